//! A minimal MCAP writer for the 5 kHz hot loop: records are laid out by hand (the MCAP
//! specification, little-endian) into a chunk buffer, and a background thread compresses
//! each finished chunk (zstd level -5), writes it with its message indexes, and keeps the
//! chunk and metadata indexes for the summary section.
//!
//! Why not the `mcap` crate's writer: it serialises every message field by field through a
//! CRC writer and a streaming compressor, with map look-ups per message, which costs about
//! 0.3 µs per message; five channels at 5 kHz would more than double the cost of a
//! closed-loop step. Here a message costs a header copy plus its payload, and compression
//! runs on another core. The files are read back with the `mcap` crate's reader (`review`)
//! and with the official Python reader (the interop test), which check this writer.
//!
//! Layout: magic, Header, Schemas, Channels, Metadata…, Chunks (each followed by its
//! MessageIndex records), Metadata…, DataEnd, then the summary section (Schemas, Channels,
//! Statistics, ChunkIndexes, MetadataIndexes, SummaryOffsets) and the Footer, magic. A chunk
//! goes to disk (and is flushed) as soon as it is compressed, so a crashed run leaves
//! every chunk but the last readable.
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use crate::error::HarnessError;

use super::records::{MAGIC, channel_record, metadata_record, op, put_str, record, schema_record};

/// One chunk's worth of messages, built by the loop thread.
struct Chunk {
    records: Vec<u8>,
    /// Per channel (index = channel id − 1): (log_time, offset in `records`).
    index: Vec<Vec<(u64, u64)>>,
    start: u64,
    end: u64,
    messages: u64,
}

enum Job {
    Chunk(Chunk),
    Metadata(String, Vec<u8>),
    /// A whole Attachment record and its index record's fields after the offset and length.
    Attachment(Vec<u8>, Vec<u8>),
    Finish,
}

/// What the background thread keeps for the summary.
struct Back {
    out: BufWriter<File>,
    pos: u64,
    zstd: zstd::bulk::Compressor<'static>,
    compressed: Vec<u8>,
    chunk_indexes: Vec<Vec<u8>>,
    metadata_indexes: Vec<Vec<u8>>,
    attachment_indexes: Vec<Vec<u8>>,
    counts: Vec<u64>,
    time: Option<(u64, u64)>,
    chunks: u32,
    returns: SyncSender<Chunk>,
    compress: bool,
}

impl Back {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.out.write_all(bytes)?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    fn chunk(&mut self, c: Chunk) -> std::io::Result<()> {
        let crc = crc32fast::hash(&c.records);
        let mut compressed = std::mem::take(&mut self.compressed);
        let name = if self.compress {
            compressed.clear();
            compressed.reserve(zstd::zstd_safe::compress_bound(c.records.len()));
            self.zstd.compress_to_buffer(&c.records, &mut compressed)?;
            "zstd"
        } else {
            ""
        };
        let data: &[u8] = if self.compress { &compressed } else { &c.records };
        let mut head = Vec::with_capacity(64);
        head.extend_from_slice(&c.start.to_le_bytes());
        head.extend_from_slice(&c.end.to_le_bytes());
        head.extend_from_slice(&(c.records.len() as u64).to_le_bytes());
        head.extend_from_slice(&crc.to_le_bytes());
        put_str(&mut head, name);
        head.extend_from_slice(&(data.len() as u64).to_le_bytes());
        let chunk_start = self.pos;
        let data_len = data.len();
        self.write(&[op::CHUNK])?;
        self.write(&((head.len() + data_len) as u64).to_le_bytes())?;
        self.write(&head)?;
        // `data` borrows the chunk or the compression buffer, not `self`.
        self.out.write_all(data)?;
        self.pos += data_len as u64;
        self.compressed = compressed;
        let chunk_len = self.pos - chunk_start;
        // Message indexes, one record per channel that has messages here.
        let index_start = self.pos;
        let mut offsets = Vec::new();
        for (i, entries) in c.index.iter().enumerate() {
            if entries.is_empty() {
                continue;
            }
            let id = i as u16 + 1;
            offsets.push((id, self.pos));
            let mut body = Vec::with_capacity(entries.len() * 16 + 6);
            body.extend_from_slice(&id.to_le_bytes());
            body.extend_from_slice(&((entries.len() * 16) as u32).to_le_bytes());
            for (t, o) in entries {
                body.extend_from_slice(&t.to_le_bytes());
                body.extend_from_slice(&o.to_le_bytes());
            }
            let r = record(op::MESSAGE_INDEX, &body);
            self.write(&r)?;
            self.counts[i] += entries.len() as u64;
        }
        let index_len = self.pos - index_start;
        let mut ci = Vec::new();
        ci.extend_from_slice(&c.start.to_le_bytes());
        ci.extend_from_slice(&c.end.to_le_bytes());
        ci.extend_from_slice(&chunk_start.to_le_bytes());
        ci.extend_from_slice(&chunk_len.to_le_bytes());
        ci.extend_from_slice(&((offsets.len() * 10) as u32).to_le_bytes());
        for (id, off) in &offsets {
            ci.extend_from_slice(&id.to_le_bytes());
            ci.extend_from_slice(&off.to_le_bytes());
        }
        ci.extend_from_slice(&index_len.to_le_bytes());
        put_str(&mut ci, name);
        ci.extend_from_slice(&(data_len as u64).to_le_bytes());
        ci.extend_from_slice(&(c.records.len() as u64).to_le_bytes());
        self.chunk_indexes.push(record(op::CHUNK_INDEX, &ci));
        self.time = Some(match self.time {
            None => (c.start, c.end),
            Some((a, b)) => (a.min(c.start), b.max(c.end)),
        });
        self.chunks += 1;
        self.out.flush()?;
        // Hand the buffer back for reuse (the loop thread may have gone: ignore).
        let _ = self.returns.try_send(c);
        Ok(())
    }

    fn metadata(&mut self, name: &str, rec: &[u8]) -> std::io::Result<()> {
        let offset = self.pos;
        self.write(rec)?;
        let mut mi = Vec::new();
        mi.extend_from_slice(&offset.to_le_bytes());
        mi.extend_from_slice(&(rec.len() as u64).to_le_bytes());
        put_str(&mut mi, name);
        self.metadata_indexes.push(record(op::METADATA_INDEX, &mi));
        self.out.flush()
    }

    fn attachment(&mut self, rec: &[u8], index_tail: &[u8]) -> std::io::Result<()> {
        let offset = self.pos;
        self.write(rec)?;
        let mut ai = Vec::with_capacity(16 + index_tail.len());
        ai.extend_from_slice(&offset.to_le_bytes());
        ai.extend_from_slice(&(rec.len() as u64).to_le_bytes());
        ai.extend_from_slice(index_tail);
        self.attachment_indexes.push(record(op::ATTACHMENT_INDEX, &ai));
        self.out.flush()
    }

    fn finish(&mut self, schemas: &[Vec<u8>], channels: &[Vec<u8>]) -> std::io::Result<()> {
        self.write(&record(op::DATA_END, &0u32.to_le_bytes()))?;
        let summary_start = self.pos;
        let mut groups: Vec<(u8, u64, u64)> = vec![];
        let mut group = |me: &mut Self, opcode: u8, recs: &[Vec<u8>]| -> std::io::Result<()> {
            if recs.is_empty() {
                return Ok(());
            }
            let start = me.pos;
            for r in recs {
                me.write(r)?;
            }
            groups.push((opcode, start, me.pos - start));
            Ok(())
        };
        group(self, op::SCHEMA, schemas)?;
        group(self, op::CHANNEL, channels)?;
        let mut st = Vec::new();
        st.extend_from_slice(&self.counts.iter().sum::<u64>().to_le_bytes());
        st.extend_from_slice(&(schemas.len() as u16).to_le_bytes());
        st.extend_from_slice(&(channels.len() as u32).to_le_bytes());
        st.extend_from_slice(&(self.attachment_indexes.len() as u32).to_le_bytes());
        st.extend_from_slice(&(self.metadata_indexes.len() as u32).to_le_bytes());
        st.extend_from_slice(&self.chunks.to_le_bytes());
        let (t0, t1) = self.time.unwrap_or((0, 0));
        st.extend_from_slice(&t0.to_le_bytes());
        st.extend_from_slice(&t1.to_le_bytes());
        let used: Vec<(u16, u64)> = self
            .counts
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(i, n)| (i as u16 + 1, *n))
            .collect();
        st.extend_from_slice(&((used.len() * 10) as u32).to_le_bytes());
        for (id, n) in used {
            st.extend_from_slice(&id.to_le_bytes());
            st.extend_from_slice(&n.to_le_bytes());
        }
        group(self, op::STATISTICS, &[record(op::STATISTICS, &st)])?;
        let ci = std::mem::take(&mut self.chunk_indexes);
        group(self, op::CHUNK_INDEX, &ci)?;
        let ai = std::mem::take(&mut self.attachment_indexes);
        group(self, op::ATTACHMENT_INDEX, &ai)?;
        let mi = std::mem::take(&mut self.metadata_indexes);
        group(self, op::METADATA_INDEX, &mi)?;
        let offsets_start = self.pos;
        for (opcode, start, len) in groups {
            let mut c = vec![opcode];
            c.extend_from_slice(&start.to_le_bytes());
            c.extend_from_slice(&len.to_le_bytes());
            self.write(&record(op::SUMMARY_OFFSET, &c))?;
        }
        let mut f = Vec::new();
        f.extend_from_slice(&summary_start.to_le_bytes());
        f.extend_from_slice(&offsets_start.to_le_bytes());
        f.extend_from_slice(&0u32.to_le_bytes());
        self.write(&record(op::FOOTER, &f))?;
        self.write(MAGIC)?;
        // Flushed to the operating system, not fsynced: like the other result files
        // (`output::write_atomic`) a log survives the process, and the footer written last
        // tells a reader whether it is complete. An fsync cost 11 ms per 20 s run here, 5 %
        // of the logging benchmark, for a durability against power loss no result file has.
        self.out.flush()
    }
}

fn back_loop(
    mut back: Back,
    jobs: Receiver<Job>,
    schemas: Vec<Vec<u8>>,
    channels: Vec<Vec<u8>>,
) -> std::io::Result<()> {
    let mut first_err: Option<std::io::Error> = None;
    for job in jobs {
        if first_err.is_some() && !matches!(job, Job::Finish) {
            continue;
        }
        let r = match job {
            Job::Chunk(c) => back.chunk(c),
            Job::Metadata(name, rec) => back.metadata(&name, &rec),
            Job::Attachment(rec, tail) => back.attachment(&rec, &tail),
            Job::Finish => {
                return match first_err {
                    Some(e) => Err(e),
                    None => back.finish(&schemas, &channels),
                };
            }
        };
        if let Err(e) = r {
            first_err = Some(e);
        }
    }
    Err(first_err.unwrap_or_else(|| std::io::Error::other("the log writer stopped without finishing")))
}

/// Streams messages into an MCAP file.
pub struct Mcap {
    path: PathBuf,
    jobs: Option<SyncSender<Job>>,
    returns: Receiver<Chunk>,
    thread: Option<JoinHandle<std::io::Result<()>>>,
    chunk: Chunk,
    n_channels: usize,
}

impl std::fmt::Debug for Mcap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mcap").field("path", &self.path).finish()
    }
}

/// A channel to declare: topic, schema name, schema encoding, schema data, message encoding.
#[derive(Clone, Debug)]
pub struct ChannelSpec {
    pub topic: String,
    pub schema_name: String,
    pub schema_encoding: String,
    pub schema_data: Vec<u8>,
    pub message_encoding: String,
}

impl Mcap {
    /// Creates the file, writes the header, schemas and channels (ids 1..=n, in order).
    pub fn create(path: &Path, channels: &[ChannelSpec], compress: bool) -> Result<Self, HarnessError> {
        let err = |err: std::io::Error| HarnessError::Write {
            path: path.to_path_buf(),
            err,
        };
        let file = File::create(path).map_err(err)?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        let mut head = Vec::new();
        head.extend_from_slice(MAGIC);
        let mut h = Vec::new();
        put_str(&mut h, "");
        put_str(&mut h, concat!("gantry-suite ", env!("CARGO_PKG_VERSION")));
        head.extend_from_slice(&record(op::HEADER, &h));
        let mut schemas = vec![];
        let mut chans = vec![];
        for (i, c) in channels.iter().enumerate() {
            let id = i as u16 + 1;
            schemas.push(schema_record(id, &c.schema_name, &c.schema_encoding, &c.schema_data));
            chans.push(channel_record(id, id, &c.topic, &c.message_encoding));
        }
        for r in schemas.iter().chain(&chans) {
            head.extend_from_slice(r);
        }
        out.write_all(&head).map_err(err)?;
        let (returns_tx, returns) = sync_channel(4);
        let back = Back {
            out,
            pos: head.len() as u64,
            zstd: zstd::bulk::Compressor::new(-5).map_err(err)?,
            compressed: Vec::new(),
            chunk_indexes: vec![],
            metadata_indexes: vec![],
            attachment_indexes: vec![],
            counts: vec![0; channels.len()],
            time: None,
            chunks: 0,
            returns: returns_tx,
            compress,
        };
        let (jobs, rx) = sync_channel(4);
        let thread = std::thread::Builder::new()
            .name(format!("mcap {}", path.display()))
            .spawn(move || back_loop(back, rx, schemas, chans))
            .map_err(err)?;
        let chunk = Chunk {
            records: Vec::with_capacity(1 << 20),
            index: vec![Vec::new(); channels.len()],
            start: 0,
            end: 0,
            messages: 0,
        };
        Ok(Self {
            path: path.to_path_buf(),
            jobs: Some(jobs),
            returns,
            thread: Some(thread),
            chunk,
            n_channels: channels.len(),
        })
    }

    /// Appends one message on channel `id` (1-based, as declared) whose data is the flat
    /// protobuf record of `values` (fields 1..=n, doubles) and `uint` (field n+1, varint),
    /// appended in fixed-size pieces (see [`super::proto::encode_into`]).
    #[inline]
    pub fn message_doubles(&mut self, id: u16, sequence: u32, log_time: u64, values: &[f64], uint: Option<u32>) {
        let data_len = super::proto::encoded_len(values.len(), uint);
        let c = &mut self.chunk;
        let offset = c.records.len() as u64;
        // Fixed-size pieces straight into the chunk (one capacity check), nothing zeroed.
        c.records.reserve(31 + data_len);
        let mut h = [0u8; 31];
        h[0] = op::MESSAGE;
        h[1..9].copy_from_slice(&((22 + data_len) as u64).to_le_bytes());
        h[9..11].copy_from_slice(&id.to_le_bytes());
        h[11..15].copy_from_slice(&sequence.to_le_bytes());
        h[15..23].copy_from_slice(&log_time.to_le_bytes());
        h[23..31].copy_from_slice(&log_time.to_le_bytes());
        c.records.extend_from_slice(&h);
        super::proto::encode_into(&mut c.records, values, uint);
        c.index[id as usize - 1].push((log_time, offset));
        if c.messages == 0 {
            c.start = log_time;
        }
        c.end = c.end.max(log_time);
        c.messages += 1;
    }

    /// Appends one message on channel `id` whose data is `data` (already encoded), with
    /// log and publish time `log_time`.
    #[inline]
    pub fn message_raw(&mut self, id: u16, sequence: u32, log_time: u64, data: &[u8]) {
        let mut h = [0u8; 9 + 22];
        h[0] = op::MESSAGE;
        h[1..9].copy_from_slice(&((22 + data.len()) as u64).to_le_bytes());
        h[9..11].copy_from_slice(&id.to_le_bytes());
        h[11..15].copy_from_slice(&sequence.to_le_bytes());
        h[15..23].copy_from_slice(&log_time.to_le_bytes());
        h[23..31].copy_from_slice(&log_time.to_le_bytes());
        let c = &mut self.chunk;
        let offset = c.records.len() as u64;
        c.records.extend_from_slice(&h);
        c.records.extend_from_slice(data);
        c.index[id as usize - 1].push((log_time, offset));
        if c.messages == 0 {
            c.start = log_time;
        }
        c.end = c.end.max(log_time);
        c.messages += 1;
    }

    /// Writes an Attachment record (a file carried in the log: the model, the scenario) after
    /// the current chunk, indexed in the summary so that readers list it without scanning.
    pub fn attachment(&mut self, name: &str, media_type: &str, log_time: u64, data: &[u8]) -> Result<(), HarnessError> {
        self.flush_chunk()?;
        let mut c = Vec::with_capacity(data.len() + name.len() + media_type.len() + 40);
        c.extend_from_slice(&log_time.to_le_bytes());
        c.extend_from_slice(&log_time.to_le_bytes());
        put_str(&mut c, name);
        put_str(&mut c, media_type);
        c.extend_from_slice(&(data.len() as u64).to_le_bytes());
        c.extend_from_slice(data);
        let crc = crc32fast::hash(&c);
        c.extend_from_slice(&crc.to_le_bytes());
        let mut tail = Vec::new();
        tail.extend_from_slice(&log_time.to_le_bytes());
        tail.extend_from_slice(&log_time.to_le_bytes());
        tail.extend_from_slice(&(data.len() as u64).to_le_bytes());
        put_str(&mut tail, name);
        put_str(&mut tail, media_type);
        self.send(Job::Attachment(record(op::ATTACHMENT, &c), tail))
    }

    fn send(&mut self, job: Job) -> Result<(), HarnessError> {
        let jobs = self.jobs.as_ref().expect("writer open");
        if jobs.send(job).is_err() {
            return Err(self.join_err());
        }
        Ok(())
    }

    fn join_err(&mut self) -> HarnessError {
        let err = match self.thread.take().map(|t| t.join()) {
            Some(Ok(Err(e))) => e,
            Some(Err(_)) => std::io::Error::other("the log writer thread panicked"),
            _ => std::io::Error::other("the log writer stopped"),
        };
        HarnessError::Write {
            path: self.path.clone(),
            err,
        }
    }

    /// Ends the current chunk and hands it to the writer thread (which writes and flushes it).
    pub fn flush_chunk(&mut self) -> Result<(), HarnessError> {
        if self.chunk.messages == 0 {
            return Ok(());
        }
        let mut fresh = self.returns.try_recv().unwrap_or_else(|_| Chunk {
            records: Vec::with_capacity(self.chunk.records.capacity()),
            index: vec![Vec::new(); self.n_channels],
            start: 0,
            end: 0,
            messages: 0,
        });
        fresh.records.clear();
        fresh.index.iter_mut().for_each(Vec::clear);
        (fresh.start, fresh.end, fresh.messages) = (0, 0, 0);
        let full = std::mem::replace(&mut self.chunk, fresh);
        self.send(Job::Chunk(full))
    }

    /// Writes a metadata record (after the current chunk).
    pub fn metadata(&mut self, name: &str, m: &BTreeMap<String, String>) -> Result<(), HarnessError> {
        self.flush_chunk()?;
        let rec = metadata_record(name, m);
        self.send(Job::Metadata(name.to_string(), rec))
    }

    /// Writes the last chunk, the summary section and the footer; waits for the writer.
    pub fn finish(mut self) -> Result<(), HarnessError> {
        self.flush_chunk()?;
        self.send(Job::Finish)?;
        self.jobs = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(err))) => Err(HarnessError::Write {
                path: self.path.clone(),
                err,
            }),
            _ => Err(HarnessError::Write {
                path: self.path.clone(),
                err: std::io::Error::other("the log writer thread panicked"),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channels() -> Vec<ChannelSpec> {
        ["/a", "/b"]
            .iter()
            .map(|t| ChannelSpec {
                topic: t.to_string(),
                schema_name: format!("test{t}").replace('/', "."),
                schema_encoding: "protobuf".into(),
                schema_data: vec![1, 2, 3],
                message_encoding: "protobuf".into(),
            })
            .collect()
    }

    /// The official reader reads back every message, in order, with its channel, sequence,
    /// time and bytes, the metadata and the summary's statistics, with and without zstd.
    #[test]
    fn the_official_reader_reads_back_what_was_written() {
        let tmp = tempfile::tempdir().unwrap();
        for compress in [true, false] {
            let path = tmp.path().join(format!("writer-test-{compress}.mcap"));
            let mut m = Mcap::create(&path, &channels(), compress).unwrap();
            let mut meta = BTreeMap::new();
            meta.insert("k".to_string(), "v".to_string());
            m.metadata("first", &meta).unwrap();
            for k in 0..1000u32 {
                m.message_doubles(1, k, 200_000 * k as u64, &[k as f64, -0.5], None);
                m.message_doubles(2, k, 200_000 * k as u64, &[1e-6 * k as f64], Some(k % 5));
                if k % 300 == 299 {
                    m.flush_chunk().unwrap();
                }
            }
            m.metadata("last", &meta).unwrap();
            m.finish().unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
            let stats = summary.stats.expect("statistics");
            assert_eq!(stats.message_count, 2000);
            assert_eq!(stats.channel_count, 2);
            assert_eq!(stats.metadata_count, 2);
            assert!(
                summary.chunk_indexes.len() >= 4,
                "{} chunks",
                summary.chunk_indexes.len()
            );
            let mut seen = [0u32; 2];
            for msg in mcap::MessageStream::new(&bytes).unwrap() {
                let msg = msg.unwrap();
                let ch = (msg.channel.id - 1) as usize;
                assert_eq!(msg.sequence, seen[ch]);
                assert_eq!(msg.log_time, 200_000 * seen[ch] as u64);
                let mut vals = [0.0; 2];
                let uint = super::super::proto::decode(&msg.data, &mut vals).unwrap();
                if ch == 0 {
                    assert_eq!((vals, uint), ([seen[0] as f64, -0.5], None));
                } else {
                    assert_eq!((vals[0], uint), (1e-6 * seen[1] as f64, Some(seen[1] % 5)));
                }
                seen[ch] += 1;
            }
            assert_eq!(seen, [1000, 1000]);
            let _ = std::fs::remove_file(&path);
        }
    }

    #[test]
    fn an_unwritable_path_is_a_write_error_naming_it() {
        let e = Mcap::create(Path::new("/proc/no/such/dir/x.mcap"), &channels(), true).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot write /proc/no/such/dir/x.mcap"),
            "{e}"
        );
    }
}
