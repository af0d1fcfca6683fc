"""Bring your own boat: copy a shipped file, change it, load it strictly, trim and analyse it.

    python examples/own_boat.py [OUT_DIR]

Here the generic boat gets bigger sail planes and 20 t of out-of-trim weight forward; the
strict loader checks the file, and the trim shows how the planes take the load.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import subsim_ctrl as sc
from subsim_ctrl.boats.loader import boat_path
from subsim_ctrl.linear.analysis import critical_speed, stability_indices
from subsim_ctrl.linear.report import trim_report


def make_file(out_dir: Path) -> Path:
    text = boat_path("generic").read_text()
    text = text.replace('name = "generic"', 'name = "my_boat"')
    text = re.sub(r"^Z_db = .*$", "Z_db = -0.0045", text, count=1, flags=re.M)
    text = re.sub(r"^M_db = .*$", "M_db = 0.00108", text, count=1, flags=re.M)
    text = re.sub(r"^x_G = .*$", "x_G = 0.05", text, count=1, flags=re.M)
    text = re.sub(r"^B = .*$", "B = 31418487.0    # N: 20 t heavy", text, count=1, flags=re.M)
    path = out_dir / "my_boat.toml"
    path.write_text(text)
    return path


def main(out_dir: str = "runs") -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    boat = sc.load_boat(make_file(out))
    model = sc.build_model(boat)
    tp = sc.trim(model, speed_kn=8, depth=50.0, plane_share="stern_only")
    print(trim_report(tp, boat))
    idx = stability_indices(boat)
    print(f"G_v {idx.G_v:+.3f}, G_h {idx.G_h:+.3f}, stern-plane critical speed "
          f"{critical_speed(boat) / 0.514444:.2f} kn")
    return {"boat": boat, "trim": tp}


if __name__ == "__main__":
    main(*sys.argv[1:])
