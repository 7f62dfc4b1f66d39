//! The viewer layout sent with every replay: the 2D scene of each scenario, the output and
//! constraint plots and the event log side by side, on the `step` timeline, side panels
//! collapsed.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView, Tabs,
    TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use super::tree::{ScenarioGroup, Tree};
use super::STEP;

/// Entity of a scenario's line at 1 in the constraint plot.
pub fn limit_entity(scenario: &str) -> String {
    format!("{scenario}/world/constraint_limit")
}

fn under(roots: &[String], rest: &str) -> Vec<String> {
    roots.iter().map(|r| format!("+ {r}/{rest}")).collect()
}

fn series(name: &str, roots: &[String], rests: &[&str]) -> TimeSeriesView {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(rests.iter().flat_map(|rest| under(roots, rest)))
}

/// The scene of one scenario: its world and every run on it.
fn scene(tree: &Tree, g: &ScenarioGroup) -> ContainerLike {
    let mut contents = vec![
        format!("+ {}/world/**", g.path),
        format!("- {}", limit_entity(&g.path)),
    ];
    contents.extend(
        g.runs
            .iter()
            .map(|&i| format!("+ {}/scene/**", tree.roots[i])),
    );
    Spatial2DView::new(format!("Scene {}", g.path.trim_start_matches('/')))
        .with_origin("/")
        .with_contents(contents)
        .into()
}

/// The layout of a replay: one scene per scenario (tabs when there are several), the plots
/// and the event log of every run, one decision tab per run.
pub fn layout(tree: &Tree) -> Blueprint {
    let roots = &tree.roots;
    let scenes: Vec<ContainerLike> = tree.scenarios.iter().map(|g| scene(tree, g)).collect();
    let scene: ContainerLike = match <[ContainerLike; 1]>::try_from(scenes) {
        Ok([one]) => one,
        Err(many) => Tabs::new(many).into(),
    };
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
    let mut constraints = under(roots, "plots/constraints/**");
    constraints.extend(
        tree.scenarios
            .iter()
            .map(|g| format!("+ {}", limit_entity(&g.path))),
    );
    let constraints = TimeSeriesView::new("Constraints: value / limit (1 = at the limit)")
        .with_origin("/")
        .with_contents(constraints);
    Blueprint::new(
        Horizontal::new([
            scene,
            Vertical::new([
                series(
                    "Deviation and correction (deg)",
                    roots,
                    &[
                        "plots/outputs/deviation_deg",
                        "plots/outputs/correction_deg",
                    ],
                )
                .into(),
                series("Acceleration (m/s^2)", roots, &["plots/outputs/accel_mps2"]).into(),
                constraints.into(),
                Tabs::new([
                    series("Inputs", roots, &["plots/inputs/**"]).into(),
                    series("Rule strengths", roots, &["plots/rules/**"]).into(),
                    series("Speed (m/s)", roots, &["plots/robot/**"]).into(),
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
