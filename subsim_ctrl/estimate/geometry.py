"""Geometry files: the hull, appendages, mass and propulsion of a design, strictly read.

A geometry file is TOML. Lengths in m, angles in degrees where the key ends in ``_deg``;
body x is forward from the reference point (``[hull] origin_from_nose`` aft of the nose),
z down. The reader collects every problem before raising, as the boat loader does:
unknown tables or keys (with a "did you mean"), missing keys, non-finite numbers,
invalid values and non-UTF-8 text are all reported at once in one
:class:`GeometryFileError` naming the file, table and key.

Tables
------
``[design]``  name, L (reference length of the primes), rho, g, speed_kn (the reference
              speed for Reynolds numbers), notes
``[hull]``    profile = "suboff" | "offsets" | "three_part"; length (overall);
              origin_from_nose; for offsets ``xi`` and ``r`` (aft of the nose);
              for three_part ``diameter``, ``bow_length``, ``stern_length``,
              ``stern_exponent``; optional ``lift_end_radius_ratio``, ``crossflow_cd``
``[[appendages]]`` one set of identical panels each: name, kind ("sail" | "planes" |
              "rudders"), panels (azimuths: "top", "bottom", "port", "starboard"),
              x_le (body x of the root leading edge), root_chord, tip_chord (or area),
              span (exposed, per panel), sweep_le_deg, thickness_ratio, mounted_on
              ("hull" or the name of a sail), z_root (for panels mounted on a sail),
              control ("delta_s" | "delta_b" | "delta_r" | "none")
``[mass]``    m (default: neutral, rho times the displaced volume), x_G (default x_B),
              BG, k_x, k_y, k_z (radii of gyration; defaults below)
``[propulsion]`` diameter, x (propeller disc), speed_max_kn, rpm_at_speed_max,
              rpm_max, rpm_min, astern_thrust_ratio; optional wake_fraction (0.25),
              thrust_deduction (0.15) and the open-water line K_T = open_water_kt0 -
              open_water_dkt_dj J (0.45, 0.37: Wageningen B4-70 at P/D = 1.0)
``[limits]``  as the boat file's [limits]
``[geometry]`` depth_gauge, mast_head_above_sail, ballast_tanks: passed to the boat file
``[measured]`` optional: source and ``values`` (coefficient -> measured value) to compare
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from ..boats import schema
from ..errors import CoefficientProblem, FileProblemsError
from ..boats.strict import StrictReader, did_you_mean

_FOLDER = "geometries"

DESIGN_KEYS = ("name", "L", "rho", "g", "speed_kn", "notes")
HULL_KEYS = ("profile", "length", "origin_from_nose", "xi", "r", "diameter", "bow_length",
             "stern_length", "stern_exponent", "lift_end_radius_ratio", "crossflow_cd")
PROFILES = ("suboff", "offsets", "three_part")
APPENDAGE_KEYS = ("name", "kind", "panels", "x_le", "root_chord", "tip_chord", "area", "span",
                  "sweep_le_deg", "thickness_ratio", "mounted_on", "z_root", "control",
                  "sizing_rule")
KINDS = ("sail", "planes", "rudders")
AZIMUTHS = ("top", "bottom", "port", "starboard")
CONTROLS = ("delta_s", "delta_b", "delta_r", "none")
MASS_KEYS = ("m", "x_G", "BG", "k_x", "k_y", "k_z")
PROPULSION_KEYS = ("diameter", "x", "speed_max_kn", "rpm_at_speed_max", "rpm_max", "rpm_min",
                   "astern_thrust_ratio", "wake_fraction", "thrust_deduction", "open_water_kt0",
                   "open_water_dkt_dj")
GEOMETRY_KEYS = ("depth_gauge", "mast_head_above_sail", "ballast_tanks")
MEASURED_KEYS = ("source", "values")
TOP = ("design", "hull", "appendages", "mass", "propulsion", "limits", "geometry", "measured")
TOP_REQUIRED = ("design", "hull", "mass", "propulsion", "limits")


class GeometryFileError(FileProblemsError):
    """A geometry file is malformed (see :class:`~subsim_ctrl.errors.FileProblemsError`)."""

    KIND = "geometry"


@dataclass(frozen=True)
class HullSpec:
    """The hull: a profile (xi aft of the nose, r) [m] and the body reference point."""

    profile: str
    length: float
    origin_from_nose: float
    xi: tuple[float, ...] = ()
    r: tuple[float, ...] = ()
    diameter: float = math.nan
    bow_length: float = math.nan
    stern_length: float = math.nan
    stern_exponent: float = 2.0
    lift_end_radius_ratio: float | None = None
    crossflow_cd: float | None = None


@dataclass(frozen=True)
class AppendageSpec:
    """One set of identical panels (m, rad; x body, forward positive, of the root leading edge)."""

    name: str
    kind: str
    panels: tuple[str, ...]
    x_le: float
    root_chord: float
    tip_chord: float
    span: float
    sweep_le: float
    thickness_ratio: float
    mounted_on: str
    z_root: float | None
    control: str
    sizing_rule: str = ""

    @property
    def panel_area(self) -> float:
        """Planform area of one panel [m^2]."""
        return 0.5 * (self.root_chord + self.tip_chord) * self.span

    @property
    def mean_chord(self) -> float:
        """Mean aerodynamic chord [m] of the trapezoidal panel."""
        lam = self.tip_chord / self.root_chord
        return 2 / 3 * self.root_chord * (1 + lam + lam * lam) / (1 + lam)

    @property
    def x_quarter_mac(self) -> float:
        """Body x [m] of the quarter point of the mean aerodynamic chord."""
        lam = self.tip_chord / self.root_chord
        y_mac = self.span / 3 * (1 + 2 * lam) / (1 + lam)
        return self.x_le - y_mac * math.tan(self.sweep_le) - 0.25 * self.mean_chord

    @property
    def half_chord_sweep(self) -> float:
        """Sweep of the half-chord line [rad]."""
        dx = self.span * math.tan(self.sweep_le) + 0.5 * (self.tip_chord - self.root_chord)
        return math.atan2(dx, self.span)


@dataclass(frozen=True)
class MassSpec:
    """Mass (None: neutral), x_G (None: at x_B), BG [m], radii of gyration [m] (None: defaults)."""

    m: float | None
    x_G: float | None
    BG: float
    k_x: float | None
    k_y: float | None
    k_z: float | None


@dataclass(frozen=True)
class PropulsionSpec:
    """Propeller disc (diameter, body x [m]) and the rpm-to-speed map."""

    diameter: float
    x: float
    speed_max_kn: float
    rpm_at_speed_max: float
    rpm_max: float
    rpm_min: float
    astern_thrust_ratio: float
    wake_fraction: float = 0.25
    thrust_deduction: float = 0.15
    open_water_kt0: float = 0.45
    open_water_dkt_dj: float = 0.37


@dataclass(frozen=True)
class Design:
    """A whole geometry file, validated."""

    name: str
    path: str
    L: float
    rho: float
    g: float
    speed_kn: float
    hull: HullSpec
    appendages: tuple[AppendageSpec, ...]
    mass: MassSpec
    propulsion: PropulsionSpec
    limits: Mapping[str, float]
    geometry: Mapping[str, Any]
    measured_source: str = ""
    measured: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    notes: str = ""


def list_geometries() -> list[str]:
    """Names of the shipped geometry files, sorted."""
    folder = resources.files(__package__) / _FOLDER
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def geometry_path(name_or_path: str | Path) -> Path:
    """A shipped geometry name or a path to a TOML file (GeometryFileError if neither)."""
    text = str(name_or_path)
    if text in list_geometries():
        return Path(str(resources.files(__package__) / _FOLDER / f"{text}.toml"))
    path = Path(text)
    if path.is_file():
        return path
    raise GeometryFileError(text, [CoefficientProblem(
        "file", None, "no such file, and not a shipped geometry ("
        + ", ".join(list_geometries()) + ")" + did_you_mean(text, list_geometries()))])


def load_geometry(name_or_path: str | Path) -> Design:
    """Read and validate a geometry file.

    Raises
    ------
    GeometryFileError
        Listing every problem found (table and key named).
    """
    path = geometry_path(name_or_path)
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GeometryFileError(str(path), [CoefficientProblem(
            "file", None, f"not UTF-8 text (byte {exc.start}): save the file as UTF-8")]) from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise GeometryFileError(str(path), [CoefficientProblem("file", None, f"not valid TOML: {exc}")]) from None
    return _Reader(str(path), doc).design()


class _Reader(StrictReader):
    """Reads one parsed geometry document, collecting every problem."""

    def string(self, name: str, t: dict, key: str, default: str = "", choices=None) -> str:
        v = t.get(key, default)
        if not isinstance(v, str):
            self.problem(name, key, f"must be a string, got {v!r}")
            return default
        if choices is not None and v not in choices:
            self.problem(name, key, f"must be one of {', '.join(choices)}, got {v!r}"
                         + did_you_mean(v, choices))
        return v

    # --- tables ---------------------------------------------------------------------------
    def design(self) -> Design:
        self.check_keys("file", self.doc, TOP, TOP_REQUIRED)
        d = self.table("design")
        self.check_keys("design", d, DESIGN_KEYS, ("name", "L", "rho", "g", "speed_kn"))
        name = self.string("design", d, "name", Path(self.path).stem)
        L = self.number("design", d, "L", positive=True)
        rho = self.number("design", d, "rho", positive=True)
        g = self.number("design", d, "g", positive=True)
        speed_kn = self.number("design", d, "speed_kn", positive=True)
        hull = self.hull()
        apps = self.appendages(hull)
        mass = self.mass()
        prop = self.propulsion()
        limits = self.limits()
        geo = self.geometry()
        meas = self.table("measured", required=False)
        self.check_keys("measured", meas, MEASURED_KEYS)
        values = meas.get("values", {})
        if not isinstance(values, dict):
            self.problem("measured", "values", "must be a table of coefficient = value")
            values = {}
        measured = {}
        for key in values:
            if key not in schema.COEFFICIENT_KEYS:
                self.problem("measured.values", key, "not a coefficient" + did_you_mean(key, schema.COEFFICIENT_KEYS))
            else:
                measured[key] = self.number("measured.values", values, key)
        notes = self.string("design", d, "notes", "")
        if self.problems:
            raise GeometryFileError(self.path, self.problems)
        return Design(name=name, path=self.path, L=L, rho=rho, g=g, speed_kn=speed_kn, hull=hull,
                      appendages=apps, mass=mass, propulsion=prop, limits=MappingProxyType(limits),
                      geometry=MappingProxyType(geo), measured_source=self.string("measured", meas, "source", ""),
                      measured=MappingProxyType(measured), notes=notes)

    def hull(self) -> HullSpec:
        h = self.table("hull")
        self.check_keys("hull", h, HULL_KEYS, ("profile", "length", "origin_from_nose"))
        profile = self.string("hull", h, "profile", "suboff", PROFILES)
        length = self.number("hull", h, "length", positive=True)
        origin = self.number("hull", h, "origin_from_nose", minimum=0.0)
        if origin > length:
            self.problem("hull", "origin_from_nose", f"must lie on the hull (0 to {length:g} m), got {origin:g}")
        kw: dict[str, Any] = {}
        if profile == "offsets":
            xi, r = self.numbers("hull", h, "xi", min_length=3), self.numbers("hull", h, "r", min_length=3)
            if len(xi) != len(r):
                self.problem("hull", None, f"xi has {len(xi)} entries but r has {len(r)}")
            if any(b <= a for a, b in zip(xi, xi[1:])):
                self.problem("hull", "xi", "stations must increase from the nose aft")
            if any(v < 0 for v in r):
                self.problem("hull", "r", "radii must be >= 0")
            kw.update(xi=xi, r=r)
        elif profile == "three_part":
            for key in ("diameter", "bow_length", "stern_length"):
                if key not in h:
                    self.problem("hull", key, "needed by profile = \"three_part\"")
                kw[key] = self.number("hull", h, key, default=math.nan, positive=True)
            kw["stern_exponent"] = self.number("hull", h, "stern_exponent", default=2.0, positive=True)
            if kw["bow_length"] + kw["stern_length"] > length:
                self.problem("hull", "stern_length", "bow_length + stern_length exceeds the length")
        lift = self.number("hull", h, "lift_end_radius_ratio", default=-1.0)
        if "lift_end_radius_ratio" in h and not 0 < lift < 1:
            self.problem("hull", "lift_end_radius_ratio", f"must be between 0 and 1, got {lift:g}")
        cd = self.number("hull", h, "crossflow_cd", default=-1.0)
        if "crossflow_cd" in h and cd <= 0:
            self.problem("hull", "crossflow_cd", f"must be positive, got {cd:g}")
        return HullSpec(profile=profile, length=length, origin_from_nose=origin,
                        lift_end_radius_ratio=lift if lift > 0 else None,
                        crossflow_cd=cd if cd > 0 else None, **kw)

    def appendages(self, hull: HullSpec) -> tuple[AppendageSpec, ...]:
        raw = self.doc.get("appendages", [])
        if not isinstance(raw, list):
            self.problem("appendages", None, "must be an array of tables [[appendages]]")
            return ()
        out, names = [], set()
        for i, a in enumerate(raw):
            name = f"appendages[{i}]"
            if not isinstance(a, dict):
                self.problem(name, None, "must be a table")
                continue
            self.check_keys(name, a, APPENDAGE_KEYS, ("name", "kind", "panels", "x_le", "root_chord", "span"))
            label = self.string(name, a, "name", f"appendage{i}")
            if label in names:
                self.problem(name, "name", f"duplicate name {label!r}")
            names.add(label)
            kind = self.string(name, a, "kind", "planes", KINDS)
            panels = a.get("panels", [])
            if not isinstance(panels, list) or not panels:
                self.problem(name, "panels", "must be a non-empty array of azimuths")
                panels = []
            for p in panels:
                if p not in AZIMUTHS:
                    self.problem(name, "panels", f"unknown azimuth {p!r}: one of {', '.join(AZIMUTHS)}"
                                 + did_you_mean(str(p), AZIMUTHS))
            if kind == "planes" and any(p in ("top", "bottom") for p in panels):
                self.problem(name, "panels", "planes are horizontal: port and/or starboard")
            if kind in ("sail", "rudders") and any(p in ("port", "starboard") for p in panels):
                self.problem(name, "panels", f"a {kind} set is vertical: top and/or bottom")
            root = self.number(name, a, "root_chord", positive=True)
            span = self.number(name, a, "span", positive=True)
            if "tip_chord" in a and "area" in a:
                self.problem(name, "area", "give tip_chord or area, not both")
            if "area" in a:
                area = self.number(name, a, "area", positive=True)
                tip = 2 * area / span - root if span > 0 else math.nan
                if not tip > 0:
                    self.problem(name, "area", f"area {area:g} m^2 with root chord {root:g} m and span "
                                 f"{span:g} m gives a tip chord <= 0")
            else:
                tip = self.number(name, a, "tip_chord", default=root, positive=True)
            control = self.string(name, a, "control", "none", CONTROLS)
            if kind == "sail" and control != "none":
                self.problem(name, "control", "a sail is fixed: control = \"none\"")
            mounted = self.string(name, a, "mounted_on", "hull")
            z_root = self.number(name, a, "z_root", default=math.nan)
            if mounted != "hull":
                if mounted not in names or not any(o.name == mounted and o.kind == "sail" for o in out):
                    self.problem(name, "mounted_on", f"{mounted!r} is not a sail listed before this set")
                if "z_root" not in a:
                    self.problem(name, "z_root", "needed for panels mounted on a sail (body z, negative up)")
            x_le = self.number(name, a, "x_le")
            if hull.length == hull.length and not (hull.origin_from_nose - hull.length <= x_le <= hull.origin_from_nose):
                self.problem(name, "x_le", f"{x_le:g} m is off the hull (body x from "
                             f"{hull.origin_from_nose - hull.length:g} to {hull.origin_from_nose:g} m)")
            out.append(AppendageSpec(
                name=label, kind=kind, panels=tuple(panels), x_le=x_le, root_chord=root, tip_chord=tip,
                span=span, sweep_le=math.radians(self.number(name, a, "sweep_le_deg", default=0.0)),
                thickness_ratio=self.number(name, a, "thickness_ratio", default=0.12, positive=True),
                mounted_on=mounted, z_root=None if math.isnan(z_root) else z_root, control=control,
                sizing_rule=self.string(name, a, "sizing_rule", "")))
        return tuple(out)

    def mass(self) -> MassSpec:
        t = self.table("mass")
        self.check_keys("mass", t, MASS_KEYS, ("BG",))
        opt = {k: (self.number("mass", t, k, positive=True) if k in t else None)
               for k in ("m", "k_x", "k_y", "k_z")}
        x_G = self.number("mass", t, "x_G") if "x_G" in t else None
        return MassSpec(m=opt["m"], x_G=x_G, BG=self.number("mass", t, "BG", default=0.0, minimum=0.0),
                        k_x=opt["k_x"], k_y=opt["k_y"], k_z=opt["k_z"])

    def propulsion(self) -> PropulsionSpec:
        t = self.table("propulsion")
        self.check_keys("propulsion", t, PROPULSION_KEYS, PROPULSION_KEYS[:6])
        n = lambda k, **kw: self.number("propulsion", t, k, **kw)  # noqa: E731
        return PropulsionSpec(diameter=n("diameter", positive=True), x=n("x"),
                              speed_max_kn=n("speed_max_kn", positive=True),
                              rpm_at_speed_max=n("rpm_at_speed_max", positive=True),
                              rpm_max=n("rpm_max", positive=True), rpm_min=n("rpm_min"),
                              astern_thrust_ratio=n("astern_thrust_ratio", default=0.6, positive=True),
                              wake_fraction=n("wake_fraction", default=0.25, minimum=0.0),
                              thrust_deduction=n("thrust_deduction", default=0.15, minimum=0.0),
                              open_water_kt0=n("open_water_kt0", default=0.45, positive=True),
                              open_water_dkt_dj=n("open_water_dkt_dj", default=0.37, positive=True))

    def limits(self) -> dict[str, float]:
        t = self.table("limits")
        required = [k for k in schema.LIMITS_KEYS if k != "stall_angle_deg"]
        self.check_keys("limits", t, schema.LIMITS_KEYS, required)
        return {k: self.number("limits", t, k, minimum=0.0) for k in schema.LIMITS_KEYS if k in t}

    def geometry(self) -> dict:
        t = self.table("geometry", required=False)
        self.check_keys("geometry", t, GEOMETRY_KEYS)
        out: dict[str, Any] = {}
        if "depth_gauge" in t:
            g = t["depth_gauge"]
            if not isinstance(g, dict):
                self.problem("geometry", "depth_gauge", "must be a table {x, y, z}")
            else:
                self.check_keys("geometry.depth_gauge", g, schema.POINT_KEYS, schema.POINT_KEYS)
                out["depth_gauge"] = {k: self.number("geometry.depth_gauge", g, k) for k in schema.POINT_KEYS}
        if "mast_head_above_sail" in t:
            out["mast_head_above_sail"] = self.number("geometry", t, "mast_head_above_sail", minimum=0.0)
        tanks = t.get("ballast_tanks", [])
        if not isinstance(tanks, list):
            self.problem("geometry", "ballast_tanks", "must be an array of tables")
            tanks = []
        clean = []
        for i, tk in enumerate(tanks):
            name = f"geometry.ballast_tanks[{i}]"
            if not isinstance(tk, dict):
                self.problem(name, None, "must be a table")
                continue
            self.check_keys(name, tk, schema.TANK_KEYS, schema.TANK_KEYS)
            row = {"name": self.string(name, tk, "name", f"tank{i}")}
            row.update({k: self.number(name, tk, k) for k in schema.TANK_KEYS[1:]})
            clean.append(row)
        out["ballast_tanks"] = tuple(clean)
        return out
