"""Signal layouts of the rigid-body model: the one place index arithmetic lives.

The same names are the python-control signal names, the result column labels
and the rerun entity paths.

State order (Gertler & Hagen 1967 body axes, reference point origin):
    u v w [m/s]   body velocities relative to the water
    p q r [rad/s] body rates
    x y z [m]     earth position of the reference point (north, east, down; z is depth)
    phi theta psi [rad]  Euler angles, order psi-theta-phi
Input order:
    delta_s delta_b delta_r [rad]  stern planes, bow/sail planes, rudder
    u_c [m/s]                      command speed (propeller rpm expressed as the steady
                                   ahead speed it would give with zero angles)
External forcing order (body axes, about the reference point):
    X Y Z [N], K M N [N m]
"""

from __future__ import annotations

STATES: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
INPUTS: tuple[str, ...] = ("delta_s", "delta_b", "delta_r", "u_c")
FORCES: tuple[str, ...] = ("X", "Y", "Z", "K", "M", "N")

STATE_UNITS: dict[str, str] = {
    "u": "m/s", "v": "m/s", "w": "m/s", "p": "rad/s", "q": "rad/s", "r": "rad/s",
    "x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad",
}
INPUT_UNITS: dict[str, str] = {"delta_s": "rad", "delta_b": "rad", "delta_r": "rad", "u_c": "m/s"}
DERIVATIVE_UNITS: dict[str, str] = {
    "u": "m/s^2", "v": "m/s^2", "w": "m/s^2", "p": "rad/s^2", "q": "rad/s^2", "r": "rad/s^2",
    "x": "m/s", "y": "m/s", "z": "m/s", "phi": "rad/s", "theta": "rad/s", "psi": "rad/s",
}

N_STATES = len(STATES)
N_INPUTS = len(INPUTS)
N_FORCES = len(FORCES)

STATE_INDEX: dict[str, int] = {name: i for i, name in enumerate(STATES)}
INPUT_INDEX: dict[str, int] = {name: i for i, name in enumerate(INPUTS)}
FORCE_INDEX: dict[str, int] = {name: i for i, name in enumerate(FORCES)}

#: States that change sign under a port/starboard mirror (y -> -y).
LATERAL_STATES: tuple[str, ...] = ("v", "p", "r", "y", "phi", "psi")
LATERAL_INPUTS: tuple[str, ...] = ("delta_r",)
LATERAL_FORCES: tuple[str, ...] = ("Y", "K", "N")
ANGLE_STATES: tuple[str, ...] = ("phi", "theta", "psi")
ANGLE_INPUTS: tuple[str, ...] = ("delta_s", "delta_b", "delta_r")


def state_index(name: str) -> int:
    """Index of state ``name`` in the state vector (raises KeyError naming the choices)."""
    try:
        return STATE_INDEX[name]
    except KeyError:
        raise KeyError(f"unknown state {name!r}; states are {', '.join(STATES)}") from None


def input_index(name: str) -> int:
    """Index of input ``name`` in the input vector (raises KeyError naming the choices)."""
    try:
        return INPUT_INDEX[name]
    except KeyError:
        raise KeyError(f"unknown input {name!r}; inputs are {', '.join(INPUTS)}") from None
