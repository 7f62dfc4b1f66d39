//! The report as Markdown (`report.md`).

use super::approach_label;
use crate::experiment::report::{stats, Cell, Report, PAPER_A1_FAILURES};

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into())
}

/// The paired differences at N as a Markdown table (empty if none).
fn comparisons_markdown(r: &Report, n: usize) -> String {
    use stats::Verdict;
    let rows: Vec<_> = r.comparisons.iter().filter(|c| c.obstacles == n).collect();
    if rows.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "\nPaired differences over the same test scenarios (first minus second, failures at {:.0} s), with 95 % bootstrap intervals ({} resamples, seeded); a claim holds only where the interval excludes 0:\n\n| comparison | scenarios | mean difference s | 95 % interval s | verdict |\n|---|---|---|---|---|\n",
        r.time_limit_s,
        stats::RESAMPLES
    );
    for c in rows {
        let i = &c.interval;
        let verdict = match i.verdict {
            Verdict::FirstFaster => format!("A{} faster", c.first_number),
            Verdict::SecondFaster => format!("A{} faster", c.second_number),
            Verdict::CannotTell => "cannot tell".to_string(),
        };
        s += &format!(
            "| A{} {} - A{} {} | {} | {:+.1} | [{:+.1}, {:+.1}] | {verdict} |\n",
            c.first_number, c.first, c.second_number, c.second, i.n, i.mean_s, i.lo_s, i.hi_s
        );
    }
    s
}

/// The paper's mechanism for Approach 1's slowness, measured (empty without runs).
fn mechanism_markdown(r: &Report) -> String {
    use crate::experiment::report::mechanism::LENGTH_BINS_M;
    let m = &r.mechanism;
    if m.cells.is_empty() {
        return String::new();
    }
    let bins: Vec<String> = (0..=LENGTH_BINS_M.len())
        .map(|i| {
            match (
                i.checked_sub(1).map(|k| LENGTH_BINS_M[k]),
                LENGTH_BINS_M.get(i),
            ) {
                (None, Some(hi)) => format!("< {hi} m"),
                (Some(lo), Some(hi)) => format!("{lo}-{hi} m"),
                (Some(lo), None) => format!(">= {lo} m"),
                (None, None) => String::new(),
            }
        })
        .collect();
    let mut s = format!(
        "## Longer steps, more conflicts, consecutive waits?\n\nThe paper explains Approach 1's slowness by its steps (section 5: at maximum acceleration it \"will reach its hypothetical boundary in every time step\", faces \"a number of critical obstacles in a particular time step\" and \"may not be able to find collision-free path in a number of consecutive time steps\"). Per decision: the planned (uncorrected) step's length and the number of sensed obstacles whose predicted path conflicts with it; the share of decisions with a conflict by step length; waits (stationary steps) per run and the longest run of consecutive waits.\n\n| N | approach | runs | step m | conflicting obstacles | conflict share {} | waits/run | longest wait run (mean / max) | runs with >= 3 in a row |\n|---|---|---|---|---|---|---|---|---|\n",
        bins.join(" / ")
    );
    for c in &m.cells {
        let share: Vec<String> = c
            .by_length
            .iter()
            .map(|b| match b.conflict_share {
                Some(x) => format!("{:.0} % ({})", 100.0 * x, b.decisions),
                None => "-".into(),
            })
            .collect();
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {:.2} | {:.2} / {} | {} |\n",
            c.obstacles,
            approach_label(c.approach),
            c.runs,
            c.mean_planned_length_m
                .map_or("-".into(), |x| format!("{x:.2}")),
            c.mean_planned_conflicts
                .map_or("-".into(), |x| format!("{x:.2}")),
            share.join(" / "),
            c.mean_waits,
            c.mean_longest_wait_run,
            c.max_longest_wait_run,
            c.runs_with_3_consecutive_waits
        );
    }
    if !m.comparisons.is_empty() {
        s += &format!(
            "\nPaired differences per run over the same test scenarios (first minus second; waits and wait runs in steps, the step in m, conflicting obstacles per step), 95 % bootstrap intervals ({} resamples); a difference holds only where the interval excludes 0:\n\n| N | comparison | metric | scenarios | mean | 95 % interval | verdict |\n|---|---|---|---|---|---|---|\n",
            stats::RESAMPLES
        );
        for w in &m.comparisons {
            let i = &w.interval;
            let verdict = match i.verdict {
                stats::Verdict::FirstFaster => format!("A{} lower", w.first_number),
                stats::Verdict::SecondFaster => format!("A{} lower", w.second_number),
                stats::Verdict::CannotTell => "cannot tell".to_string(),
            };
            s += &format!(
                "| {} | A{} - A{} | {} | {} | {:+.2} | [{:+.2}, {:+.2}] | {verdict} |\n",
                w.obstacles,
                w.first_number,
                w.second_number,
                w.metric.replace('_', " "),
                i.n,
                i.mean_s,
                i.lo_s,
                i.hi_s
            );
        }
    }
    s + "\n"
}

/// The Markdown report, with the plots `plots` (PNG file names) shown.
pub fn markdown(r: &Report, plots: &[String]) -> String {
    let mut s = intro(r);
    let mut ns: Vec<usize> = r.table.iter().map(|c| c.obstacles).collect();
    ns.dedup();
    for n in ns {
        s += &paper_table(r, n);
        s += &other_columns(r, n);
        s += &comparisons_markdown(r, n);
        if let Some((_, f)) = PAPER_A1_FAILURES.iter().find(|(pn, _)| *pn == n) {
            s += &format!(
                "\nThe paper's Approach 1 failed (timeout) in {f} of 20 scenarios at N = {n}.\n"
            );
        }
        s += "\n";
    }
    if !plots.is_empty() {
        s += "## Plots\n\n";
        for p in plots {
            s += &format!("![{p}]({p})\n\n");
        }
    }
    s += &mechanism_markdown(r);
    s += &training_table(r);
    if !r.interesting.is_empty() {
        s += "## Runs worth a look\n\n";
        for i in &r.interesting {
            s += &format!("- {}\n  - `{}`\n  - `{}`\n", i.why, i.explain, i.replay);
        }
    }
    s
}

/// What the report was computed from, how to read it, and what is missing or left out.
fn intro(r: &Report) -> String {
    let mut s = String::from("# navrec experiment report\n\n");
    s += &format!(
        "Computed from the {} recordings in `{}` (format v{}). Travel times in seconds; a failed run counts as the {:.0} s time limit in the \"with failures\" columns (the paper's view). Standard deviations are sample (n-1). Failures: `timeout`; `collision` = the robot, moving, ran into an obstacle; `behind` = an obstacle hit the robot from behind or while it stood still (the paper neglects these). `after unforeseen bounce` = collisions whose obstacle had bounced (off another obstacle, or off a wall the prediction ignored) since the decision. The `all` view columns are the same runs under the contact policy `all` (every contact ends the run), derived exactly from `paper` recordings: a run under `all` is the same run cut at its first contact. CPU time is per decision on this machine.\n\n",
        r.runs.len(),
        r.dir.display(),
        r.format_version,
        r.time_limit_s
    );
    if !r.missing.is_empty() {
        s += &format!(
            "**Partial experiment: {} planned recordings are missing** (interrupted?): {}\n\n",
            r.missing.len(),
            r.missing.join(", ")
        );
    }
    if !r.skipped.is_empty() {
        s += &format!(
            "**{} recordings are left out of this report:**\n\n",
            r.skipped.len()
        );
        for k in &r.skipped {
            s += &format!("- `{}`: {}\n", k.file, k.reason);
        }
        s += "\n";
    }
    if !r.warnings.is_empty() {
        s += "Warnings:\n\n";
        for w in &r.warnings {
            s += &format!("- {w}\n");
        }
        s += "\n";
    }
    s
}

/// A cell's approach, with its knowledge base's fitness.
fn label(c: &Cell) -> String {
    format!(
        "{}{}",
        approach_label(c.approach),
        c.kb_fitness
            .as_ref()
            .map(|f| format!(" (fitness {f})"))
            .unwrap_or_default()
    )
}

/// Table 2 at N as the paper shows it (a screen wide).
fn paper_table(r: &Report, n: usize) -> String {
    let mut s = String::new();
    // Table 2 as the paper shows it first (a screen wide), the rest in a second table.
    s += &format!("## {n} obstacles\n\n| approach | runs | reached | mean with failures | std with failures | paper mean | paper std | ours - paper | failures |\n|---|---|---|---|---|---|---|---|---|\n");
    for c in r.table.iter().filter(|c| c.obstacles == n) {
        s += &format!(
            "| {} | {} | {} | {:.3} | {:.3} | {} | {} | {} | {} |\n",
            label(c),
            c.runs,
            c.reached,
            c.mean_with_failures_s,
            c.std_with_failures_s,
            opt(c.paper_mean_s),
            opt(c.paper_std_s),
            c.diff_mean_s
                .map(|x| format!("{x:+.1}"))
                .unwrap_or_else(|| "-".into()),
            c.runs - c.reached,
        );
    }
    s
}

/// The rest of the cells' columns at N.
fn other_columns(r: &Report, n: usize) -> String {
    let mut s = String::new();
    s += "\n| approach | mean of reached | std of reached | timeouts | collisions | behind | after unforeseen bounce | `all` view: reached | `all` view: mean with failures | stalls | deadlocks | CPU median us | CPU p99 us |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for c in r.table.iter().filter(|c| c.obstacles == n) {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {} | {} | {:.1} | {:.1} |\n",
            label(c),
            opt(c.mean_s),
            opt(c.std_s),
            c.timeouts,
            c.collisions,
            c.collisions_from_behind,
            c.unforeseen_bounce_collisions,
            c.all_reached,
            c.all_mean_with_failures_s,
            c.stalls,
            c.deadlocks,
            c.cpu_median_us,
            c.cpu_p99_us
        );
    }
    s
}

/// "Did training help?" (empty without training rows).
fn training_table(r: &Report) -> String {
    let mut s = String::new();
    if !r.training.is_empty() {
        s += "## Did training help? On the training scenarios\n\nMean effective travel time on the 100 training scenarios of each case (a failed run counts as 324 s + 100 s), from the training recordings: the kept knowledge base against the manual FLC on the same scenarios and model (epoch 1 of the nn-flc training, nominal widths and every rule).\n\n| N | approach | fitness | knowledge base | training time | failures | manual FLC | failures |\n|---|---|---|---|---|---|---|---|\n";
        for t in &r.training {
            s += &format!(
                "| {} | {} | {} | {} | {:.3} | {} | {} | {} |\n",
                t.obstacles,
                t.approach,
                t.fitness.as_deref().unwrap_or("-"),
                t.kb_id,
                t.mean_training_time_s,
                t.training_failures,
                opt(t.manual_flc_mean_training_time_s),
                t.manual_flc_training_failures
                    .map(|f| f.to_string())
                    .unwrap_or_else(|| "-".into())
            );
        }
        s += "\n";
    }
    s
}
