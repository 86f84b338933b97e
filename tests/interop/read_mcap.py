"""Reads an MCAP log of the suite with the official `mcap` package (PyPI) and prints, as
JSON, the number of messages per topic, the summary's statistics, the schema encodings,
the run's metadata names and its attachments; with Foxglove's own schema classes
(`foxglove-schemas-protobuf`, PyPI) it decodes `/tf` as `foxglove.FrameTransforms`. Used by
tests/it/mcap_logs.rs; readers and schema definitions no one here wrote."""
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
        attachments = [[a.name, a.media_type, len(a.data)] for a in reader.iter_attachments()]
    decoded = decode_fields(path)
    stats = summary.statistics if summary else None
    print(json.dumps({
        "counts": counts,
        "statistics_message_count": stats.message_count if stats else None,
        "chunk_count": stats.chunk_count if stats else None,
        "encodings": encodings,
        "metadata": metadata,
        "decoded_fields": decoded,
        "attachments": attachments,
        "attachment_count": stats.attachment_count if stats else None,
        "foxglove": foxglove(path),
        "tracking_error": tracking_error(path),
    }))


def foxglove(path: str):
    """Every `/tf` message decoded with Foxglove's published `FrameTransforms` class: the
    count, the first message's frames, and the largest Y travel of the Y carriage's frame."""
    try:
        from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    except ImportError:
        return None
    n, frames, y = 0, None, []
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=["/tf"]):
            assert schema.name == "foxglove.FrameTransforms", schema.name
            m = FrameTransforms.FromString(message.data)
            n += 1
            if frames is None:
                frames = [[t.parent_frame_id, t.child_frame_id] for t in m.transforms]
            for t in m.transforms:
                stamp = t.timestamp.seconds * 1_000_000_000 + t.timestamp.nanos
                assert stamp == message.log_time, (stamp, message.log_time)
                if t.child_frame_id == "y_carriage":
                    y.append(t.translation.y)
    return {"count": n, "frames": frames, "y_carriage_y": [min(y), max(y)] if y else None}


def tracking_error(path: str):
    """`/tracking_error.true_um` against (`/true_state.position` − `/reference.x_d`)·1e6 of
    the same tick: the largest difference (µm)."""
    try:
        from mcap_protobuf.decoder import DecoderFactory
    except ImportError:
        return None
    by_seq: dict[int, dict[str, object]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        topics = ["/tracking_error", "/true_state", "/reference"]
        for _, channel, message, proto in reader.iter_decoded_messages(topics=topics):
            by_seq.setdefault(message.sequence, {})[channel.topic] = proto
    worst, n = 0.0, 0
    for m in by_seq.values():
        if len(m) == 3:
            want = (m["/true_state"].position - m["/reference"].x_d) * 1e6
            worst = max(worst, abs(m["/tracking_error"].true_um - want))
            n += 1
    return {"ticks": n, "max_abs_diff_um": worst}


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
        n_channels = len(reader.get_summary().channels)
        for _, channel, _, proto in reader.iter_decoded_messages():
            if channel.topic not in fields:
                fields[channel.topic] = [d.name for d in proto.DESCRIPTOR.fields]
            if len(fields) == n_channels:
                break
    return fields


if __name__ == "__main__":
    main(sys.argv[1])
