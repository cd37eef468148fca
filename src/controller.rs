//! Controller files: a genome saved as JSON with its topology and where it came from.

use crate::evolve::InstanceFitness;
use crate::files::{FileError, read_text, write_atomic};
use crate::network::Genome;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of every controller file.
pub const FORMAT: &str = "islands-controller";
/// The version of the file format this build writes. (2: a position's fitness is an
/// [`InstanceFitness`], under `per_instance`.)
pub const VERSION: u32 = 2;
/// The versions this build reads: version 1's names are read as version 2's.
pub const READS: std::ops::RangeInclusive<u32> = 1..=VERSION;

/// A saved controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`] when written; any of [`READS`] when read.
    pub version: u32,
    /// Where the controller came from.
    pub origin: Origin,
    /// The genome, with its topology.
    pub genome: Genome,
}

/// Where a controller came from, and what it achieved there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// What made it: `evolve`, or an experiment's name and run.
    pub source: String,
    /// The seed of the run that made it.
    pub seed: u64,
    /// The starting positions it was evolved on.
    pub positions: Vec<usize>,
    /// Births of the run when it was saved.
    pub births: u64,
    /// Its fitness over those positions, a mean over its trials.
    pub fitness: f64,
    /// Its fitness on each position (`per_position` before version 2).
    #[serde(alias = "per_position")]
    pub per_instance: Vec<InstanceFitness>,
}

/// A controller file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ControllerFileError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{path}: not a controller file: {message}")]
    Malformed { path: String, message: String },
}

impl ControllerFile {
    pub fn new(origin: Origin, genome: Genome) -> Self {
        ControllerFile {
            format: FORMAT.to_owned(),
            version: VERSION,
            origin,
            genome,
        }
    }

    /// Parse a controller file's text; `path` names it in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self, ControllerFileError> {
        let malformed = |message: String| ControllerFileError::Malformed {
            path: path.display().to_string(),
            message,
        };
        let file: ControllerFile =
            serde_json::from_str(text).map_err(|e| malformed(e.to_string()))?;
        if file.format != FORMAT {
            return Err(malformed(format!(
                "format = {:?}: must be {FORMAT:?}",
                file.format
            )));
        }
        if !READS.contains(&file.version) {
            return Err(malformed(format!(
                "version = {}: this build reads versions {} to {}",
                file.version,
                READS.start(),
                READS.end()
            )));
        }
        Ok(file)
    }

    pub fn load(path: &Path) -> Result<Self, ControllerFileError> {
        Self::parse(path, &read_text(path)?)
    }

    /// The file as pretty JSON.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a controller always serialises");
        s.push('\n');
        s
    }

    /// Save atomically.
    pub fn save(&self, path: &Path) -> Result<(), FileError> {
        write_atomic(path, self.to_json().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{Gene, Topology};

    fn sample() -> ControllerFile {
        let t = Topology::default();
        let genes = (0..t.gene_count())
            .map(|g| Gene {
                present: g % 3 != 0,
                weight: g as f64 / 100.0 - 0.4,
            })
            .collect();
        let origin = Origin {
            source: "evolve".into(),
            seed: 7,
            positions: vec![5],
            births: 12,
            fitness: 251.5,
            per_instance: vec![InstanceFitness {
                instance: 5,
                fitness: 251.5,
                trials: 10,
            }],
        };
        ControllerFile::new(origin, Genome::new(t, genes).unwrap())
    }

    #[test]
    fn a_file_round_trips_through_disk() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.json");
        let f = sample();
        f.save(&p).unwrap();
        assert_eq!(ControllerFile::load(&p).unwrap(), f);
    }

    #[test]
    fn a_version_1_file_reads_as_the_same_controller() {
        // Version 1 named a position's fitness `per_position`, with `position` fields.
        let current = sample().to_json();
        assert!(current.contains("\"per_instance\"") && current.contains("\"instance\": 5"));
        let old = current
            .replace("\"version\": 2", "\"version\": 1")
            .replace("\"per_instance\"", "\"per_position\"")
            .replace("\"instance\": 5", "\"position\": 5");
        let read = ControllerFile::parse(Path::new("old.json"), &old).unwrap();
        assert_eq!(read.version, 1);
        assert_eq!(read.origin, sample().origin);
        assert_eq!(read.genome, sample().genome);
        // The bench's evolved controller is a version 1 file.
        let bench = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/fixtures/evolved.json");
        let file = ControllerFile::load(Path::new(bench)).unwrap();
        assert_eq!((file.version, file.origin.per_instance.len()), (1, 9));
    }

    #[test]
    fn malformed_or_mismatched_files_are_refused_by_name() {
        let p = Path::new("c.json");
        let good = sample().to_json();
        let cases = [
            (good[..good.len() / 2].to_owned(), "EOF"),
            (good.replace("islands-controller", "something"), "format"),
            (
                good.replace("\"version\": 2", "\"version\": 9"),
                "version = 9",
            ),
            (good.replace("\"hidden\": 4", "\"hidden\": 3"), "genes"),
            (good.replace("\"seed\"", "\"sed\""), "unknown field"),
            (
                good.replace("\"version\": 2", "\"version\": 0"),
                "version = 0",
            ),
        ];
        for (text, want) in cases {
            let e = ControllerFile::parse(p, &text).unwrap_err().to_string();
            assert!(e.starts_with("c.json: not a controller file"), "{e}");
            assert!(e.contains(want), "{e} should mention {want}");
        }
    }
}
