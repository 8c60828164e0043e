"""`snhc render`: real .bap files on real bodies, written as MP4, GIF, PNG frames, contact sheet."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.tools.cli import main


@pytest.fixture
def applause(data_file):
    return str(data_file("bap/epfl_1998/applause.bap"))


@pytest.fixture
def nancy(data_file):
    return str(data_file("vrml/nancy_3name3d_v1.2b.wrl"))


def not_empty(rgb: np.ndarray) -> bool:
    """More than a flat background: the body is drawn."""
    return rgb.reshape(-1, 3).std(axis=0).max() > 10


def test_mp4_with_contact_sheet(tmp_path, applause, nancy, capsys, ctx):
    import imageio.v2 as imageio
    from PIL import Image

    out = tmp_path / "clap.mp4"
    code = main(["render", applause, "--body", nancy, "--out", str(out), "--frames", "0:12",
                 "--size", "160x120", "--contact-sheet"])
    assert code == 0
    printed = capsys.readouterr()
    assert f"wrote {out} (12 frames, 160x120, 30 fps)" in printed.out
    assert "12/12" in printed.err  # the progress bar reached the end
    assert "dropped" in printed.out  # Nancy has no finger joints: the report says so
    reader = imageio.get_reader(str(out))
    frames = [f for f in reader]
    assert reader.get_meta_data()["fps"] == 30
    assert len(frames) == 12 and frames[0].shape == (120, 160, 3)
    assert not_empty(frames[0])
    sheet = Image.open(tmp_path / "clap-sheet.png")
    assert sheet.size == (4 * 80, 3 * 60)  # 12 half-size frames, 4 across


def test_gif_and_png_frames_match_the_deterministic_mode(tmp_path, applause, nancy, ctx):
    from PIL import Image

    gif = tmp_path / "clap.gif"
    folder = tmp_path / "frames"
    assert main(["render", applause, "--body", nancy, "--out", str(gif),
                 "--frames", "40:44", "--size", "96x72", "--camera", "three-quarter"]) == 0
    assert main(["render", applause, "--body", nancy, "--out", f"{folder}/",
                 "--frames", "40:44", "--size", "96x72", "--camera", "three-quarter"]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 4 and im.size == (96, 72)
        assert im.info["duration"] == 30  # 1/30 s, in the GIF's 1/100 s steps
    names = sorted(p.name for p in folder.iterdir())
    assert names == [f"frame_{k:05d}.png" for k in range(40, 44)]
    pngs = [np.asarray(Image.open(folder / n).convert("RGB")) for n in names]
    assert all(not_empty(p) for p in pngs)
    again = tmp_path / "again"
    assert main(["render", applause, "--body", nancy, "--out", f"{again}/",
                 "--frames", "41", "--size", "96x72", "--camera", "three-quarter"]) == 0
    np.testing.assert_array_equal(np.asarray(Image.open(again / "frame_00041.png")), pngs[1])


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--frames", "50:99"], "outside the clip's frames 0:59"),
        (["--frames", "x"], "is not A:B"),
        (["--frames", "5:2"], "selects no frames"),
        (["--frames=-1:2"], "outside the clip's frames 0:59"),
        (["--body", "nobody.wrl"], "no such body"),
        (["--out", "clip.avi"], "give a .mp4, a .gif or a folder"),
        (["--size", "161x120", "--out", "odd.mp4"], "even width and height"),
    ],
)
def test_user_mistakes_are_one_clear_message(tmp_path, applause, nancy, capsys, extra, message,
                                             monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["render", applause, "--body", nancy, "--out", "x.mp4", *extra]
    assert main(argv) == 1
    out, err = capsys.readouterr()
    assert message in err and "Traceback" not in err
    assert "<- BAP" not in out  # the mistake comes before the long BAP report, not after it


def test_missing_bap_file(tmp_path, capsys):
    assert main(["render", str(tmp_path / "nope.bap"), "--out", str(tmp_path / "x.gif")]) == 1
    assert "no such animation file" in capsys.readouterr().err


def test_demo_without_a_window_writes_a_video_and_a_contact_sheet(tmp_path, capsys, ctx,
                                                                  monkeypatch):
    import imageio.v2 as imageio

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["demo", "--out", str(tmp_path), "--size", "160x120"]) == 0
    out = capsys.readouterr().out
    assert f"wrote {tmp_path / 'demo.mp4'}" in out
    assert f"wrote {tmp_path / 'demo-sheet.png'}" in out
    frames = [f for f in imageio.get_reader(str(tmp_path / "demo.mp4"))]  # no list(): len is inf
    assert len(frames) > 1 and not_empty(frames[len(frames) // 2])


def test_with_adds_characters_side_by_side_each_from_its_start(tmp_path, applause, data_file,
                                                               capsys, ctx):
    from PIL import Image

    from snhc.tools.commands.render import parse_also

    assert parse_also("a.bap@1.5") == ("a.bap", 1.5)
    assert parse_also("odd@name.bap") == ("odd@name.bap", 0.0)
    welcome = data_file("bap/epfl_1998/welcome.bap")  # 52 frames at 10 fps: 5.2 s
    bof = data_file("bap/epfl_1998/bof.bap")
    folder = tmp_path / "three"
    assert main(["render", applause, "--with", f"{welcome}@0.5", "--with", str(bof),
                 "--out", f"{folder}/", "--frames", "150", "--size", "240x120"]) == 0
    assert "outside the clip's frames 0:171" in _frames_error(applause, welcome, capsys)
    rgb = np.asarray(Image.open(folder / "frame_00150.png").convert("RGB")).astype(int)
    from snhc.engine.render.renderer import BACKGROUND

    sky = rgb[: rgb.shape[0] // 3]  # above the horizon only figures differ from the sky
    figure_columns = (np.abs(sky - np.array(BACKGROUND) * 255).sum(axis=2) > 60).any(axis=0)
    columns = np.flatnonzero(figure_columns)
    groups = 1 + np.count_nonzero(np.diff(columns) > 12)  # a hand held out is closer than that
    assert groups == 3, "three figures side by side"


def _frames_error(applause, welcome, capsys) -> str:
    """The scene's length, as the error for one frame too many reports it (0.5 s + 5.2 s)."""
    capsys.readouterr()
    main(["render", applause, "--with", f"{welcome}@0.5", "--out", "x.gif", "--frames", "0:999"])
    return capsys.readouterr().err


def test_readme_images_keep_third_party_renders_apart(tmp_path, ctx, nancy, applause):
    """tools/make_readme_images.py: the project's own pictures in one folder, Nancy elsewhere."""
    from PIL import Image

    from snhc.tools.make_readme_images import render_all

    own, third = tmp_path / "images", tmp_path / "third"
    written = list(render_all(ctx, (160, 120), own, third))
    assert sorted(p.name for p in own.iterdir()) == ["demo-sheet.png", "lineup.png", "player.png"]
    assert sorted(p.name for p in third.iterdir()) == ["applause-nancy-sheet.png",
                                                       "applause-nancy.png"]
    assert sum("third-party" in str(w) for w in written) == 2
    sheet = np.asarray(Image.open(own / "demo-sheet.png").convert("RGB"))
    assert sheet.shape == (3 * 60, 4 * 80, 3)  # 12 half-size frames, 4 a row
    player = np.asarray(Image.open(own / "player.png").convert("RGB")).astype(int)
    assert not_empty(player.astype(np.uint8))
    top = player[:20, :100]  # the status line's box and glyphs
    # white glyphs on a box that halves the background behind it
    assert (top.min(axis=2) > 230).sum() > 20 and (top.max(axis=2) < 130).sum() > 200
