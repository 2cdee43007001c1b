#!/usr/bin/env python3
"""Watch a running rehab session over Foxglove's WebSocket protocol, as Foxglove would.

A client of the documented protocol (subprotocol `foxglove.sdk.v1`) written with the
`websockets` package (pip), none of this project's code: it waits for the server to advertise
TOPIC, subscribes to it, and counts the messages it receives for SECONDS, decoding each with
Foxglove's published protobuf classes (foxglove-schemas-protobuf), or a CDR channel with the
ROS 2 message definition the server advertised (mcap-ros2-support's decoder, what Foxglove does
with a `ros2msg` schema). Prints the rate and exits non-zero when no message came or one did not
decode.

    python3 scripts/watch_foxglove_live.py ws://127.0.0.1:8765 /foxglove/hand 3
    python3 scripts/watch_foxglove_live.py ws://127.0.0.1:8765 /device/state 3
"""

import asyncio
import json
import struct
import sys
import time

import websockets
from mcap_ros2._dynamic import generate_dynamic
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

CLASSES = {
    "foxglove.FrameTransforms": FrameTransforms,
    "foxglove.Log": Log,
    "foxglove.PosesInFrame": PosesInFrame,
    "foxglove.SceneUpdate": SceneUpdate,
}
MESSAGE_DATA = 0x01


async def watch(url: str, topic: str, seconds: float) -> int:
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], open_timeout=10) as ws:
        channel = None
        deadline = time.monotonic() + 20
        while channel is None:
            if time.monotonic() > deadline:
                print(f"FAIL: {topic} was not advertised within 20 s")
                return 1
            frame = await asyncio.wait_for(ws.recv(), timeout=20)
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg.get("op") == "advertise":
                    for c in msg["channels"]:
                        if c["topic"] == topic:
                            channel = c
        if channel["encoding"] == "cdr":
            decode = generate_dynamic(channel["schemaName"], channel["schema"])[channel["schemaName"]]
        else:
            decode = CLASSES[channel["schemaName"]].FromString
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": channel["id"]}]}))
        count, first, last_time = 0, None, None
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            try:
                frame = await asyncio.wait_for(ws.recv(), timeout=seconds)
            except asyncio.TimeoutError:
                break
            if isinstance(frame, str) or frame[0] != MESSAGE_DATA:
                continue
            subscription, log_time = struct.unpack_from("<IQ", frame, 1)
            if subscription != 1:
                continue
            message = decode(frame[13:])
            if first is None:
                first = message
            if last_time is not None and log_time < last_time:
                print(f"FAIL: log time went back: {log_time} after {last_time}")
                return 1
            last_time = log_time
            count += 1
        elapsed = time.monotonic() - start
        rate = count / elapsed
        print(f"{topic}: {count} messages in {elapsed:.2f} s ({rate:.1f}/s), schema {channel['schemaName']}")
        if first is not None and channel["schemaName"] == "foxglove.PosesInFrame":
            p = first.poses[0].position
            print(f"first: frame {first.frame_id}, position ({p.x:.4f}, {p.y:.4f}, {p.z:.4f}) m")
        elif first is not None and channel["encoding"] == "cdr":
            print(f"first: version {first.version}, dof {first.dof}, time {first.time:.3f} s, position {list(first.position)[:first.dof]}")
        return 0 if count > 0 else 1


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    return asyncio.run(watch(sys.argv[1], sys.argv[2], float(sys.argv[3])))


if __name__ == "__main__":
    sys.exit(main())
