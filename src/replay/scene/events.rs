//! The event markers of a run, under `<run>/scene/events`: every event so far where it
//! happened, only those of the current step labelled.

use rerun::components::{Color, Text};
use rerun::{Points2D, RecordingStream};

use super::{each, ui};
use crate::frame::{EventKind, EventMsg};
use crate::replay::columns::{both, send, Times};
use crate::replay::series::{event_level, event_name};
use crate::replay::{ReplayError, Run};

/// Event markers: every event so far where it happened (red error, orange warning, blue
/// info), only the events of the current step labelled, so that labels near G do not pile
/// up. Rows at every decision point, event and the end of the run.
pub fn log_events(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let events = &run.rec.events;
    // Row times: (step, t) of decisions, events and the end, in order.
    let mut at: Vec<(u32, f64)> = run
        .rec
        .decisions
        .iter()
        .map(|d| (d.step, d.t))
        .chain(events.iter().map(|e| (e.step, e.t)))
        .chain([(run.end_step(), run.rec.summary.travel_time_s)])
        .collect();
    at.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    at.dedup_by(|a, b| a.0 == b.0 && (a.1 - b.1).abs() < 1e-9);
    let mut times = Times::stepped();
    let (mut lengths, mut pos, mut colors, mut radii, mut labels) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &(k, t) in &at {
        times.push(k, t);
        let seen = events
            .iter()
            .filter(|e| e.step < k || (e.step == k && e.t <= t + 1e-9));
        let mut n = 0;
        for e in seen {
            pos.push([e.x as f32, e.y as f32]);
            colors.push(Color::from_u32(event_color(e.kind)));
            radii.push(ui(event_radius(e.kind)));
            labels.push(Text::from(if e.step == k {
                event_label(e)
            } else {
                String::new()
            }));
            n += 1;
        }
        lengths.push(n);
    }
    let n = times.len();
    send(
        rec,
        &run.ent("scene/events"),
        &times,
        both(
            Points2D::update_fields()
                .with_positions(pos)
                .with_colors(colors)
                .with_radii(radii)
                .with_labels(labels)
                .columns(lengths.iter().copied()),
            Points2D::update_fields()
                .with_many_draw_order(each(40.0, n))
                .columns_of_unit_batches(),
        ),
    )
}

fn event_color(kind: EventKind) -> u32 {
    match event_level(kind) {
        rerun::TextLogLevel::ERROR => 0xE0201BFF,
        rerun::TextLogLevel::WARN => 0xFF9F1CFF,
        _ => 0x3C78D8FF,
    }
}

fn event_radius(kind: EventKind) -> f32 {
    match kind {
        EventKind::AvoidanceCorrection => 3.0,
        _ => 5.0,
    }
}

/// The label of an event in the scene (empty for frequent ones, or ones always next to a
/// stall: the text log has their details).
fn event_label(e: &EventMsg) -> String {
    match e.kind {
        EventKind::AvoidanceCorrection | EventKind::InfeasiblePlan | EventKind::NoRuleFired => {
            String::new()
        }
        k => event_name(k).to_string(),
    }
}
