//! The shipped knowledge bases, compiled into the binary from `recordings/kb/` (Eq. 20's
//! fitness) and `recordings/kb/travel-time/` (the travel-time fitness), each with its
//! training recording. Where they are found is this one rule: in the binary, whatever the
//! working directory and wherever the build tree went. A retrained knowledge base written
//! over one of them (`navrec train` writes into `recordings/kb/` by default) is shipped by
//! the next build; until then `--kb FILE` or `--kb-dir DIR` uses it.

use std::path::PathBuf;

use crate::control::Approach;

/// One shipped knowledge base: its name (`<approach>-n<N>`), its folder under
/// `recordings/kb/` ("" or "travel-time"), its JSON and its training recording.
pub struct Shipped {
    pub name: &'static str,
    pub folder: &'static str,
    pub json: &'static [u8],
    pub training: &'static [u8],
}

impl Shipped {
    /// The path it was compiled from, relative to the repository (names it in errors).
    pub fn json_path(&self) -> PathBuf {
        self.dir().join(format!("{}.json", self.name))
    }

    /// The path of its training recording, relative to the repository.
    pub fn training_path(&self) -> PathBuf {
        self.dir().join(format!("{}.train.mcap", self.name))
    }

    fn dir(&self) -> PathBuf {
        PathBuf::from("recordings").join("kb").join(self.folder)
    }
}

macro_rules! shipped {
    ($folder:literal, $($name:literal),+ $(,)?) => {
        [$(Shipped {
            name: $name,
            folder: $folder,
            json: include_bytes!(concat!("../../../recordings/kb/", $folder, "/", $name, ".json")),
            training: include_bytes!(concat!(
                "../../../recordings/kb/", $folder, "/", $name, ".train.mcap"
            )),
        }),+]
    };
}

/// The twelve knowledge bases of a folder: each learned approach at N = 4, 8, 12 and 16.
macro_rules! every_case {
    ($folder:literal) => {
        shipped!(
            $folder,
            "nn-flc-n4",
            "nn-flc-n8",
            "nn-flc-n12",
            "nn-flc-n16",
            "ga-flc-n4",
            "ga-flc-n8",
            "ga-flc-n12",
            "ga-flc-n16",
            "ga-anfis-n4",
            "ga-anfis-n8",
            "ga-anfis-n12",
            "ga-anfis-n16",
        )
    };
}

/// The knowledge bases of Eq. 20's fitness, the ones the approaches use by default.
pub static EQ20: [Shipped; 12] = every_case!("");

/// The knowledge bases of the travel-time fitness (`--kb-dir recordings/kb/travel-time`).
pub static TRAVEL_TIME: [Shipped; 12] = every_case!("travel-time");

/// The shipped knowledge base `approach` uses at N = `n` by default, if one is shipped.
pub fn default_for(approach: Approach, n: usize) -> Option<&'static Shipped> {
    let name = format!("{}-n{n}", approach.name());
    EQ20.iter().find(|s| s.name == name)
}

/// Every shipped knowledge base (both fitnesses).
pub fn all() -> impl Iterator<Item = &'static Shipped> {
    EQ20.iter().chain(TRAVEL_TIME.iter())
}
