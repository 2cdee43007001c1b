#!/usr/bin/env python3
"""Load a rehab session recording with rerun's own MCAP loader and check what it made of it.

Uses the `rerun-sdk` package (pip): its `rerun` binary converts the MCAP file to an .rrd
(`rerun mcap convert`, rerun's Foxglove decoders), and the SDK reads the .rrd back. Checks that
the handle's transform (`/foxglove/transforms`, child frame `handle`) and the hand's pose
(`/foxglove/hand`) are there as rerun transforms and poses, with one sample per message of the
recording (counted with the standard `mcap` reader) and the same positions (rerun keeps them as
32-bit floats: 1e-6 m).

    python3 scripts/check_rerun.py SESSION.mcap OUT.rrd
"""

import subprocess
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from rerun.chunk import RrdReader

TOLERANCE = 1e-6


def from_mcap(path: str):
    """The handle's translations and the hand's positions, in log-time order."""
    handle, hand = [], []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(
            topics=["/foxglove/transforms", "/foxglove/hand"]
        ):
            if channel.topic == "/foxglove/hand":
                p = msg.poses[0].position
                hand.append((p.x, p.y, p.z))
            else:
                for tf in msg.transforms:
                    if tf.child_frame_id == "handle":
                        t = tf.translation
                        handle.append((t.x, t.y, t.z))
    return handle, hand


def column(batch, name):
    return batch.column(batch.schema.get_field_index(name)).to_pylist()


def from_rrd(path: str):
    """The same, as rerun loaded them."""
    handle, hand = [], []
    for chunk in RrdReader(path).store().stream().to_chunks():
        batch = chunk.to_record_batch()
        entity = str(chunk.entity_path)
        names = batch.schema.names
        if entity == "/foxglove/transforms" and "Transform3D:child_frame" in names:
            rows = zip(column(batch, "Transform3D:child_frame"), column(batch, "Transform3D:translation"))
            for child, translation in rows:
                if child and child[0] == "handle":
                    handle.append(tuple(translation[0]))
        elif entity == "/foxglove/hand" and "InstancePoses3D:translations" in names:
            for translations in column(batch, "InstancePoses3D:translations"):
                if translations:
                    hand.append(tuple(translations[0]))
    return handle, hand


def same(name: str, ours, theirs) -> bool:
    if len(ours) != len(theirs):
        print(f"FAIL: {name}: {len(theirs)} samples in rerun, {len(ours)} in the recording")
        return False
    for k, (a, b) in enumerate(zip(sorted(ours), sorted(theirs))):
        if any(abs(x - y) > TOLERANCE for x, y in zip(a, b)):
            print(f"FAIL: {name}: sample {k}: {b} in rerun, {a} in the recording")
            return False
    print(f"{name}: {len(theirs)} samples in rerun, as in the recording")
    return True


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    mcap_path, rrd_path = sys.argv[1], sys.argv[2]
    rerun = Path(sys.executable).parent / "rerun"
    done = subprocess.run(
        [str(rerun), "mcap", "convert", mcap_path, "-o", rrd_path],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        print(f"FAIL: rerun mcap convert: {done.stderr[-2000:]}")
        return 1
    ours, theirs = from_mcap(mcap_path), from_rrd(rrd_path)
    if not ours[0]:
        print("FAIL: the recording has no handle transforms")
        return 1
    ok = same("handle transform", ours[0], theirs[0]) and same("hand pose", ours[1], theirs[1])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
