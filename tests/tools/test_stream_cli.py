"""`snhc stream`: a .bvh or .bap to a VMC receiver on 127.0.0.1; bad input is one line."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time

import pytest
from pythonosc.dispatcher import Dispatcher
from pythonosc.osc_server import BlockingOSCUDPServer

from snhc.tools.cli import main

TINY = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT LeftHip
  {
    OFFSET 10 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftKnee
    {
      OFFSET 0 -40 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 -40 0
      }
    }
  }
}
MOTION
Frames: 5
Frame Time: 0.02
""" + "".join(f"0 85 {k} 0 0 0 {10 * k} 0 0 0 {-5 * k} 0\n" for k in range(5))


@pytest.fixture
def receiver():
    got: list[tuple[str, tuple]] = []
    dispatcher = Dispatcher()
    dispatcher.set_default_handler(lambda address, *args: got.append((address, args)))
    server = BlockingOSCUDPServer(("127.0.0.1", 0), dispatcher)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield server.server_address[1], got
    server.shutdown()
    server.server_close()


def frames(got) -> int:
    return sum(address == "/VMC/Ext/T" for address, _ in got)


def test_a_bvh_is_retargeted_and_sent(tmp_path, receiver, capsys):
    port, got = receiver
    (tmp_path / "tiny.bvh").write_text(TINY)
    assert main(["stream", str(tmp_path / "tiny.bvh"), "--vmc", f"127.0.0.1:{port}"]) == 0
    time.sleep(0.2)
    out = capsys.readouterr().out
    assert "Biovision names: 3 joints mapped" in out and "5 frames at 50 fps" in out
    assert frames(got) == 5
    thighs = [args for address, args in got if address == "/VMC/Ext/Bone/Pos"
              and args[0] == "LeftUpperLeg"]
    assert len(thighs) == 5 and thighs[0][4:] != thighs[-1][4:]


@pytest.mark.slow
def test_loop_goes_on_until_interrupted(tmp_path, receiver):
    port, got = receiver
    (tmp_path / "tiny.bvh").write_text(TINY)
    proc = subprocess.Popen([sys.executable, "-m", "snhc.tools.cli", "stream",
                             str(tmp_path / "tiny.bvh"), "--vmc", f"127.0.0.1:{port}", "--loop",
                             "-q"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while frames(got) < 12 and time.monotonic() < deadline:  # more than twice round
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert frames(got) >= 12
    assert proc.returncode == 130 and err.strip() == "snhc stream: interrupted"


@pytest.mark.parametrize(("argv", "words"), [
    (["stream", "missing.bvh", "--vmc", "127.0.0.1:39539"], "missing.bvh"),
    (["stream", "x.bap", "--vmc", "127.0.0.1:port"], "is not a number"),
    (["stream", "x.bap", "--vmc", "127.0.0.1:39539", "--fps", "10"],
         "fps=10 does not apply to a .bap file"),
])
def test_bad_input_is_one_line(tmp_path, capsys, argv, words, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.bap").write_text("3.1 x 25 0\n")
    assert main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("snhc stream: error:") and words in err and "\n" not in err


def test_help_explains_itself(capsys):
    with pytest.raises(SystemExit):
        main(["stream", "--help"])
    out = capsys.readouterr().out
    assert "--vmc HOST:PORT" in out and "--loop" in out and "Unity" in out
