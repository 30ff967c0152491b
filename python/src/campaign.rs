//! Campaigns from Python (`attitude.campaign`): the local engine on every core, and
//! the three parts a Dask campaign is made of: a driver that owns the output
//! directory and its journal ([`CampaignDriver`]), the chunk a worker runs
//! ([`campaign_run_chunk`], the GIL released) and the outputs written from the
//! journal. Both paths write what `attitude campaign` writes, byte for byte: the same
//! crate does the work.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use attitude_campaign::engine::{CampaignError, pending, prepare_dir, run_chunk, run_local};
use attitude_campaign::journal::{Journal, read_frames, read_journal};
use attitude_campaign::outputs::write_outputs;
use attitude_campaign::record::RunRecord;
use attitude_campaign::rerun::{campaign_in, rerun};
use attitude_campaign::summary::{passes, reason};
use attitude_campaign::{Campaign, SpecError};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::run::{RunData, run_data};

/// The exception for a campaign that cannot be read, its sentence after `context`
/// (the file's name, as the command line says it).
fn spec_error(e: SpecError, context: &str) -> PyErr {
    let message = format!("{context}{e}");
    match e {
        SpecError::Io { ref source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        SpecError::Io { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// The exception for a campaign that cannot run or write its outputs.
fn campaign_error(e: CampaignError) -> PyErr {
    match e {
        CampaignError::Io(_) | CampaignError::Outputs(_) => PyOSError::new_err(e.to_string()),
        CampaignError::OtherCampaign(_) | CampaignError::Run(_) => PyValueError::new_err(e.to_string()),
    }
}

/// The campaign of `spec`: a file's path (`is_path`), else its TOML text with
/// relative paths taken from `base_dir`.
fn load(spec: &str, is_path: bool, base_dir: &str) -> PyResult<Campaign> {
    if is_path {
        Campaign::load(Path::new(spec)).map_err(|e| spec_error(e, &format!("{spec}: ")))
    } else {
        Campaign::from_toml(spec, Path::new(base_dir)).map_err(|e| spec_error(e, ""))
    }
}

/// Runs campaign `spec` into `out` on `threads` threads (0: every core), the GIL
/// released; Ctrl-C (a pending KeyboardInterrupt) stops it with what finished
/// written. Returns the summary's text and whether it was stopped early.
#[pyfunction]
#[pyo3(signature = (spec, is_path, base_dir, out, threads=0, resume=false))]
pub fn campaign_run_local(
    py: Python<'_>,
    spec: &str,
    is_path: bool,
    base_dir: &str,
    out: &str,
    threads: usize,
    resume: bool,
) -> PyResult<(String, bool)> {
    let campaign = load(spec, is_path, base_dir)?;
    let stop = AtomicBool::new(false);
    let mut interrupted = None;
    let report = py.detach(|| {
        let mut look = |_: &attitude_campaign::engine::Progress| {
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                stop.store(true, Ordering::Relaxed);
                interrupted.get_or_insert(e);
            }
        };
        run_local(&campaign, Path::new(out), threads, resume, &stop, &mut look)
    });
    let report = report.map_err(campaign_error)?;
    if let Some(e) = interrupted {
        return Err(e);
    }
    Ok((report.summary.text(), report.stopped))
}

/// Runs the runs `runs` of the campaign `spec_text` (relative paths from
/// `base_dir`) on this thread, the GIL released, and returns their records'
/// frames: what a Dask worker does with its chunk.
#[pyfunction]
pub fn campaign_run_chunk<'py>(
    py: Python<'py>,
    spec_text: &str,
    base_dir: &str,
    runs: Vec<u64>,
) -> PyResult<Bound<'py, PyBytes>> {
    let campaign = Campaign::from_toml(spec_text, Path::new(base_dir)).map_err(|e| spec_error(e, ""))?;
    let frames = py
        .detach(|| run_chunk(&campaign, runs))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(PyBytes::new(py, &frames))
}

/// A campaign's output directory and its journal, where a Dask campaign's driver
/// gathers the chunks its workers return.
#[pyclass(module = "attitude._native", frozen)]
pub struct CampaignDriver {
    campaign: Campaign,
    dir: PathBuf,
    journal: Mutex<Journal>,
    pending: Vec<u64>,
    /// The directory's lock, held while the driver lives.
    _lock: attitude_campaign::out_dir::DirLock,
}

#[pymethods]
impl CampaignDriver {
    /// Opens `out` for campaign `spec` (see `campaign_run_local`), a new directory
    /// or (`resume`) one holding this campaign's journal.
    #[new]
    #[pyo3(signature = (spec, is_path, base_dir, out, resume=false))]
    fn new(spec: &str, is_path: bool, base_dir: &str, out: &str, resume: bool) -> PyResult<CampaignDriver> {
        let campaign = load(spec, is_path, base_dir)?;
        let dir = PathBuf::from(out);
        let lock = prepare_dir(&campaign, &dir, resume).map_err(campaign_error)?;
        // Written where the lock is: the directory without links.
        let dir = lock.path().to_path_buf();
        let (journal, done) = Journal::open(&dir, resume)
            .map_err(|e| PyOSError::new_err(format!("cannot write the journal in {out}: {e}")))?;
        let pending = pending(&campaign, &done);
        Ok(CampaignDriver {
            campaign,
            dir,
            journal: Mutex::new(journal),
            pending,
            _lock: lock,
        })
    }

    /// The campaign's TOML text, as a worker reads it.
    #[getter]
    fn spec_text(&self) -> &str {
        &self.campaign.text
    }

    /// The directory the spec's relative paths are taken from.
    #[getter]
    fn base_dir(&self) -> String {
        std::path::absolute(&self.campaign.base_dir)
            .unwrap_or_else(|_| self.campaign.base_dir.clone())
            .to_string_lossy()
            .into_owned()
    }

    /// The campaign's number of runs.
    #[getter]
    fn runs(&self) -> u64 {
        self.campaign.runs
    }

    /// The runs the journal lacked when the directory was opened, in order.
    #[getter]
    fn pending(&self) -> Vec<u64> {
        self.pending.clone()
    }

    /// Appends a chunk's frames (from `campaign_run_chunk`) to the journal and
    /// writes it to disk; returns the records' run indices and how many failed.
    fn append(&self, frames: &[u8]) -> PyResult<(Vec<u64>, u64)> {
        let (records, valid) = read_frames(frames);
        if valid != frames.len() {
            return Err(PyValueError::new_err(format!(
                "a chunk's frames are torn after {} of {} bytes",
                valid,
                frames.len()
            )));
        }
        let mut journal = self.journal.lock().unwrap_or_else(|p| p.into_inner());
        let io =
            |e: std::io::Error| PyOSError::new_err(format!("cannot write the journal in {}: {e}", self.dir.display()));
        journal.append_frames(frames).map_err(io)?;
        journal.flush().map_err(io)?;
        let failed = records.iter().filter(|r| r.failure.is_some()).count() as u64;
        Ok((records.iter().map(|r| r.run).collect(), failed))
    }

    /// Writes runs.parquet, summary.json and the figures from the journal (the GIL
    /// released); returns the summary's text and whether runs are missing.
    fn finish(&self, py: Python<'_>) -> PyResult<(String, bool)> {
        let io =
            |e: std::io::Error| PyOSError::new_err(format!("cannot write the journal in {}: {e}", self.dir.display()));
        self.journal
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .flush()
            .map_err(io)?;
        let summary = py
            .detach(|| write_outputs(&self.campaign, &self.dir))
            .map_err(|e| PyOSError::new_err(e.to_string()))?;
        Ok((summary.text(), summary.runs_done < summary.runs))
    }
}

/// The campaign whose results are in `dir`, and its journal's records by run index
/// (each run once).
fn recorded(dir: &str) -> PyResult<(Campaign, Vec<RunRecord>)> {
    let campaign = campaign_in(Path::new(dir)).map_err(|e| spec_error(e, &format!("{dir}: ")))?;
    let mut records = read_journal(Path::new(dir))
        .map_err(|e| PyOSError::new_err(format!("cannot read the journal in {dir}: {e}")))?;
    records.sort_by_key(|r| r.run);
    records.dedup_by_key(|r| r.run);
    Ok((campaign, records))
}

/// The runs recorded in the campaign directory `dir`, in run order: `(run, pass,
/// reason)` as runs.parquet has them (the reason empty for a run that passes).
#[pyfunction]
pub fn campaign_records(dir: &str) -> PyResult<Vec<(u64, bool, String)>> {
    let (campaign, records) = recorded(dir)?;
    Ok(records
        .iter()
        .map(|r| (r.run, passes(&campaign, r), reason(&campaign, r)))
        .collect())
}

/// The parameter values run `record` flew with: the campaign's nominal ones with
/// the dispersed values that name a plant parameter over them.
fn run_parameters(c: &Campaign, record: Option<&RunRecord>) -> Vec<f64> {
    let mut parameters = c.scenario.parameters.clone();
    let Some(record) = record else {
        return parameters;
    };
    for (name, value) in c.plan.columns.iter().zip(&record.values) {
        if let Some(i) = c
            .scenario
            .model
            .description
            .parameters
            .iter()
            .position(|v| v.name == name)
        {
            parameters[i] = *value;
        }
    }
    parameters
}

/// The runs `runs` of the campaign in directory `dir` flown again (the GIL
/// released), each with every variable at every communication point, as
/// `attitude campaign rerun DIR --run K` writes it: for each, its `RunData` and
/// why it failed to run (None when it integrated to the end).
#[pyfunction]
pub fn campaign_rerun(py: Python<'_>, dir: &str, runs: Vec<u64>) -> PyResult<Vec<(RunData, Option<String>)>> {
    let (campaign, records) = recorded(dir)?;
    let flown = py
        .detach(|| runs.iter().map(|&k| rerun(&campaign, k)).collect::<Result<Vec<_>, _>>())
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    runs.iter()
        .zip(flown)
        .map(|(&k, (trajectory, failure))| {
            let record = records.binary_search_by_key(&k, |r| r.run).ok().map(|i| &records[i]);
            let flat = trajectory.rows.concat();
            let data = run_data(
                py,
                &campaign.scenario,
                &trajectory.columns,
                flat,
                &run_parameters(&campaign, record),
            )?;
            Ok((data, failure))
        })
        .collect()
}
