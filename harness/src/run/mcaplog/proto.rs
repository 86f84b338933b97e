//! Protobuf schemas and encoders of the MCAP log's messages.
//!
//! Every message is a flat record of `double` fields (plus one `uint32`, the estimator's
//! update kind), so the encoder is a few bytes of tag and eight bytes of value per field:
//! `key = (field << 3) | wire_type` with wire type 1 (64-bit) for doubles and 0 (varint)
//! for the update. Foxglove decodes it from the `FileDescriptorSet` stored as the schema and
//! plots any field by path (`/control.w_d`, `/estimates.m_r`). JSON would cost ~20× more per
//! tick at 5 kHz.
use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

use crate::plant::Pose;

/// A flat message: its name and its fields in field-number order (1, 2, …).
#[derive(Clone, Debug, PartialEq)]
pub struct MsgDef {
    /// Fully qualified name, e.g. `gantry.v1.Control`.
    pub full_name: String,
    /// Names of the `double` fields, numbered from 1.
    pub doubles: Vec<String>,
    /// Name of a trailing `uint32` field, if any.
    pub uint: Option<String>,
}

/// A protobuf field name from an estimate name (`m_r*b_r` → `m_r_b_r`).
pub fn field_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        format!("_{s}")
    } else {
        s
    }
}

impl MsgDef {
    pub fn new(full_name: &str, doubles: &[&str], uint: Option<&str>) -> Self {
        Self {
            full_name: full_name.into(),
            doubles: doubles.iter().map(|d| field_name(d)).collect(),
            uint: uint.map(Into::into),
        }
    }

    /// The `FileDescriptorSet` bytes that MCAP's protobuf profile stores as the schema.
    pub fn descriptor_set(&self) -> Vec<u8> {
        let (package, name) = self.full_name.rsplit_once('.').unwrap_or(("", &self.full_name));
        let mut fields: Vec<FieldDescriptorProto> = self
            .doubles
            .iter()
            .enumerate()
            .map(|(i, n)| field(n, i as i32 + 1, Type::Double, None, Label::Optional))
            .collect();
        if let Some(u) = &self.uint {
            fields.push(field(
                u,
                self.doubles.len() as i32 + 1,
                Type::Uint32,
                None,
                Label::Optional,
            ));
        }
        let file_name = format!("{}.proto", self.full_name.replace('.', "/"));
        FileDescriptorSet {
            file: vec![file(&file_name, package, &[], name, fields)],
        }
        .encode_to_vec()
    }
}

/// A field of a message descriptor; `type_name` names a message field's type
/// (`.foxglove.Vector3`).
fn field(name: &str, number: i32, t: Type, type_name: Option<&str>, label: Label) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(label as i32),
        r#type: Some(t as i32),
        type_name: type_name.map(Into::into),
        json_name: Some(name.into()),
        ..Default::default()
    }
}

/// A proto3 file of one message, importing `deps`.
fn file(name: &str, package: &str, deps: &[&str], msg: &str, fields: Vec<FieldDescriptorProto>) -> FileDescriptorProto {
    FileDescriptorProto {
        name: Some(name.into()),
        package: Some(package.into()),
        dependency: deps.iter().map(|d| d.to_string()).collect(),
        message_type: vec![DescriptorProto {
            name: Some(msg.into()),
            field: fields,
            ..Default::default()
        }],
        syntax: Some("proto3".into()),
        ..Default::default()
    }
}

/// Foxglove's `foxglove.FrameTransforms` schema (a list of `foxglove.FrameTransform`: a
/// timestamp, parent and child frame ids, a translation and a rotation quaternion), with the
/// files it imports, as Foxglove's own `.proto` definitions declare them (same packages,
/// names, field numbers and types; `tests/it/mcap_logs.rs` decodes the messages with Foxglove's
/// published Python classes).
pub fn frame_transforms_descriptor_set() -> Vec<u8> {
    let opt = Label::Optional;
    let xyz = |w: bool| {
        let mut f: Vec<FieldDescriptorProto> = ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(i, n)| field(n, i as i32 + 1, Type::Double, None, opt))
            .collect();
        if w {
            f.push(field("w", 4, Type::Double, None, opt));
        }
        f
    };
    let files = vec![
        file(
            "google/protobuf/timestamp.proto",
            "google.protobuf",
            &[],
            "Timestamp",
            vec![
                field("seconds", 1, Type::Int64, None, opt),
                field("nanos", 2, Type::Int32, None, opt),
            ],
        ),
        file("foxglove/Vector3.proto", "foxglove", &[], "Vector3", xyz(false)),
        file("foxglove/Quaternion.proto", "foxglove", &[], "Quaternion", xyz(true)),
        file(
            "foxglove/FrameTransform.proto",
            "foxglove",
            &[
                "foxglove/Quaternion.proto",
                "foxglove/Vector3.proto",
                "google/protobuf/timestamp.proto",
            ],
            "FrameTransform",
            vec![
                field("timestamp", 1, Type::Message, Some(".google.protobuf.Timestamp"), opt),
                field("parent_frame_id", 2, Type::String, None, opt),
                field("child_frame_id", 3, Type::String, None, opt),
                field("translation", 4, Type::Message, Some(".foxglove.Vector3"), opt),
                field("rotation", 5, Type::Message, Some(".foxglove.Quaternion"), opt),
            ],
        ),
        file(
            "foxglove/FrameTransforms.proto",
            "foxglove",
            &["foxglove/FrameTransform.proto"],
            "FrameTransforms",
            vec![field(
                "transforms",
                1,
                Type::Message,
                Some(".foxglove.FrameTransform"),
                Label::Repeated,
            )],
        ),
    ];
    FileDescriptorSet { file: files }.encode_to_vec()
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn put_len(out: &mut Vec<u8>, field: u32, len: usize) {
    put_varint(out, u64::from(field << 3 | 2));
    put_varint(out, len as u64);
}

fn put_double(out: &mut Vec<u8>, field: u32, v: f64) {
    put_varint(out, u64::from(field << 3 | 1));
    out.extend_from_slice(&v.to_le_bytes());
}

fn varint_len(mut v: u64) -> usize {
    let mut n = 1;
    while v >= 0x80 {
        v >>= 7;
        n += 1;
    }
    n
}

/// Encodes a `foxglove.FrameTransforms` of `frames` (child frame id, pose), each relative
/// to `parent`, stamped `t_ns`, into `out` (cleared; its capacity is kept, so after the
/// first call this allocates nothing).
pub fn encode_frame_transforms<'a>(
    out: &mut Vec<u8>,
    t_ns: u64,
    parent: &str,
    frames: impl IntoIterator<Item = (&'a str, Pose)>,
) {
    out.clear();
    let (secs, nanos) = (t_ns / 1_000_000_000, (t_ns % 1_000_000_000) as u32);
    let stamp_len = 1 + varint_len(secs) + 1 + varint_len(u64::from(nanos));
    for (child, p) in frames {
        let body = (1 + varint_len(stamp_len as u64) + stamp_len)
            + (1 + varint_len(parent.len() as u64) + parent.len())
            + (1 + varint_len(child.len() as u64) + child.len())
            + (2 + 27)
            + (2 + 36);
        put_len(out, 1, body);
        put_len(out, 1, stamp_len);
        put_varint(out, 1 << 3);
        put_varint(out, secs);
        put_varint(out, 2 << 3);
        put_varint(out, u64::from(nanos));
        put_len(out, 2, parent.len());
        out.extend_from_slice(parent.as_bytes());
        put_len(out, 3, child.len());
        out.extend_from_slice(child.as_bytes());
        put_len(out, 4, 27);
        for (i, v) in p.pos.iter().enumerate() {
            put_double(out, i as u32 + 1, *v);
        }
        put_len(out, 5, 36);
        let [w, x, y, z] = p.quat;
        for (i, v) in [x, y, z, w].iter().enumerate() {
            put_double(out, i as u32 + 1, *v);
        }
    }
}

/// The length of [`encode_into`]'s output for `n` doubles and `uint`.
#[inline]
pub fn encoded_len(n: usize, uint: Option<u32>) -> usize {
    9 * n + uint.map_or(0, |u| 1 + varint_len(u64::from(u)))
}

/// Appends `values` as fields 1..=n (doubles, n ≤ 15 so that every key is one byte) and
/// `uint` as field n+1 (varint) to `out`, in fixed-size pieces (9 bytes per double): the
/// loop's path, for which a caller has reserved [`encoded_len`] bytes.
#[inline]
pub fn encode_into(out: &mut Vec<u8>, values: &[f64], uint: Option<u32>) {
    debug_assert!(values.len() <= 15, "one-byte field keys");
    for (i, v) in values.iter().enumerate() {
        let mut f = [0u8; 9];
        f[0] = (((i as u8) + 1) << 3) | 1;
        f[1..].copy_from_slice(&v.to_le_bytes());
        out.extend_from_slice(&f);
    }
    if let Some(u) = uint {
        out.push(((values.len() as u8) + 1) << 3);
        put_varint(out, u64::from(u));
    }
}

/// As [`encode_into`], into `buf` (cleared): for tests.
#[cfg(test)]
pub fn encode(buf: &mut Vec<u8>, values: &[f64], uint: Option<u32>) {
    buf.clear();
    encode_into(buf, values, uint);
    assert_eq!(buf.len(), encoded_len(values.len(), uint));
}

/// Decodes a message written by [`encode_into`]: the doubles by field number (1-based → index)
/// into `doubles`, and the varint field, if present.
pub fn decode(data: &[u8], doubles: &mut [f64]) -> Result<Option<u32>, crate::error::DecodeError> {
    let mut i = 0usize;
    let mut uint = None;
    let varint = |i: &mut usize| -> Result<u64, crate::error::DecodeError> {
        let (mut v, mut shift) = (0u64, 0u32);
        loop {
            let b = *data.get(*i).ok_or(crate::error::DecodeError::TruncatedVarint)?;
            *i += 1;
            v |= ((b & 0x7f) as u64) << shift;
            if b < 0x80 {
                return Ok(v);
            }
            shift += 7;
            if shift > 63 {
                return Err(crate::error::DecodeError::LongVarint);
            }
        }
    };
    while i < data.len() {
        let key = varint(&mut i)?;
        let (field, wire) = ((key >> 3) as usize, key & 7);
        match wire {
            1 => {
                let bytes: [u8; 8] = data
                    .get(i..i + 8)
                    .ok_or(crate::error::DecodeError::TruncatedDouble)?
                    .try_into()
                    .unwrap();
                i += 8;
                if field >= 1 && field <= doubles.len() {
                    doubles[field - 1] = f64::from_le_bytes(bytes);
                }
            }
            0 => uint = Some(varint(&mut i)? as u32),
            w => return Err(crate::error::DecodeError::WireType(w)),
        }
    }
    Ok(uint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_decode_roundtrip_is_bit_exact() {
        let vals = [0.1, -2.5e-7, f64::MIN_POSITIVE, 1e300];
        let mut buf = Vec::new();
        encode(&mut buf, &vals, Some(3));
        let mut out = [0.0; 4];
        assert_eq!(decode(&buf, &mut out).unwrap(), Some(3));
        for (a, b) in vals.iter().zip(out) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn frame_transforms_decode_with_prost_against_the_schema() {
        // prost's well-known Timestamp and hand-written mirrors of Foxglove's messages.
        #[derive(Clone, PartialEq, prost::Message)]
        struct V3 {
            #[prost(double, tag = "1")]
            x: f64,
            #[prost(double, tag = "2")]
            y: f64,
            #[prost(double, tag = "3")]
            z: f64,
        }
        #[derive(Clone, PartialEq, prost::Message)]
        struct Q {
            #[prost(double, tag = "1")]
            x: f64,
            #[prost(double, tag = "2")]
            y: f64,
            #[prost(double, tag = "3")]
            z: f64,
            #[prost(double, tag = "4")]
            w: f64,
        }
        #[derive(Clone, PartialEq, prost::Message)]
        struct Ft {
            #[prost(message, optional, tag = "1")]
            timestamp: Option<prost_types::Timestamp>,
            #[prost(string, tag = "2")]
            parent_frame_id: String,
            #[prost(string, tag = "3")]
            child_frame_id: String,
            #[prost(message, optional, tag = "4")]
            translation: Option<V3>,
            #[prost(message, optional, tag = "5")]
            rotation: Option<Q>,
        }
        #[derive(Clone, PartialEq, prost::Message)]
        struct Fts {
            #[prost(message, repeated, tag = "1")]
            transforms: Vec<Ft>,
        }
        let p = Pose {
            pos: [0.1, -0.2, 0.3],
            quat: [0.5, 0.5, -0.5, 0.5],
        };
        let mut buf = vec![];
        encode_frame_transforms(
            &mut buf,
            1_765_000_000_123_456_789,
            "world",
            [("x_carriage", p), ("tool", Pose::default())],
        );
        let m = Fts::decode(buf.as_slice()).unwrap();
        assert_eq!(m.transforms.len(), 2);
        let f = &m.transforms[0];
        assert_eq!(
            (f.parent_frame_id.as_str(), f.child_frame_id.as_str()),
            ("world", "x_carriage")
        );
        let ts = f.timestamp.unwrap();
        assert_eq!((ts.seconds, ts.nanos), (1_765_000_000, 123_456_789));
        assert_eq!(
            f.translation,
            Some(V3 {
                x: 0.1,
                y: -0.2,
                z: 0.3
            })
        );
        assert_eq!(
            f.rotation,
            Some(Q {
                x: 0.5,
                y: -0.5,
                z: 0.5,
                w: 0.5
            })
        );
        assert_eq!(m.transforms[1].child_frame_id, "tool");
        let set = FileDescriptorSet::decode(frame_transforms_descriptor_set().as_slice()).unwrap();
        let names: Vec<&str> = set.file.iter().map(|f| f.name()).collect();
        assert_eq!(names.last(), Some(&"foxglove/FrameTransforms.proto"));
    }

    #[test]
    fn descriptor_set_decodes_with_the_fields() {
        let d = MsgDef::new("gantry.v1.Estimates", &["B", "m_r*b_r"], Some("update"));
        let set = FileDescriptorSet::decode(d.descriptor_set().as_slice()).unwrap();
        let msg = &set.file[0].message_type[0];
        assert_eq!(msg.name(), "Estimates");
        assert_eq!(set.file[0].package(), "gantry.v1");
        let names: Vec<&str> = msg.field.iter().map(|f| f.name()).collect();
        assert_eq!(names, ["B", "m_r_b_r", "update"]);
    }
}
