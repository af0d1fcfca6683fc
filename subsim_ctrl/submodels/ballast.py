"""Main ballast tanks: blowing and venting, with lags and the air-bank and depth pressures.

Each tank holds a water volume V (full when submerged). Blowing drives water out at

    Q = Q_ref sqrt(max(p_bank - p_sea, 0) / (p_bank0 - p_atm))

so deeper water (higher p_sea = p_atm + rho g d) and a falling air-bank pressure both slow it.
The bank (volume V_bank, from the tank's air_bank_volume_m3) loses pressure as air at p_sea
fills the tank: p_bank = p_bank0 - p_sea V_blown / V_bank (isothermal). Venting refills the
tank at the vent rate. Valves open and close through a first-order lag (time_constant_s).

The effect on the boat replaces W - B: the water blown out is a weight change at the tank
position, returned as body-axis forcing (force and moment about the reference point). The
mass matrix is not rebuilt during a blow (the change of m and inertia is a few per cent);
the weight and the CG shift, which dominate a buoyant ascent, are exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

P_ATM = 101325.0  #: Pa


@dataclass(frozen=True)
class BallastEvent:
    """At ``time`` [s], 'blow' or 'vent' (or 'stop') the named tanks (empty: all)."""

    time: float
    action: str
    tanks: tuple[str, ...] = ()


@dataclass(frozen=True)
class TankState:
    """Per tank: water volume [m^3], valve opening 0..1, bank pressure [Pa], action."""

    water: np.ndarray
    valve: np.ndarray
    bank_pressure: np.ndarray
    action: tuple[str, ...]


def initial_tanks(boat) -> TankState:
    tanks = boat.geometry.ballast_tanks
    return TankState(water=np.array([t.capacity_m3 for t in tanks], dtype=float),
                     valve=np.zeros(len(tanks)),
                     bank_pressure=np.array([t.air_bank_pressure_bar * 1e5 for t in tanks]),
                     action=tuple("none" for _ in tanks))


def ballast_step(state: TankState, boat, depth: float, t: float, dt: float,
                 events: tuple[BallastEvent, ...]) -> TankState:
    """Advance the tanks over dt [s] at the reference-point ``depth`` [m]."""
    tanks = boat.geometry.ballast_tanks
    actions = list(state.action)
    for ev in events:
        if ev.time <= t < ev.time + dt:
            for i, tank in enumerate(tanks):
                if not ev.tanks or tank.name in ev.tanks:
                    actions[i] = ev.action
    water = state.water.copy()
    valve = state.valve.copy()
    bank = state.bank_pressure.copy()
    for i, tank in enumerate(tanks):
        target = 0.0 if actions[i] in ("none", "stop") else 1.0
        tau = max(tank.time_constant_s, 1e-6)
        valve[i] += (target - valve[i]) * (1.0 - math.exp(-dt / tau))
        p_sea = P_ATM + boat.rho * boat.g * max(depth + tank.z, 0.0)
        if actions[i] == "blow":
            p0 = tank.air_bank_pressure_bar * 1e5
            drive = max(bank[i] - p_sea, 0.0) / max(p0 - P_ATM, 1.0)
            flow = tank.blow_rate_m3_s * math.sqrt(drive) * valve[i]
            out = min(flow * dt, water[i])
            water[i] -= out
            bank[i] = max(bank[i] - p_sea * out / max(tank.air_bank_volume_m3, 1e-9), P_ATM)
        elif actions[i] == "vent":
            water[i] = min(water[i] + tank.vent_rate_m3_s * valve[i] * dt, tank.capacity_m3)
    return TankState(water, valve, bank, tuple(actions))


def ballast_forcing(state: TankState, boat, x: np.ndarray) -> np.ndarray:
    """Body-axis loads (6,) of the water blown out of each tank: a weight change at the tank."""
    tanks = boat.geometry.ballast_tanks
    f = np.zeros(6)
    if not tanks or all(state.water[i] >= t.capacity_m3 for i, t in enumerate(tanks)):
        return f
    phi, th = x[9], x[10]
    down = np.array([-math.sin(th), math.cos(th) * math.sin(phi), math.cos(th) * math.cos(phi)])
    for i, tank in enumerate(tanks):
        dW = -boat.rho * boat.g * (tank.capacity_m3 - state.water[i])   # lighter: negative weight
        F = dW * down
        r = np.array([tank.x, 0.0, tank.z])
        f[:3] += F
        f[3:] += np.cross(r, F)
    return f
