#!/usr/bin/env python3
"""Check a rehab session recording's Foxglove channels against the session's own channels.

Uses only the standard readers (pip: mcap, mcap-ros2-support, mcap-protobuf-support,
foxglove-schemas-protobuf), none of this project's code:

- every message of /foxglove/transforms, /foxglove/hand, /foxglove/reference and /foxglove/scene
  decodes, both with the FileDescriptorSet embedded in the file and with Foxglove's published
  classes (foxglove-schemas-protobuf), to the same message;
- the column blocks of every state and assistance command (/blocks/..., rehab.ColumnBlock) decode
  with the FileDescriptorSet embedded in the file, and each /device/state preview is the state
  they hold at its time;
- the hand's pose and the handle's transform equal the device state logged at the same time
  (the blocks' states, or /device/state in older files) to 1e-9 m; world -> device_base -> handle is there; the reference equals
  the assistance command's reference at its time;
- /foxglove/log holds one line per game event (its JSON) and per safety status;
- the scene, applied update by update (entities replaced by id, deletions), holds at each
  /game/scene time an entity for every item of that scene, spheres where the item is.

    python3 scripts/check_foxglove.py SESSION.mcap [--layout docs/foxglove/session_layout.json]

With --layout, also checks that every panel the layout places is configured and that every topic
and field its panels name is in the recording (a plot of `/device/state.position[0]` needs the
topic and its field `position`).

Prints counts per channel and exits non-zero with the first mismatch.
"""

import bisect
import json
import math
import struct
import sys
from types import SimpleNamespace
from collections import defaultdict

from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory

PUBLISHED = {
    "foxglove.FrameTransforms": FrameTransforms,
    "foxglove.Log": Log,
    "foxglove.PosesInFrame": PosesInFrame,
    "foxglove.SceneUpdate": SceneUpdate,
}
TOLERANCE = 1e-9
# The hand's pose at most this often (app/src/recording/foxglove.rs POSE_PERIOD_NS).
POSE_PERIOD_NS = 10_000_000


def fail(message: str) -> int:
    print(f"FAIL: {message}")
    return 1


def read(path: str):
    """Every message by topic: (log time, decoded) in log-time order."""
    ros2, protobuf = Ros2DecoderFactory(), ProtobufDecoderFactory()
    decoders = {}
    by_topic = defaultdict(list)
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            enc = channel.message_encoding
            if enc == "json":
                value = json.loads(message.data)
            elif enc in ("cdr", "protobuf"):
                if channel.id not in decoders:
                    factory = ros2 if enc == "cdr" else protobuf
                    decoders[channel.id] = factory.decoder_for(enc, schema)
                value = decoders[channel.id](message.data)
                if channel.topic.startswith("/blocks/"):
                    names = channel.metadata["columns"].split(",")
                    by_topic[channel.topic].extend(block_rows(value, names))
                    continue
                if enc == "protobuf":
                    published = PUBLISHED[schema.name].FromString(message.data)
                    if published.SerializeToString(deterministic=True) != value.SerializeToString(
                        deterministic=True
                    ):
                        raise ValueError(f"{channel.topic}: the embedded and published schemas differ")
            else:
                raise ValueError(f"{channel.topic}: unknown encoding {enc}")
            by_topic[channel.topic].append((message.log_time, value))
    return by_topic


def block_rows(block, names):
    """The rows of a rehab.ColumnBlock (docs/recording.md): (log time, row), each row a
    SimpleNamespace whose `position` is a list for columns `position[0]`, `position[1]`, ..."""
    columns = []
    for col in block.columns:
        if len(col.bits):
            columns.append([struct.unpack("<d", struct.pack("<Q", b))[0] for b in col.bits])
            continue
        v = list(col.numbers) + [0] * (block.count - len(col.numbers))
        for _ in range(col.order):
            acc, out = 0, []
            for x in v:
                acc = (acc + x + 2**63) % 2**64 - 2**63
                out.append(acc)
            v = out
        columns.append([math.ldexp(k, -col.places) for k in v] if col.places else v)
    rows = []
    for i in range(block.count):
        fields = {}
        for name, values in zip(names, columns):
            base, _, index = name.partition("[")
            if index:
                fields.setdefault(base, []).append(values[i])
            else:
                fields[base] = values[i]
        rows.append((fields.pop("log_time"), SimpleNamespace(**fields)))
    return rows


def near(a, b) -> bool:
    return all(abs(x - y) <= TOLERANCE for x, y in zip(a, b))


def xyz(v) -> tuple:
    return (v.x, v.y, v.z)


def check_poses(m) -> int:
    # Two states can share a log time (the haptic thread took both in one tick): a pose is one
    # of the states logged at its time.
    # Every state is in the blocks (a file of format 2); /device/state previews them.
    all_states = m.get("/blocks/device/state") or m["/device/state"]
    by_time = defaultdict(list)
    for t, s in all_states:
        by_time[t].append(s)
    for t, s in m["/device/state"]:
        if not any(list(s.position) == list(b.position) and s.sequence == b.sequence for b in by_time[t]):
            return fail(f"the /device/state preview at {t} ns is not the state the blocks hold then")
    states = defaultdict(list)
    for t, s in all_states:
        dof = min(s.dof, 3)
        states[t].append(tuple(s.position[i] if i < dof else 0.0 for i in range(3)))
    hands = m["/foxglove/hand"]
    if len(hands) < 10:
        return fail(f"{len(hands)} hand poses")
    for t, p in hands:
        if t not in states:
            return fail(f"a hand pose at {t} ns with no device state then")
        if p.frame_id != "device_base" or not any(near(xyz(p.poses[0].position), s) for s in states[t]):
            return fail(f"hand pose at {t} ns: {xyz(p.poses[0].position)} != state {states[t]}")
    # The rate rule, exact whatever the machine's load: the first pose is at the first state, and
    # each next one at the first state logged 10 ms or more after it (POSE_PERIOD_NS).
    times = sorted(states)
    expected, i = [], 0
    while i < len(times):
        expected.append(times[i])
        i = bisect.bisect_left(times, times[i] + POSE_PERIOD_NS, i + 1)
    got = [t for t, _ in hands]
    if got != expected:
        where = next((k for k, (a, b) in enumerate(zip(got, expected)) if a != b), min(len(got), len(expected)))
        return fail(f"{len(got)} hand poses where the {POSE_PERIOD_NS / 1e6:g} ms rule gives {len(expected)}: they part at pose {where}")
    handles, parents = 0, set()
    for t, msg in m["/foxglove/transforms"]:
        for tf in msg.transforms:
            parents.add((tf.parent_frame_id, tf.child_frame_id))
            if tf.child_frame_id == "handle":
                handles += 1
                if not any(near(xyz(tf.translation), s) for s in states.get(t, [])):
                    return fail(f"handle transform at {t} ns != state {states.get(t)}")
    if ("world", "device_base") not in parents or ("device_base", "handle") not in parents:
        return fail(f"the frames world -> device_base -> handle are not all there: {sorted(parents)}")
    if m.get("/arm/joints") and ("device_base", "arm/forearm") not in parents:
        return fail("the arm is reconstructed but its segments have no transforms")
    references = defaultdict(list)
    for t, a in m.get("/blocks/device/assistance") or m["/device/assistance"]:
        if a.enabled:
            references[t].append(tuple(a.reference_position[:3]))
    for t, p in m["/foxglove/reference"]:
        # The reference pose is one of the assistance commands (on) logged at its time.
        if not any(near(xyz(p.poses[0].position), r) for r in references.get(t, [])):
            return fail(f"reference pose at {t} ns does not match an assistance command then")
    print(f"/foxglove/hand: {len(hands)} poses equal to the device state (1e-9 m)")
    if handles != len(hands):
        return fail(f"{handles} handle transforms for {len(hands)} hand poses")
    print(f"/foxglove/transforms: {handles} handle transforms, frames {sorted(parents)}")
    print(f"/foxglove/reference: {len(m['/foxglove/reference'])} poses")
    return 0


def check_scene(m) -> int:
    updates = m["/foxglove/scene"]
    scenes = m["/game/scene"]
    if not updates:
        return fail("no scene updates")
    entities, i, checked = {}, 0, 0
    for t, scene in scenes:
        while i < len(updates) and updates[i][0] <= t:
            update = updates[i][1]
            for d in update.deletions:
                if d.id not in entities:
                    return fail(f"deletion of {d.id!r} at {updates[i][0]} ns: no such entity")
                del entities[d.id]
            for e in update.entities:
                entities[e.id] = e
            i += 1
        seen = defaultdict(int)
        for item in scene["items"]:
            # A repeated name's entity is NAME#2, NAME#3, ...
            seen[item["name"]] += 1
            n = seen[item["name"]]
            e = entities.get(item["name"] if n == 1 else f"{item['name']}#{n}")
            if e is None:
                return fail(f"scene at {t} ns: item {item['name']!r} has no entity")
            if "Sphere" in item["shape"]:
                if not near(xyz(e.spheres[0].pose.position), item["position"]):
                    return fail(f"scene at {t} ns: {item['name']!r} is not where the item is")
        checked += 1
    deletions = sum(len(u.deletions) for _, u in updates)
    print(f"/foxglove/scene: {len(updates)} updates, {deletions} deletions, {checked} scenes matched")
    return 0


def check_log(m) -> int:
    logs = m["/foxglove/log"]
    events = m["/game/events"]
    statuses = m["/device/status"]
    def key(t, kind):
        return (t, json.dumps(kind, sort_keys=True))

    game = sorted(key(t, json.loads(line.message)) for t, line in logs if line.name == "game")
    if sorted(key(t, e["kind"]) for t, e in events) != game:
        return fail(f"{len(game)} game lines in the log for {len(events)} game events, or not the same")
    device = [line for _, line in logs if line.name == "device"]
    if len(device) != len(statuses) or not all(d.message.startswith("safety: ") for d in device):
        return fail(f"{len(device)} device lines in the log for {len(statuses)} status messages")
    print(f"/foxglove/log: {len(game)} game events, {len(device)} safety statuses")
    return 0


def panels(node):
    if isinstance(node, str):
        yield node
    else:
        yield from panels(node["first"])
        yield from panels(node["second"])


def check_layout(m, path: str) -> int:
    with open(path) as f:
        layout = json.load(f)
    configs = layout["configById"]
    for panel in panels(layout["layout"]):
        if panel not in configs:
            return fail(f"{path}: panel {panel} is placed but not configured")
    named = []
    for panel, config in configs.items():
        for p in config.get("paths", []):
            topic, _, field = p["value"].partition(".")
            named.append((panel, topic, field.split("[")[0]))
        for topic in config.get("topics", {}):
            named.append((panel, topic, ""))
        if "topicToRender" in config:
            named.append((panel, config["topicToRender"], ""))
    for panel, topic, field in named:
        if not m.get(topic):
            return fail(f"{path}: {panel} names {topic}, which the recording does not have")
        if field and not hasattr(m[topic][0][1], field):
            return fail(f"{path}: {panel} plots {topic}.{field}: no such field")
    print(f"{path}: {len(named)} topics and fields of {len(configs)} panels are in the recording")
    return 0


def main() -> int:
    args = sys.argv[1:]
    layout = None
    if len(args) == 3 and args[1] == "--layout":
        layout = args[2]
        args = args[:1]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    m = read(args[0])
    for topic in ("/foxglove/transforms", "/foxglove/hand", "/foxglove/scene", "/device/state"):
        if not m.get(topic):
            return fail(f"no {topic} messages")
    return (
        check_poses(m)
        or check_scene(m)
        or check_log(m)
        or (check_layout(m, layout) if layout else 0)
    )


if __name__ == "__main__":
    sys.exit(main())
