//! A bounded linear pass over an MCAP file: every record the mcap crate's sans-io reader
//! yields, with every size it may reserve bounded by what the file can hold (a flipped bit in
//! a chunk header then gives an error, not an allocation of terabytes). Stops at the first
//! error and keeps what came before it, which is what `navrec recover` needs.

use std::collections::BTreeMap;

use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// Smallest bound on one record or decompressed chunk, bytes (our chunks are 1 MiB).
const MIN_RECORD_LIMIT: usize = 4 << 20;
/// Largest bound, bytes.
const MAX_RECORD_LIMIT: usize = 1 << 30;
/// Decompressed data a file may stand for, per byte of file (zstd on JSON stays far below).
const MAX_EXPANSION: usize = 64;

/// The largest record or decompressed chunk a file of `file_len` bytes can hold.
pub fn record_limit(file_len: usize) -> usize {
    file_len
        .saturating_mul(MAX_EXPANSION)
        .clamp(MIN_RECORD_LIMIT, MAX_RECORD_LIMIT)
}

/// A schema record.
#[derive(Debug, Clone)]
pub struct SchemaRec {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// A channel record.
#[derive(Debug, Clone)]
pub struct ChannelRec {
    pub topic: String,
    pub schema_id: u16,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
}

/// A message record, linked to its channel's topic.
#[derive(Debug, Clone)]
pub struct ScannedMessage {
    pub channel_id: u16,
    pub topic: String,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
}

/// What a linear pass found, up to its end or its first error.
#[derive(Debug, Default)]
pub struct Scan {
    pub profile: String,
    pub library: String,
    pub schemas: BTreeMap<u16, SchemaRec>,
    pub channels: BTreeMap<u16, ChannelRec>,
    /// Channel ids in the order their records appeared.
    pub channel_order: Vec<u16>,
    pub messages: Vec<ScannedMessage>,
    pub attachments: Vec<(String, String, Vec<u8>)>,
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// Whether the data-end record was reached.
    pub data_end: bool,
    /// The first error, and how many bytes of the file had been handed to the reader then.
    pub error: Option<(String, usize)>,
    /// Bytes read when the last record before the error was complete.
    pub intact_bytes: usize,
}

/// What a scan expects at the end of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileEnd {
    /// A closed file: the summary, the footer and the closing magic follow the data section.
    Closed,
    /// A file that may have been cut off (a killed run): no closing magic is required, and the
    /// scan stops at the data-end record.
    MaybeCutOff,
}

/// Reads `bytes` linearly, expecting the end `end`.
pub fn scan(bytes: &[u8], end: FileEnd) -> Scan {
    scan_keeping(bytes, end, &|_| true)
}

/// [`scan`], keeping only the messages of the topics `keep` accepts (the others are read
/// and checked like every record, but not copied).
pub fn scan_keeping(bytes: &[u8], end: FileEnd, keep: &dyn Fn(&str) -> bool) -> Scan {
    let skip_end_magic = end == FileEnd::MaybeCutOff;
    let limit = record_limit(bytes.len());
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_prevalidate_chunk_crcs(true)
            .with_skip_end_magic(skip_end_magic)
            .with_emit_chunks(false),
    );
    let mut out = Scan::default();
    let mut pos = 0usize;
    while let Some(event) = reader.next_event() {
        let record = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(bytes.len() - pos);
                reader.insert(n).copy_from_slice(&bytes[pos..pos + n]);
                reader.notify_read(n);
                pos += n;
                continue;
            }
            Ok(LinearReadEvent::Record { data, opcode }) => match strings_fit(opcode, data) {
                true => mcap::parse_record(opcode, data).map_err(|e| e.to_string()),
                false => Err(format!(
                    "record (opcode {opcode:#04x}, {} bytes) holds a string longer than itself",
                    data.len()
                )),
            },
            Err(e) => Err(e.to_string()),
        };
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                out.error = Some((e, pos));
                break;
            }
        };
        if let Err(e) = add(&mut out, record, keep) {
            out.error = Some((e.to_string(), pos));
            break;
        }
        out.intact_bytes = pos;
        if out.data_end && skip_end_magic {
            break;
        }
    }
    out
}

/// Whether every string of a record fits in its body. The mcap crate reserves a string's
/// claimed length before reading it, so a flipped bit in a length prefix would reserve up to
/// 4 GiB; this walks the layouts of the records that hold strings (MCAP spec) first.
fn strings_fit(opcode: u8, body: &[u8]) -> bool {
    use mcap::records::op;
    struct Cur<'a>(&'a [u8]);
    impl Cur<'_> {
        fn skip(&mut self, n: usize) -> Option<()> {
            self.0 = self.0.get(n..)?;
            Some(())
        }
        fn u32(&mut self) -> Option<usize> {
            let b: [u8; 4] = self.0.get(..4)?.try_into().ok()?;
            self.0 = &self.0[4..];
            usize::try_from(u32::from_le_bytes(b)).ok()
        }
        fn string(&mut self) -> Option<()> {
            let n = self.u32()?;
            self.skip(n)
        }
        fn string_map(&mut self) -> Option<()> {
            let n = self.u32()?;
            let mut m = Cur(self.0.get(..n)?);
            while !m.0.is_empty() {
                m.string()?;
                m.string()?;
            }
            self.skip(n)
        }
    }
    let mut c = Cur(body);
    let ok = match opcode {
        op::HEADER => c.string().and_then(|_| c.string()),
        op::SCHEMA => c.skip(2).and_then(|_| c.string()).and_then(|_| c.string()),
        op::CHANNEL => c
            .skip(4)
            .and_then(|_| c.string())
            .and_then(|_| c.string())
            .and_then(|_| c.string_map()),
        op::CHUNK_INDEX => c.skip(32).and_then(|_| {
            let n = c.u32()?;
            c.skip(n)?;
            c.skip(8)?;
            c.string()
        }),
        op::ATTACHMENT => c.skip(16).and_then(|_| c.string()).and_then(|_| c.string()),
        op::ATTACHMENT_INDEX => c.skip(40).and_then(|_| c.string()).and_then(|_| c.string()),
        op::METADATA => c.string().and_then(|_| c.string_map()),
        op::METADATA_INDEX => c.skip(16).and_then(|_| c.string()),
        _ => Some(()),
    };
    ok.is_some()
}

fn add(out: &mut Scan, record: Record, keep: &dyn Fn(&str) -> bool) -> Result<(), mcap::McapError> {
    match record {
        Record::Header(h) => {
            out.profile = h.profile;
            out.library = h.library;
        }
        Record::Schema { header, data } => {
            if header.id == 0 {
                return Err(mcap::McapError::InvalidSchemaId);
            }
            out.schemas.entry(header.id).or_insert(SchemaRec {
                name: header.name,
                encoding: header.encoding,
                data: data.into_owned(),
            });
        }
        Record::Channel(c) => {
            if c.schema_id != 0 && !out.schemas.contains_key(&c.schema_id) {
                return Err(mcap::McapError::UnknownSchema(c.topic, c.schema_id));
            }
            if !out.channels.contains_key(&c.id) {
                out.channel_order.push(c.id);
                out.channels.insert(
                    c.id,
                    ChannelRec {
                        topic: c.topic,
                        schema_id: c.schema_id,
                        message_encoding: c.message_encoding,
                        metadata: c.metadata,
                    },
                );
            }
        }
        Record::Message { header, data } => {
            let topic = out
                .channels
                .get(&header.channel_id)
                .map(|c| &c.topic)
                .ok_or(mcap::McapError::UnknownChannel(
                    header.sequence,
                    header.channel_id,
                ))?;
            if !keep(topic) {
                return Ok(());
            }
            let topic = topic.clone();
            out.messages.push(ScannedMessage {
                channel_id: header.channel_id,
                topic,
                sequence: header.sequence,
                log_time: header.log_time,
                publish_time: header.publish_time,
                data: data.into_owned(),
            });
        }
        Record::Attachment { header, data, .. } => {
            out.attachments
                .push((header.name, header.media_type, data.into_owned()));
        }
        Record::Metadata(m) => out.metadata.push((m.name, m.metadata)),
        Record::DataEnd(_) => out.data_end = true,
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_grows_with_the_file_and_is_capped() {
        assert_eq!(record_limit(0), MIN_RECORD_LIMIT);
        assert_eq!(record_limit(1 << 20), 64 << 20);
        assert_eq!(record_limit(usize::MAX), MAX_RECORD_LIMIT);
    }
}
