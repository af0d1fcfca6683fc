# The two commands a newcomer needs (see README.md). Each builds .venv on first use.
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: run test bench screenshots clean-venv

$(STAMP): pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -e '.[test]'
	$(VENV)/bin/python -m subsim_ctrl.precompile
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/subsim run periscope-depth --out runs/pd.rrd --force

test: $(STAMP)
	@$(VENV)/bin/python -m pytest -q; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "pytest collected no tests: treated as a failure"; exit 1; fi; \
	exit $$rc

# speed figures side by side in one run, the machine named (the README's speed table comes from here)
bench: $(STAMP)
	$(VENV)/bin/python tests/benchmarks/bench.py

# each default layout rendered by the real viewer to runs/screenshots/*.png (needs xvfb, mesa-vulkan-drivers)
screenshots: $(STAMP)
	$(VENV)/bin/python tests/render_layouts.py runs/screenshots

clean-venv:
	rm -rf $(VENV)
