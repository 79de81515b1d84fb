//! Output files written atomically: to a temporary file next to the destination, renamed
//! into place only by [`Pending::commit`]. Dropped without commit (any error), the temporary
//! file is removed, so no partial output is ever left behind.

use super::json::{EncodeJson, Precision};
use crate::cli::CompressionArg;
use anyhow::{anyhow, Context, Result};
use mcap::records::{MessageHeader, Metadata};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

/// A temporary file that becomes `dest` on commit.
#[derive(Debug)]
pub struct Pending {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl Pending {
    /// Creates the temporary file for `dest`.
    pub fn create(dest: &Path) -> Result<(Self, File)> {
        let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = dest.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        let f = File::create(&tmp)
            .with_context(|| format!("{}: cannot create output", dest.display()))?;
        Ok((Self { tmp, dest: dest.to_path_buf(), committed: false }, f))
    }

    /// Renames the temporary file into place.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.dest)
            .with_context(|| format!("{}: cannot move output into place", self.dest.display()))?;
        self.committed = true;
        Ok(())
    }

    /// The destination.
    pub fn dest(&self) -> &Path {
        &self.dest
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A text or binary output written atomically.
#[derive(Debug)]
pub struct AtomicFile {
    pending: Pending,
    /// The buffered writer.
    pub w: BufWriter<File>,
}

impl AtomicFile {
    /// Creates the temporary file for `dest`.
    pub fn create(dest: &Path) -> Result<Self> {
        let (pending, f) = Pending::create(dest)?;
        Ok(Self { pending, w: BufWriter::new(f) })
    }

    /// Flushes and renames into place.
    pub fn commit(mut self) -> Result<()> {
        self.w
            .flush()
            .with_context(|| format!("{}: write failed", self.pending.dest().display()))?;
        self.pending.commit()
    }
}

/// Writes `value` as pretty-printed JSON (and a final newline) to `dest`, atomically: the
/// `--summary-json` and `--json` documents.
pub fn write_json(dest: &Path, value: &impl serde::Serialize) -> Result<()> {
    let mut f = AtomicFile::create(dest)?;
    serde_json::to_writer_pretty(&mut f.w, value)
        .with_context(|| format!("{}: write failed", dest.display()))?;
    writeln!(f.w)?;
    f.commit()
}

/// Uncompressed bytes per MCAP chunk: zstd level 1's window (2^19 bytes), so that a chunk's
/// stream never outgrows the window and the compressor stays on its plain fast path. The
/// mcap crate's default, 1 MiB, sends the second half of each chunk through zstd's slower
/// external-dictionary path: measured with callgrind on a 216 s route log, 512 KiB takes 3.6 %
/// fewer instructions for the whole replay at 0.4 % more bytes.
const CHUNK_SIZE: u64 = 1 << 19;

/// An MCAP output written atomically, with JSON channels and copied input channels.
pub struct McapOut {
    pending: Pending,
    writer: mcap::Writer<BufWriter<File>>,
    /// Per input channel id: its output channel (a handful of ids: tables, no hashing per
    /// message).
    copied: Vec<Option<u16>>,
    /// Per output channel id: the last sequence number written.
    seq: Vec<u32>,
    /// The JSON encoding buffer, reused from message to message.
    json: Vec<u8>,
    /// How [`Self::write_encoded`] writes floats.
    precision: Precision,
}

impl std::fmt::Debug for McapOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapOut").field("dest", &self.pending.dest()).finish()
    }
}

impl McapOut {
    /// Creates the output (zstd-compressed chunks).
    pub fn create(dest: &Path) -> Result<Self> {
        Self::create_with(dest, CompressionArg::Zstd)
    }

    /// Creates the output with the chunk compression `compression`.
    pub fn create_with(dest: &Path, compression: CompressionArg) -> Result<Self> {
        let (pending, f) = Pending::create(dest)?;
        let compression = match compression {
            CompressionArg::Zstd => Some(mcap::Compression::Zstd),
            CompressionArg::Lz4 => Some(mcap::Compression::Lz4),
            CompressionArg::None => None,
        };
        let writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("dekf ", env!("CARGO_PKG_VERSION")))
            .compression(compression)
            // zstd level 1: about half the CPU time of the default level 3 for a few percent
            // larger files (JSON logs compress ~10x either way). It is still ~30 % of a replay's
            // instructions (callgrind, 360 s route log: zstd-1 11.7e9 instructions, 38.7 MB;
            // lz4 10.7e9, 72.3 MB; none 8.1e9, 144 MB), kept because the other two cost 1.9x
            // and 3.7x the disk.
            .compression_level(1)
            // Compression runs on the caller's thread: the replay writes from a thread of its
            // own (ThreadedMcapOut), and zstd's worker pool only added locking on 2 cores.
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE))
            .create(BufWriter::new(f))
            .map_err(|e| anyhow!("{}: cannot start MCAP output: {e}", dest.display()))?;
        Ok(Self {
            pending,
            writer,
            copied: Vec::new(),
            seq: Vec::new(),
            json: Vec::new(),
            precision: Precision::default(),
        })
    }

    /// Sets how [`Self::write_encoded`] writes floats (default [`Precision::Compact`]);
    /// [`Self::write_json`] (serde) always writes the full form.
    pub fn set_precision(&mut self, precision: Precision) {
        self.precision = precision;
    }

    fn err(&self, e: mcap::McapError) -> anyhow::Error {
        anyhow!("{}: MCAP write failed: {e}", self.pending.dest().display())
    }

    /// Adds a JSON channel with a JSON Schema; returns its id.
    pub fn json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &serde_json::Value,
        metadata: BTreeMap<String, String>,
    ) -> Result<u16> {
        let text = serde_json::to_vec(schema)?;
        let sid =
            self.writer.add_schema(schema_name, "jsonschema", &text).map_err(|e| self.err(e))?;
        self.writer.add_channel(sid, topic, "json", &metadata).map_err(|e| self.err(e))
    }

    /// Adds a channel with a raw schema (e.g. `ros2msg` + `cdr`); returns its id.
    pub fn raw_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema: &[u8],
        message_encoding: &str,
    ) -> Result<u16> {
        let sid = self
            .writer
            .add_schema(schema_name, schema_encoding, schema)
            .map_err(|e| self.err(e))?;
        self.writer
            .add_channel(sid, topic, message_encoding, &BTreeMap::new())
            .map_err(|e| self.err(e))
    }

    /// Writes bytes to a channel at `time_ns` (log and publish time).
    pub fn write(&mut self, channel: u16, time_ns: u64, data: &[u8]) -> Result<()> {
        let c = usize::from(channel);
        if self.seq.len() <= c {
            self.seq.resize(c + 1, 0);
        }
        self.seq[c] = self.seq[c].wrapping_add(1);
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.seq[c],
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.writer.write_to_known_channel(&header, data).map_err(|e| self.err(e))
    }

    /// Serialises `value` as JSON to a channel, through one buffer reused from message to
    /// message (no allocation, and no copy as the buffer grows, per message).
    pub fn write_json<T: serde::Serialize>(
        &mut self,
        channel: u16,
        time_ns: u64,
        value: &T,
    ) -> Result<()> {
        self.write_buffered(channel, time_ns, |data| {
            serde_json::to_writer(data, value).map_err(anyhow::Error::from)
        })
    }

    /// Writes `value`'s [`EncodeJson`] text (floats as [`Self::set_precision`] says) to a
    /// channel, through the same reused buffer as [`Self::write_json`].
    pub fn write_encoded<T: EncodeJson>(
        &mut self,
        channel: u16,
        time_ns: u64,
        value: &T,
    ) -> Result<()> {
        let precision = self.precision;
        self.write_buffered(channel, time_ns, |data| {
            value.encode_json(data, precision).map_err(anyhow::Error::from)
        })
    }

    /// Fills the reused JSON buffer with `encode` and writes it to a channel.
    fn write_buffered(
        &mut self,
        channel: u16,
        time_ns: u64,
        encode: impl FnOnce(&mut Vec<u8>) -> Result<()>,
    ) -> Result<()> {
        let mut data = core::mem::take(&mut self.json);
        data.clear();
        let r = encode(&mut data).and_then(|()| self.write(channel, time_ns, &data));
        self.json = data;
        r
    }

    /// Copies an input message (its schema and channel are registered on first use).
    pub fn copy(&mut self, msg: &mcap::Message<'_>) -> Result<()> {
        let input = usize::from(msg.channel.id);
        let id = match self.copied.get(input) {
            Some(Some(id)) => *id,
            _ => {
                let sid = match &msg.channel.schema {
                    Some(s) => self
                        .writer
                        .add_schema(&s.name, &s.encoding, &s.data)
                        .map_err(|e| self.err(e))?,
                    None => 0,
                };
                let id = self
                    .writer
                    .add_channel(
                        sid,
                        &msg.channel.topic,
                        &msg.channel.message_encoding,
                        &msg.channel.metadata,
                    )
                    .map_err(|e| self.err(e))?;
                if self.copied.len() <= input {
                    self.copied.resize(input + 1, None);
                }
                self.copied[input] = Some(id);
                id
            }
        };
        let header = MessageHeader {
            channel_id: id,
            sequence: msg.sequence,
            log_time: msg.log_time,
            publish_time: msg.publish_time,
        };
        self.writer.write_to_known_channel(&header, &msg.data).map_err(|e| self.err(e))
    }

    /// Writes a metadata record.
    pub fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        self.writer
            .write_metadata(&Metadata { name: name.to_string(), metadata: entries })
            .map_err(|e| self.err(e))
    }

    /// Finishes the file (summary, footer) and renames it into place.
    pub fn commit(mut self) -> Result<()> {
        self.writer.finish().map_err(|e| self.err(e))?;
        let McapOut { pending, writer, .. } = self;
        let mut inner = writer.into_inner();
        inner.flush().with_context(|| format!("{}: write failed", pending.dest().display()))?;
        drop(inner);
        pending.commit()
    }
}

/// One queued write. Jobs own no heap memory of the queueing thread: a copied message's bytes
/// live in its batch's arena, so nothing allocated on one thread is freed on the other (glibc's
/// malloc serialises such frees on an arena lock, which cost more than the thread gained).
enum Job<M> {
    Json {
        channel: u16,
        time_ns: u64,
        msg: M,
    },
    Copy {
        channel: Arc<mcap::Channel<'static>>,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        bytes: Range<usize>,
    },
}

/// The jobs of one hand-over and the bytes of their copied messages. Batches go back to the
/// queueing thread for reuse.
struct Batch<M> {
    jobs: Vec<Job<M>>,
    bytes: Vec<u8>,
}

impl<M> Batch<M> {
    fn new() -> Self {
        Self { jobs: Vec::with_capacity(BATCH), bytes: Vec::new() }
    }
}

/// Jobs per hand-over to the writer thread: enough to make the channel's cost negligible
/// against the JSON encoding and compression of one filter step's four messages.
const BATCH: usize = 256;

/// Batches in flight: bounds the memory between the threads (about 1 MB).
const QUEUE: usize = 4;

/// An [`McapOut`] on its own thread: the caller queues JSON messages of type `M` (encoded by
/// their [`EncodeJson`]) and copies of
/// input messages; serialisation, chunking and compression happen on the writer thread, so a
/// replay's filter and its output's encoding use both cores. Writes keep their order. The first
/// write error stops the writer; the next queueing call or [`Self::commit`] returns it.
/// Dropped without commit, the thread is joined and the temporary file removed, as with
/// [`McapOut`].
pub struct ThreadedMcapOut<M: EncodeJson + Send + 'static> {
    tx: Option<SyncSender<Batch<M>>>,
    back: Receiver<Batch<M>>,
    batch: Batch<M>,
    handle: Option<JoinHandle<(McapOut, Result<()>)>>,
}

impl<M: EncodeJson + Send + 'static> std::fmt::Debug for ThreadedMcapOut<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ThreadedMcapOut").field("queued", &self.batch.jobs.len()).finish()
    }
}

impl<M: EncodeJson + Send + 'static> ThreadedMcapOut<M> {
    /// Moves `out` (its channels already registered) to a writer thread.
    pub fn spawn(out: McapOut) -> Result<Self> {
        let (tx, rx) = sync_channel::<Batch<M>>(QUEUE);
        let (back_tx, back) = sync_channel::<Batch<M>>(QUEUE + 2);
        let handle = std::thread::Builder::new()
            .name("dekf-writer".into())
            .spawn(move || {
                let mut out = out;
                for mut batch in rx {
                    // By reference: a job is a few hundred bytes, not worth moving out.
                    for job in &batch.jobs {
                        let r = match job {
                            Job::Json { channel, time_ns, msg } => {
                                out.write_encoded(*channel, *time_ns, msg)
                            }
                            Job::Copy { channel, sequence, log_time, publish_time, bytes } => out
                                .copy(&mcap::Message {
                                    channel: channel.clone(),
                                    sequence: *sequence,
                                    log_time: *log_time,
                                    publish_time: *publish_time,
                                    data: Cow::Borrowed(&batch.bytes[bytes.clone()]),
                                }),
                        };
                        if let Err(e) = r {
                            return (out, Err(e));
                        }
                    }
                    batch.jobs.clear();
                    batch.bytes.clear();
                    // The queueing side may be gone (error path): then the batch is dropped.
                    let _ = back_tx.try_send(batch);
                }
                (out, Ok(()))
            })
            .context("cannot start the output writer thread")?;
        Ok(Self { tx: Some(tx), back, batch: Batch::new(), handle: Some(handle) })
    }

    fn push(&mut self, job: Job<M>) -> Result<()> {
        self.batch.jobs.push(job);
        if self.batch.jobs.len() >= BATCH {
            self.flush()?;
        }
        Ok(())
    }

    /// Queues a JSON message (serialised on the writer thread).
    pub fn write_json(&mut self, channel: u16, time_ns: u64, msg: M) -> Result<()> {
        self.push(Job::Json { channel, time_ns, msg })
    }

    /// Queues a copy of an input message (its bytes are copied into the queue).
    pub fn copy(&mut self, msg: &mcap::Message<'static>) -> Result<()> {
        let start = self.batch.bytes.len();
        self.batch.bytes.extend_from_slice(&msg.data);
        let job = Job::Copy {
            channel: msg.channel.clone(),
            sequence: msg.sequence,
            log_time: msg.log_time,
            publish_time: msg.publish_time,
            bytes: start..self.batch.bytes.len(),
        };
        self.push(job)
    }

    fn flush(&mut self) -> Result<()> {
        let next = self.back.try_recv().unwrap_or_else(|_| Batch::new());
        let batch = std::mem::replace(&mut self.batch, next);
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(batch).is_ok());
        if sent {
            Ok(())
        } else {
            // The writer stopped: its error explains why.
            Err(self.join().err().unwrap_or_else(|| anyhow!("the output writer stopped")))
        }
    }

    /// Stops the thread; returns the writer and its result.
    fn join(&mut self) -> Result<McapOut> {
        self.tx = None;
        let handle = self.handle.take().ok_or_else(|| anyhow!("the output writer stopped"))?;
        match handle.join() {
            Ok((out, Ok(()))) => Ok(out),
            Ok((_out, Err(e))) => Err(e),
            Err(_) => Err(anyhow!("the output writer thread panicked")),
        }
    }

    /// Writes what is queued, finishes the file and renames it into place.
    pub fn commit(mut self) -> Result<()> {
        self.flush()?;
        self.join()?.commit()
    }
}

impl<M: EncodeJson + Send + 'static> Drop for ThreadedMcapOut<M> {
    fn drop(&mut self) {
        // Without commit: stop the writer (what was sent is written, but the file is never
        // finished), and McapOut's Pending removes the temporary file.
        self.batch.jobs.clear();
        if self.handle.is_some() {
            let _ = self.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("dekf-write-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn files_in(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn one_channel(dest: &Path) -> (McapOut, u16) {
        let mut out = McapOut::create(dest).unwrap();
        let ch = out
            .json_channel("/x", "X", &serde_json::json!({"type": "object"}), BTreeMap::new())
            .unwrap();
        (out, ch)
    }

    #[test]
    fn threaded_writes_keep_order_and_commit() {
        let d = tmp_dir("ok");
        let dest = d.join("out.mcap");
        let (out, ch) = one_channel(&dest);
        let mut t = ThreadedMcapOut::<serde_json::Value>::spawn(out).unwrap();
        let n = 3 * BATCH as u64 + 7; // several hand-overs and a partial last batch
        for i in 0..n {
            t.write_json(ch, i, serde_json::json!({ "i": i })).unwrap();
        }
        t.commit().unwrap();
        assert_eq!(files_in(&d), ["out.mcap"]);
        let bytes = std::fs::read(&dest).unwrap();
        let got: Vec<u64> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                assert_eq!(v["i"].as_u64(), Some(m.log_time));
                m.log_time
            })
            .collect();
        assert_eq!(got, (0..n).collect::<Vec<_>>());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn threaded_write_error_is_returned_and_nothing_is_left() {
        let d = tmp_dir("err");
        let dest = d.join("out.mcap");
        let (out, ch) = one_channel(&dest);
        let mut t = ThreadedMcapOut::<serde_json::Value>::spawn(out).unwrap();
        t.write_json(ch, 0, serde_json::json!({})).unwrap();
        // An unknown channel: the writer thread fails on this job.
        t.write_json(ch + 100, 1, serde_json::json!({})).unwrap();
        let err = t.commit().unwrap_err().to_string();
        assert!(err.contains("out.mcap") && err.contains("MCAP write failed"), "{err}");
        assert!(files_in(&d).is_empty(), "{:?}", files_in(&d));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn threaded_drop_without_commit_leaves_nothing() {
        let d = tmp_dir("drop");
        let (out, ch) = one_channel(&d.join("out.mcap"));
        let mut t = ThreadedMcapOut::<serde_json::Value>::spawn(out).unwrap();
        for i in 0..(BATCH as u64 + 1) {
            t.write_json(ch, i, serde_json::json!({})).unwrap();
        }
        drop(t);
        assert!(files_in(&d).is_empty(), "{:?}", files_in(&d));
        std::fs::remove_dir_all(&d).unwrap();
    }
}
