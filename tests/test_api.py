"""The library checks its own options (issues 17 and 20): hostile and wrong arguments to the
front door, each a documented error with one line, raised before any work.

All cases run in one child process under a 1.5 GB address-space limit, each with a 20 s
alarm, as a real caller would meet them: `import snhc`, then the call. Each names the error
class it must raise and words its one-line message must hold. The built-in avatar and the
project's own demo clip are the inputs: nothing from ../shared/data is needed.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DEMO = REPO / "content" / "default" / "demo.bap"
LIMIT_BYTES = 1_500_000_000
SECONDS = 20

# name -> (the call, with `clip`, `out` and `tmp` in scope; error class; words of the line)
CASES: dict[str, tuple[str, str, str]] = {
    "render size 0x0": ("snhc.render(clip, None, out('a.mp4'), size=(0, 0))",
                        "ConfigError", "each side must be 16..8192"),
    "render size 1.5x2": ("snhc.render(clip, None, out('a.mp4'), size=(1.5, 2))",
                          "TypeError", "whole pixels"),
    "render a huge size": ("snhc.render(clip, None, out('a.mp4'), size=(100000, 100000))",
                           "ConfigError", "100000x100000"),
    "render size text": ("snhc.render(clip, None, out('a.mp4'), size='640x480')",
                         "TypeError", "size must be"),
    "render camera top": ("snhc.render(clip, None, out('a.mp4'), camera='top')",
                          "ConfigError", "'top' is not a preset: front, side, three-quarter"),
    "render frames text": ("snhc.render(clip, None, out('a.mp4'), frames='x')",
                           "TypeError", "frames must be a range"),
    "render frames outside": ("snhc.render(clip, None, out('a.mp4'), frames=range(5000, 5002))",
                              "ConfigError", "outside the clip's"),
    "render an empty slice": ("snhc.render(clip, None, out('a.mp4'), frames=slice(9000, None))",
                              "ConfigError", "select none of the clip's"),
    "render to a .txt": ("snhc.render(clip, None, out('a.txt'))", "OutputError", ".mp4, a .gif"),
    "render a missing motion": ("snhc.render(tmp / 'none.bvh', None, out('a.mp4'))",
                                "SourceError", "none.bvh: no such motion file"),
    "play at speed 0": ("snhc.play(clip, speed=0)", "ConfigError", "speed 0"),
    "play on camera top": ("snhc.play(clip, camera='top')", "ConfigError", "not a preset"),
    "times nan": ("snhc.joint_positions(clip, times=[0.0, float('nan')])",
                  "ConfigError", "times[1] is nan"),
    "times 2-D": ("snhc.joint_positions(clip, times=[[0.1, 0.2]])", "ConfigError", "1-D"),
    "times text": ("snhc.joint_positions(clip, times=['soon'])", "TypeError", "times must be"),
    "times 2e6": ("snhc.joint_positions(clip, times=np.zeros(2_000_000))",
                  "ConfigError", "ask in parts"),
    "unit degrees": ("snhc.read_bap(demo, unit='degrees')", "ConfigError", "unit 'degrees'"),
    "layout typo": ("snhc.read_bap(demo, layout='vreng')", "ConfigError", "layout 'vreng'"),
    "read_bap a number": ("snhc.read_bap(42)", "TypeError", "path must be a path"),
    "read_bap a folder": ("snhc.read_bap(tmp)", "SourceError", "not a regular file"),
    "write_bap text": ("snhc.write_bap('text', out('a.bap'))", "TypeError",
                       "needs a BapClip, not str"),
    "write_bap nan": ("snhc.write_bap(nan_clip(), out('a.bap'))", "ConfigError", "is nan"),
    "write_bap into a folder": ("snhc.write_bap(clip, tmp)", "OutputError", "cannot write"),
    "write_bap under a file": ("snhc.write_bap(clip, tmp / 'demo.copy' / 'a.bap')",
                               "OutputError", "cannot write"),
    "export_bvh to .glb": ("snhc.export_bvh(clip, None, out('x.glb'))", "OutputError",
                           "a BVH file ends with .bvh"),
    "export_gltf to .bvh": ("snhc.export_gltf(clip, None, out('x.bvh'))", "OutputError",
                            "ends with .glb or .gltf"),
    "open_motion unit on a .bvh": ("snhc.open_motion(tmp / 'w.bvh', unit='vreng')",
                                   "ConfigError", "unit='vreng' does not apply to a .bvh"),
    "open_motion fps on a .bap": ("snhc.open_motion(demo, fps=30)", "ConfigError",
                                  "fps=30 does not apply to a .bap"),
    "open_motion fps 0": ("snhc.open_motion(tmp / 'w.bvh', fps=0)", "ConfigError",
                          "fps 0 is not a positive number"),
    "open_motion a .txt": ("snhc.open_motion(tmp / 'demo.copy')", "SourceError",
                           "not a motion file snhc reads (give a .bap or .bvh file)"),
    "import_bvh a .bap": ("snhc.import_bvh(demo)", "SourceError", "reads a .bvh file"),
    "load_body a number": ("snhc.load_body(3)", "TypeError", "body must be a path"),
    "load_body a .obj": ("snhc.load_body(tmp / 'x.obj')", "SourceError", "not a body snhc reads"),
    "load_body missing": ("snhc.load_body(tmp / 'none.wrl')", "SourceError", "no such body"),
    "joint_index a typo": ("snhc.load_body().joint_index('l_wirst')", "KeyError",
                           "no joint 'l_wirst'"),
}

WORKER = r"""
import json, resource, signal, sys, traceback
resource.setrlimit(resource.RLIMIT_AS, (int(sys.argv[1]),) * 2)
from pathlib import Path
import numpy as np
import snhc

tmp, demo = Path(sys.argv[3]), Path(sys.argv[4])
clip = snhc.read_bap(demo)
(tmp / "demo.copy").write_bytes(demo.read_bytes())
(tmp / "x.obj").write_text("o cube\n")
(tmp / "w.bvh").write_text("HIERARCHY\n")

def out(name):
    return tmp / "out" / name

def nan_clip():
    values = clip.values.astype(float)
    values[clip.masks] = float("nan")  # every value written is one
    return snhc.BapClip(clip.version, clip.name, clip.fps, values, clip.masks,
                        clip.frame_numbers, clip.nbaps)

def expire(signum, frame):
    raise TimeoutError("no answer in time")

signal.signal(signal.SIGALRM, expire)
found = {}
for name, code in json.load(sys.stdin).items():
    signal.alarm(int(sys.argv[2]))
    try:
        eval(code)
        found[name] = ["returned", ""]
    except Exception as exc:
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
        found[name] = [type(exc).__name__, str(message)]
    except BaseException as exc:
        found[name] = ["crash", "".join(traceback.format_exception(exc))]
    finally:
        signal.alarm(0)
print(json.dumps(found))
"""


@pytest.fixture(scope="module")
def answers(tmp_path_factory) -> dict[str, list[str]]:
    tmp = tmp_path_factory.mktemp("api")
    calls = {name: code for name, (code, _, _) in CASES.items()}
    proc = subprocess.run([sys.executable, "-c", WORKER, str(LIMIT_BYTES), str(SECONDS),
                           str(tmp), str(DEMO)], input=json.dumps(calls), text=True,
                          capture_output=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    found = json.loads(proc.stdout)
    assert not (tmp / "out").exists(), "something was written"
    return found


@pytest.mark.parametrize("name", list(CASES))
def test_a_wrong_argument_is_one_documented_error(answers, name):
    _, error, words = CASES[name]
    kind, message = answers[name]
    assert kind == error, (name, kind, message)
    assert words in message and "\n" not in message, (name, message)


def test_the_documented_errors_are_value_and_snhc_errors():
    import snhc

    assert issubclass(snhc.ConfigError, ValueError) and issubclass(snhc.ConfigError,
                                                                   snhc.SnhcError)
    for name in ("ParseError", "SourceError", "OutputError"):
        assert issubclass(getattr(snhc, name), snhc.SnhcError)


def test_read_bap_has_a_real_signature():
    import inspect

    import snhc

    params = inspect.signature(snhc.read_bap).parameters
    assert list(params) == ["path", "lenient", "unit", "layout"]
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in list(params.values())[1:])


def test_the_version_is_pyprojects_through_the_metadata():
    from importlib.metadata import version

    import snhc

    declared = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    assert snhc.__version__ == version("snhc") == declared


def test_a_body_prints_as_one_short_line():
    import snhc

    body = snhc.load_body()
    text = repr(body)
    assert "\n" not in text and len(text) < 120, text
    triangles = sum(len(s.triangles) for s in body.segments)
    assert text.startswith(f"<LoadedBody {body.name!r}: {len(body.joints)} joints, "
                           f"{triangles:,} triangles, ") and text.endswith("; 0 diagnostics>")
    assert repr(snhc.Body(body.name, body.joints, body.segments, body.materials,
                          body.metres_per_unit)).startswith("<Body ")
    assert str(body) == text  # print(body) is the same line


def test_joint_index_takes_the_standard_name_an_alias_or_the_files_name():
    import snhc

    body = snhc.load_body()
    wrist = body.joint_index("l_wrist")
    assert body.joints[wrist].name == "l_wrist"
    assert body.joint_index("hanim_l_wrist") == wrist  # an X3D-era spelling
