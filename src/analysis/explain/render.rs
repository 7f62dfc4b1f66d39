//! The text of `navrec explain`: the header, every step's account, the outcome.

use super::types::Explanation;

/// The explanation as text (`only`: the step that was asked for).
pub fn render(e: &Explanation) -> String {
    let mut t = format!(
        "{}: {} N={} seed {}\n",
        e.file,
        e.approach,
        e.obstacles,
        e.seed
            .map(|s| s.to_string())
            .unwrap_or_else(|| "custom".into())
    );
    for s in &e.steps {
        for l in &s.text {
            t += l;
            t += "\n";
        }
    }
    t += "outcome:\n";
    for l in &e.outcome.text {
        t += "  ";
        t += l;
        t += "\n";
    }
    t
}
