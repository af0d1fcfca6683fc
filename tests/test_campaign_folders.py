"""Campaign folders that a user can trust: resume after a kill, damaged chunks, mismatched grids,
Ctrl-C, and a cluster that loses all its workers."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from controllers.for_batch import design_batch
from subsim_ctrl.campaign import CampaignSpec, CampaignWarning, done_case_ids, expand, read_table, run_campaign
from subsim_ctrl.cli import main
from subsim_ctrl.errors import ScenarioError

SMALL = ["--sea-states", "3", "--headings-deg", "0,180", "--speeds-kn", "6", "--seeds", "3", "--duration", "20",
         "--chunk", "1"]


def _campaign(folder, *extra):
    return [sys.executable, "-m", "subsim_ctrl.cli", "campaign", *SMALL, *extra, "--out", str(folder), "--quiet"]


def _start_and_wait_for_chunks(folder, n: int, *extra) -> subprocess.Popen:
    """A campaign started in its own process, returned once n chunks are on disk."""
    proc = subprocess.Popen(_campaign(folder, *extra), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list((folder / "chunks").glob("*.parquet"))) < n:
        time.sleep(0.02)
    return proc


def test_resume_after_sigkill_runs_only_what_is_missing(tmp_path):
    folder = tmp_path / "killed"
    proc = _start_and_wait_for_chunks(folder, 2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = done_case_ids(folder)
    assert 2 <= len(kept) <= 6
    ran = subprocess.run([sys.executable, "-m", "subsim_ctrl.cli", "campaign", "--resume", str(folder), "--quiet"],
                         capture_output=True, text=True)
    assert ran.returncode == 0, ran.stderr
    table = read_table(folder)
    assert sorted(table.column("case_id").to_pylist()) == sorted(c["case_id"] for c in expand(
        CampaignSpec.from_json((folder / "campaign.json").read_text())))


def test_a_damaged_chunk_is_moved_aside_and_its_cases_run_again(tmp_path, capsys):
    folder = tmp_path / "c"
    assert main(["campaign", *SMALL, "--out", str(folder), "--quiet"]) == 0
    chunk = sorted((folder / "chunks").glob("*.parquet"))[0]
    lost = set(pq.read_table(chunk).column("case_id").to_pylist())
    chunk.write_bytes(chunk.read_bytes()[:40])                  # truncated, as a kill mid-write would leave it
    capsys.readouterr()
    assert main(["review", str(folder)]) == 0                    # the review reports it and summarises the rest
    err = capsys.readouterr().err
    assert "damaged chunk" in err and err.startswith("subsim: warning: ")
    assert (folder / "damaged" / chunk.name).exists()
    assert main(["campaign", "--resume", str(folder), "--quiet"]) == 0
    assert lost <= set(read_table(folder).column("case_id").to_pylist())
    assert read_table(folder).num_rows == 6


def test_grid_flags_with_resume_must_match(tmp_path, capsys):
    folder = tmp_path / "c"
    assert main(["campaign", *SMALL[:-2], "--chunk", "6", "--out", str(folder), "--quiet"]) == 0
    before = (folder / "campaign.json").read_text()
    capsys.readouterr()
    assert main(["campaign", "--resume", str(folder), "--speeds-kn", "8", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--speeds-kn" in err and "differ" in err
    assert main(["campaign", "--resume", str(folder), "--speeds-kn", "6", "--quiet"]) == 0     # the same grid
    assert (folder / "campaign.json").read_text() == before
    with pytest.raises(ScenarioError, match="differs from the folder's own"):
        run_campaign(CampaignSpec(seeds=(9,)), folder, design_batch, resume=True)


def test_ctrl_c_says_what_was_kept_and_how_to_resume(tmp_path):
    folder = tmp_path / "c"
    # 80 cases, so that the campaign is still running when the signal comes (6 could all finish
    # between the first chunk and the signal); the interrupt makes the size cost nothing
    proc = _start_and_wait_for_chunks(folder, 1, "--seeds", "40")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert "cases are kept in" in err and f"--resume {folder}" in err


def test_all_workers_lost_stops_the_campaign_and_keeps_its_chunks(tmp_path):
    import threading

    from distributed import Client, LocalCluster

    # 80 one-case chunks: with 8, the worker could finish them all between the first chunk and
    # its retirement, and the campaign would end normally (the test then failed, and closing the
    # cluster while the helper thread was still scaling it hung)
    spec = CampaignSpec(sea_states=(3,), headings_deg=(0.0, 180.0), speeds_kn=(6.0,), seeds=tuple(range(1, 41)),
                        duration=20.0, chunk_size=1)
    folder = tmp_path / "c"
    stop = threading.Event()
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        def lose_the_workers():                 # once the first chunk is on disk, the cluster shrinks to nothing
            deadline = time.time() + 120
            while time.time() < deadline and not stop.is_set() and not list((folder / "chunks").glob("*.parquet")):
                time.sleep(0.05)
            if not stop.is_set():
                cluster.scale(0)

        helper = threading.Thread(target=lose_the_workers, daemon=True)
        helper.start()
        t0 = time.time()
        try:
            with pytest.raises(ScenarioError, match="no Dask workers for 3 s"):
                run_campaign(spec, folder, design_batch, scheduler=client, worker_timeout=3.0)
        finally:
            stop.set()
            helper.join(timeout=30)
        assert time.time() - t0 < 100                          # it did not wait forever
    kept = done_case_ids(folder)
    assert kept and len(kept) < 80
    assert json.loads((folder / "campaign.json").read_text())["seeds"] == list(range(1, 41))


def test_warning_class_is_exported():
    assert issubclass(CampaignWarning, UserWarning)


def test_a_lost_chunk_with_an_empty_message_is_still_reported():
    from subsim_ctrl.campaign import _first_line

    assert _first_line(TimeoutError()) == "TimeoutError: "
    assert _first_line(ValueError("first\nsecond"), width=3) == "ValueError: fir"
