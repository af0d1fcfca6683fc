"""The sea-state analog: sea states, spectra, realised seaways and wave loads."""

from .realisation import Seaway
from .seastates import BALES_NORTH_ATLANTIC, WMO_SEA_STATES, sea_state

__all__ = ["BALES_NORTH_ATLANTIC", "Seaway", "WMO_SEA_STATES", "sea_state"]
