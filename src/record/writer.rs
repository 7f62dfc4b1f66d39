//! The pinned MCAP writer. Every option that could change the bytes is fixed here: zstd at
//! the default level, one compression thread, a 1 MiB chunk size, the library string. The
//! file is written through [`crate::atomic::TempFile`] and committed on `finish`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::foxglove::{self, Foxglove};
use super::{RecordingError, PROFILE};
use crate::atomic::TempFile;
use crate::frame::{schemas, Frame, FrameSink};

/// The writer's output: a seekable file, or a stream (a FIFO, a device, standard output)
/// that the MCAP writer only asks for its position (with seeking disabled).
enum Out {
    File(BufWriter<File>),
    Stream(mcap::write::NoSeek<BufWriter<File>>),
}

impl std::io::Write for Out {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Out::File(f) => f.write(buf),
            Out::Stream(s) => s.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Out::File(f) => f.flush(),
            Out::Stream(s) => s.flush(),
        }
    }
}

impl std::io::Seek for Out {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        match self {
            Out::File(f) => f.seek(pos),
            Out::Stream(s) => s.seek(pos),
        }
    }
}

impl Out {
    fn into_file(self) -> Result<File, std::io::Error> {
        let buf = match self {
            Out::File(f) => f,
            Out::Stream(s) => s.into_inner(),
        };
        buf.into_inner().map_err(|e| e.into_error())
    }
}

/// A JSON Schema as a recording embeds it: without its `description` annotations. The MCAP
/// format keeps a copy of every schema in the summary, uncompressed; the descriptions were two
/// thirds of a short run's file. The full schemas, descriptions included, are `navrec
/// schemas` (committed in `schemas/`), and a recording's messages validate against both.
/// Keys of `properties`, `patternProperties`, `$defs` and `definitions` are names, not
/// annotations: a field called `description` stays.
pub fn without_descriptions(schema: &serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    fn walk(v: &Value, names: bool) -> Value {
        match v {
            Value::Object(m) => Value::Object(
                m.iter()
                    .filter(|(k, x)| names || !(k.as_str() == "description" && x.is_string()))
                    .map(|(k, x)| {
                        let holds_names = !names
                            && matches!(
                                k.as_str(),
                                "properties" | "patternProperties" | "$defs" | "definitions"
                            );
                        (k.clone(), walk(x, holds_names))
                    })
                    .collect(),
            ),
            Value::Array(a) => Value::Array(a.iter().map(|x| walk(x, false)).collect()),
            other => other.clone(),
        }
    }
    walk(schema, false)
}

/// A topic to declare: name, schema name, JSON Schema.
pub struct TopicSpec {
    pub topic: String,
    pub schema_name: String,
    pub schema: serde_json::Value,
}

/// An MCAP file being written to `<dir>/.<name>.<pid>.<n>.partial`, renamed to its path on
/// `finish`. Dropped without `finish`, it removes the partial file and leaves any existing
/// file alone. A process killed while writing leaves the partial file, whose complete chunks
/// `navrec recover` keeps (see [`McapWriter::flush`]).
pub struct McapWriter {
    writer: mcap::Writer<Out>,
    channels: BTreeMap<String, u16>,
    sequence: u32,
    tmp: TempFile,
    path: PathBuf,
}

fn write_options() -> mcap::WriteOptions {
    mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(1024 * 1024))
        .compression_threads(0)
        .profile(PROFILE)
        .library(concat!("navrec ", env!("CARGO_PKG_VERSION")))
}

impl McapWriter {
    /// Creates the writer and declares the topics.
    pub fn create(path: &Path, topics: &[TopicSpec]) -> Result<Self, RecordingError> {
        let io = |source| RecordingError::Io {
            path: path.to_path_buf(),
            source,
        };
        let tmp = TempFile::new(path).map_err(|e| io(e.source))?;
        let file = tmp.create().map_err(|e| io(e.source))?;
        let stream = tmp.is_stream();
        let out = if stream {
            Out::Stream(mcap::write::NoSeek::new(BufWriter::new(file)))
        } else {
            Out::File(BufWriter::new(file))
        };
        let mut w = Self {
            writer: write_options().disable_seeking(stream).create(out)?,
            channels: BTreeMap::new(),
            sequence: 0,
            tmp,
            path: path.to_path_buf(),
        };
        for t in topics {
            let embedded = without_descriptions(&t.schema);
            w.declare(&t.topic, &t.schema_name, &serde_json::to_vec(&embedded)?)?;
        }
        Ok(w)
    }

    /// Declares a topic whose JSON Schema is `schema` as it is to be written.
    pub fn declare(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &[u8],
    ) -> Result<(), RecordingError> {
        let sid = self.writer.add_schema(schema_name, "jsonschema", schema)?;
        let cid = self
            .writer
            .add_channel(sid, topic, "json", &BTreeMap::new())?;
        self.channels.insert(topic.to_string(), cid);
        Ok(())
    }

    /// Writes one message at simulated time `t` seconds.
    pub fn write(&mut self, topic: &str, t_secs: f64, data: &[u8]) -> Result<(), RecordingError> {
        self.write_at_ns(topic, super::log_time_ns(t_secs), data)
    }

    /// Writes one message with its log time in nanoseconds (as another file recorded it).
    pub fn write_at_ns(
        &mut self,
        topic: &str,
        log_time: u64,
        data: &[u8],
    ) -> Result<(), RecordingError> {
        let cid = *self
            .channels
            .get(topic)
            .ok_or_else(|| RecordingError::UnknownTopic(topic.to_string()))?;
        let seq = self.sequence;
        self.sequence = self.sequence.wrapping_add(1);
        self.writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: cid,
                sequence: seq,
                log_time,
                publish_time: log_time,
            },
            data,
        )?;
        Ok(())
    }

    /// Closes the current chunk and writes it to the file, so that what was written so far
    /// survives the process being killed (`navrec recover` reads it back).
    pub fn flush(&mut self) -> Result<(), RecordingError> {
        self.writer.flush()?;
        Ok(())
    }

    /// Adds an attachment (e.g. a knowledge base).
    pub fn attach(
        &mut self,
        name: &str,
        media_type: &str,
        data: &[u8],
    ) -> Result<(), RecordingError> {
        self.writer.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: std::borrow::Cow::Borrowed(data),
        })?;
        Ok(())
    }

    /// Adds a metadata record.
    pub fn metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), RecordingError> {
        self.writer.write_metadata(&mcap::records::Metadata {
            name: name.to_string(),
            metadata: entries,
        })?;
        Ok(())
    }

    /// Finishes the file and renames it into place; returns the final path.
    pub fn finish(self) -> Result<PathBuf, RecordingError> {
        let Self {
            mut writer,
            tmp,
            path,
            ..
        } = self;
        writer.finish()?;
        writer
            .into_inner()
            .into_file()
            .map_err(|source| RecordingError::Io {
                path: tmp.path().to_path_buf(),
                source,
            })?;
        tmp.commit().map_err(|e| RecordingError::Io {
            path: e.path,
            source: e.source,
        })?;
        Ok(path)
    }
}

/// The run-recording sink: one channel per run topic, then the Foxglove topics built from
/// the frames ([`super::foxglove`]).
pub struct McapSink {
    writer: McapWriter,
    foxglove: Foxglove,
    /// Foxglove messages a frame completed, to write after it.
    completed: Vec<foxglove::Message>,
}

impl McapSink {
    /// Creates a run recording at `path` (written to a temporary file until `finish`).
    pub fn create(path: &Path) -> Result<Self, RecordingError> {
        let topics: Vec<TopicSpec> = schemas()
            .into_iter()
            .map(|(topic, name, schema)| TopicSpec {
                topic: topic.to_string(),
                schema_name: name.to_string(),
                schema,
            })
            .collect();
        let mut writer = McapWriter::create(path, &topics)?;
        for (s, data) in foxglove::SCHEMAS.iter().zip(foxglove::schema_data()) {
            writer.declare(s.topic, s.name, data)?;
        }
        Ok(Self {
            writer,
            foxglove: Foxglove::new(),
            completed: Vec::new(),
        })
    }

    fn write_completed(&mut self) -> Result<(), RecordingError> {
        for m in self.completed.drain(..) {
            self.writer.write_at_ns(m.topic, m.log_time, &m.data)?;
        }
        Ok(())
    }

    /// Finishes and renames into place.
    pub fn finish(mut self) -> Result<PathBuf, RecordingError> {
        self.foxglove.finish(&mut self.completed)?;
        self.write_completed()?;
        self.writer.finish()
    }
}

impl FrameSink for McapSink {
    type Error = RecordingError;
    fn emit(&mut self, frame: Frame) -> Result<(), RecordingError> {
        let data = frame.to_json()?;
        self.writer.write(frame.topic(), frame.time(), &data)?;
        self.foxglove.on_frame(&frame, &mut self.completed)?;
        self.write_completed()
    }
}
