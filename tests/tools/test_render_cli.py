"""`snhc render`: real .bap files on real bodies, written as MP4, GIF, PNG frames, contact sheet."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.tools.cli import main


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
    assert f"wrote {out} (12 frames 0..11, 160x120, 30 fps)" in printed.out
    assert "clap.mp4: 12/12 frames in " in printed.err  # off a terminal: one final line
    assert "<- BAP" not in printed.out  # the BAP -> joint table only with -v
    reader = imageio.get_reader(str(out))
    frames = [f for f in reader]
    assert reader.get_meta_data()["fps"] == 30
    assert len(frames) == 12 and frames[0].shape == (120, 160, 3)
    assert not_empty(frames[0])
    sheet = Image.open(tmp_path / "clap-sheet.png")
    assert sheet.size == (4 * 80, 3 * 60)  # 12 half-size frames, 4 across


@pytest.mark.slow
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
        delays = []
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
        assert delays == [30, 40, 30, 30]  # frames start at k/30 s, to the 1/100 s
    names = sorted(p.name for p in folder.iterdir())
    assert names == [f"frame_{k:05d}.png" for k in range(40, 44)]
    pngs = [np.asarray(Image.open(folder / n).convert("RGB")) for n in names]
    assert all(not_empty(p) for p in pngs)
    again = tmp_path / "again"
    assert main(["render", applause, "--body", nancy, "--out", f"{again}/",
                 "--frames", "41", "--size", "96x72", "--camera", "three-quarter"]) == 0
    np.testing.assert_array_equal(np.asarray(Image.open(again / "frame_00041.png")), pngs[1])


@pytest.mark.slow
def test_a_whole_clip_as_gif_lasts_as_long_as_the_clip(tmp_path, applause, ctx):
    from PIL import Image

    gif = tmp_path / "applause.gif"
    assert main(["render", applause, "--out", str(gif), "--size", "64x48", "-q"]) == 0
    with Image.open(gif) as im:
        delays = []
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
    assert len(delays) == 59  # every frame kept, none merged
    assert abs(sum(delays) / 1000 - 59 / 30) < 1 / 30  # 1.97 s, to one frame (was 1.77)


@pytest.mark.slow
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


@pytest.mark.slow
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


@pytest.mark.slow
def test_with_adds_characters_side_by_side_each_from_its_start(tmp_path, applause, data_file,
                                                               capsys, ctx):
    from PIL import Image

    from snhc.tools.commands.options import parse_also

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


@pytest.mark.slow
def test_readme_images_keep_third_party_renders_apart(tmp_path, ctx, nancy, applause):
    """tools/make_readme_images.py: the project's own pictures in one folder, Nancy elsewhere."""
    from PIL import Image

    from snhc.tools.make_readme_images import render_all

    own, third = tmp_path / "images", tmp_path / "third"
    written = list(render_all(ctx, (160, 120), own, third))
    assert sorted(p.name for p in own.iterdir()) == ["crowd-sheet.png", "demo-sheet.png",
                                                     "lineup.png", "player.png"]
    assert sorted(p.name for p in third.iterdir()) == ["applause-nancy-sheet.png",
                                                       "applause-nancy.png"]
    assert sum("third-party" in str(w) for w in written) == 2
    sheet = np.asarray(Image.open(own / "demo-sheet.png").convert("RGB"))
    assert sheet.shape == (3 * 60, 4 * 80, 3)  # 12 half-size frames, 4 a row
    crowd = np.asarray(Image.open(own / "crowd-sheet.png").convert("RGB"))
    assert crowd.shape == (2 * 60, 2 * 80, 3) and not_empty(crowd)  # 4 frames, 2 a row
    player = np.asarray(Image.open(own / "player.png").convert("RGB")).astype(int)
    assert not_empty(player.astype(np.uint8))
    top = player[:20, :100]  # the status line's box and glyphs
    # white glyphs on a box that halves the background behind it
    assert (top.min(axis=2) > 230).sum() > 20 and (top.max(axis=2) < 130).sum() > 200


# -- the options every command that reads a .bap shares ---------------------------------------
def test_verbose_prints_the_bap_table_and_quiet_prints_nothing(tmp_path, applause, nancy, capsys,
                                                               ctx):
    args = ["render", applause, "--body", nancy, "--frames", "0:2", "--size", "64x48"]
    assert main([*args, "--out", str(tmp_path / "v.gif"), "-v"]) == 0
    out, err = capsys.readouterr()
    assert "<- BAP" in out and "dropped" in out and "wrote" in out  # Nancy has no fingers
    assert main([*args, "--out", str(tmp_path / "q.gif"), "-q"]) == 0
    out, err = capsys.readouterr()
    assert out == "" and "frames in" not in err and (tmp_path / "q.gif").is_file()


def max_angle(engine, joint: str) -> float:
    """The largest rotation (degrees) of `joint` over the main character's clip."""
    (_, char, anim), *_ = engine.characters()
    j = anim.sampler.graph.index(joint)
    times = np.arange(anim.sampler.num_frames) / anim.sampler.fps
    w = np.abs(anim.sampler.sample(times).rotations[:, j, 0])
    return float(np.degrees(2 * np.arccos(np.clip(w, 0, 1))).max())


@pytest.mark.parametrize(("options", "degrees"), [([], 28.65), (["--unit", "vreng"], 90.0)])
def test_unit_vreng_plays_a_vreng_sit_at_90_degrees(tmp_path, data_file, capsys, ctx,
                                                     monkeypatch, options, degrees):
    import snhc.tools.commands.render as render

    seen = []
    monkeypatch.setattr(render, "render_frames", lambda engine, *a, **k: seen.append(engine))
    sit = data_file("bap/vreng_2020/sit.bap")  # hips and knees to 90 degrees, in VREng's unit
    assert main(["render", str(sit), "--out", str(tmp_path / "sit.gif"), "-q", *options]) == 0
    assert max_angle(seen[0], "l_hip") == pytest.approx(degrees, abs=0.01)
    assert max_angle(seen[0], "r_knee") == pytest.approx(degrees, abs=0.01)


@pytest.mark.parametrize("name", ["play", "render", "demo", "bap-info"])
def test_every_command_that_reads_a_bap_takes_unit_and_layout(name, capsys):
    with pytest.raises(SystemExit):
        main([name, "--help"])
    out = capsys.readouterr().out
    assert "--unit {standard,vreng}" in out and "--layout {standard,n2068,vreng-old}" in out
    if name != "bap-info":
        assert "-q, --quiet" in out and "-v, --verbose" in out


def test_a_usage_error_shows_the_subcommands_usage(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["render", "x.bap", "--out", "x.gif", "--no-such-option"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: snhc render")
    assert "unrecognized arguments: --no-such-option" in err


# -- one frame-number convention: the file's -------------------------------------------------
@pytest.mark.slow
def test_frames_and_png_names_are_the_files_frame_numbers(tmp_path, applause, nancy, capsys, ctx):
    from snhc.content.bap import read_bap, write_bap

    clip = read_bap(applause)
    clip.frame_numbers = clip.frame_numbers + 639  # as a tracked file numbers them: 639..697
    tracked = write_bap(clip, tmp_path / "tracked.bap")
    folder = tmp_path / "frames"
    assert main(["render", str(tracked), "--body", nancy, "--out", f"{folder}/",
                 "--frames", "639:641", "--size", "64x48", "--contact-sheet"]) == 0
    assert "(2 frames 639..640," in capsys.readouterr().out
    assert sorted(p.name for p in folder.iterdir()) == ["contact-sheet.png", "frame_00639.png",
                                                        "frame_00640.png"]
    assert main(["render", str(tracked), "--out", "x.gif", "--frames", "0:2"]) == 1
    assert "outside the clip's frames 639:698" in capsys.readouterr().err
    from snhc import render  # the Python API numbers frames the same way

    render(read_bap(tracked), nancy, f"{tmp_path / 'api'}/", size=(64, 48),
           frames=range(639, 641))
    assert sorted(p.name for p in (tmp_path / "api").iterdir()) == ["frame_00639.png",
                                                                   "frame_00640.png"]


def test_an_output_name_with_a_terminal_escape_is_printed_escaped(tmp_path, applause, capsys):
    # issue 20: raw escapes reached the terminal through output file names (the progress line)
    out = tmp_path / "e\x1b[31mred.gif"
    assert main(["render", applause, "--size", "64x48", "--frames", "0:2", "-o", str(out)]) == 0
    printed = capsys.readouterr()
    assert "\x1b" not in printed.out + printed.err
    assert "e\\x1b[31mred.gif: 2/2 frames in " in printed.err and out.is_file()


@pytest.mark.slow
def test_several_files_play_one_after_another_crossfading(tmp_path, data_file, capsys, ctx):
    """applause.bap then cmu_walk.bvh, crossfading over 0.5 s: the scene lasts both less the
    fade, and a frame in the fade is neither clip's own."""
    from PIL import Image

    applause = data_file("bap/epfl_1998/applause.bap")
    walk = data_file("bvh/cmu_walk.bvh")
    folder = tmp_path / "seq"
    fade_mid = round((59 / 30 - 0.25) * 30)  # frame 52: half way through the crossfade
    code = main(["render", str(applause), str(walk), "--crossfade", "0.5", "--out",
                 f"{folder}/", "--size", "96x72", "--frames", f"{fade_mid}", "-q"])
    assert code == 0, capsys.readouterr().err
    frames = round((59 / 30 + 344 / 120 - 0.5) * 30)  # 130
    assert main(["render", str(applause), str(walk), "--crossfade", "0.5", "--out",
                 str(tmp_path / "x.gif"), "--size", "64x48"]) == 0
    assert f"({frames} frames 0..{frames - 1}, 64x48, 30 fps)" in capsys.readouterr().out
    mixed = np.asarray(Image.open(folder / f"frame_{fade_mid:05d}.png").convert("RGB"))
    assert not_empty(mixed)
    for one, frame in ((applause, fade_mid), (walk, round(0.25 * 30))):
        alone = tmp_path / f"alone_{frame}"
        assert main(["render", str(one), "--out", f"{alone}/", "--size", "96x72", "--fps",
                     "30", "--frames", str(frame), "-q"] if one == walk else
                    ["render", str(one), "--out", f"{alone}/", "--size", "96x72", "--frames",
                     str(frame), "-q"]) == 0
        other = np.asarray(Image.open(alone / f"frame_{frame:05d}.png").convert("RGB"))
        assert np.abs(other.astype(int) - mixed).max() > 60


@pytest.mark.parametrize("args, message", [
    (["{a}", "--crossfade", "0.5"], "--crossfade needs two FILEs or more"),
    (["{a}", "{a}", "--crossfade", "1.5"], "a crossfade of 1.5 s is more than half of "
                                          "applause.bap (1.96667 s)"),
    (["{a}", "{a}", "--crossfade", "-1"], "crossfade -1 is not a finite number at least 0"),
])
def test_a_crossfade_that_cannot_be_is_one_line(args, message, tmp_path, applause, capsys):
    argv = [a.format(a=applause) for a in args]
    assert main(["render", *argv, "--out", str(tmp_path / "x.gif")]) == 1
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.gif").exists()
