//! The command line: clap types in one place, one `run` per subcommand, exit codes decided
//! only here (0 success, 1 "different" for diff, 2 error, 130 interrupted). Data to stdout, diagnostics to
//! stderr; a closed stdout (broken pipe) is a clean exit.

mod bench;
mod diff;
mod experiment;
mod explain;
mod export;
mod fuzzy;
mod golden;
mod inspect;
pub mod options;
pub mod record;
mod recover;
mod replay;
mod scenario;
mod schemas;
pub mod sweep;
pub mod train;

pub use schemas::all as schema_files;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// navrec: record, replay and compare neuro-fuzzy navigation of a car-like robot.
#[derive(Debug, Parser)]
#[command(name = "navrec", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    // In the order a user follows: what runs, then what looks, then the tools (`--help`
    // lists them so).
    /// A small experiment on built-in defaults (N = 8, 5 scenarios, the six approaches and A7), its
    /// report and a guide to what to run next.
    Demo(experiment::DemoArgs),
    /// The paper's experiment: all approaches on the test scenarios of each N, then the report.
    Experiment(experiment::ExperimentArgs),
    /// Simulate one run of one approach on one scenario and record it to MCAP.
    Record(record::Args),
    /// Train a learned approach (nn-flc, ga-flc, ga-anfis) and write its knowledge base.
    Train(train::Args),
    /// Parameter studies: a sweep file's points on all local cores or as Slurm job arrays.
    Sweep(sweep::Args),
    /// Write the report (Table 2, CSVs, plots, the page report.html) of a directory of recordings.
    Report(experiment::ReportArgs),
    /// Stream recordings to a Rerun viewer (spawned, or at a URL) or save them as an .rrd.
    Replay(replay::Args),
    /// Read a recording back and print its configuration, outcome and events.
    Inspect(inspect::Args),
    /// Explain one recording step by step and the cause of its outcome.
    Explain(explain::Args),
    /// Compare two recordings of the same scenario decision by decision.
    Diff(diff::Args),
    /// Write recordings as four tables (runs, decisions, constraints, events) in Parquet or
    /// CSV, for pandas and polars.
    Export(export::Args),
    /// Check or re-record (bless) the golden recordings in recordings/golden/.
    Golden(golden::Args),
    /// Keep every complete chunk of a recording that was cut off (a killed run or training)
    /// and write it as a valid recording.
    Recover(recover::Args),
    /// Print a scenario as JSON (the format `record --scenario` reads).
    Scenario(scenario::Args),
    /// Write the JSON Schemas of every recorded message.
    Schemas(schemas::Args),
    /// Evaluate the manual FLC for one input and print its full trace.
    Fuzzy(fuzzy::Args),
    /// Measure inference, decision, run, training and replay speed on this machine.
    Bench(bench::Args),
}

/// Outcome of a subcommand that succeeded.
pub enum Exit {
    Ok,
    /// A comparison found differences (exit 1).
    Different,
    /// Stopped by Ctrl-C after saving what it had (exit 130).
    Interrupted,
}

pub use crate::interrupt::Interrupted;

/// Reads a run recording and prints its warnings on stderr.
pub fn read_recording(path: &std::path::Path) -> anyhow::Result<crate::record::Recording> {
    let r = crate::record::Recording::read(path)?;
    print_warnings(&r);
    Ok(r)
}

/// Prints the warnings of a recording that was read on stderr.
pub fn print_warnings(r: &crate::record::Recording) {
    for w in &r.warnings {
        eprintln!("warning: {}: {w}", r.path.display());
    }
}

/// Lists on stderr the recordings a command left out, and why.
pub fn print_left_out(skipped: &[crate::experiment::report::Skipped]) {
    for k in skipped {
        eprintln!("left out {}: {}", k.file, k.reason);
    }
}

/// Writes to stdout, treating a closed pipe as success.
pub fn out(text: &str) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|_| stdout.flush())
    {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// An error and its causes, each said once ([`chain_text`]).
pub fn error_text(e: &anyhow::Error) -> String {
    chain_text(e.chain().map(|c| c.to_string()))
}

/// The causes joined by ": ", each thing said once: a cause that the one before already
/// says is left out, and a cause that starts with what the one before ends with (the
/// path of `cannot record PATH` followed by `PATH: the output path is a directory`) is
/// given without it.
fn chain_text(causes: impl Iterator<Item = String>) -> String {
    let mut out = String::new();
    let mut last = String::new();
    for s in causes {
        if !last.is_empty() && last.contains(&s) {
            continue;
        }
        let shown = match s.split_once(": ") {
            Some((head, rest)) if !head.is_empty() && last.ends_with(head) => rest,
            _ => s.as_str(),
        };
        if !out.is_empty() {
            out += ": ";
        }
        out += shown;
        last = s;
    }
    out
}

/// Runs the CLI and returns the process exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    // Ctrl-C outside a long command's scope removes temporary files and exits 130.
    if let Err(e) = crate::interrupt::install() {
        eprintln!("warning: Ctrl-C will not stop cleanly: {e}");
    }
    let result = match cli.command {
        Command::Record(a) => record::run(a),
        Command::Recover(a) => recover::run(a),
        Command::Fuzzy(a) => fuzzy::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Scenario(a) => scenario::run(a),
        Command::Schemas(a) => schemas::run(a),
        Command::Experiment(a) => experiment::experiment(a),
        Command::Report(a) => experiment::report(a),
        Command::Export(a) => export::run(a),
        Command::Demo(a) => experiment::demo(a),
        Command::Diff(a) => diff::run(a),
        Command::Explain(a) => explain::run(a),
        Command::Golden(a) => golden::run(a),
        Command::Train(a) => train::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Sweep(a) => sweep::run(a),
    };
    // A Ctrl-C that is removing the temporary files ends the process with 130 (an error its
    // removal caused is not reported).
    crate::interrupt::settle();
    match result {
        Ok(Exit::Ok) => ExitCode::SUCCESS,
        Ok(Exit::Different) => ExitCode::from(1),
        Ok(Exit::Interrupted) => ExitCode::from(130),
        Err(e) => {
            if let Some(i) = e.downcast_ref::<Interrupted>() {
                eprintln!("{i}");
                return ExitCode::from(130);
            }
            if let Some(io) = e.downcast_ref::<std::io::Error>() {
                if io.kind() == std::io::ErrorKind::BrokenPipe {
                    return ExitCode::SUCCESS;
                }
            }
            eprintln!("error: {}", error_text(&e));
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::chain_text;

    #[test]
    fn help_lists_what_runs_then_what_looks_then_the_tools() {
        use clap::CommandFactory;
        let names: Vec<String> = super::Cli::command()
            .get_subcommands()
            .map(|c| c.get_name().to_string())
            .collect();
        let want = [
            "demo",
            "experiment",
            "record",
            "train",
            "sweep", // what runs
            "report",
            "replay",
            "inspect",
            "explain",
            "diff",
            "export", // what looks
            "golden",
            "recover",
            "scenario",
            "schemas",
            "fuzzy",
            "bench", // the tools
        ];
        assert_eq!(names, want);
    }

    #[test]
    fn an_error_chain_says_each_thing_once() {
        let t = |v: &[&str]| chain_text(v.iter().map(|s| s.to_string()));
        assert_eq!(
            t(&["cannot record /t/x", "/t/x: the output path is a directory"]),
            "cannot record /t/x: the output path is a directory"
        );
        assert_eq!(
            t(&[
                "/t: Is a directory (os error 21)",
                "Is a directory (os error 21)"
            ]),
            "/t: Is a directory (os error 21)"
        );
        assert_eq!(t(&["cannot read a", "b: c"]), "cannot read a: b: c");
    }
}
