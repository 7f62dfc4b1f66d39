//! The report's and the sweep's web pages in a real browser: a small experiment (with one
//! unreadable recording beside its runs) and a small sweep with failed points are made with
//! the binary, then `tests/browser_check.py` opens `report.html` and `sweep.html` from
//! file:// in headless Chromium (Debian's, driven by Selenium; tests/setup.sh installs both)
//! and checks what a person would see against the `report.json` and `sweep.json` written
//! beside them: no console errors and nothing fetched, Table 2's cells, the forest plot's
//! marks on the correct side of zero, the paths redrawn for another scenario, the runs'
//! filters, the heatmap's tooltips and links, the brushes.
//!
//! Without Chromium this test fails and says how to install it; set NAVREC_NO_BROWSER=1 to
//! leave it out on a machine that cannot run a browser (it says so).

use crate::common;

use std::path::Path;

use common::{code, navrec, python3, root, stderr};

/// Debian's Chromium and its WebDriver, which the driver script is given by path.
const BROWSER: [&str; 2] = ["/usr/bin/chromium", "/usr/bin/chromedriver"];

/// A small experiment sweep: three seeds and a knowledge-base folder that does not exist,
/// so that half the points fail at run time (the page shows them as failed cells).
const SWEEP: &str = r#"
job = "experiment"
name = "browser"
[base]
approaches = "flc,ga-flc"   # one pair compared: A2 - A4
obstacles = "4"
test = 2
[axes]
seed = [0, 3, 5]
kb-dir = ["recordings/kb", "no/such/kb/folder"]   # ga-flc fails in the second folder
"#;

/// A small experiment: 5 approaches (one learned, one that fails now and then) x N = 4, 8 x
/// 3 scenarios, 30 runs in well under a second.
const EXPERIMENT: &str =
    "experiment -n 4,8 --test 3 --approaches default,flc,ga-flc,potential-field,velocity-obstacle";

/// The experiment above, and a recording that cannot be read beside its runs, reported again
/// so that the page lists it.
fn experiment(dir: &Path) {
    let d = dir.to_str().expect("a UTF-8 temporary path");
    let mut args: Vec<&str> = EXPERIMENT.split_whitespace().collect();
    args.extend(["-o", d]);
    let o = navrec(&args);
    assert_eq!(code(&o), 0, "experiment: {}", stderr(&o));
    std::fs::write(dir.join("broken.mcap"), b"not an MCAP file").expect("write broken.mcap");
    let o = navrec(&["report", d]);
    assert_eq!(code(&o), 0, "report: {}", stderr(&o));
    assert!(
        dir.join("report.html").is_file(),
        "navrec report writes report.html"
    );
}

/// The sweep above, run on this machine (exit 2: some points failed, as planned).
fn sweep(dir: &Path) {
    let file = dir.join("browser.toml");
    std::fs::write(&file, SWEEP).expect("write the sweep file");
    let out = dir.join("sweep");
    let (f, o) = (
        file.to_str().expect("UTF-8 path"),
        out.to_str().expect("UTF-8 path"),
    );
    let run = navrec(&["sweep", "run", f, "-o", o, "-q"]);
    assert_eq!(code(&run), 2, "the sweep's failed points: {}", stderr(&run));
    assert!(
        out.join("report/sweep.html").is_file(),
        "sweep run writes sweep.html"
    );
}

#[test]
fn the_pages_show_what_their_reports_say_in_a_real_browser() {
    if std::env::var_os("NAVREC_NO_BROWSER").is_some() {
        eprintln!(
            "NAVREC_NO_BROWSER is set: the browser test of report.html and sweep.html is LEFT OUT"
        );
        return;
    }
    for b in BROWSER {
        assert!(
            Path::new(b).is_file(),
            "{b} is missing: run tests/setup.sh (it installs Debian's chromium and chromium-driver), or set NAVREC_NO_BROWSER=1 to leave this test out"
        );
    }
    let t = common::tmpdir();
    let exp = t.path().join("experiment");
    experiment(&exp);
    sweep(t.path());
    let script = root().join("tests/browser_check.py");
    let script = script.to_str().expect("UTF-8 path");
    let page = exp.join("report.html");
    let out = python3(
        &[script, "report", page.to_str().expect("UTF-8 path")],
        &root(),
    );
    eprintln!("{out}");
    assert!(out.contains("all checks passed"), "{out}");
    let page = t.path().join("sweep/report/sweep.html");
    let out = python3(
        &[script, "sweep", page.to_str().expect("UTF-8 path")],
        &root(),
    );
    eprintln!("{out}");
    assert!(out.contains("all checks passed"), "{out}");
}
