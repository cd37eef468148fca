//! Controller files: a genome saved as JSON with its topology and where it came from.

use crate::files::{FileError, read_text, write_atomic};
use crate::network::Genome;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of every controller file.
pub const FORMAT: &str = "islands-controller";
/// The version of the file format this build writes and reads.
pub const VERSION: u32 = 1;

/// A saved controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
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
    /// Its fitness on each position: (position, mean, trials).
    pub per_position: Vec<PositionFitness>,
}

/// A controller's fitness on one starting position.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionFitness {
    pub position: usize,
    pub fitness: f64,
    pub trials: u32,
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
        if file.version != VERSION {
            return Err(malformed(format!(
                "version = {}: this build reads version {VERSION}",
                file.version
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
            per_position: vec![PositionFitness {
                position: 5,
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
    fn malformed_or_mismatched_files_are_refused_by_name() {
        let p = Path::new("c.json");
        let good = sample().to_json();
        let cases = [
            (good[..good.len() / 2].to_owned(), "EOF"),
            (good.replace("islands-controller", "something"), "format"),
            (
                good.replace("\"version\": 1", "\"version\": 9"),
                "version = 9",
            ),
            (good.replace("\"hidden\": 4", "\"hidden\": 3"), "genes"),
            (good.replace("\"seed\"", "\"sed\""), "unknown field"),
        ];
        for (text, want) in cases {
            let e = ControllerFile::parse(p, &text).unwrap_err().to_string();
            assert!(e.starts_with("c.json: not a controller file"), "{e}");
            assert!(e.contains(want), "{e} should mention {want}");
        }
    }
}
