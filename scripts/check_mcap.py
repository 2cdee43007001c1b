#!/usr/bin/env python3
"""Decode every message of a rehab session recording with the standard Python MCAP reader.

Uses only `mcap`, `mcap-ros2-support` and `mcap-protobuf-support` (pip), none of this project's
code: the CDR channels are decoded with the ros2msg schemas embedded in the file, the Foxglove
channels with the protobuf FileDescriptorSets embedded in it, the JSON channels with `json`. Prints one
line per topic (messages, first decoded fields) and exits non-zero if any message fails to decode.

    python3 scripts/check_mcap.py SESSION.mcap [--truncated]

With --truncated the file may end early (a killed session): the messages before the cut must
decode, and the cut is reported instead of failing.
"""

import json
import sys
from collections import Counter

from mcap.reader import NonSeekingReader, make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory


def main() -> int:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    truncated_ok = "--truncated" in sys.argv
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    counts: Counter = Counter()
    first = {}
    ros2 = DecoderFactory()
    protobuf = ProtobufDecoderFactory()
    decoders = {}
    cut = None
    with open(args[0], "rb") as f:
        # A cut file has no summary at its end: read it front to back, in file order.
        if truncated_ok:
            reader = NonSeekingReader(f, decoder_factories=[ros2])
        else:
            reader = make_reader(f, decoder_factories=[ros2])
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                if channel.message_encoding == "json":
                    value = json.loads(message.data)
                elif channel.message_encoding in ("cdr", "protobuf"):
                    decoder = decoders.get(channel.id)
                    if decoder is None:
                        factory = ros2 if channel.message_encoding == "cdr" else protobuf
                        decoder = factory.decoder_for(channel.message_encoding, schema)
                        decoders[channel.id] = decoder
                    value = decoder(message.data)
                else:
                    print(f"{channel.topic}: unknown encoding {channel.message_encoding}")
                    return 1
                counts[channel.topic] += 1
                first.setdefault(channel.topic, value)
        except Exception as e:  # the reader's errors at a cut are of several kinds
            if not truncated_ok:
                print(f"error after {sum(counts.values())} messages: {e!r}", file=sys.stderr)
                return 1
            cut = repr(e)
    for topic in sorted(counts):
        value = first[topic]
        if isinstance(value, dict):
            fields = ", ".join(list(value)[:4])
        else:
            names = getattr(value, "__slots__", None)
            if names is None and hasattr(value, "DESCRIPTOR"):
                names = [f.name for f in value.DESCRIPTOR.fields]
            fields = ", ".join((names or [])[:4]) or type(value).__name__
        print(f"{topic}: {counts[topic]} messages ({fields})")
    print(f"total: {sum(counts.values())} messages decoded")
    if cut is not None:
        print(f"the file ends early: {cut}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
