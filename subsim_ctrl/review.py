"""Log review: metrics recomputed from what a run log holds, side by side."""

from __future__ import annotations

from .recording import LoggedRun, read_run
from .simulation.metrics import compute_metrics, metrics_table


def logged_metrics(run: LoggedRun) -> dict:
    """Metrics computed from the logged signals (never a stored copy)."""
    params = dict(run.metadata.get("metric_parameters", {}))
    return compute_metrics(run.t, lambda name: run.signals[name], params)


def review(path, against=None) -> dict[str, dict]:
    """Column title -> metrics for one log, or two side by side (``against``)."""
    runs = [read_run(path)] + ([read_run(against)] if against else [])
    columns = {}
    for i, run in enumerate(runs):
        md = run.metadata
        title = f"{md.get('scenario', 'run')}/{md.get('estimator', '')}"
        if title in columns:
            title = f"{title} ({i + 1})"
        columns[title] = logged_metrics(run)
    return columns


def review_text(path, against=None) -> str:
    columns = review(path, against)
    runs = [read_run(path)] + ([read_run(against)] if against else [])
    head = [f"{r.path}: {r.metadata.get('scenario')} on {r.metadata.get('boat')}, {r.metadata.get('sea')}, "
            f"seed {r.metadata.get('seed')}, {len(r.t)} samples" for r in runs]
    return "\n".join(head) + "\n\n" + metrics_table(columns)
