#!/usr/bin/env python3
"""Reads a rehab-device's state and sends an emergency stop, from docs/protocol.md alone.

    pip install eclipse-zenoh
    python3 docs/examples/python_client.py tcp/127.0.0.1:7450 planar
"""
import json
import struct
import sys
import time

import zenoh

STATE = struct.Struct("<IIQd6d6d6d6d6dddQBBB5xd")  # after the 4-byte CDR header
STATES = ["idle", "armed", "stopping", "stopped", "fault"]


def main() -> int:
    endpoint = sys.argv[1] if len(sys.argv) > 1 else "tcp/127.0.0.1:7450"
    device = sys.argv[2] if len(sys.argv) > 2 else "planar"
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    samples = []

    def on_state(sample):
        payload = bytes(sample.payload.to_bytes())
        if payload[:4] != b"\x00\x01\x00\x00":
            return
        f = STATE.unpack_from(payload, 4)
        version, dof, seq, t = f[0], f[1], f[2], f[3]
        position = f[4:4 + dof]
        state, cause = f[-4], f[-3]
        samples.append((version, seq, t, position, STATES[state], cause))

    with zenoh.open(conf) as session:
        session.declare_subscriber(f"rehab/device/{device}/state", on_state)
        time.sleep(1.0)
        n = len(samples)
        if n == 0:
            print("no state received", file=sys.stderr)
            return 1
        version, seq, t, position, state, cause = samples[-1]
        print(f"{n} state samples in 1 s; last: version {version} seq {seq} t {t:.3f} s "
              f"position {['%.4f' % p for p in position]} state {state}")
        stop = {"version": 2, "source": "python example", "reason": "demonstration"}
        session.put(f"rehab/device/{device}/estop", json.dumps(stop))
        time.sleep(0.5)
        print(f"after e-stop: state {samples[-1][4]} cause {samples[-1][5]}")
        return 0 if samples[-1][4] in ("stopping", "stopped") else 2


if __name__ == "__main__":
    sys.exit(main())
