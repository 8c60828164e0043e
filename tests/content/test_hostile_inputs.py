"""Hostile inputs to `snhc convert` and `snhc info` (issue 9, the input side), and to the
motion commands (issue 20): BVH import, `.bap` reading, VMC streaming, tracking a large video.

Every file is made here from code, small on disk (the biggest is a 64 KB gzip), except a few
motion files that stand for large real ones (cmu_walk tiled to 6 MB, a 1080p clip of a real
webcam video). All cases run in one child process under a 1.5 GB address-space limit
(`resource.setrlimit`), each with a 120 s alarm against a hang (a limit, not a time budget: the
slowest convert case took 1.0 s with the machine loaded, the slowest motion case, tracking the
1080p clip, 12.9 s), through the CLI's own entry point. Each must end in one line naming its
file (with line:column where there is one) or in a warning: never a traceback, a MemoryError or
a hang, nothing overwritten, nothing read outside its pack or model folder, no raw terminal
escape printed.
"""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from snhc.content.bdp import dumps
from snhc.content.pack import save_pack

LIMIT_BYTES = 1_500_000_000
SECONDS = 120  # the alarm: generous, so that a loaded machine does not trip it
HEAD = "#VRML V2.0 utf8\n"
PROTOS = """PROTO Joint [ exposedField SFString name "" exposedField SFVec3f center 0 0 0
  exposedField SFVec3f translation 0 0 0 exposedField MFNode children [] ]
  { Transform { center IS center translation IS translation children IS children } }
PROTO Segment [ exposedField SFString name "" exposedField MFNode children [] ]
  { Group { children IS children } }
"""
SHAPE = """Shape { appearance Appearance { material Material { %s } }
  geometry IndexedFaceSet { coord Coordinate { point [ %s ] } coordIndex [ %s ] } }"""
TRIANGLE = "0 0 0, 1 0 0, 0 1 0"


def humanoid(shape: str = SHAPE % ("", TRIANGLE, "0 1 2 -1"), extra: str = "") -> str:
    """A one-joint humanoid with one shape, after the PROTOs it needs."""
    return (PROTOS + 'Joint { name "HumanoidRoot" children [ Segment { name "pelvis" '
            f"children [ {shape} ] }} {extra} ] }}\n")


@dataclass
class Case:
    argv: list[str]
    refused: str | None = None  # words of the one error line (None: the command succeeds)
    where: str = ""  # the file the line names, with ":line:" when there is one
    warned: str = ""  # words of a warning the report must hold
    check: object = None  # a callable run afterwards: nothing overwritten, nothing leaked
    result: dict = field(default_factory=dict)


WORKER = r"""
import contextlib, io, json, resource, signal, sys, time, traceback
resource.setrlimit(resource.RLIMIT_AS, (int(sys.argv[1]),) * 2)
from snhc.tools.cli import main

def expire(signum, frame):
    raise TimeoutError("no answer in time")

signal.signal(signal.SIGALRM, expire)
out = []
for argv in json.load(sys.stdin):
    stdout, stderr = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    signal.alarm(int(sys.argv[2]))
    try:
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            rc = main(argv)
    except BaseException as exc:
        rc = "crash: " + "".join(traceback.format_exception(exc))
    finally:
        signal.alarm(0)
    out.append({"rc": rc, "out": stdout.getvalue(), "err": stderr.getvalue(),
                "seconds": time.perf_counter() - start})
peak = int(open('/proc/self/status').read().split('VmHWM:')[1].split()[0]) * 1024
print(json.dumps({"cases": out, "peak_bytes": peak}))
"""


def _gz(path: Path, text: str) -> str:
    path.write_bytes(gzip.compress(text.encode(), 9))
    assert path.stat().st_size < 75_000, path  # every hostile file is small on disk
    return str(path)


def _pack_with_manifest(folder: Path, **changes) -> Path:
    from test_bdp import sample_body

    save_pack(sample_body(), folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest.update(changes)
    (folder / "manifest.json").write_text(json.dumps(manifest))
    return folder


def _bdp_text(edit) -> str:
    from test_bdp import sample_body

    return edit(dumps(sample_body()))


def build(d: Path) -> dict[str, Case]:
    """The hostile cases, their files made in `d`."""
    cases: dict[str, Case] = {}
    model = d / "m.wrl"
    model.write_text(HEAD + humanoid())

    # -- nothing overwritten ------------------------------------------------------------
    other = d / "not_a_pack"
    other.mkdir()
    (other / "manifest.json").write_text('{"mine": true}\n')
    cases["convert into a non-pack folder"] = Case(
        ["convert", str(model), "-o", str(other)], "not a content pack", str(other),
        check=lambda: (other / "manifest.json").read_text() == '{"mine": true}\n')
    cases["convert onto its own model file"] = Case(
        ["convert", str(model), "-o", str(model), "--force"], "is a file", str(model),
        check=lambda: model.read_text() == HEAD + humanoid())
    forced = d / "forced"
    forced.mkdir()
    (forced / "notes.txt").write_text("x")
    cases["convert --force into a non-pack folder"] = Case(
        ["convert", str(model), "-o", str(forced), "--force"],
        check=lambda: (forced / "manifest.json").is_file())

    # -- nothing read outside its pack ------------------------------------------------------
    for name, body in [("etc passwd", "/etc/passwd"), ("proc self mem", "/proc/self/mem"),
                       ("another pack", "../other_pack/body.bdp")]:
        folder = _pack_with_manifest(d / name.replace(" ", "_"), body=body)
        cases[f"manifest body {name}"] = Case(["info", str(folder)], "leaves the pack folder",
                                              str(folder))
    _pack_with_manifest(d / "other_pack")
    linked = _pack_with_manifest(d / "linked_body")
    (linked / "body.bdp").unlink()
    (linked / "body.bdp").symlink_to(d / "other_pack" / "body.bdp")
    cases["body.bdp a link out of the pack"] = Case(["info", str(linked)],
                                                    "leaves the pack folder", str(linked))
    nested = d / "nested"
    nested.mkdir()
    (nested / "manifest.json").write_text("[" * 100_000)
    cases["manifest of 100,000 ["] = Case(["info", str(nested)], "nested too deeply",
                                          str(nested / "manifest.json"))

    # -- terminal escapes and surrogates ---------------------------------------------------
    escape = "\x1b]0;owned\x07\x1b[2J"
    evil = d / "escape.wrl"
    evil.write_text(f"{HEAD}# Copyright (c) {escape} someone\n" + humanoid())
    evil_pack = d / "escape_pack"
    cases["escape in a header comment"] = Case(
        ["convert", str(evil), "-o", str(evil_pack)], warned="escaped",
        check=lambda: "\x1b" not in (evil_pack / "manifest.json").read_text()
        and "\\x1b]0;owned" in (evil_pack / "manifest.json").read_text())
    named = d / "escape.bdp"
    named.write_text(_bdp_text(lambda t: t.replace('name "Nancy', 'name "\\u001b[2J\\u0007Nancy')))
    cases["escape in a BDP name"] = Case(["info", str(named)], warned="\\x1b[2J\\x07Nancy")
    lone = d / "surrogate.bdp"
    lone.write_text(_bdp_text(lambda t: t.replace('name "Nancy', 'name "\\ud800Nancy')))
    cases["lone surrogate in a BDP name"] = Case(["info", str(lone)], "lone surrogate",
                                                 f"{lone}:2:")

    raw = d / "raw_escape.bdp"
    raw.write_text(_bdp_text(lambda t: t.replace('name "Nancy', 'name "\x1b[2JNancy')))
    cases["raw escape inside a BDP string"] = Case(["info", str(raw)], "bad string",
                                                   f"{raw}:2:")
    defs = d / "escape_def.wrl"
    defs.write_text(HEAD + humanoid(extra="DEF \x1bX Joint { }"))
    cases["escape in a DEF name"] = Case(
        ["convert", str(defs), "-o", str(d / "o6")], warned="\\x1bX",
        check=lambda: "\x1b" not in (d / "o6" / "body.bdp").read_text())
    cases["a device as the model"] = Case(["convert", "/dev/zero", "-o", str(d / "o7")],
                                          "not a regular file", "/dev/zero")

    # -- a model behind a linked folder ----------------------------------------------------
    real = d / "real_model"
    real.mkdir()
    (real / "part.wrl").write_text(HEAD + SHAPE % ("", TRIANGLE, "0 1 2 -1"))
    (real / "m.wrl").write_text(HEAD + humanoid('Inline { url "part.wrl" }'))
    (d / "link_to_model").symlink_to(real)
    cases["model reached through a linked folder"] = Case(
        ["convert", str(d / "link_to_model" / "m.wrl"), "-o", str(d / "linked_out")],
        warned="vertices   3")
    (real / "escape.wrl").write_text(HEAD + humanoid('Inline { url "../m.wrl" }'))
    cases["Inline leaving the linked folder"] = Case(
        ["convert", str(d / "link_to_model" / "escape.wrl"), "-o", str(d / "escape_out"),
         "--skeleton-only"], warned="leaves the model folder")

    # -- bounded work and memory -----------------------------------------------------------
    amplified = ('<?xml version="1.0"?>\n<!DOCTYPE X3D [<!ENTITY e "' + "x" * 8000 + '">]>\n'
                 "<!--" + " " * (63 << 20) + "-->\n<X3D><Scene><WorldInfo title='"
                 + "&e;" * 20000 + "'/></Scene></X3D>\n")
    x3d = _gz(d / "amplified.x3d.gz", amplified)
    cases["X3D entities under expat's limit and a 63 MiB comment"] = Case(
        ["convert", x3d, "-o", str(d / "o1")], "once its entities are expanded", f"{x3d}:2:")
    newlines = _gz(d / "newlines.wrl.gz", HEAD + "\n" * (63 << 20) + humanoid())
    cases["63 MiB of newlines"] = Case(["convert", newlines, "-o", str(d / "o2")],
                                       warned="joints     1")
    runs = {
        "long MFString": 'WorldInfo { info [' + '"ab" ' * 300_000 + "] }",
        "hex run": "Coordinate { point [ 0 0 0 ] } IndexedFaceSet { coordIndex ["
        + "0x1 " * 300_000 + "] }",
        "unknown-field run": "Transform { bogus " + "1 " * 300_000 + "}",
    }
    for name, text in runs.items():
        path = _gz(d / (name.replace(" ", "_") + ".wrl.gz"), HEAD + text + "\n")
        cases[name] = Case(["convert", path, "-o", str(d / name)], "max_items", f"{path}:2:")

    strings = ("<WorldInfo info='" + '"ab" ' * 140_000 + "'/>") * 2
    x3d_strings = _gz(d / "strings.x3d.gz", f"<X3D><Scene>{strings}</Scene></X3D>")
    cases["X3D MFString attributes, each under the limit"] = Case(
        ["convert", x3d_strings, "-o", str(d / "o8")], "max_items", f"{x3d_strings}:1:")

    # -- validation -------------------------------------------------------------------------
    far = d / "far_points.wrl"
    far.write_text(HEAD + humanoid(SHAPE % ("", TRIANGLE + ", 1e300 0 0", "0 1 2 -1 0 3 2 -1")))
    cases["points at 1e300"] = Case(["convert", str(far), "-o", str(d / "o3")],
                                    warned=f"{far}:")
    loud = d / "materials.wrl"
    material = "diffuseColor 1e300 -5 0.5 transparency 7"
    loud.write_text(HEAD + humanoid(SHAPE % (material, TRIANGLE, "0 1 2 -1")))
    cases["materials out of range"] = Case(["convert", str(loud), "-o", str(d / "o4")],
                                           warned="transparency 7 outside [0, 1]: clamped")
    split = d / "split_rows.bdp"
    split.write_text(_bdp_text(_split_row))
    cases["BDP rows split across lines"] = Case(["info", str(split)], "expected 3 numbers",
                                                f"{split}:")
    for name, edit in [("forward", lambda t: t.replace('"HumanoidRoot" -1', '"HumanoidRoot" 2')),
                       ("cyclic", _cycle)]:
        path = d / f"{name}_parent.bdp"
        path.write_text(_bdp_text(edit))
        cases[f"{name} joint parent"] = Case(["info", str(path)], "not a joint before it",
                                             f"{path}:")
    centre = d / "far_centre.wrl"
    finger = ('Joint { name "l_index1" center 0 0.9 0 children [ Segment { name '
              '"l_index_proximal" children [ ' + SHAPE % ("", "0 0 0, 0.1 0 0, 0 0.1 0",
                                                           "0 1 2 -1") + " ] } ] }")
    centre.write_text(HEAD + humanoid(SHAPE % ("", "0 0 0, 1 0 0, 0 1 0", "0 1 2 -1"), finger))
    cases["joint centre far from its geometry"] = Case(
        ["convert", str(centre), "-o", str(d / "o5")], warned="joint 'l_index1': centre")
    return cases


def _split_row(text: str) -> str:
    # the first two rows of positions as 2 + 4 numbers: the right total, split unevenly
    head, rest = text.split("positions\n", 1)
    first, second, tail = rest.split("\n", 2)
    a = first.split(" ")
    return f"{head}positions\n{' '.join(a[:2])}\n{a[2]} {second}\n{tail}"


def _cycle(text: str) -> str:
    # joint 1 names joint 2 as its parent and joint 2 names joint 1: a loop
    lines = text.split("\n")
    start = lines.index("joints 3") + 1
    for k, parent in ((1, 2), (2, 1)):
        words = lines[start + k].split(" ")
        words[1] = str(parent)
        lines[start + k] = " ".join(words)
    return "\n".join(lines)


# -- motion: BVH in, .bap files, VMC, a large video (issue 20) -----------------------------------
SHARED = Path(os.environ.get("SNHC_SHARED_DATA", Path(__file__).resolve().parents[2].parent
                             / "shared" / "data"))
BVH_HEAD = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS %d %s\n"
SIX = "Xposition Yposition Zposition Zrotation Xrotation Yrotation"
LEG = ("  JOINT LeftHip\n  {\n    OFFSET 0.1 -0.1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    End Site\n    {\n      OFFSET 0 -0.4 0\n    }\n  }\n")


def _bvh(frames: int = 3, frame_time: str = "0.0333333", joints: str = LEG,
         root: tuple[int, str] = (6, SIX), row: str | None = None) -> str:
    """A small BVH: Hips (6 channels) and a LeftHip with an End Site, `frames` rows."""
    columns = root[0] + 3 * joints.count("CHANNELS 3")
    row = row if row is not None else " ".join(["0.5"] * columns)
    return (BVH_HEAD % root + joints + "}\nMOTION\n" f"Frames: {frames}\n"
            f"Frame Time: {frame_time}\n" + (row + "\n") * frames)


def _chain(n: int, frames: int) -> str:
    """A hierarchy n joints deep (Hips, then LeftHip and n - 2 joints below it)."""
    joints = "".join(f"JOINT j{i}\n{{\nOFFSET 0 -0.01 0\nCHANNELS 3 Zrotation Xrotation "
                     "Yrotation\n" for i in range(n - 2))
    joints = "JOINT LeftHip\n{\nOFFSET 0.1 -0.1 0\nCHANNELS 0\n" + joints + \
        "End Site\n{\nOFFSET 0 -0.1 0\n}\n" + "}\n" * (n - 1)
    return _bvh(frames, joints=joints, row=" ".join(["0"] * (6 + 3 * (n - 2))))


def _wide(n: int, frames: int) -> str:
    """Hips with n - 1 joints without channels under it: a file of 223 KB, and n x frames
    joint rotations to work out (5,000 x 2,000 used to ask for 687 MB to 2.7 GB)."""
    joints = "".join(f"  JOINT j{i} {{ OFFSET 0 1 0 CHANNELS 0 }}\n" for i in range(n - 2))
    return _bvh(frames, joints=LEG + joints)


def _tiled_walk(target: int) -> str | None:
    """cmu_walk's motion repeated to `target` bytes: a long real take."""
    path = SHARED / "bvh" / "cmu_walk.bvh"
    if not path.exists():
        return None
    head, _, motion = path.read_text().partition("MOTION")
    rows = motion.strip().splitlines()[2:]
    block = "\n".join(rows) + "\n"
    times = target // len(block) + 1
    return (head + f"MOTION\nFrames: {len(rows) * times}\nFrame Time: 0.00833333\n"
            + block * times)


def _bap_at(fps: str) -> str:
    """A two-frame .bap (one masked BAP) at the header's frame rate `fps`."""
    mask = " ".join(["1"] + ["0"] * 185)
    return f"3.1 odd {fps} 2\n{mask}\n0 100\n{mask}\n1 200\n"


def _hd_video(path: Path, frames: int) -> Path | None:
    """A real webcam clip scaled to 1920x1080 (MJPG), or None without OpenCV or the data."""
    try:
        import cv2
    except ImportError:
        return None
    source = SHARED / "video" / "headtrackr" / "capture4.mp4"
    if not source.exists():
        return None
    cap = cv2.VideoCapture(str(source))
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 20.0, (1920, 1080))
    for _ in range(frames):
        ok, frame = cap.read()
        out.write(cv2.resize(frame, (1920, 1080)))
    out.release()
    cap.release()
    return path


def _name_of(path: Path) -> str:
    from snhc.content.bap import read_bap

    return read_bap(path).name


def build_motion(d: Path) -> dict[str, Case]:
    """The motion cases, their files made in `d` (the tracker's last: it imports torch)."""
    cases: dict[str, Case] = {}
    m = d / "motion"
    m.mkdir()

    def export(name: str, text: str, refused: str | None = None, where: str = "",
               **more) -> None:
        path = m / name
        path.write_text(text)
        cases[f"BVH: {name}"] = Case(["export", str(path), "-o", str(m / (name + ".bap"))],
                                     refused, where.replace("FILE", str(path)), **more)

    # -- valid input accepted ----------------------------------------------------------------
    export("bom.bvh", "\ufeff" + _bvh(), warned="wrote")
    export("tabs.bvh", _bvh().replace("Frame Time: ", "Frame\tTime:\t\t"), warned="wrote")
    export("crlf.bvh", _bvh().replace("\n", "\r\n"), warned="wrote")
    export("my walk.bvh", _bvh(), warned="wrote",
           check=lambda: _name_of(m / "my walk.bvh.bap") == "my_walk")
    export("#take1.bvh", _bvh(), warned="wrote",
           check=lambda: _name_of(m / "#take1.bvh.bap") == "take1")
    export("deep.bvh", _chain(10_000, 2), warned="wrote")  # was a RecursionError
    export("wide.bvh", _wide(5_000, 2_000), warned="wrote")
    walk = _tiled_walk(6_000_000)
    if walk is not None:
        export("walk6mb.bvh", walk, warned="wrote")
    # -- unbounded work refused in one line -----------------------------------------------
    export("deeper.bvh", _chain(10_001, 2), "more than 10,000 joints (MAX_JOINTS)", "FILE:")
    export("rows.bvh", _bvh(1_500_000, joints="", root=(1, "Zrotation"), row="0"),
           "more than 250,000 (MAX_FRAMES)", "FILE")  # 6 MB of one-value rows: 20 s before
    for time in ("1e-300", "1e300", "0", "nan"):
        export(f"time{time}.bvh", _bvh(frame_time=time), "frame time", "FILE:")
    export("cut.bvh", _bvh()[:-20], "frame has", "FILE:")
    (m / "zero.bvh").symlink_to("/dev/zero")
    cases["BVH: /dev/zero through a link"] = Case(
        ["export", str(m / "zero.bvh"), "-o", str(m / "zero.bap")], "not a regular file",
        str(m / "zero.bvh"))
    cases["BVH: /dev/zero"] = Case(["export", "/dev/zero", "-o", str(m / "z.bap")],
                                   "not a regular file", "/dev/zero")
    os.mkfifo(m / "fifo.bvh")
    cases["BVH: a FIFO"] = Case(["export", str(m / "fifo.bvh"), "-o", str(m / "f.bap")],
                                "not a regular file", str(m / "fifo.bvh"))
    os.mkfifo(m / "fifo.bap")
    for command in (["bap-info"], ["export", "-o", str(m / "f.bvh")],
                    ["stream", "--vmc", "127.0.0.1:9"]):
        cases[f".bap: a FIFO to {command[0]}"] = Case(
            [command[0], str(m / "fifo.bap"), *command[1:]], "not a regular file",
            str(m / "fifo.bap"))
    # -- no raw escape reaches the terminal -------------------------------------------------
    export("names.bvh", _bvh().replace("LeftHip", "Left\x1b]0;owned\x07Hip"), warned="\\x1b]0")
    escaped = m / "out\x1b[2J.bap"
    cases["BVH: an escape in the output name"] = Case(
        ["export", str(m / "bom.bvh"), "-o", str(escaped)], warned="out\\x1b[2J.bap")
    # -- VMC ----------------------------------------------------------------------------------
    (m / "slow.bap").write_text(_bap_at("1e-300"))
    (m / "fast.bap").write_text(_bap_at("1e300"))
    for name in ("slow", "fast"):
        cases[f"VMC: a clip at {name} rates"] = Case(
            ["stream", str(m / f"{name}.bap"), "--vmc", "127.0.0.1:9"], "VMC sends in real time")
    cases["VMC: a 5,000-character host"] = Case(
        ["stream", str(m / "slow.bap"), "--vmc", "h" * 5000 + ":9"], "the host name is 5000")
    cases["VMC: an escape in the host"] = Case(
        ["stream", str(m / "slow.bap"), "--vmc", "ho\x1b[2Jst:9"], "control character")
    # -- a 1080p video ------------------------------------------------------------------------
    video = _hd_video(m / "hd.avi", 38)
    if video is not None:
        cases["track: 1080p, its reference frames held smaller"] = Case(
            ["track", str(video), "--reference-frames", "36", "-o", str(m / "hd.bap"), "-q"],
            check=lambda: (m / "hd.bap").is_file())
        cases["track: 1080p at --size 1920x1080"] = Case(
            ["track", str(video), "--size", "1920x1080", "-o", str(m / "hd2.bap")],
            "use --reference-frames 32 or fewer", check=lambda: not (m / "hd2.bap").exists())
    return cases


@pytest.fixture(scope="module")
def hostile(tmp_path_factory) -> dict[str, Case]:
    d = tmp_path_factory.mktemp("hostile")
    cases = build(d) | build_motion(d)
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    argv = json.dumps([c.argv for c in cases.values()])
    proc = subprocess.run([sys.executable, "-c", WORKER, str(LIMIT_BYTES), str(SECONDS)],
                          input=argv, capture_output=True, text=True, env=env, cwd=d,
                          timeout=SECONDS * len(cases))
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = json.loads(proc.stdout)
    for case, result in zip(cases.values(), report["cases"], strict=True):
        case.result = result
    handled = sum(1 for c in cases.values() if _verdict(c) is None)
    slowest = max(cases, key=lambda n: cases[n].result["seconds"])
    print(f"\nhostile inputs: {len(cases)} tried, {handled} handled; child peak "
          f"{report['peak_bytes'] / 1e6:.0f} MB under a {LIMIT_BYTES / 1e9:.1f} GB limit; "
          f"slowest {slowest!r} {cases[slowest].result['seconds']:.1f} s")
    return cases


def _verdict(case: Case) -> str | None:
    """What is wrong with a case's outcome, or None."""
    r = case.result
    if not isinstance(r["rc"], int):
        return r["rc"]  # a traceback, a MemoryError, or the alarm
    if case.refused is not None:
        lines = r["err"].splitlines()
        if r["rc"] != 1 or len(lines) != 1:
            return f"expected one error line, got rc {r['rc']}: {r['err']!r}"
        if case.refused not in lines[0] or case.where not in lines[0]:
            return f"the line does not name {case.where!r} and say {case.refused!r}: {lines[0]}"
    elif r["rc"] != 0:
        return f"expected success, got rc {r['rc']}: {r['err']!r}"
    if case.warned and case.warned not in r["out"]:
        return f"no {case.warned!r} in the report: {r['out']!r}"
    if "\x1b" in r["out"] + r["err"]:
        return "a raw escape reached the terminal"
    if "root:" in r["out"] + r["err"]:
        return "/etc/passwd was read"
    if case.check is not None and not case.check():
        return "its after-check failed (something overwritten or stored raw)"
    return None


@pytest.mark.slow
def test_every_hostile_input_ends_in_one_line_or_a_warning(hostile):
    failures = {name: _verdict(case) for name, case in hostile.items() if _verdict(case)}
    assert failures == {}
