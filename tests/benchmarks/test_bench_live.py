"""benchmarks/bench_live.py under Xvfb: the live pipeline records every stage's time for the
frames it carries (capture, measured, mailbox, piped, drawn, swapped, vmc), in order. The
figures themselves are the benchmark's to print, not a test's to judge."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_live.py"


@pytest.mark.slow
@pytest.mark.window
def test_the_live_pipeline_stamps_every_stage(shared_data, tmp_path):
    if shutil.which("xvfb-run") is None:
        pytest.skip("needs xvfb-run (apt-get install -y xvfb xauth)")
    video = shared_data / "video" / "people" / "liveportrait_d6.mp4"
    if not video.is_file():
        pytest.skip(f"real data not found: {video}")
    out = tmp_path / "live.json"
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1024x768x24", sys.executable,
                           str(BENCH), "--seconds", "14", "--video", str(video), "--json",
                           str(out)], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stdout + done.stderr
    assert "capture -> swapped" in done.stdout and "capture -> vmc" in done.stdout
    result = json.loads(out.read_text())
    stamped = result["stamped"]
    assert all(stamped[s] > 0 for s in ("capture", "measured", "mailbox", "piped", "drawn",
                                         "swapped", "vmc")), stamped
    order = ("capture", "measured", "mailbox", "piped", "drawn", "swapped")
    shown = [f for f in result["frames"].values() if all(s in f for s in order)]
    assert shown and all([f[s] for s in order] == sorted(f[s] for s in order) for f in shown)
    sent = [f for f in result["frames"].values() if "vmc" in f and "mailbox" in f]
    assert sent and all(f["mailbox"] <= f["vmc"] for f in sent)
    assert result["vmc_received"] > 0 and result["drawn"] > 0
