//! `navrec recover`: like `mcap recover`, keeps every complete chunk (every message whose
//! chunk was written out whole and passes its CRC) of a recording that was cut off, such as
//! the `.partial` file of a killed run or training, and writes it as a valid recording; then
//! says what was kept and what was lost.

use std::path::{Path, PathBuf};

use super::{out, Exit};
use crate::record::recover::{recover, Loss, Recovery};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The broken recording (.mcap, or the `.partial` file a killed command left behind).
    pub file: PathBuf,
    /// Where to write the recovered recording.
    #[arg(long, short = 'o')]
    pub output: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let r = recover(&a.file, &a.output)?;
    out(&(kept_text(&r, &a.output) + &loss_text(&r.loss) + &unfinished_text(&r)))?;
    Ok(Exit::Ok)
}

/// "recovered N messages into OUT: /topic n, ...".
fn kept_text(r: &Recovery, output: &Path) -> String {
    let mut t = format!(
        "recovered {} messages into {}:",
        r.messages,
        output.display()
    );
    for (topic, n) in &r.kept {
        t += &format!(" {topic} {n},");
    }
    t.pop();
    t + "\n"
}

fn loss_text(loss: &Loss) -> String {
    match loss {
        Loss::Nothing => "nothing lost: every record of the data section was intact (only the summary and footer were rebuilt)\n".to_string(),
        Loss::NothingBeforeEnd => "nothing lost before the end of the file\n".to_string(),
        Loss::Tail {
            intact_bytes,
            file_bytes,
            error,
        } => format!(
            "lost: the last {} of {file_bytes} bytes (from byte {intact_bytes} on: {error}); a chunk cut off there cannot be read\n",
            file_bytes.saturating_sub(*intact_bytes),
        ),
    }
}

/// A note when the recovered run or training did not finish.
fn unfinished_text(r: &Recovery) -> String {
    let has = |topic: &str| r.kept.contains_key(topic);
    let mut t = String::new();
    if !has(crate::frame::topics::SUMMARY) && has(crate::frame::topics::CONFIG) {
        t += "the run has no /run/summary (it did not finish): the recovered file holds its messages, but `inspect`, `explain` and `replay` need a finished run\n";
    }
    if !has(crate::train::topics::RESULT) && has(crate::train::topics::CONFIG) {
        t += &format!(
            "the training has no /train/result (it did not finish): {} iterations were recovered\n",
            r.kept_of(crate::train::topics::PROGRESS)
        );
    }
    t
}
