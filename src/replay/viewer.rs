//! Finding the Rerun viewer to spawn and checking its version: viewer and SDK must share the
//! minor version, so a missing or mismatched `rerun` is a clear error that names the
//! version to install, before anything is spawned.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::{ReplayError, RERUN_VERSION};

/// The `rerun` viewer executable on PATH, if any.
pub fn viewer_on_path() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(format!("rerun{}", std::env::consts::EXE_SUFFIX)))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata()
            .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
            .unwrap_or(false)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// The first `x.y.z` version in the output of `rerun --version` (`rerun-cli 0.36.3 [rustc
/// ...]`), as `(major, minor, patch text)`.
pub fn parse_version(text: &str) -> Option<(u64, u64, String)> {
    text.split_whitespace().find_map(|word| {
        let mut parts = word.splitn(3, '.');
        let major = parts.next()?.parse().ok()?;
        let minor = parts.next()?.parse().ok()?;
        let patch = parts.next()?;
        patch
            .starts_with(|c: char| c.is_ascii_digit())
            .then(|| (major, minor, word.to_string()))
    })
}

/// The viewer on PATH if it is of this navrec's Rerun minor version; otherwise the error
/// a user sees (no viewer, a viewer that does not run, or another version).
pub fn check_viewer() -> Result<PathBuf, ReplayError> {
    let exe = viewer_on_path().ok_or(ReplayError::NoViewer)?;
    let unusable = |detail: String| ReplayError::ViewerUnusable {
        path: exe.clone(),
        detail,
    };
    let out = Command::new(&exe)
        .arg("--version")
        .output()
        .map_err(|e| unusable(e.to_string()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(unusable(format!(
            "{}: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let found = parse_version(&text).ok_or_else(|| {
        unusable(format!(
            "no version in its output '{}'",
            text.trim().chars().take(80).collect::<String>()
        ))
    })?;
    let want = parse_version(RERUN_VERSION);
    match want {
        Some((major, minor, _)) if (major, minor) == (found.0, found.1) => Ok(exe),
        _ => Err(ReplayError::ViewerVersion {
            path: exe,
            found: found.2,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_are_read_from_the_viewer_banner() {
        assert_eq!(
            parse_version("rerun-cli 0.36.3 [rustc 1.90.0] x86_64-unknown-linux-gnu"),
            Some((0, 36, "0.36.3".into()))
        );
        assert_eq!(
            parse_version("rerun-cli 0.21.0-alpha.1"),
            Some((0, 21, "0.21.0-alpha.1".into()))
        );
        assert_eq!(parse_version("rerun 1.2"), None);
        assert_eq!(parse_version("no version here"), None);
    }
}
