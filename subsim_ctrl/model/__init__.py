"""The standard equations of motion: mass matrix, right-hand side kernel, model record."""

from .standard import StandardModel, build_model

__all__ = ["StandardModel", "build_model"]
