"""Closed-loop runs: scenarios as data, the hybrid simulator, results and metrics."""
