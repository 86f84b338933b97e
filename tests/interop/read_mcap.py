"""Reads an MCAP log of the suite with the official `mcap` package (PyPI) and prints, as
JSON, the number of messages per topic, the summary's statistics, the schema encodings,
and the run's metadata names. Used by tests/mcap_logs.rs; a reader no one here wrote."""
import json
import sys

from mcap.reader import make_reader


def main(path: str) -> None:
    counts: dict[str, int] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        encodings = {}
        last_seq = {}
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            encodings[channel.topic] = [schema.encoding if schema else None, channel.message_encoding]
            if last_seq.get(channel.topic, -1) >= message.sequence:
                raise SystemExit(f"{channel.topic}: sequence not increasing at {message.sequence}")
            last_seq[channel.topic] = message.sequence
        metadata = [m.name for m in reader.iter_metadata()]
    decoded = decode_fields(path)
    stats = summary.statistics if summary else None
    print(json.dumps({
        "counts": counts,
        "statistics_message_count": stats.message_count if stats else None,
        "chunk_count": stats.chunk_count if stats else None,
        "encodings": encodings,
        "metadata": metadata,
        "decoded_fields": decoded,
    }))


def decode_fields(path: str):
    """With mcap-protobuf-support installed, decode a few messages per topic through the
    schema stored in the file (as Foxglove does) and return their field names."""
    try:
        from mcap_protobuf.decoder import DecoderFactory
    except ImportError:
        return None
    fields: dict[str, list[str]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, proto in reader.iter_decoded_messages():
            if channel.topic not in fields:
                fields[channel.topic] = [d.name for d in proto.DESCRIPTOR.fields]
            if len(fields) == 5:
                break
    return fields


if __name__ == "__main__":
    main(sys.argv[1])
