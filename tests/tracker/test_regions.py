import cv2
import numpy as np
import torch

from snhc.tracker.regions import block_counts, label_blocks, person_region


def test_block_labels_match_opencv_components():
    rng = np.random.default_rng(0)
    on = rng.random((20, 30, 40)) < 0.55
    labels = label_blocks(torch.from_numpy(on)).numpy()
    for grid, lab in zip(on, labels, strict=True):
        n, ref = cv2.connectedComponents(grid.astype(np.uint8), connectivity=4)
        pairs = set(zip(ref[grid].tolist(), lab[grid].tolist(), strict=True))
        assert len(pairs) == n - 1 == len(set(lab[grid].tolist()))
        assert (lab[~grid] == 0).all()


def test_block_counts_pad_partial_blocks():
    mask = torch.ones(2, 10, 13, dtype=torch.bool)
    counts = block_counts(mask, 4)
    assert counts.shape == (2, 3, 4)
    assert counts.sum().item() == 2 * 10 * 13
    assert counts[0, 2, 3].item() == 2 * 1


def test_person_region_keeps_the_big_blob_and_drops_noise():
    mask = np.zeros((3, 120, 160), bool)
    cv2.ellipse(mask[0].view(np.uint8), (80, 60), (20, 35), 0, 0, 360, 1, -1)
    mask[0, 5:8, 5:8] = True  # a reflection
    rng = np.random.default_rng(2)
    mask[0] |= rng.random((120, 160)) < 0.01  # sensor noise
    mask[1, 10:14, 10:14] = True  # only a small blob: no person
    mask[2, 20:60, 10:30] = True  # two blobs: the larger wins
    mask[2, 30:100, 100:150] = True
    regions = person_region(torch.from_numpy(mask))
    assert regions.found.tolist() == [True, False, True]
    person = regions.person.numpy()
    blob = np.zeros((120, 160), np.uint8)
    cv2.ellipse(blob, (80, 60), (20, 35), 0, 0, 360, 1, -1)
    assert (person[0] & (blob == 0)).sum() < 0.02 * blob.sum()  # noise gone
    assert (person[0] & (blob == 1)).sum() == blob.sum()  # exact boundary kept
    assert not person[0, 5:8, 5:8].any()
    assert not person[1].any()
    assert person[2, 30:100, 100:150].all() and not person[2, 20:60, 10:30].any()
    assert regions.count[2].item() == 2
