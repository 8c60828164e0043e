"""`snhc render --crowd N`: a crowd over the floor, written as a GIF with its contact sheet."""

from __future__ import annotations

import pytest

from snhc.content.pack import DEFAULT_PACK
from snhc.tools.cli import main

DEMO = str(DEFAULT_PACK.parent / "demo.bap")


def test_a_crowd_renders_to_a_gif_and_a_contact_sheet(tmp_path, capsys, ctx):
    from PIL import Image

    out = tmp_path / "crowd.gif"
    code = main(["render", DEMO, "--crowd", "40", "--with", DEMO + "@1", "--frames", "0:3",
                 "--size", "160x120", "--out", str(out), "--contact-sheet"])
    assert code == 0
    assert f"wrote {out} (3 frames 0..2, 160x120, 25 fps)" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.n_frames == 3 and gif.size == (160, 120)
    assert Image.open(tmp_path / "crowd-sheet.png").size == (3 * 80, 60)


@pytest.mark.parametrize("count", ["0", "five", "99999"])
def test_a_bad_crowd_size_is_one_line(tmp_path, capsys, count):
    with pytest.raises(SystemExit) as exit_info:
        main(["render", DEMO, "--crowd", count, "--out", str(tmp_path / "x.gif")])
    assert exit_info.value.code == 2
    assert "--crowd" in capsys.readouterr().err
