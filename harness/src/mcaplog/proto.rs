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
        let field = |i: usize, n: &str, t: Type| FieldDescriptorProto {
            name: Some(n.to_string()),
            number: Some(i as i32 + 1),
            label: Some(Label::Optional as i32),
            r#type: Some(t as i32),
            json_name: Some(n.to_string()),
            ..Default::default()
        };
        let mut fields: Vec<FieldDescriptorProto> = self
            .doubles
            .iter()
            .enumerate()
            .map(|(i, n)| field(i, n, Type::Double))
            .collect();
        if let Some(u) = &self.uint {
            fields.push(field(self.doubles.len(), u, Type::Uint32));
        }
        let file = FileDescriptorProto {
            name: Some(format!("{}.proto", self.full_name.replace('.', "/"))),
            package: Some(package.to_string()),
            message_type: vec![DescriptorProto {
                name: Some(name.to_string()),
                field: fields,
                ..Default::default()
            }],
            syntax: Some("proto3".into()),
            ..Default::default()
        };
        FileDescriptorSet { file: vec![file] }.encode_to_vec()
    }
}

/// Largest encoded message: 15 doubles (one-byte keys) and a u32 varint.
pub const MAX_ENCODED: usize = 15 * 9 + 1 + 5;

/// Encodes `values` as fields 1..=n (doubles, n ≤ 15 so that every key is one byte) and
/// `uint` as field n+1 (varint) into `out`; returns the number of bytes written.
#[inline]
pub fn encode_to_slice(out: &mut [u8], values: &[f64], uint: Option<u32>) -> usize {
    debug_assert!(values.len() <= 15, "one-byte field keys");
    let mut p = 0;
    for (i, v) in values.iter().enumerate() {
        out[p] = (((i as u8) + 1) << 3) | 1;
        out[p + 1..p + 9].copy_from_slice(&v.to_le_bytes());
        p += 9;
    }
    if let Some(mut u) = uint {
        out[p] = ((values.len() as u8) + 1) << 3;
        p += 1;
        while u >= 0x80 {
            out[p] = (u as u8) | 0x80;
            u >>= 7;
            p += 1;
        }
        out[p] = u as u8;
        p += 1;
    }
    p
}

/// As [`encode_to_slice`], into `buf` (cleared): for tests.
#[cfg(test)]
pub fn encode(buf: &mut Vec<u8>, values: &[f64], uint: Option<u32>) {
    let mut out = [0u8; MAX_ENCODED];
    let n = encode_to_slice(&mut out, values, uint);
    buf.clear();
    buf.extend_from_slice(&out[..n]);
}

/// Decodes a message written by [`encode_to_slice`]: the doubles by field number (1-based → index)
/// into `doubles`, and the varint field, if present.
pub fn decode(data: &[u8], doubles: &mut [f64]) -> Result<Option<u32>, String> {
    let mut i = 0usize;
    let mut uint = None;
    let varint = |i: &mut usize| -> Result<u64, String> {
        let (mut v, mut shift) = (0u64, 0u32);
        loop {
            let b = *data.get(*i).ok_or("truncated varint")?;
            *i += 1;
            v |= ((b & 0x7f) as u64) << shift;
            if b < 0x80 {
                return Ok(v);
            }
            shift += 7;
            if shift > 63 {
                return Err("varint too long".into());
            }
        }
    };
    while i < data.len() {
        let key = varint(&mut i)?;
        let (field, wire) = ((key >> 3) as usize, key & 7);
        match wire {
            1 => {
                let bytes: [u8; 8] = data.get(i..i + 8).ok_or("truncated double")?.try_into().unwrap();
                i += 8;
                if field >= 1 && field <= doubles.len() {
                    doubles[field - 1] = f64::from_le_bytes(bytes);
                }
            }
            0 => uint = Some(varint(&mut i)? as u32),
            w => return Err(format!("unexpected wire type {w}")),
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
