"""What convert checks before a body goes into a pack: out-of-range points and materials,
non-printable text, and joint centres far from their geometry (with --fit-centres)."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
from test_hostile_inputs import HEAD, SHAPE, TRIANGLE, humanoid

from snhc.content.centres import misplaced
from snhc.content.convert import convert
from snhc.content.load import load_body
from snhc.content.pack import load_pack, save_pack
from snhc.content.printable import printable

SPHEREMAN = "vrml/freewrl_hanim/decompressed/SphereMan_1.1.wrl"
INDEX1 = "translation -0.018404 -0.093030 0.039723\n"  # l_index1's line in SphereMan


def test_printable_escapes_controls_and_surrogates_only():
    assert printable("Nancy — «3Name3D» ©") == "Nancy — «3Name3D» ©"
    assert printable("a\x1b]0;x\x07\x1b[2J\tb") == "a\\x1b]0;x\\x07\\x1b[2J\\x09b"
    assert printable("\ud800\u200b") == "\\ud800\\u200b"


def test_points_beyond_float32_are_named(tmp_path):
    path = tmp_path / "far.wrl"
    path.write_text(HEAD + humanoid(SHAPE % ("", TRIANGLE + ", 1e300 0 0", "0 1 2 -1 0 3 2 -1")))
    conv = convert(path)
    assert any(w.startswith(f"{path}:") and "1 point(s) beyond the float32" in w
               for w in map(str, conv.diagnostics)), conv.diagnostics
    assert conv.stats["triangles"] == 1


def test_materials_are_clamped_with_a_warning(tmp_path):
    path = tmp_path / "m.wrl"
    material = "diffuseColor 1e300 -5 0.5 shininess -1 transparency 7 ambientIntensity 2"
    path.write_text(HEAD + humanoid(SHAPE % (material, TRIANGLE, "0 1 2 -1")))
    conv = convert(path)
    m = conv.body.materials[0]
    assert (m.diffuse, m.shininess, m.transparency, m.ambient_intensity) == \
        ((1.0, 0.0, 0.5), 0.0, 1.0, 1.0)
    assert any("diffuse 1e+300 -5 0.5" in w and "clamped" in w for w in map(str, conv.diagnostics))


def test_escapes_are_stored_escaped(tmp_path):
    path = tmp_path / "e.wrl"
    path.write_text(f"{HEAD}# Copyright (c) \x1b[2J me\n" + humanoid())
    folder = save_pack(convert(path).body, tmp_path / "pack")
    assert "\x1b" not in (folder / "manifest.json").read_text()
    assert load_pack(folder).provenance["copyright"] == "Copyright (c) \\x1b[2J me"


def test_real_models_have_no_misplaced_centres(converted):
    for rel in ("vrml/nancy_3name3d_v1.2b.wrl", SPHEREMAN, "x3d/BoxMan.x3d",
                "vrml/freewrl_hanim/dork-proto.wrl"):
        assert misplaced(converted(rel).body) == [], rel


def test_a_finger_centre_by_the_head_is_named_and_fitted(data_file, converted, tmp_path):
    """SphereMan with l_index1's centre moved 0.65 m up (towards the head): the warning
    names it, and --fit-centres puts it back within 1 cm of where the real model has it."""
    text = data_file(SPHEREMAN).read_text()
    assert text.count(INDEX1) == 1
    path = tmp_path / "sphereman_far_finger.wrl"
    path.write_text(text.replace(INDEX1, INDEX1.rstrip("\n") + " center 0 0.65 0\n"))
    conv = convert(path)
    [warning] = [w for w in map(str, conv.diagnostics) if "centre" in w]
    assert warning.startswith("joint 'l_index1': centre 0.559 units from its parent")
    fitted = convert(path, fit_centres=True)
    real = converted(SPHEREMAN).body
    i = real.joint_index("l_index1")
    assert np.linalg.norm(fitted.body.joints[i].center - real.joints[i].center) < 0.011
    assert misplaced(fitted.body) == []


@pytest.mark.parametrize("suffix", [".x3d.gz", ".x3dz"])
def test_body_option_reads_gzipped_x3d_as_a_model(data_file, tmp_path, suffix):
    path = tmp_path / f"boxman{suffix}"
    path.write_bytes(gzip.compress(data_file("x3d/BoxMan.x3d").read_bytes()))
    body = load_body(path)
    assert len(body.joints) > 10 and body.source == path
