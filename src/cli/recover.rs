//! `navrec recover`: like `mcap recover`, keeps every complete chunk (every message whose
//! chunk was written out whole and passes its CRC) of a recording that was cut off, such as
//! the `.partial` file of a killed run or training, and writes it as a valid recording; then
//! says what was kept and what was lost.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{bail, Context};

use super::{out, Status};
use crate::record::scan::scan;
use crate::record::{McapWriter, PROFILE};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The broken recording (.mcap, or the `.partial` file a killed command left behind).
    pub file: PathBuf,
    /// Where to write the recovered recording.
    #[arg(long, short = 'o')]
    pub output: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<Status> {
    let bytes =
        std::fs::read(&a.file).with_context(|| format!("cannot read {}", a.file.display()))?;
    if !bytes.starts_with(mcap::MAGIC) {
        bail!(
            "{}: not an MCAP file (it does not start with the MCAP magic bytes)",
            a.file.display()
        );
    }
    let same = match (a.file.canonicalize(), a.output.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    if same {
        bail!("the output must be another file than the input");
    }
    let s = scan(&bytes, true);
    if s.profile != PROFILE {
        bail!(
            "{}: not a navrec recording (profile '{}', library '{}')",
            a.file.display(),
            s.profile.escape_debug(),
            s.library.escape_debug()
        );
    }
    let mut w = McapWriter::create(&a.output, &[])
        .with_context(|| format!("cannot create {}", a.output.display()))?;
    // Every topic with its schema as the file has it, byte for byte (Foxglove's schemas are
    // written as their vendored files).
    for c in s.channel_order.iter().filter_map(|id| s.channels.get(id)) {
        match s.schemas.get(&c.schema_id) {
            Some(x) => w.declare(&c.topic, &x.name, &x.data)?,
            None => w.declare(&c.topic, "", b"null")?,
        }
    }
    let mut kept: BTreeMap<&str, usize> = BTreeMap::new();
    for m in &s.messages {
        w.write_at_ns(&m.topic, m.log_time, &m.data)?;
        *kept.entry(m.topic.as_str()).or_default() += 1;
    }
    for (name, media_type, data) in &s.attachments {
        w.attach(name, media_type, data)?;
    }
    for (name, entries) in &s.metadata {
        w.metadata(name, entries.clone())?;
    }
    w.finish()?;
    let mut t = format!(
        "recovered {} messages into {}:",
        s.messages.len(),
        a.output.display()
    );
    for (topic, n) in &kept {
        t += &format!(" {topic} {n},");
    }
    t.pop();
    t += "\n";
    match &s.error {
        None if s.data_end => {
            t += "nothing lost: every record of the data section was intact (only the summary and footer were rebuilt)\n";
        }
        None => t += "nothing lost before the end of the file\n",
        Some((e, _)) => {
            let lost = bytes.len().saturating_sub(s.intact_bytes);
            t += &format!(
                "lost: the last {lost} of {} bytes (from byte {} on: {e}); a chunk cut off there cannot be read\n",
                bytes.len(),
                s.intact_bytes
            );
        }
    }
    if !kept.contains_key(crate::frame::topics::SUMMARY)
        && kept.contains_key(crate::frame::topics::CONFIG)
    {
        t += "the run has no /run/summary (it did not finish): the recovered file holds its messages, but `inspect`, `explain` and `replay` need a finished run\n";
    }
    if !kept.contains_key(crate::train::topics::RESULT)
        && kept.contains_key(crate::train::topics::CONFIG)
    {
        t +=
            &format!(
            "the training has no /train/result (it did not finish): {} iterations were recovered\n",
            kept.get(crate::train::topics::PROGRESS).copied().unwrap_or(0)
        );
    }
    out(&t)?;
    Ok(Status::Ok)
}
