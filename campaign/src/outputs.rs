//! What a campaign writes from its journal: runs.parquet, summary.json and the
//! figures, all functions of the records sorted by run, so the same whichever
//! engine, thread or worker produced them.

use std::path::Path;

use crate::journal::read_journal;
use crate::parquet_out::write_runs;
use crate::record::RunRecord;
use crate::spec::Campaign;
use crate::summary::{Summary, summarize};

/// The outputs' file names in a campaign's directory.
pub const RUNS: &str = "runs.parquet";
/// The summary's file name.
pub const SUMMARY: &str = "summary.json";
/// The figures' folder.
pub const FIGURES: &str = "figures";

/// Why the outputs could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct OutputError(pub String);

/// The journal's records, sorted by run, each run once (a run a worker did twice,
/// its chunk given again after the worker was lost, gave the same record).
pub fn sorted_records(c: &Campaign, dir: &Path) -> Result<Vec<RunRecord>, OutputError> {
    let mut records =
        read_journal(dir).map_err(|e| OutputError(format!("cannot read the journal in {}: {e}", dir.display())))?;
    records.retain(|r| r.run < c.runs);
    records.sort_by_key(|r| r.run);
    records.dedup_by_key(|r| r.run);
    for r in &records {
        if r.values.len() != c.plan.columns.len() || r.metrics.len() != c.metrics.len() {
            return Err(OutputError(format!(
                "run {} in the journal of {} was recorded by another campaign",
                r.run,
                dir.display()
            )));
        }
    }
    Ok(records)
}

/// Writes runs.parquet, summary.json and the figures of `dir`'s journal.
pub fn write_outputs(c: &Campaign, dir: &Path) -> Result<Summary, OutputError> {
    let records = sorted_records(c, dir)?;
    write_runs(c, &records, &dir.join(RUNS)).map_err(OutputError)?;
    let summary = summarize(c, &records);
    let json = serde_json::to_string_pretty(&summary).map_err(|e| OutputError(e.to_string()))?;
    std::fs::write(dir.join(SUMMARY), json + "\n")
        .map_err(|e| OutputError(format!("cannot write the summary: {e}")))?;
    crate::figures::draw_all(c, &records, &summary, &dir.join(FIGURES)).map_err(OutputError)?;
    Ok(summary)
}
