"""The package as a user installs it: one name `snhc`, a front door, no torch for the player."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def _outside(tmp_path: Path, code: str) -> str:
    """Run `code` in a fresh Python whose working folder is outside the checkout."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, text=True,
                          capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_only_snhc_lands_at_the_top(tmp_path):
    out = _outside(tmp_path, (
        "import importlib.util as u, snhc\n"
        "print([n for n in ('content', 'engine', 'tracker', 'tools') if u.find_spec(n)])\n"
        "print(sorted(n for n in ('content', 'engine', 'tracker', 'tools')"
        " if u.find_spec('snhc.' + n)))\n"))
    assert out.splitlines() == ["[]", "['content', 'engine', 'tools', 'tracker']"]


def test_a_part_folder_imported_by_its_own_name_is_refused():
    """From the checkout `import content.bap.clip` would find the folder and load a second copy
    of every module (two BapClip classes): each part refuses, and names the package to import."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    for part, module in (("content", "content.bap.clip"), ("engine", "engine.pose"),
                         ("tracker", "tracker.baps"), ("tools", "tools.cli")):
        done = subprocess.run([sys.executable, "-c", f"import {module}"], cwd=REPO, env=env,
                              text=True, capture_output=True, timeout=120)
        assert done.returncode == 1
        assert done.stderr.splitlines()[-1] == (
            f"ImportError: {part}: this folder is the subpackage snhc.{part}; import that")


def test_import_snhc_is_light_and_lists_its_front_door(tmp_path):
    out = _outside(tmp_path, (
        "import sys, snhc\n"
        "heavy = [m for m in ('torch', 'moderngl', 'glfw', 'cv2') if m in sys.modules]\n"
        "print(heavy, snhc.__version__)\n"
        "missing = [n for n in snhc.__all__ if not hasattr(snhc, n)]\n"
        "print(missing, issubclass(snhc.ParseError, snhc.SnhcError))\n"))
    first, second = out.splitlines()
    assert first.startswith("[] ") and first.split()[1][0].isdigit()
    assert second == "[] True"


def test_the_front_door_on_the_built_in_avatar(tmp_path):
    import snhc
    from snhc.content.bap import BapClip

    body = snhc.load_body()
    clip = snhc.read_bap(REPO / "content" / "default" / "demo.bap")
    assert isinstance(clip, BapClip)
    xyz = snhc.joint_positions(clip, body)
    assert xyz.shape == (clip.num_frames, len(body.joints), 3)
    assert xyz.std(axis=0).max() > 0.01  # the demo moves
    half = snhc.joint_positions(clip, body, times=[0.5 / clip.fps])
    assert half.shape == (1, len(body.joints), 3)
    assert abs(half[0] - (xyz[0] + xyz[1]) / 2).max() < 0.01  # halfway between frames 0 and 1


def _clean_copy(dest: Path) -> Path:
    """The checkout as a clone holds it: pip builds a wheel inside the folder it installs from
    (build/, *.egg-info), and that folder must not be the checkout."""
    shutil.copytree(REPO, dest, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", ".node", "build", "out", "*.egg-info", "__pycache__", ".*_cache"))
    return dest


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("SNHC_SKIP_VENV") == "1", reason="SNHC_SKIP_VENV=1")
def test_a_player_only_install_has_no_torch_and_plays_the_demo(tmp_path):
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    pip = subprocess.run([py, "-m", "pip", "install", "-q", "-c", REPO / "constraints.txt",
                          _clean_copy(tmp_path / "snhc")], capture_output=True, text=True,
                         timeout=600)
    assert pip.returncode == 0, pip.stderr[-2000:]
    probe = subprocess.run([py, "-c", "import importlib.util as u; print(u.find_spec('torch'))"],
                           capture_output=True, text=True, cwd=tmp_path)
    assert probe.stdout.strip() == "None"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "PYTHONPATH")}
    demo = subprocess.run([env_dir / "bin" / "snhc", "demo", "--no-window", "--size", "160x120",
                           "--out", tmp_path / "out"], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=300)
    assert demo.returncode == 0, demo.stderr[-2000:]
    assert (tmp_path / "out" / "demo.mp4").stat().st_size > 10_000
    # what needs the tracker extra says how to install it, in one line, without a traceback
    for argv in (["track", "--device", "0", "--play"], ["track", "clip.mp4"],
                 ["play", "tracker:0"]):
        done = subprocess.run([env_dir / "bin" / "snhc", *argv], capture_output=True,
                              text=True, cwd=tmp_path, env={**env, "DISPLAY": ":0"},
                              timeout=120)
        assert done.returncode == 1 and len(done.stderr.splitlines()) == 1, done.stderr
        assert "needs the tracker extra, which is not installed (no torch, " in done.stderr
        assert "bash tools/setup.sh live" in done.stderr


@pytest.mark.slow
@pytest.mark.window
@pytest.mark.skipif(os.environ.get("SNHC_SKIP_VENV") == "1", reason="SNHC_SKIP_VENV=1")
def test_the_live_command_from_a_fresh_clone_drives_the_avatar(tmp_path, shared_data):
    """The README's `bash tools/setup.sh live` in a clean copy of the checkout (its own .venv,
    the tracker extra installed), a webcam clip standing in for the camera, under Xvfb: the
    avatar is driven live (the face found, head poses drawn), then the window's time limit
    (40 s: a fresh venv's first start of the tracker's process compiles torch's modules)."""
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run not found (apt-get install -y xvfb xauth)")
    video = shared_data / "video" / "headtrackr" / "capture4.mp4"
    if not video.is_file():
        pytest.skip(f"real data not found: {video}")
    clone = _clean_copy(tmp_path / "snhc")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "PYTHONPATH")}
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 800x600x24", "bash",
                           "tools/setup.sh", "live", str(video), "--quit-after", "40", "-v"],
                          cwd=clone, env={**env, "PYTHON": sys.executable}, capture_output=True,
                          text=True, timeout=1200)
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    assert "setup: installing snhc[tracker]" in done.stdout
    assert "method: face (a face is in view from the start" in done.stdout
    said = re.search(r"quit: time limit; (\d+) head poses tracked, (\d+) frames drawn",
                     done.stdout)
    assert "face found" in done.stdout and said, done.stdout
    assert int(said[1]) > 5 and int(said[2]) > 5
