"""Boat (coefficient) files: schema, strict loader and frozen records."""

from .loader import BoatFileWarning, list_boats, load_boat
from .records import Boat

__all__ = ["Boat", "BoatFileWarning", "list_boats", "load_boat"]
