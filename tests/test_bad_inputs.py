"""Bad input on every subcommand: exit 2, one `subsim: error:` line naming the flag, file or key,
no traceback, nothing silently replaced, and nothing finished lost."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from subsim_ctrl.cli import main

GOOD_BOAT = (Path(__file__).resolve().parents[1] / "subsim_ctrl" / "boats" / "data" / "dsrv.toml").read_text()


def boat_with(tmp_path: Path, old: str, new: str) -> str:
    """A copy of a shipped boat file with one line changed; its path."""
    assert old in GOOD_BOAT, old
    path = tmp_path / "boat.toml"
    path.write_text(GOOD_BOAT.replace(old, new, 1))
    return str(path)


def scenario_file(tmp_path: Path, text: str) -> str:
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    return str(path)


# (argv, what the one error line must name). {tmp} is a fresh folder.
CASES = [
    # run: every flag override goes through the scenario validator
    (["run", "periscope-depth", "--speed-kn", "0"], "--speed-kn"),
    (["run", "periscope-depth", "--speed-kn", "-3"], "--speed-kn"),
    (["run", "periscope-depth", "--speed-kn", "100"], "--speed-kn"),
    (["run", "periscope-depth", "--speed-kn", "nan"], "--speed-kn"),
    (["run", "periscope-depth", "--speed-kn", "inf"], "--speed-kn"),
    (["run", "periscope-depth", "--depth", "-10"], "--depth"),
    (["run", "periscope-depth", "--depth", "0"], "--depth"),
    (["run", "periscope-depth", "--depth", "5000"], "--depth"),
    (["run", "periscope-depth", "--depth", "nan"], "--depth"),
    (["run", "periscope-depth", "--duration", "-5"], "--duration"),
    (["run", "periscope-depth", "--duration", "0"], "--duration"),
    (["run", "periscope-depth", "--duration", "nan"], "--duration"),
    (["run", "periscope-depth", "--duration", "1e9"], "--duration"),
    (["run", "periscope-depth", "--seed", "-1"], "--seed"),
    (["run", "periscope-depth", "--sea-state", "-1"], "--sea-state"),
    (["run", "periscope-depth", "--sea-state", "9"], "--sea-state"),
    (["run", "periscope-depth", "--heading-deg", "nan"], "--heading-deg"),
    (["run", "periscope-depth", "--heading-deg", "1e6"], "--heading-deg"),
    (["run", "sternplane-jam", "--jam-deg", "nan"], "--jam-deg"),
    (["run", "sternplane-jam", "--jam-deg", "60"], "--jam-deg"),
    (["run", "sternplane-jam", "--jam-time", "-1"], "--jam-time"),
    (["run", "sternplane-jam", "--recovery", "pray"], "--recovery"),
    (["run", "no-such-scenario"], "no-such-scenario"),
    (["run", "periscope-dept"], "did you mean 'periscope-depth'"),
    (["run", "periscope-depth", "--out", "{tmp}/run.txt"], "must end in .rrd"),
    (["run", "periscope-depth", "--out", "{tmp}"], "must end in .rrd"),
    (["run", "periscope-depth", "--out", "{tmp}/existing.rrd/x.rrd"], "is a file"),
    (["run", "periscope-depth", "--out", "{tmp}/existing.rrd"], "--force"),
    (["run", "periscope-depth", "--boat", "no-such-boat"], "no-such-boat"),
    (["run", "periscope-depth", "--estimator", "magic"], "--estimator"),
    (["run", "periscope-depth", "--depth-autopilot", "magic"], "--depth-autopilot"),
    (["run", "{tmp}/bad-scenario-speed.toml"], "[initial] speed_kn"),
    (["run", "{tmp}/bad-scenario-rate.toml"], "controller_rate_hz"),
    (["run", "{tmp}/bad-scenario-jam.toml"], "[jams[0]] angle_deg"),
    (["run", "{tmp}/bad-scenario-utf8.toml"], "UTF-8"),
    (["run", "{tmp}/bad-scenario-toml.toml"], "not valid TOML"),
    (["run", "{tmp}/bad-scenario-key.toml"], "did you mean 'duration'"),
    (["run", "{tmp}/bad-scenario-tanks.toml"], "[ballast[0]] tanks"),
    (["run", "{tmp}/bad-scenario-seed.toml"], "[scenario] seed"),
    (["run", "{tmp}/bad-scenario-rpm.toml"], "[orders.rpm[0]] rpm"),
    # manoeuvre: no flag replaced by a default, angles within the boat's limits
    (["manoeuvre", "turning-circle", "--rudder-deg", "90"], "--rudder-deg"),
    (["manoeuvre", "turning-circle", "--rudder-deg", "nan"], "--rudder-deg"),
    (["manoeuvre", "turning-circle", "--speed-kn", "0"], "--speed-kn"),
    (["manoeuvre", "turning-circle", "--speed-kn", "40"], "--speed-kn"),
    (["manoeuvre", "turning-circle", "--depth", "-5"], "--depth"),
    (["manoeuvre", "zigzag", "--rudder-deg", "45"], "--rudder-deg"),
    (["manoeuvre", "limit-dive", "--stern-plane-deg", "-60"], "--stern-plane-deg"),
    (["manoeuvre", "sternplane-jam-recovery", "--jam-deg", "80"], "--jam-deg"),
    (["manoeuvre", "turning-circle", "--out", "{tmp}"], "must end in .rrd"),
    (["manoeuvre", "turning-circle", "--out", "{tmp}/existing.rrd"], "--force"),
    (["manoeuvre", "turning-circle", "--boat", "{tmp}/boat-diameter.toml"], "[geometry] diameter"),
    (["manoeuvre", "load-supportability", "--speeds-kn", "2:16:0"], "--speeds-kn"),
    # campaign: grids, chunking, folders, resume
    (["campaign", "--sea-states", "3.7", "--out", "{tmp}/c"], "--sea-states"),
    (["campaign", "--sea-states", "9", "--out", "{tmp}/c"], "--sea-states"),
    (["campaign", "--sea-states", "3,3", "--out", "{tmp}/c"], "repeat"),
    (["campaign", "--headings-deg", "0:180:0", "--out", "{tmp}/c"], "--headings-deg"),
    (["campaign", "--headings-deg", "180:0:45", "--out", "{tmp}/c"], "--headings-deg"),
    (["campaign", "--headings-deg", "a,b", "--out", "{tmp}/c"], "--headings-deg"),
    (["campaign", "--speeds-kn", "0", "--out", "{tmp}/c"], "--speeds-kn"),
    (["campaign", "--speeds-kn", "99", "--out", "{tmp}/c"], "--speeds-kn"),
    (["campaign", "--seeds", "-3,1", "--out", "{tmp}/c"], "--seeds"),
    (["campaign", "--chunk", "0", "--out", "{tmp}/c"], "--chunk"),
    (["campaign", "--duration", "-1", "--out", "{tmp}/c"], "duration"),
    (["campaign", "--speeds-kn", "0:1e9:1", "--out", "{tmp}/c"], "--speeds-kn"),
    (["campaign", "--jam-deg", "10", "--out", "{tmp}/c"], "has no [[jams]]"),
    (["campaign", "--chunk", "100000", "--duration", "80000", "--out", "{tmp}/c"], "GB of records"),
    (["campaign", "--resume", "{tmp}/missing"], "no such campaign folder"),
    (["campaign", "--resume", "{tmp}"], "no campaign.json"),
    (["campaign", "--resume", "{tmp}/broken-campaign"], "not a valid campaign"),
    (["campaign", "--out", "{tmp}/existing.rrd"], "is a file"),
    (["campaign", "--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1", "--sea-states", "3",
      "--headings-deg", "180", "--speeds-kn", "6", "--seeds", "1", "--duration", "10", "--out", "{tmp}/c"],
     "--scheduler"),
    # openloop, design, trim, linearize, seaway, show, review, estimate
    (["openloop", "--speed-kn", "0"], "--speed-kn"),
    (["openloop", "--duration", "nan"], "--duration"),
    (["openloop", "--dt", "0"], "--dt"),
    (["openloop", "--rudder-deg", "45"], "--rudder-deg"),
    (["openloop", "--out", "{tmp}"], "is a folder"),
    (["openloop", "--out", "{tmp}/existing.rrd/x.txt"], "is a file"),
    (["openloop", "--out", "{tmp}/existing.rrd"], "--force"),
    (["design", "--speed-kn", "50"], "--speed-kn"),
    (["design", "--sea-state", "12"], "--sea-state"),
    (["design", "--rate-hz", "0"], "--rate-hz"),
    (["design", "--plots", "{tmp}/existing.rrd"], "--plots"),
    (["show", "--boat", "no-such-boat"], "no-such-boat"),
    (["show", "--boat", "{tmp}/boat-utf8.toml"], "UTF-8"),
    (["show", "--boat", "{tmp}/boat-nan.toml"], "[mass] m"),
    (["show", "--boat", "{tmp}/boat-speeds.toml"], "speed_min_kn"),
    (["show", "--boat", "{tmp}/boat-rpm.toml"], "u_c_per_rpm"),
    (["show", "--boat", "{tmp}/boat-wb.toml"], "out_of_trim"),
    (["show", "--boat", "{tmp}/boat-tanks.toml"], "ballast_tanks"),
    (["show", "--boat", "{tmp}/boat-diameter.toml"], "[geometry] diameter"),
    (["review", "{tmp}/missing.rrd"], "missing.rrd"),
    (["review", "{tmp}/existing.rrd"], "existing.rrd"),
]


@pytest.fixture
def workspace(tmp_path):
    """Files the cases refer to: an existing output, bad scenarios, bad boats, a broken campaign."""
    (tmp_path / "existing.rrd").write_bytes(b"not a log")
    scen = "[scenario]\nname = \"bad\"\nduration = 20.0\n"
    for name, text in {
        "speed": scen + "[initial]\nspeed_kn = -2.0\n",
        "rate": scen + "dt = 0.5\ncontroller_rate_hz = 10.0\n",
        "jam": scen + "[[jams]]\nsurface = \"delta_s\"\nangle_deg = \"lots\"\ntime = 5.0\n",
        "toml": "[scenario\n",
        "key": "[scenario]\nduraton = 5\n",
        "tanks": scen + "[[ballast]]\ntime = 1.0\naction = \"blow\"\ntanks = [1, 2]\n",
        "seed": "[scenario]\nseed = 1.5\n",
        "rpm": scen + "[[orders.rpm]]\ntime = 1.0\nrpm = \"flank\"\n",
    }.items():
        (tmp_path / f"bad-scenario-{name}.toml").write_text(text)
    (tmp_path / "bad-scenario-utf8.toml").write_bytes(b"[scenario]\nname = \"\xff\xfe\"\n")
    (tmp_path / "boat-utf8.toml").write_bytes(GOOD_BOAT.encode().replace(b"DSRV", b"\xff\xfe", 1))
    variants = {
        "nan": ("m = ", "m = nan #"),
        "speeds": ("speed_min_kn = ", "speed_min_kn = 99 #"),
        "rpm": ("u_c_per_rpm = ", "u_c_per_rpm = 0.0 #"),
        "wb": ("B = ", "B = 7.0 #"),
        "diameter": ("diameter = ", "diameter = -2.4 #"),
    }
    for name, (old, new) in variants.items():
        src = boat_with(tmp_path, old, new)
        Path(src).rename(tmp_path / f"boat-{name}.toml")
    tank_text = GOOD_BOAT + "\n[[geometry.ballast_tanks]]\n" if "ballast_tanks" not in GOOD_BOAT else GOOD_BOAT
    (tmp_path / "boat-tanks.toml").write_text(tank_text.replace("[geometry]\n", "[geometry]\nballast_tanks = [1, 2]\n", 1))
    broken = tmp_path / "broken-campaign"
    broken.mkdir()
    (broken / "campaign.json").write_text("{not json")
    return tmp_path


@pytest.mark.parametrize("argv, names", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_bad_input_is_one_named_line_and_exit_2(workspace, capsys, argv, names):
    argv = [a.replace("{tmp}", str(workspace)) for a in argv]
    before = sorted(p.name for p in workspace.iterdir())
    try:
        code = main(argv + ["--quiet"] if argv[0] in ("run", "campaign") else argv)
    except SystemExit as exc:                 # argparse's own errors (a choice not offered)
        code = exc.code
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("subsim") and "error" in ln]
    assert code == 2, err
    assert lines, err
    assert "Traceback" not in err
    assert any(names in ln for ln in lines), err
    assert all(len(ln) < 400 for ln in lines)
    after = sorted(p.name for p in workspace.iterdir())
    assert set(before) <= set(after)                       # nothing that was there is lost
    assert (workspace / "existing.rrd").read_bytes() == b"not a log"      # nor overwritten
    assert not (workspace / "c").exists()                  # a failed start leaves nothing behind


def test_there_are_at_least_80_cases_over_every_subcommand():
    assert len(CASES) >= 80
    commands = {c[0][0] for c in CASES}
    assert {"run", "manoeuvre", "campaign", "openloop", "design", "show", "review"} <= commands


def test_zero_is_a_value_not_a_default(tmp_path, capsys):
    """--rudder-deg 0 is run as 0 (no turn), not replaced by the 20 deg default."""
    out = tmp_path / "tc.rrd"
    assert main(["openloop", "--duration", "30", "--rudder-deg", "0", "--out", str(tmp_path / "s.txt")]) == 0
    assert "delta_r 0 deg" in capsys.readouterr().out
    assert main(["manoeuvre", "pull-out", "--rudder-deg", "5", "--out", str(out)]) == 0
    from subsim_ctrl.recording import read_run

    assert abs(math.degrees(read_run(out)["delta_r"][0])) == pytest.approx(5.0, abs=1e-9)   # not 20


def test_a_diverging_run_exits_1_and_keeps_the_log(tmp_path, capsys):
    text = (Path(__file__).resolve().parents[1] / "subsim_ctrl" / "boats" / "data" / "generic.toml").read_text()
    lines, table = [], ""
    for line in text.splitlines():
        if line.startswith("["):
            table = line.strip()
        if table == "[coefficients]" and line.split("=")[0].strip() in ("Z_w", "M_q"):
            line = line.split("=")[0] + "= 3.0"
        lines.append(line)
    boat = tmp_path / "diverging.toml"
    boat.write_text("\n".join(lines) + "\n")
    out = tmp_path / "d.rrd"
    code = main(["run", "depth-change", "--boat", str(boat), "--duration", "60", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert "diverged" in err and "Traceback" not in err
    assert out.exists() and str(out) in err                # what was computed is kept
    assert not any("pitch limit" in ln for ln in err.splitlines() if "error" in ln)


def test_warnings_are_one_line(tmp_path):
    boat = boat_with(tmp_path, "M_q = ", "M_q = 0.01 #")
    proc = subprocess.run([sys.executable, "-m", "subsim_ctrl.cli", "show", "--boat", boat], capture_output=True, text=True)
    warning_lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert proc.returncode == 0
    assert warning_lines and all(ln.startswith("subsim: warning: ") for ln in warning_lines), proc.stderr
    assert "M_q" in proc.stderr


def test_a_broken_pipe_is_silent():
    proc = subprocess.run(f"{sys.executable} -m subsim_ctrl.cli show --boat generic | head -c 10", shell=True,
                          capture_output=True, text=True)
    assert proc.stderr == ""


def test_debug_shows_the_traceback(capsys):
    with pytest.raises(Exception) as err:
        main(["run", "periscope-depth", "--speed-kn", "0", "--debug"])
    assert "--speed-kn" in str(err.value)


def test_scenario_replace_validates_like_a_file():
    from subsim_ctrl.errors import ScenarioError
    from subsim_ctrl.simulation.scenario import load_scenario

    s = load_scenario("periscope-depth")
    with pytest.raises(ScenarioError, match=r"Scenario.duration: must be a finite number"):
        s.replace(duration=math.nan)
    with pytest.raises(ScenarioError, match=r"Scenario.sea_state: must be an integer"):
        s.replace(sea_state=3.7)
    assert s.replace(sea_state=0).sea_state == 0            # zero stays zero
