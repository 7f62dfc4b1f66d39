//! `navrec inspect`: read a recording back and print what it holds.

use std::path::PathBuf;

use super::{out, Status};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (.mcap) to read.
    pub file: PathBuf,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Status> {
    let r = super::read_recording(&a.file)?;
    let c = &r.config;
    let s = &r.summary;
    if a.json {
        let v = serde_json::json!({
            "file": a.file,
            "format_version": c.format_version,
            "navrec_version": c.navrec_version,
            "approach": c.approach,
            "approach_number": c.approach_number,
            "kb_id": c.kb_id,
            "kb_digest": c.kb_digest,
            "seed": c.seed,
            "obstacles": c.obstacles,
            "avoidance": c.avoidance,
            "prediction": c.model.prediction,
            "contacts": c.contacts,
            "accel_anchor": c.model.accel_anchor,
            "world": c.model.world,
            "kb_fitness": c.kb_fitness,
            "kb_mismatch": c.kb_mismatch,
            "messages": r.frames.len(),
            "summary": s,
            "events": r.events,
        });
        out(&(serde_json::to_string_pretty(&v)? + "\n"))?;
        return Ok(Status::Ok);
    }
    let mut t = format!("{}\n", a.file.display());
    t += &format!(
        "  approach {} (A{}), N = {}, seed {}, avoidance {}, prediction {}, contacts {}, format v{}, navrec {}\n",
        c.approach,
        c.approach_number,
        c.obstacles,
        c.seed
            .map(|s| s.to_string())
            .unwrap_or_else(|| "custom".into()),
        c.avoidance,
        c.model.prediction,
        c.contacts,
        c.format_version,
        c.navrec_version
    );
    let w = &c.model.world;
    t += &format!(
        "  world: obstacle radius {} m, speed {} m/s, gap {} m, endpoint clearance {} m{}\n",
        crate::params::WorldParams::range_text(w.obstacle_radius_m),
        crate::params::WorldParams::range_text(w.obstacle_speed_mps),
        w.obstacle_gap_m,
        w.endpoint_clearance_m,
        if c.format_version < 3 {
            " (not recorded before format v3: the default world, in which every such recording was made)"
        } else {
            ""
        }
    );
    if c.format_version < 2 {
        t += &format!(
            "  recorded by format v{}: revision 1's model (options not recorded then are shown at their revision-1 values)\n",
            c.format_version
        );
    }
    if !c.kb_mismatch.is_empty() {
        t += &format!(
            "  warning: run under other options than its knowledge base's training: {}\n",
            c.kb_mismatch.join("; ")
        );
    }
    if let Some(id) = &c.kb_id {
        t += &format!(
            "  knowledge base {id} ({}), fitness {}\n",
            c.kb_digest.as_deref().unwrap_or("?"),
            c.kb_fitness.as_deref().unwrap_or("eq20 (revision 1)")
        );
    }
    t += &format!(
        "  outcome {} after {:.3} s, {} steps, {} stalls, {} deadlocks, {} collisions, path {:.3} m, {:.3} m from G\n",
        s.outcome, s.travel_time_s, s.steps, s.stalls, s.deadlocks, s.collisions, s.path_length_m, s.distance_to_goal_m
    );
    t += &format!(
        "  {} messages, CPU per decision mean {:.1} us, max {:.1} us\n",
        r.frames.len(),
        s.cpu_time_ns_mean / 1e3,
        s.cpu_time_ns_max as f64 / 1e3
    );
    t += &format!("  events ({}):\n", r.events.len());
    for e in &r.events {
        t += &format!(
            "    step {:>2} t={:>8.3}s {:<20} {}\n",
            e.step,
            e.t,
            format!("{:?}", e.kind),
            e.detail
        );
    }
    out(&t)?;
    Ok(Status::Ok)
}
