"""Geometry files: strict reading, and the written boat file passes the strict boat loader."""

from __future__ import annotations

import math
import warnings

import pytest

import subsim_ctrl as sc
from subsim_ctrl.boats import schema
from subsim_ctrl.estimate import (GeometryFileError, OutputExistsError, estimate, geometry_path,
                                  load_geometry, write_boat)
from subsim_ctrl.estimate.provenance import METHODS


def _text(name="suboff"):
    return geometry_path(name).read_text(encoding="utf-8")


def test_all_problems_at_once_with_did_you_mean(tmp_path):
    bad = _text().replace("root_chord = 0.3683", "root_chrd = 0.3683").replace("BG = 0.0243", "BG = nan")
    bad = bad.replace('kind = "rudders"', 'kind = "ruders"')
    p = tmp_path / "bad.toml"
    p.write_text(bad, encoding="utf-8")
    with pytest.raises(GeometryFileError) as info:
        load_geometry(p)
    msg = str(info.value)
    assert str(p) in msg
    assert "root_chrd" in msg and "did you mean 'root_chord'" in msg
    assert "[mass] BG" in msg and "finite" in msg
    assert "'rudders'" in msg
    assert len(info.value.problems) >= 4


def test_non_utf8_refused(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(_text().replace("# suboff", "# suboff \xe9t\xe9").encode("latin-1"))
    with pytest.raises(GeometryFileError, match="UTF-8"):
        load_geometry(p)


def test_unknown_name_is_an_error_naming_it():
    with pytest.raises(GeometryFileError, match="no_such_boat"):
        load_geometry("no_such_boat")


@pytest.mark.parametrize("name", ["suboff", "generic"])
def test_written_boat_is_strict_and_complete(tmp_path, name):
    est = estimate(load_geometry(name))
    assert set(est.coefficients) == set(schema.COEFFICIENT_KEYS)
    assert all(math.isfinite(v) for v in est.coefficients.values())
    path = write_boat(est, tmp_path / f"{name}.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no odd-sign warnings either
        boat = sc.load_boat(path)
    assert not boat.provenance.absent_means_zero
    assert set(boat.provenance.values) == set(schema.COEFFICIENT_KEYS)
    for k, v in boat.coefficients.items():
        assert v == pytest.approx(est.coefficients[k], rel=1e-5, abs=1e-12)
    with pytest.raises(OutputExistsError, match=str(path)):
        write_boat(est, path)
    write_boat(est, path, force=True)


def test_methods_cover_only_contract_keys():
    assert set(METHODS) <= set(schema.COEFFICIENT_KEYS)


def test_signs_of_the_physics(tmp_path):
    """Stern surfaces damp and stabilise; the sail raises the side force and rolls the boat."""
    est = estimate(load_geometry("generic"))
    c = est.coefficients
    assert c["Z_w"] < 0 and c["Y_v"] < 0 and c["M_q"] < 0 and c["N_r"] < 0 and c["K_p"] < 0
    assert c["M_w"] > 0 and c["N_v"] < 0                 # Munk moment destabilising
    assert c["Z_ds"] < 0 and c["M_ds"] < 0               # +delta_s: bow down
    assert c["Z_db"] < 0 and c["M_db"] > 0               # +delta_b: bow up
    assert c["Y_dr"] > 0 and c["N_dr"] < 0               # +delta_r: yaw to port
    assert c["K_v"] < 0                                  # sail above the axis
    parts = {p.name: p.values for p in est.contributions}
    ideal, tilt = parts["added mass"], parts["lift tilt"]
    assert ideal["X_wq"] == pytest.approx(c["Z_wdot"]) and ideal["X_vr"] == pytest.approx(-c["Y_vdot"])
    # the lift leans forward at incidence (L alpha - D_i > 0): drift alone eases the axial force,
    # and the stern surfaces' lever arm takes some of the ideal-fluid X_vr back
    assert tilt["X_vv"] > 0 and tilt["X_ww"] > 0 and tilt["X_rr"] > 0 and tilt["X_qq"] > 0
    assert tilt["X_vr"] < 0 and tilt["X_wq"] > 0
    assert c["X_vr"] == pytest.approx(ideal["X_vr"] + tilt["X_vr"])
    assert abs(c["Y_v"]) > abs(c["Z_w"])                 # the sail adds side force


def test_estimate_command_refuses_to_overwrite(tmp_path, capsys):
    from subsim_ctrl.cli import main

    out = tmp_path / "s.toml"
    assert main(["estimate", "suboff", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "Z_w" in printed and "Roddy" in printed and "%" in printed
    assert main(["estimate", "suboff", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(out) in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert main(["estimate", "suboff", "--out", str(out), "--force"]) == 0


def test_one_problem_is_one_line_and_several_are_counted(tmp_path):
    with pytest.raises(GeometryFileError) as info:
        load_geometry("no_such_boat")
    assert str(info.value).splitlines() == [f"no_such_boat: {info.value.problems[0]}"]
    bad = _text().replace("root_chord = 0.3683", "root_chrd = 0.3683").replace("BG = 0.0243", "BG = nan")
    p = tmp_path / "bad.toml"
    p.write_text(bad, encoding="utf-8")
    with pytest.raises(GeometryFileError) as info:
        load_geometry(p)
    first, *rest = str(info.value).splitlines()
    assert first == f"{p}: {len(info.value.problems)} problems in the geometry file"
    assert len(rest) == len(info.value.problems)
