//! Reports: Table 1 from the records (Markdown, CSV), and figures (SVG) drawn from traces
//! and fitness histories.

pub(crate) mod chart;
pub mod figures;
#[cfg(feature = "render")]
pub mod frame;
pub mod table;
pub mod trajectories;

use crate::experiment::read_results;
use crate::experiment::runner::EXPERIMENT_COPY;
use crate::files::{lock_dir, write_atomic};
use std::path::{Path, PathBuf};
pub use table::ReportError;

/// What [`write_report`] wrote.
#[derive(Clone, Debug)]
pub struct Report {
    /// The whole report in Markdown, as `table.md` holds it.
    pub markdown: String,
    /// Every file written, in order.
    pub written: Vec<PathBuf>,
}

/// Report the results directory `dir`, holding its lock: read every record (a corrupt
/// record or a damaged companion file is an error naming it), make the tables and the
/// figures, and only then write them beside the results, each atomically. A bad input
/// leaves the files there as they were; a failed write (a full disk) leaves each file
/// whole, the old one or the new.
pub fn write_report(dir: &Path) -> Result<Report, ReportError> {
    // What is no results directory is refused by name, and gets no lock file.
    if !dir.join(EXPERIMENT_COPY).is_file() {
        read_results(dir)?;
    }
    let _lock = lock_dir(dir)?;
    let results = read_results(dir)?;
    let mut outputs = table::tables(dir, &results)?;
    outputs.extend(figures::figures(dir, &results)?);
    let mut written = Vec::new();
    for (name, text) in &outputs {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    let markdown = outputs.swap_remove(0).1;
    Ok(Report { markdown, written })
}

/// Text made safe inside SVG (XML) markup.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
