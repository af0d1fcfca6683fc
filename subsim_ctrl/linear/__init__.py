"""Trim, linearisation and stability analysis (the plant side's python-control users)."""
