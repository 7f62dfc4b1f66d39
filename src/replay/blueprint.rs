//! The viewer layout sent with every replay: the 2D scene, the output and constraint plots
//! and the event log side by side, on the `step` timeline, side panels collapsed.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView, Tabs,
    TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use super::STEP;

fn under(roots: &[String], rest: &str) -> Vec<String> {
    roots.iter().map(|r| format!("+ {r}/{rest}")).collect()
}

fn series(name: &str, roots: &[String], rests: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(rests.iter().flat_map(|rest| under(roots, rest)))
        .into()
}

/// The layout for recordings under `roots` (each like `/flc`).
pub fn layout(roots: &[String]) -> Blueprint {
    let scene = Spatial2DView::new("Scene")
        .with_origin("/")
        .with_contents(under(roots, "scene/**"));
    let events = TextLogView::new("Events")
        .with_origin("/")
        .with_contents(under(roots, "events"));
    // A text document view shows one document: one tab per recording.
    let decisions: Vec<ContainerLike> = roots
        .iter()
        .map(|r| {
            TextDocumentView::new(format!("Decision {}", r.trim_start_matches('/')))
                .with_origin(r.as_str())
                .with_contents([format!("+ {r}/decision")])
                .into()
        })
        .collect();
    Blueprint::new(
        Horizontal::new([
            scene.into(),
            Vertical::new([
                series(
                    "Deviation and correction (deg)",
                    roots,
                    &[
                        "plots/outputs/deviation_deg",
                        "plots/outputs/correction_deg",
                    ],
                ),
                series("Acceleration (m/s^2)", roots, &["plots/outputs/accel_mps2"]),
                series(
                    "Constraints: value vs limit",
                    roots,
                    &["plots/constraints/**"],
                ),
                Tabs::new([
                    series("Inputs", roots, &["plots/inputs/**"]),
                    series("Rule strengths", roots, &["plots/rules/**"]),
                    series("Speed (m/s)", roots, &["plots/robot/**"]),
                ])
                .into(),
            ])
            .into(),
            Vertical::new([events.into(), Tabs::new(decisions).into()]).into(),
        ])
        .with_column_shares([2.2, 1.6, 1.4]),
    )
    .with_time_panel(TimePanel::new().with_timeline(STEP))
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}
