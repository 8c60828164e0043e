"""glTF export on real data: every EPFL clip on Nancy, BoxMan (seamless skin) and the built-in
avatar passes the Khronos glTF-Validator with no error and no warning, and pygltflib reads it
back with the joints where snhc's forward kinematics puts them (1e-5 model units)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pytest

import snhc
from snhc.content.errors import OutputError
from snhc.engine.gltf import export_gltf

pygltflib = pytest.importorskip("pygltflib")

REPO = Path(__file__).resolve().parents[2]
VALIDATOR = REPO / ".node" / "node_modules" / "gltf-validator"
CLIPS = ("applause", "bof", "sad", "welcome")
BODIES = {"nancy": "vrml/nancy_3name3d_v1.2b.wrl", "boxman": "x3d/BoxMan.x3d", "avatar": None}

# Validate many files in one node process: prints one JSON report per file, in order.
VALIDATE_JS = """
const fs = require('fs'), path = require('path');
const validator = require(process.argv[1]);
(async () => {
  for (const file of process.argv.slice(2)) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const external = async (uri) =>
      new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))));
    const report = await validator.validateBytes(bytes, {uri: file, maxIssues: 20,
                                                         externalResourceFunction: external});
    console.log(JSON.stringify(report.issues));
  }
})().catch((e) => { console.error(String(e)); process.exit(2); });
"""


def validate(paths: list[Path]) -> list[dict]:
    """The validator's issue reports (numErrors, numWarnings, messages) for each file."""
    if not (VALIDATOR / "package.json").exists():
        reason = f"gltf-validator not installed in {VALIDATOR} (bash tools/setup.sh test does it)"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    done = subprocess.run(["node", "-e", VALIDATE_JS, str(VALIDATOR), *map(str, paths)],
                          capture_output=True, text=True, timeout=120, check=True)
    return [json.loads(line) for line in done.stdout.splitlines()]


@pytest.fixture(scope="module")
def bodies(converted):
    return {name: converted(rel).body if rel else snhc.load_body(None)
            for name, rel in BODIES.items()}


@pytest.fixture(scope="module")
def exported(bodies, shared_data, tmp_path_factory):
    """{(body, clip): (path, clip, body)} for the 12 exports, each a .glb."""
    out = tmp_path_factory.mktemp("gltf")
    files = {}
    for clip_name in CLIPS:
        clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / f"{clip_name}.bap")
        for name, body in bodies.items():
            (path,) = export_gltf(clip, body, out / f"{name}-{clip_name}.glb")
            files[name, clip_name] = (path, clip, body)
    return files


@pytest.mark.slow
def test_every_export_passes_the_khronos_validator(exported):
    paths = [entry[0] for entry in exported.values()]
    reports = validate(paths)
    assert len(reports) == len(paths) == 12
    for path, report in zip(paths, reports, strict=True):
        assert (report["numErrors"], report["numWarnings"]) == (0, 0), (path.name, report)


# -- reading a glTF back with pygltflib ------------------------------------------------------
_DTYPES = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def load(path: Path):
    gltf = pygltflib.GLTF2().load(str(path))
    blob = gltf.binary_blob() if path.suffix == ".glb" else \
        (path.parent / unquote(gltf.buffers[0].uri)).read_bytes()
    return gltf, blob


def accessor(gltf, blob: bytes, index: int) -> np.ndarray:
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    width = _WIDTH[acc.type]
    data = np.frombuffer(blob, _DTYPES[acc.componentType], acc.count * width,
                         view.byteOffset + (acc.byteOffset or 0))
    return data.reshape(acc.count, width).astype(np.float64)


def _matrix(xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = xyzw / np.linalg.norm(xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def world_positions(gltf, blob: bytes, time: float) -> dict[str, np.ndarray]:
    """Each named node's world origin at a keyframe time, from the file alone."""
    local = {i: (np.array(n.translation or [0.0] * 3), np.array(n.rotation or [0, 0, 0, 1.0]))
             for i, n in enumerate(gltf.nodes)}
    for channel in gltf.animations[0].channels:
        sampler = gltf.animations[0].samplers[channel.sampler]
        times = accessor(gltf, blob, sampler.input)[:, 0]
        key = int(np.argmin(np.abs(times - time)))
        value = accessor(gltf, blob, sampler.output)[key]
        t, r = local[channel.target.node]
        is_move = channel.target.path == "translation"
        local[channel.target.node] = (value, r) if is_move else (t, value)
    out: dict[str, np.ndarray] = {}

    def walk(i: int, parent: np.ndarray) -> None:
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = _matrix(local[i][1]), local[i][0]
        world = parent @ m
        out[gltf.nodes[i].name] = world[:3, 3]
        for child in gltf.nodes[i].children or []:
            walk(child, world)

    for root in gltf.scenes[0].nodes:
        walk(root, np.eye(4))
    return out


@pytest.mark.slow
def test_joints_read_back_where_the_fk_puts_them(exported):
    for path, clip, body in exported.values():
        gltf, blob = load(path)
        fk = snhc.joint_positions(clip, body)  # (F, J, 3), model units
        for k in (0, clip.num_frames // 2, clip.num_frames - 1):
            read = world_positions(gltf, blob, k / clip.fps)
            got = np.array([read[j.name] for j in body.joints]) / body.metres_per_unit
            np.testing.assert_allclose(got, fk[k], rtol=0, atol=1e-5, err_msg=f"{path} {k}")


def test_the_animation_has_a_rotation_channel_per_moving_joint(exported):
    path, clip, body = exported["nancy", "applause"]
    gltf, _ = load(path)
    rotated = {gltf.nodes[c.target.node].name for c in gltf.animations[0].channels
               if c.target.path == "rotation"}
    assert rotated == set(_rotated(clip, body)) and len(rotated) > 5
    samplers = gltf.animations[0].samplers
    assert {s.interpolation for s in samplers} == {"LINEAR"}
    assert gltf.accessors[samplers[0].input].count == clip.num_frames
    assert gltf.accessors[samplers[0].input].max == [pytest.approx((clip.num_frames - 1)
                                                                   / clip.fps)]


def _rotated(clip, body) -> list[str]:
    """The joints whose local rotation leaves the identity at some frame, from the pose layer."""
    from snhc.engine.pose import ClipBinding, JointGraph

    binding = ClipBinding(clip, JointGraph.from_body(body))
    turned = np.abs(binding.rotations[..., 0]).min(axis=0) < 1 - 1e-12
    return [n for n, t in zip(binding.graph.names, turned, strict=True) if t]


def test_boxman_keeps_its_skin_weights_and_rigid_parts_weigh_one(exported):
    path, _, body = exported["boxman", "welcome"]
    gltf, blob = load(path)
    weights = np.concatenate([accessor(gltf, blob, p.attributes.WEIGHTS_0)
                              for p in gltf.meshes[0].primitives])
    blended = weights[(weights > 0).sum(axis=1) > 1]
    source = np.concatenate([s.skin_weights for s in body.segments if s.skin_weights is not None])
    source = source[(source > 0).sum(axis=1) > 1]
    assert len(blended) == len(source) > 0  # the seamless skin's blended vertices survive
    np.testing.assert_allclose(np.sort(blended, axis=1), np.sort(source, axis=1), atol=1e-6)
    vertices = sum(len(s.positions) for s in body.segments)
    assert len(weights) == vertices
    assert len(gltf.meshes) == len(gltf.skins) == 1
    assert gltf.skins[0].joints == list(range(len(body.joints)))


def test_asset_carries_the_models_licence_and_materials_map(exported):
    path, _, body = exported["nancy", "sad"]
    gltf, _ = load(path)
    assert "3Name3D" in gltf.asset.copyright and body.provenance["usage"] in gltf.asset.copyright
    assert gltf.asset.version == "2.0" and gltf.asset.generator.startswith("snhc")
    for material, source in zip(gltf.materials, body.materials, strict=True):
        pbr = material.pbrMetallicRoughness
        assert pbr.baseColorFactor[:3] == pytest.approx(source.diffuse)
        assert pbr.metallicFactor == 0.0 and 0.0 < pbr.roughnessFactor <= 1.0
        assert material.name == source.name


def test_gltf_json_with_bin_validates_and_reads_back(bodies, shared_data, tmp_path):
    clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / "bof.bap")
    body = bodies["nancy"]
    paths = export_gltf(clip, body, tmp_path / "bof nancy.gltf")  # the .bin's URI is escaped
    assert [p.name for p in paths] == ["bof nancy.gltf", "bof nancy.bin"]
    (report,) = validate(paths[:1])
    assert (report["numErrors"], report["numWarnings"]) == (0, 0), report
    gltf, blob = load(paths[0])
    read = world_positions(gltf, blob, 45 / clip.fps)
    fk = snhc.joint_positions(clip, body)[45]
    np.testing.assert_allclose([read[j.name] for j in body.joints], fk, atol=1e-5)


def test_a_wrong_suffix_is_one_clear_error(bodies, shared_data, tmp_path):
    clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / "bof.bap")
    with pytest.raises(OutputError, match=r"\.glb or \.gltf"):
        export_gltf(clip, bodies["nancy"], tmp_path / "bof.obj")


@pytest.mark.slow
def test_root_translation_moves_the_whole_body(bodies, shared_data, tmp_path):
    """The EPFL files never translate the root: add a walk forward (BAP 183, mm) and a bob."""
    from dataclasses import replace

    clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / "welcome.bap")
    values = clip.values.copy()
    k = np.arange(clip.num_frames)
    values[:, 180], values[:, 182] = 20 * np.sin(k / 4), 30 * k
    clip = replace(clip, values=values)
    body = bodies["avatar"]
    (path,) = export_gltf(clip, body, tmp_path / "walk.glb")
    (report,) = validate([path])
    assert (report["numErrors"], report["numWarnings"]) == (0, 0), report
    gltf, blob = load(path)
    fk = snhc.joint_positions(clip, body)
    last = clip.num_frames - 1
    read = world_positions(gltf, blob, last / clip.fps)
    np.testing.assert_allclose([read[j.name] for j in body.joints], fk[last], atol=1e-5)
    root = body.centers[body.joint_index("HumanoidRoot")]
    assert read["HumanoidRoot"][2] - root[2] == pytest.approx(0.03 * last, abs=1e-5)


@pytest.mark.slow
def test_the_front_door_takes_paths(shared_data, tmp_path):
    clip = shared_data / "bap" / "epfl_1998" / "bof.bap"
    paths = snhc.export_gltf(str(clip), None, tmp_path / "bof.glb")
    assert paths == [tmp_path / "bof.glb"]
    gltf, _ = load(paths[0])
    assert len(gltf.nodes) == len(snhc.load_body().joints) + 1  # the joints and the mesh node
    assert snhc.export_bvh(clip, None, tmp_path / "bof.bvh").read_text().startswith("HIERARCHY")


def test_a_body_with_two_roots_gets_one_skeleton_node(shared_data, tmp_path):
    """glTF wants a skin's joints under one common root: two root joints get a plain parent."""
    from snhc.content.model import Body, Joint, Material, Segment

    def triangle(j: int) -> Segment:
        points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32) + j
        return Segment(f"s{j}", j, 0, points, np.tile(np.float32([0, 0, 1]), (3, 1)),
                       np.array([[0, 1, 2]], np.uint32), np.float32([[0, 0, 1]]))

    joints = [Joint("HumanoidRoot", -1, np.zeros(3)), Joint("skullbase", -1, np.ones(3))]
    body = Body("two", joints, [triangle(0), triangle(1)], [Material()])
    clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / "sad.bap")
    (path,) = export_gltf(clip, body, tmp_path / "two.glb")
    (report,) = validate([path])
    assert (report["numErrors"], report["numWarnings"]) == (0, 0), report
    gltf, blob = load(path)
    assert gltf.nodes[gltf.skins[0].skeleton].children == [0, 1]
    read = world_positions(gltf, blob, 100 / clip.fps)
    np.testing.assert_allclose([read[j.name] for j in joints],
                               snhc.joint_positions(clip, body)[100], atol=1e-5)
