"""The no-surface backend: the engine loop with no window and no GL, its VMC system sending a
live source's newest pose at the source's rate (what a windowless live session needs)."""

from __future__ import annotations

import math
import threading
import time

import numpy as np

from snhc.content.pack import DEFAULT_PACK, load_pack
from snhc.engine.loop.nosurface import stream
from snhc.engine.sources.live import LiveSource
from snhc.engine.vmc import VmcSender, VmcSystem


def head_angles(got) -> list[float]:
    """The Head bone's rotation angle in each bundle received, degrees."""
    return [math.degrees(2 * math.acos(min(1.0, abs(args[7]))))
            for address, args in got if address == "/VMC/Ext/Bone/Pos" and args[0] == "Head"]


def nod(source: LiveSource, k: int, degrees: float) -> None:
    values, mask = np.zeros(296, np.int64), np.zeros(296, bool)
    values[49], mask[49] = round(math.radians(degrees) * 1e5), True  # BAP 50 skullbase_tilt
    source.push(k, values, mask)


def wait_for(check, seconds: float = 20.0) -> None:
    deadline = time.monotonic() + seconds  # a safety net, not a timing assertion
    while not check():
        assert time.monotonic() < deadline, "nothing arrived"
        time.sleep(0.01)


def test_a_live_source_streams_its_newest_pose_until_stopped(receiver):
    port, got = receiver
    live = LiveSource(fps=50.0, name="nodding head")
    sender = VmcSender("127.0.0.1", port)
    stop = threading.Event()
    ran: list[int] = []
    thread = threading.Thread(target=lambda: ran.append(
        stream(live, load_pack(DEFAULT_PACK), systems=[VmcSystem(sender)], stop=stop)))
    thread.start()
    try:
        nod(live, 0, 10.0)
        wait_for(lambda: any(abs(a - 10.0) < 0.01 for a in head_angles(got)))
        nod(live, 1, -25.0)
        wait_for(lambda: abs(head_angles(got)[-1] - 25.0) < 0.01)
    finally:
        stop.set()
        thread.join(timeout=30)
    assert not thread.is_alive() and ran == [sender.sent]
    time.sleep(0.2)  # the last datagrams
    stamps = [args[0] for address, args in got if address == "/VMC/Ext/T"]
    assert len(stamps) == sender.sent > 2
    np.testing.assert_allclose(stamps, np.arange(len(stamps)) / 50.0, atol=1e-9)  # k / fps
