"""ClipBinding poses frames lazily, by chunks: the same poses as posing the whole clip at once,
and only the chunks a sample needs."""

from __future__ import annotations

import numpy as np

from snhc.content.bap import read_bap
from snhc.engine.pose import ClipBinding, JointGraph
from snhc.engine.pose.binding import pose_from_values


def test_lazy_chunks_give_the_poses_of_the_whole_clip_bit_for_bit(data_file, hanim_body):
    clip = read_bap(data_file("bap/epfl_1998/welcome.bap"))  # 52 frames: chunks of 16 below
    graph = JointGraph.from_body(hanim_body)
    binding = ClipBinding(clip, graph)
    binding.CHUNK = 16
    whole = pose_from_values(graph, clip.si_values())
    np.testing.assert_array_equal(binding.rotations, whole.rotations)
    np.testing.assert_array_equal(binding.translation, whole.translation)
    np.testing.assert_array_equal(binding.frame_pose(37).rotations, whole.rotations[37:38])


def test_a_sample_poses_only_the_chunks_it_needs(data_file, hanim_body):
    clip = read_bap(data_file("bap/epfl_1998/applause.bap"))  # 59 frames at 30 fps
    binding = ClipBinding(clip, JointGraph.from_body(hanim_body))
    binding.CHUNK, binding.CACHED_CHUNKS = 8, 2
    binding.sample(np.array([0.0, 1 / 30]))  # frames 0..2: chunk 0
    assert list(binding._chunks) == [0]
    binding.sample(np.array([20 / 30, 50 / 30]))  # frames 20, 21, 50, 51: chunks 2 and 6
    assert list(binding._chunks) == [2, 6]  # chunk 0 dropped: at most CACHED_CHUNKS kept
