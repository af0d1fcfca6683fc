"""The subsim command line: summaries, the open-loop run and error reporting."""

from __future__ import annotations

from subsim_ctrl.cli import main


def test_boats_lists_every_shipped_boat(capsys):
    assert main(["boats"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == ["dsrv", "generic", "nps_auv2", "suboff_model"]
    generic = lines[1]
    assert "L_OA  71.56 m" in generic and "3222.7 t" in generic and "Roddy" in generic


def test_show_prints_particulars_and_provenance(capsys):
    assert main(["show", "generic"]) == 0
    out = capsys.readouterr().out
    assert "m' = 0.018333" in out
    assert "BG 0.400 m" in out
    assert "Roddy" in out and "M_w +0.010324" in out


def test_openloop_prints_a_table_and_writes_the_summary(tmp_path, capsys):
    out_file = tmp_path / "s.txt"
    assert main(["openloop", "--duration", "60", "--delta-r-deg", "10", "--at", "10",
                 "--out", str(out_file)]) == 0
    out = capsys.readouterr().out
    assert "depth [m]" in out and str(out_file) in out
    last = out_file.read_text().strip().splitlines()[-1].split()
    assert float(last[0]) == 60.0
    assert float(last[4]) < -10.0          # positive rudder turns the boat to port: heading falls


def test_bad_boat_is_a_clear_error(capsys):
    assert main(["show", "no-such-boat"]) == 2
    err = capsys.readouterr().err
    assert "no-such-boat" in err and "not a shipped boat" in err
