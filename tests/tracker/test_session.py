"""A run over real video ends cleanly, leaves a valid .bap, and never spoils the file that was
there before: written under a partial name, renamed at the end."""

import pytest

from snhc.content.bap import read_bap
from snhc.content.errors import OutputError
from snhc.tracker.capture import VideoSource
from snhc.tracker.pipeline import Tracker, TrackerConfig
from snhc.tracker.session import batch_size, run_tracking


def _run(path, out, **kw):
    return run_tracking(VideoSource(path), Tracker(TrackerConfig()), out=out, **kw)


@pytest.mark.slow
def test_a_truncated_video_keeps_every_tracked_frame(wallflower_clip, tmp_path):
    clip = wallflower_clip(487, 690)  # 150 reference frames, the person from 637
    cut = tmp_path / "cut.avi"
    data = clip.read_bytes()
    cut.write_bytes(data[: int(len(data) * 0.85)])
    report = _run(cut, tmp_path / "h.bap")
    assert report.broken and "ended early" in report.problem()
    bap = read_bap(tmp_path / "h.bap")
    assert len(bap.frame_numbers) == report.tracked > 0
    assert bap.fps == 15 and bap.masks[:, 47:49].all()
    # frames are numbered by the clip's frame index: the person enters at 637 - 487 = 150
    assert bap.frame_numbers[0] >= 150


@pytest.mark.slow
def test_an_interrupted_run_keeps_its_partial_file_and_the_old_one(wallflower_clip, tmp_path):
    clip = wallflower_clip(487, 690)
    keep = tmp_path / "h.bap"
    keep.write_text("what was there before")
    seen = []

    def interrupt(obs):
        seen.append(obs.frame)
        if len(seen) == 30:
            raise KeyboardInterrupt

    report = _run(clip, keep, on_observation=interrupt, batch=8)
    assert report.stopped and report.interrupted and report.problem() is None
    assert keep.read_text() == "what was there before"
    assert report.written == [tmp_path / "h.partial.bap"]
    bap = read_bap(tmp_path / "h.partial.bap", lenient=True)  # flushed frame by frame
    assert len(bap.frame_numbers) == report.tracked <= 30
    assert bap.frame_numbers.tolist() == [f for f in seen if f in set(bap.frame_numbers)]


@pytest.mark.slow
def test_a_finished_run_replaces_the_file_at_the_end(wallflower_clip, tmp_path):
    keep = tmp_path / "h.bap"
    keep.write_text("old")
    sizes = []
    report = _run(wallflower_clip(487, 690), keep,
                  on_observation=lambda obs: sizes.append(keep.stat().st_size))
    assert set(sizes) == {3}  # untouched while the run went on
    assert report.written == [keep] and not (tmp_path / "h.partial.bap").exists()
    assert len(read_bap(keep).frame_numbers) == report.tracked > 0


@pytest.mark.slow
def test_an_output_that_cannot_be_opened_leaves_nothing(wallflower_clip, tmp_path):
    keep = tmp_path / "h.bap"
    keep.write_text("old")
    with pytest.raises(OutputError):
        _run(wallflower_clip(487, 690), keep, debug_video=tmp_path / "dbg.txt")
    assert keep.read_text() == "old" and sorted(tmp_path.iterdir()) == [keep]


def test_a_batch_is_bounded_by_its_pixels():
    assert batch_size(32, (160, 120)) == 32
    assert batch_size(32, (640, 480)) == 32
    assert batch_size(32, (4096, 4096)) == 1
    assert batch_size(32, (1280, 960)) == 8


@pytest.mark.slow
def test_a_person_who_never_appears(wallflower_clip, tmp_path):
    """A run that tracks nothing writes no .bap: an existing one stays, none appears (the
    table, which shows why, is written)."""
    keep = tmp_path / "h.bap"
    keep.write_text("my old head")
    report = _run(wallflower_clip(0, 230), keep, csv=tmp_path / "t.csv")  # empty room only
    assert report.tracked == 0 and report.missing == 80
    assert "no person was found" in report.problem()
    assert keep.read_text() == "my old head" and report.written == [tmp_path / "t.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h.bap", "t.csv"]  # no temporary
    report = _run(wallflower_clip(0, 230), tmp_path / "new.bap")
    assert report.written == [] and not (tmp_path / "new.bap").exists()


def test_a_video_shorter_than_the_reference_phase(wallflower_clip, tmp_path):
    keep = tmp_path / "h.bap"
    keep.write_text("my old head")
    report = _run(wallflower_clip(0, 40), keep)
    assert "during the reference phase" in report.problem()
    assert keep.read_text() == "my old head" and report.written == []


@pytest.mark.slow
@pytest.mark.parametrize("batch", [1, 32])
def test_batch_size_does_not_change_the_result(wallflower_clip, tmp_path, batch):
    clip = wallflower_clip(487, 690)
    report = _run(clip, tmp_path / f"h{batch}.bap", batch=batch)
    bap = read_bap(tmp_path / f"h{batch}.bap")
    ref_path = tmp_path / "ref.bap"
    if not ref_path.exists():
        _run(clip, ref_path, batch=7)
    ref = read_bap(ref_path)
    assert report.tracked == len(ref.frame_numbers)
    assert (bap.values == ref.values).all()


@pytest.mark.slow
def test_a_camera_that_vanishes_ends_with_what_was_tracked_saved(wallflower_clip, tmp_path):
    source = VideoSource(wallflower_clip(487, 690))
    source.is_camera, source.name = True, "camera 0"  # a camera unplugged after 203 frames
    out = tmp_path / "cam.bap"
    report = run_tracking(source, Tracker(TrackerConfig()), out=out)
    assert report.broken and "camera 0 stopped delivering frames" in report.problem()
    assert report.written == [out] and not (tmp_path / "cam.partial.bap").exists()
    assert len(read_bap(out).frame_numbers) == report.tracked > 40


@pytest.mark.slow
def test_a_full_disk_keeps_the_old_file_and_the_partial_one(wallflower_clip, tmp_path,
                                                            monkeypatch):
    from snhc.content.bap import BapWriter

    written = []
    real = BapWriter.write_frame

    def write_frame(self, *args, **kw):  # the disk fills up after 20 frames
        if len(written) == 20:
            raise OSError(28, "No space left on device")
        written.append(args[0])
        real(self, *args, **kw)

    monkeypatch.setattr(BapWriter, "write_frame", write_frame)
    keep = tmp_path / "h.bap"
    keep.write_text("old")
    report = _run(wallflower_clip(487, 690), keep)
    assert report.broken and "writing failed (No space left on device)" in report.problem()
    assert keep.read_text() == "old" and report.written == [tmp_path / "h.partial.bap"]
    assert read_bap(report.written[0], lenient=True).frame_numbers.tolist() == written


@pytest.mark.slow
def test_the_summary_counts_what_was_measured_and_what_was_held(wallflower_clip, tmp_path):
    # 150 reference frames of the empty room, then John walks in (clip frame 150 = 637)
    report = _run(wallflower_clip(487, 700), tmp_path / "h.bap")
    assert report.frames_read == 213 and report.reference_frames == 150
    assert report.first_found == 152 and report.measured == report.tracked == 61
    assert report.held == 0 and report.problem() is None
    assert report.summary().startswith("213 frames read, 150 reference; measured 61 of 63 "
                                       "frames, held 0, 2 before the person was found; ")
    assert report.measures() == "nothing held of 63 frames"
