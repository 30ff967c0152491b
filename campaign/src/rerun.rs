//! One run again, alone, with its full trajectory: what `attitude campaign rerun
//! DIR --run K` writes as CSV and a figure. Run k draws from (seed, k) alone, so it
//! is the run the campaign recorded, bit for bit.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use attitude::scenario::{Trajectory, columns};

use crate::engine::{BASE_DIR, SPEC_COPY};
use crate::run::{Observer, RunError, execute};
use crate::spec::{Campaign, SpecError};

/// The campaign whose results are in `dir` (its spec copy, relative paths from
/// where the spec was).
pub fn campaign_in(dir: &Path) -> Result<Campaign, SpecError> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).map_err(|source| SpecError::Io {
            path: path.display().to_string(),
            source,
        })
    };
    let text = read(SPEC_COPY)?;
    let base = read(BASE_DIR)?;
    Campaign::from_toml(&text, Path::new(base.trim_end()))
}

/// Every communication point as a row: time, the inputs, the states, the outputs.
struct Rows(Vec<Vec<f64>>);

impl Observer for Rows {
    fn observe(&mut self, _k: u64, time: f64, measured: &[f64], inputs: &[f64]) {
        let mut row = Vec::with_capacity(1 + inputs.len() + measured.len());
        row.push(time);
        row.extend_from_slice(inputs);
        row.extend_from_slice(measured);
        self.0.push(row);
    }
}

/// Run `k` of `c` with every variable at every communication point, and the
/// sentence of its failure if it failed (the trajectory then ends there).
pub fn rerun(c: &Campaign, k: u64) -> Result<(Trajectory, Option<String>), RunError> {
    if k >= c.runs {
        return Err(RunError::Setup(format!(
            "the campaign has runs 0 to {}, not {k}",
            c.runs - 1
        )));
    }
    let mut c = c.clone();
    c.plan.evaluate_outputs = true;
    let mut rows = Rows(Vec::with_capacity(c.steps() as usize + 1));
    let outcome = execute(&c, k, &mut rows, &AtomicBool::new(false))?;
    let columns = columns(c.scenario.model.description);
    Ok((Trajectory { columns, rows: rows.0 }, outcome.failure))
}
