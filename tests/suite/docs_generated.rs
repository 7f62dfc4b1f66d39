//! The generated pages carry only what their generators compute: each page is rebuilt from
//! its committed data by its generator and compared with the committed page, so a page that
//! drifts from its data (or data edited without its page) fails here.

use std::path::Path;
use std::process::Command;

fn check(script: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = Command::new("python3")
        .arg(root.join(script))
        .arg("check")
        .current_dir(root)
        .output()
        .expect("python3 runs (the README's test command needs Python 3)");
    assert!(
        o.status.success(),
        "{script} check: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn fidelity_page_is_its_data() {
    check("docs/fidelity_tables.py");
}

#[test]
fn calibration_page_is_its_data() {
    check("docs/calibration.py");
}
