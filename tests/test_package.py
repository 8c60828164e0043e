"""The package as a user installs it: one name `snhc`, a front door, no torch for the player."""

from __future__ import annotations

import os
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
