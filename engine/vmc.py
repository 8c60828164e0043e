"""VMC out: a body's pose as VMC protocol messages (OSC over UDP), one bundle per frame.

Each bundle holds `/VMC/Ext/OK 1`, `/VMC/Ext/T time`, `/VMC/Ext/Root/Pos "root"` (the avatar's
root object: at the origin, unturned) and one `/VMC/Ext/Bone/Pos name px py pz qx qy qz qw` per
Unity humanoid bone the body has: its position and rotation in its humanoid parent's frame
(Hips: in the root's), metres, Unity's left-handed frame. The H-Anim → Unity map and the axis
conversion are in docs/interchange.md ("VMC out"):

* H-Anim: right-handed, +Y up, facing +Z, +X the humanoid's left. Unity: left-handed, +Y up,
  +Z forward, +X right. So positions mirror X, (x, y, z) → (−x, y, z), and a rotation R becomes
  M·R·M with M = diag(−1, 1, 1): quaternion (w, x, y, z) → Unity (x, −y, −z, w).
* Rotations are from the T-pose, the rest a Unity humanoid (a VRM model) gives identity local
  rotations: the H-Anim rest (arms down, every joint frame parallel to the body frame) is the
  T-pose with the arms a quarter turn lower (`t_pose_rest`), so a bone's rotation sent is
  A_pᵀ·(R_pᵀ·R_b)·A_b, with R the player's world rotations and A that rest turn.

`VmcSender` sends one body's world transforms; `VmcSystem` is the engine system that sends the
first character's each drawn frame (`snhc play --vmc`, `snhc track --play --vmc`); `snhc stream`
sends a clip without a window.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from snhc.content.errors import ConfigError, OutputError
from snhc.content.printable import printable
from snhc.engine.cache import IdentityCache
from snhc.engine.ecs import World
from snhc.engine.pose import JointGraph
from snhc.engine.pose.quat import from_matrix
from snhc.engine.scene import Animation, Skeleton

DEFAULT_PORT = 39539  # the VMC protocol's usual receiver port
RATES = (0.01, 1000.0)  # frames per second `snhc stream` sends a clip at


def _bones() -> list[tuple[str, str, tuple[str, ...]]]:
    """(Unity bone, Unity parent, H-Anim joints that can stand for it, first present wins)."""
    bones: list[tuple[str, str, tuple[str, ...]]] = [
        ("Hips", "", ("HumanoidRoot",)),
        ("Spine", "Hips", tuple(f"vl{i}" for i in range(5, 0, -1))),
        ("Chest", "Spine", tuple(f"vt{i}" for i in range(12, 6, -1))),
        ("UpperChest", "Chest", tuple(f"vt{i}" for i in range(6, 0, -1))),
        ("Neck", "UpperChest", tuple(f"vc{i}" for i in range(7, 0, -1))),
        ("Head", "Neck", ("skullbase",)),
    ]
    fingers = (("Thumb", "thumb", (1, 2, 3)), ("Index", "index", (1, 2, 3)),
               ("Middle", "middle", (1, 2, 3)), ("Ring", "ring", (1, 2, 3)),
               ("Little", "pinky", (1, 2, 3)))
    for side, s in (("Left", "l"), ("Right", "r")):
        bones += [
            (f"{side}Eye", "Head", (f"{s}_eyeball_joint",)),
            (f"{side}Shoulder", "UpperChest", (f"{s}_sternoclavicular", f"{s}_acromioclavicular")),
            (f"{side}UpperArm", f"{side}Shoulder", (f"{s}_shoulder",)),
            (f"{side}LowerArm", f"{side}UpperArm", (f"{s}_elbow",)),
            (f"{side}Hand", f"{side}LowerArm", (f"{s}_wrist",)),
            (f"{side}UpperLeg", "Hips", (f"{s}_hip",)),
            (f"{side}LowerLeg", f"{side}UpperLeg", (f"{s}_knee",)),
            (f"{side}Foot", f"{side}LowerLeg", (f"{s}_ankle",)),
            (f"{side}Toes", f"{side}Foot", (f"{s}_metatarsal",)),
        ]
        for unity, hanim, numbers in fingers:
            parent = f"{side}Hand"
            for part, n in zip(("Proximal", "Intermediate", "Distal"), numbers, strict=True):
                bones.append((f"{side}{unity}{part}", parent, (f"{s}_{hanim}{n}",)))
                parent = f"{side}{unity}{part}"
    return bones


UNITY_BONES = _bones()
MIRROR = np.diag([-1.0, 1.0, 1.0])  # H-Anim <-> Unity: X is left in one, right in the other


def t_pose_rest(bone: str) -> np.ndarray:
    """The rotation taking a Unity bone from the T-pose (a humanoid's rest, every local rotation
    identity) to the H-Anim rest, in the H-Anim body frame: the arms from the upper arm down,
    hands and fingers included, hang a quarter turn about the forward axis (Z) lower; the rest of
    the body rests alike in both."""
    arm = ("UpperArm", "LowerArm", "Hand", "Thumb", "Index", "Middle", "Ring", "Little")
    if not any(part in bone for part in arm):
        return np.eye(3)
    angle = -np.pi / 2 if bone.startswith("Left") else np.pi / 2  # left arm: +X down to -Y
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def parse_target(text: str) -> tuple[str, int]:
    """'HOST:PORT' (or ':PORT', or 'HOST' for the default port 39539) -> (host, port). A host
    name longer than DNS allows (253 characters, 63 a label) or holding spaces or control
    characters is one line here, not an encoding error from the resolver."""
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = text, str(DEFAULT_PORT)
    shown = printable(text if len(text) <= 60 else text[:57] + "...")
    try:
        port = int(port_text)
    except ValueError:
        raise ConfigError(f"--vmc '{shown}': the port {printable(port_text[:20])!r} is not a "
                          "number") from None
    if not 0 < port < 65536:
        raise ConfigError(f"--vmc '{shown}': port {port} is not in 1..65535")
    labels = host.strip("[]").rstrip(".").split(".")
    if len(host) > 253 or max(map(len, labels)) > 63:
        raise ConfigError(f"--vmc '{shown}': the host name is {len(host)} characters; a host "
                          "name has at most 253, 63 between dots")
    if any(c.isspace() or not c.isprintable() for c in host):
        raise ConfigError(f"--vmc '{shown}': the host name holds a space or a control "
                          "character")
    return host or "127.0.0.1", port


def check_rate(fps: float) -> float:
    """A clip's frame rate, if VMC can send it in real time (RATES); else one line. A rate of
    1e-300 would wait 1e300 s for its second frame, 1e300 send every frame at once."""
    if not (np.isfinite(fps) and RATES[0] <= fps <= RATES[1]):
        raise ConfigError(f"the clip's frame rate is {fps:g} fps; VMC sends in real time at "
                          f"{RATES[0]:g} to {RATES[1]:g} frames per second")
    return float(fps)


def to_unity(rotation: np.ndarray, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """H-Anim (..., 3, 3) rotation and (..., 3) position -> Unity quaternion (..., 4) as
    (x, y, z, w) and position: X mirrored (module docstring)."""
    w, x, y, z = np.moveaxis(from_matrix(rotation), -1, 0)
    return np.stack([x, -y, -z, w], axis=-1), position @ MIRROR


@dataclass(frozen=True)
class BoneMap:
    """The Unity bones one body has: names, their joints and each one's humanoid parent bone."""

    names: tuple[str, ...]
    joints: np.ndarray  # (B,) joint index of each bone
    parents: np.ndarray  # (B,) index into names of the parent bone, -1 for Hips
    rest: np.ndarray  # (B, 3, 3) each bone's H-Anim rest orientation from the T-pose

    @classmethod
    def for_graph(cls, graph: JointGraph) -> BoneMap:
        present = set(graph.names)
        chosen: dict[str, int] = {}
        parent_of: dict[str, str] = {}
        for unity, parent, candidates in UNITY_BONES:
            joint = next((c for c in candidates if c in present), None)
            parent_of[unity] = parent
            if joint is not None and graph.index(joint) not in chosen.values():
                chosen[unity] = graph.index(joint)
        if "Hips" not in chosen:  # a body rooted elsewhere: its first root is the hips
            chosen = {"Hips": int(graph.roots[0]), **chosen}
        names = tuple(chosen)
        parents = []
        for unity in names:
            up = parent_of[unity]
            while up and up not in chosen:  # a bone the body lacks: its parent stands in
                up = parent_of[up]
            parents.append(names.index(up) if up else -1)
        return cls(names, np.array([chosen[n] for n in names]), np.array(parents),
                   np.stack([t_pose_rest(n) for n in names]))

    def local(self, graph: JointGraph, world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B, 3, 3) rotations and (B, 3) positions (model units) of each bone in its parent
        bone's frame, from the T-pose rest, from one character's (J, 4, 4) world transforms
        (still in the H-Anim body frame: `to_unity` converts)."""
        rot = world[self.joints, :3, :3] @ self.rest  # from the T-pose, not H-Anim's rest
        pos = np.einsum("bij,bj->bi", world[self.joints, :3, :3], graph.centers[self.joints]) \
            + world[self.joints, :3, 3]
        parent_rot = np.where((self.parents < 0)[:, None, None], np.eye(3),
                              rot[self.parents])
        parent_pos = np.where((self.parents < 0)[:, None], 0.0, pos[self.parents])
        inverse = np.swapaxes(parent_rot, -1, -2)
        return inverse @ rot, np.einsum("bij,bj->bi", inverse, pos - parent_pos)


def _osc_string(text: str) -> bytes:
    """An OSC string: UTF-8, NUL-terminated, padded with NULs to a multiple of 4 bytes."""
    data = text.encode() + b"\0"
    return data + b"\0" * (-len(data) % 4)


class VmcPacket:
    """One body's VMC bundle as bytes, from a template made once for its bones: per frame only
    the time and the bones' 7 floats change, written in one numpy assignment. The same bytes
    as python-osc's builder gives (tested), about 50 times faster (a live frame's VMC packet
    is on its way in tens of microseconds, not 2.8 ms of Python objects)."""

    def __init__(self, names: tuple[str, ...]) -> None:
        bone = _osc_string("/VMC/Ext/Bone/Pos") + _osc_string(",sfffffff")
        elements = [_osc_string("/VMC/Ext/OK") + _osc_string(",i") + struct.pack(">i", 1),
                    _osc_string("/VMC/Ext/T") + _osc_string(",f") + bytes(4),
                    _osc_string("/VMC/Ext/Root/Pos") + _osc_string(",sfffffff")
                    + _osc_string("root") + struct.pack(">7f", 0, 0, 0, 0, 0, 0, 1)]
        elements += [bone + _osc_string(name) + bytes(28) for name in names]
        data, floats = bytearray(b"#bundle\0" + b"\0" * 7 + b"\1"), []  # timetag: at once
        for element in elements:
            data += struct.pack(">i", len(element)) + element
            floats.append(len(data) - 28)  # where an element's last 28 bytes begin
        self._template = np.frombuffer(bytes(data), dtype=np.uint8)
        self._time = floats[1] + 24  # the T message's one float, its last 4 bytes
        self._bones = (np.asarray(floats[3:])[:, None] + np.arange(28)).ravel()

    def pack(self, t: float, places: np.ndarray, quats: np.ndarray) -> bytes:
        """The bundle for time t, (B, 3) positions and (B, 4) quaternions (x, y, z, w)."""
        out = self._template.copy()
        out[self._time:self._time + 4] = np.frombuffer(struct.pack(">f", t), dtype=np.uint8)
        values = np.concatenate([places, quats], axis=1).astype(">f4")
        out[self._bones] = values.view(np.uint8).ravel()
        return out.tobytes()


class VmcSender:
    """Sends VMC bundles over UDP to one receiver."""

    def __init__(self, host: str, port: int) -> None:
        from pythonosc.udp_client import SimpleUDPClient

        self.target = f"{host}:{port}"
        try:
            self.client = SimpleUDPClient(host, port)
        except OSError as exc:
            raise OutputError(f"VMC {printable(self.target)}: {exc.strerror or exc}") from None
        except UnicodeError:  # a host name the IDNA codec refuses (an empty label, ...)
            raise ConfigError(f"VMC {printable(self.target)}: not a host name") from None
        self._maps: IdentityCache[JointGraph, BoneMap] = IdentityCache()
        self._packets: IdentityCache[BoneMap, VmcPacket] = IdentityCache()
        self.sent = 0

    def bones(self, graph: JointGraph) -> BoneMap:
        return self._maps.get(graph, BoneMap.for_graph)

    def bundle(self, graph: JointGraph, world: np.ndarray, t: float):
        """One frame's OSC bundle from one character's (J, 4, 4) world transforms."""
        from pythonosc.osc_bundle_builder import IMMEDIATELY, OscBundleBuilder
        from pythonosc.osc_message_builder import OscMessageBuilder

        def message(address: str, *args: str | int | float):
            builder = OscMessageBuilder(address=address)
            for arg in args:
                builder.add_arg(arg)
            return builder.build()

        bones = self.bones(graph)
        rot, pos = bones.local(graph, world)
        quats, places = to_unity(rot, pos * graph.metres_per_unit)
        builder = OscBundleBuilder(IMMEDIATELY)
        builder.add_content(message("/VMC/Ext/OK", 1))
        builder.add_content(message("/VMC/Ext/T", float(t)))
        builder.add_content(message("/VMC/Ext/Root/Pos", "root", 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                    1.0))
        for name, p, q in zip(bones.names, places.tolist(), quats.tolist(), strict=True):
            builder.add_content(message("/VMC/Ext/Bone/Pos", name, *p, *q))
        return builder.build()

    def packet(self, graph: JointGraph, world: np.ndarray, t: float) -> bytes:
        """`bundle`'s bytes, from the bones' template (`VmcPacket`)."""
        bones = self.bones(graph)
        rot, pos = bones.local(graph, world)
        quats, places = to_unity(rot, pos * graph.metres_per_unit)
        return self._packets.get(bones, lambda b: VmcPacket(b.names)).pack(t, places, quats)

    def send(self, graph: JointGraph, world: np.ndarray, t: float) -> None:
        """Send one frame; a receiver that is not there is not an error (UDP)."""
        try:
            self.client.send(cast(Any, _Datagram(self.packet(graph, world, t))))
        except OSError as exc:
            raise OutputError(f"VMC {self.target}: cannot send: {exc.strerror or exc}") from None
        self.sent += 1


@dataclass(frozen=True)
class _Datagram:
    """Bytes as python-osc's client sends them (it sends the `dgram` of what it is given)."""

    dgram: bytes


class VmcSystem:
    """The engine system that sends the first character's pose each frame (after skeletons)."""

    def __init__(self, sender: VmcSender) -> None:
        self.sender = sender

    def update(self, world: World, t: float) -> None:
        for entity, skel in world.query(Skeleton):
            if skel.world is not None:
                self.sender.send(skel.graph, skel.world, t)
                if world.has(entity, Animation):  # a live frame's latency: its packet is out
                    mark = getattr(world.get(entity, Animation).sampler, "mark", None)
                    if mark is not None:
                        mark("vmc")
                return


def vmc_systems(target: str | None) -> list[VmcSystem]:
    """The systems `--vmc HOST:PORT` adds to a played scene: none without the option."""
    if target is None:
        return []
    return [VmcSystem(VmcSender(*parse_target(target)))]
