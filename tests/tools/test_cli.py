"""The `snhc` dispatcher: help for every command, clean errors, no torch on the way in."""

from __future__ import annotations

import subprocess
import sys

import pytest

from snhc.tools.cli import COMMANDS, main


def test_top_level_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 0
    out = capsys.readouterr().out
    for name, (_, help_text) in COMMANDS.items():
        assert name in out and help_text in out


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_each_command_explains_itself(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main([name, "--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: snhc {name}")
    assert len(out.splitlines()) > 4  # a description and options, not just a usage line


def test_unknown_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["no-such-command"])
    assert stop.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_usage_error_shows_that_commands_usage(name: str,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main([name, "x", "--no-such-option"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: snhc {name}"), err  # not the top-level `snhc COMMAND ...`
    assert f"snhc {name}: error:" in err


def test_a_user_mistake_is_one_line_not_a_traceback(tmp_path) -> None:
    missing = tmp_path / "missing.bap"
    run = subprocess.run(
        [sys.executable, "-m", "snhc.tools.cli", "bap-info", str(missing)],
        capture_output=True, text=True, timeout=60,
    )
    assert run.returncode == 1
    assert "Traceback" not in run.stderr
    assert run.stderr.startswith("snhc bap-info: error:") and "missing.bap" in run.stderr


def test_help_imports_no_subcommand_and_no_torch() -> None:
    code = (
        "import sys; from snhc.tools.cli import build_parser; build_parser([]).format_help();"
        "assert 'torch' not in sys.modules; assert 'snhc.tools.commands.track' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_test_file_names_are_unique() -> None:
    # pytest's default import mode needs unique basenames across tests/ (tests/ mirrors packages)
    from pathlib import Path

    names = [p.name for p in Path(__file__).resolve().parents[1].rglob("test_*.py")]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)


MOTION_COMMANDS = ("play", "render", "export", "stream", "bap-info")


@pytest.mark.parametrize("name", MOTION_COMMANDS)
def test_the_help_of_every_command_that_takes_a_motion_names_its_formats(name, capsys):
    # one motion opener (issue 17): .bap, .bvh and .vrma wherever a motion is taken; the help
    # says so on the command's own page and in `snhc --help`
    with pytest.raises(SystemExit):
        main([name, "--help"])
    own = capsys.readouterr().out
    assert main([]) == 0
    line = next(t for t in capsys.readouterr().out.splitlines() if t.strip().startswith(name))
    for words in (own, line):
        assert ".bvh" in words and ".vrma" in words, (name, words[:200])


def test_track_help_names_every_motion_its_body_clip_takes(capsys):
    # --body-clip opens its file with the same motion opener: a .vrma plays under the live
    # head (tried with idle_loop.vrma on Godette), and its help said ".bap or .bvh"
    with pytest.raises(SystemExit):
        main(["track", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    clip = text[text.index("--body-clip FILE|none with --play"):][:120]
    assert ".bap" in clip and ".bvh" in clip and ".vrma" in clip, clip


def test_info_says_it_takes_models_and_avatars(capsys):
    assert main([]) == 0
    line = next(t for t in capsys.readouterr().out.splitlines() if t.strip().startswith("info"))
    assert "avatar" in line and "model" in line
