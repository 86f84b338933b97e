//! MCAP records laid out by hand, as the specification writes them (little-endian, strings
//! and maps length-prefixed): the opcodes and the records the writer emits outside chunks.
use std::collections::BTreeMap;

/// The magic bytes an MCAP file starts and ends with.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// The records' opcodes (MCAP specification).
pub(crate) mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const ATTACHMENT: u8 = 0x09;
    pub const ATTACHMENT_INDEX: u8 = 0x0A;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

pub(crate) fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
    b.extend_from_slice(s.as_bytes());
}

fn put_map(b: &mut Vec<u8>, m: &BTreeMap<String, String>) {
    let mut inner = Vec::new();
    for (k, v) in m {
        put_str(&mut inner, k);
        put_str(&mut inner, v);
    }
    b.extend_from_slice(&(inner.len() as u32).to_le_bytes());
    b.extend_from_slice(&inner);
}

/// A whole record: opcode, u64 length, content.
pub(crate) fn record(opcode: u8, content: &[u8]) -> Vec<u8> {
    let mut r = Vec::with_capacity(content.len() + 9);
    r.push(opcode);
    r.extend_from_slice(&(content.len() as u64).to_le_bytes());
    r.extend_from_slice(content);
    r
}

pub(crate) fn schema_record(id: u16, name: &str, encoding: &str, data: &[u8]) -> Vec<u8> {
    let mut c = Vec::new();
    c.extend_from_slice(&id.to_le_bytes());
    put_str(&mut c, name);
    put_str(&mut c, encoding);
    c.extend_from_slice(&(data.len() as u32).to_le_bytes());
    c.extend_from_slice(data);
    record(op::SCHEMA, &c)
}

pub(crate) fn channel_record(id: u16, schema: u16, topic: &str, encoding: &str) -> Vec<u8> {
    let mut c = Vec::new();
    c.extend_from_slice(&id.to_le_bytes());
    c.extend_from_slice(&schema.to_le_bytes());
    put_str(&mut c, topic);
    put_str(&mut c, encoding);
    put_map(&mut c, &BTreeMap::new());
    record(op::CHANNEL, &c)
}

pub(crate) fn metadata_record(name: &str, m: &BTreeMap<String, String>) -> Vec<u8> {
    let mut c = Vec::new();
    put_str(&mut c, name);
    put_map(&mut c, m);
    record(op::METADATA, &c)
}
