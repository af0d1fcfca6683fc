"""Sea-state tables: WMO code (Hs bands) and the NATO / Bales open-ocean table (Hs, Tp).

Sources
-------
* WMO sea-state code: the World Meteorological Organization's bands of significant
  wave height (also Tupper, *Introduction to Naval Architecture*, Table 5.4).
* Bales, Lee & Voelker (1981), *Standardized Wave and Wind Environments for NATO
  Operational Areas*, DTNSRDC/SPD-0919-01; the "Open Ocean Annual Sea State
  Occurrences" table (Bales 1983) as reproduced in Journee & Massie, *Offshore
  Hydromechanics*: mean Hs and most probable modal (peak) period Tp, North Atlantic.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ScenarioError

#: WMO code -> (description, Hs lower, Hs upper) [m].
WMO_SEA_STATES = {
    0: ("calm (glassy)", 0.0, 0.0), 1: ("calm (rippled)", 0.0, 0.1), 2: ("smooth (wavelets)", 0.1, 0.5),
    3: ("slight", 0.5, 1.25), 4: ("moderate", 1.25, 2.5), 5: ("rough", 2.5, 4.0),
    6: ("very rough", 4.0, 6.0), 7: ("high", 6.0, 9.0), 8: ("very high", 9.0, 14.0),
    9: ("phenomenal", 14.0, float("inf")),
}


@dataclass(frozen=True)
class SeaState:
    """One row of the NATO / Bales open-ocean table (North Atlantic)."""

    number: int
    Hs: float            # m, mean significant wave height of the band
    Tp: float            # s, most probable modal (peak) period
    Tp_range: tuple[float, float]   # s, 5th to 95th percentile
    wind_kn: float       # kn, mean sustained wind at 19.5 m
    probability: float   # %, annual occurrence, North Atlantic


#: Bales (1983) North Atlantic; sea states 0-1 have no period (Tp set by the PM relation 5 sqrt(Hs)).
BALES_NORTH_ATLANTIC = {
    1: SeaState(1, 0.05, 1.1, (1.1, 1.1), 3.0, 0.0),
    2: SeaState(2, 0.3, 7.5, (3.3, 12.8), 8.5, 7.2),
    3: SeaState(3, 0.88, 7.5, (5.0, 14.8), 13.5, 22.4),
    4: SeaState(4, 1.88, 8.8, (6.1, 15.2), 19.0, 28.7),
    5: SeaState(5, 3.25, 9.7, (8.3, 15.5), 24.5, 15.5),
    6: SeaState(6, 5.0, 12.4, (9.8, 16.2), 37.5, 18.7),
    7: SeaState(7, 7.5, 15.0, (11.8, 18.5), 51.5, 6.1),
    8: SeaState(8, 11.5, 16.4, (14.2, 18.6), 59.5, 1.2),
}
#: Bales (1983) North Pacific most probable Tp [s] (same Hs bands).
BALES_NORTH_PACIFIC_TP = {2: 7.5, 3: 7.5, 4: 8.8, 5: 9.7, 6: 13.8, 7: 15.8, 8: 18.0}


def sea_state(number: int, ocean: str = "north_atlantic") -> SeaState:
    """The table row for a sea-state number (1 to 8).

    Raises
    ------
    ScenarioError
        For a number outside the table or an unknown ocean.
    """
    if number not in BALES_NORTH_ATLANTIC:
        raise ScenarioError(f"sea state must be 1 to 8 (NATO/Bales table), got {number!r}")
    row = BALES_NORTH_ATLANTIC[number]
    if ocean == "north_atlantic":
        return row
    if ocean == "north_pacific":
        tp = BALES_NORTH_PACIFIC_TP.get(number, row.Tp)
        return SeaState(row.number, row.Hs, tp, row.Tp_range, row.wind_kn, row.probability)
    raise ScenarioError(f"ocean must be 'north_atlantic' or 'north_pacific', got {ocean!r}")
