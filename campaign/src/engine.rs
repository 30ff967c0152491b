//! The local engine: every run of a campaign on every core of this machine, in
//! process, each finished run appended to the journal as it comes, the outputs
//! written from the journal at the end (or when stopped).
//!
//! Workers take run indices one at a time from a shared counter, so the load stays
//! balanced whatever the runs cost; a run's result depends on (seed, k) alone, and
//! the outputs are sorted by run, so they are the same bytes whatever the number
//! of threads and whichever finished first.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::journal::Journal;
use crate::observe::{envelope_steps, run_record};
use crate::out_dir::{self, DirLock};
use crate::outputs::{OutputError, write_outputs};
use crate::record::RunRecord;
use crate::run::RunError;
use crate::spec::Campaign;
use crate::summary::Summary;

/// The spec's copy in a campaign's output directory.
pub const SPEC_COPY: &str = "spec.toml";
/// Where the spec's relative paths were taken from, beside the copy.
pub const BASE_DIR: &str = "base_dir.txt";

/// How far a campaign has come.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Runs finished (this session and before it, on `--resume`).
    pub done: u64,
    /// Runs of the campaign.
    pub total: u64,
    /// Runs finished that failed to start or integrate.
    pub failed: u64,
    /// Runs finished in this session.
    pub done_now: u64,
    /// Time since this session started.
    pub elapsed: Duration,
}

/// Why a campaign could not run or write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The output directory or the journal cannot be written.
    #[error("{0}")]
    Io(String),
    /// The directory holds another campaign's results.
    #[error("{0}")]
    OtherCampaign(String),
    /// A run found the campaign itself wrong (a dispersion that never reached its
    /// model); what finished before is written.
    #[error("{0}")]
    Run(#[from] RunError),
    /// The outputs could not be written.
    #[error("{0}")]
    Outputs(#[from] OutputError),
}

/// How a campaign ended.
#[derive(Debug, Clone)]
pub struct Report {
    /// The summary written.
    pub summary: Summary,
    /// Whether it was stopped before every run finished.
    pub stopped: bool,
}

/// Creates `dir` and keeps the spec beside the results, or (`resume`) checks that
/// `dir` holds this campaign; returns its lock, to be held while the campaign writes
/// there. A `dir` that holds another campaign is refused either way: starting there
/// would replace its results. So is one another campaign is writing in now, one of
/// another user or that anyone may write in, and one that is no campaign's folder
/// but holds files of a campaign's names. This campaign's own results may be written
/// again (the same spec writes the same bytes).
pub fn prepare_dir(c: &Campaign, dir: &Path, resume: bool) -> Result<DirLock, CampaignError> {
    let io = |e: std::io::Error| CampaignError::Io(format!("cannot write {}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(io)?;
    let lock = out_dir::lock(out_dir::private_dir(dir)?)?;
    // From here on the directory without links, where everything is written.
    let dir = lock.path();
    out_dir::check_nothing_replaced(dir)?;
    let copy = dir.join(SPEC_COPY);
    if !resume && std::fs::read_to_string(&copy).is_ok_and(|before| before != c.text) {
        return Err(CampaignError::OtherCampaign(format!(
            "{} holds another campaign (its {SPEC_COPY} differs from this spec): choose another --out, or remove it to start again",
            dir.display()
        )));
    }
    if resume {
        let before = std::fs::read_to_string(&copy)
            .map_err(|e| CampaignError::OtherCampaign(format!("{} holds no campaign to resume: {e}", dir.display())))?;
        if before != c.text {
            return Err(CampaignError::OtherCampaign(format!(
                "{} holds another campaign (its {SPEC_COPY} differs from this spec)",
                dir.display()
            )));
        }
        return Ok(lock);
    }
    std::fs::write(&copy, &c.text).map_err(io)?;
    let base = std::path::absolute(&c.base_dir).unwrap_or_else(|_| c.base_dir.clone());
    std::fs::write(dir.join(BASE_DIR), base.to_string_lossy().as_bytes()).map_err(io)?;
    Ok(lock)
}

/// The runs a journal's records leave to do, in order.
pub fn pending(c: &Campaign, done: &[RunRecord]) -> Vec<u64> {
    let mut finished = vec![false; c.runs as usize];
    for r in done {
        if let Some(slot) = finished.get_mut(r.run as usize) {
            *slot = true;
        }
    }
    (0..c.runs).filter(|k| !finished[*k as usize]).collect()
}

/// Runs campaign `c` into `dir` on `threads` threads (0: one per core), going on
/// from its journal when `resume`; stops taking runs once `stop` is raised, and
/// writes the outputs of what finished. `progress` is called after runs finish, at
/// most ten times a second.
pub fn run_local(
    c: &Campaign,
    dir: &Path,
    threads: usize,
    resume: bool,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Report, CampaignError> {
    let lock = prepare_dir(c, dir, resume)?;
    let dir = lock.path();
    let io = |e: std::io::Error| CampaignError::Io(format!("cannot write the journal in {}: {e}", dir.display()));
    let (mut journal, done) = Journal::open(dir, resume).map_err(io)?;
    let todo = pending(c, &done);
    let mut state = Progress {
        done: done.len() as u64,
        total: c.runs,
        failed: done.iter().filter(|r| r.failure.is_some()).count() as u64,
        done_now: 0,
        elapsed: Duration::ZERO,
    };
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .min(todo.len().max(1));
    let steps = envelope_steps(c);
    let cursor = AtomicUsize::new(0);
    let started = Instant::now();
    let mut error = None;
    std::thread::scope(|scope| -> Result<(), CampaignError> {
        let (send, receive) = mpsc::sync_channel::<Result<RunRecord, RunError>>(4 * threads);
        for _ in 0..threads {
            let send = send.clone();
            let (todo, cursor, steps) = (&todo, &cursor, &steps);
            scope.spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    let Some(&k) = todo.get(cursor.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    if send.send(run_record(c, k, steps, stop)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(send);
        let mut last_report = Instant::now();
        let mut last_flush = Instant::now();
        for result in receive {
            match result {
                Ok(record) => {
                    journal.append(&record).map_err(io)?;
                    state.done += 1;
                    state.done_now += 1;
                    state.failed += u64::from(record.failure.is_some());
                }
                Err(RunError::Stopped) => {}
                Err(e) => {
                    // The campaign is wrong: stop the others, keep what finished.
                    stop.store(true, Ordering::Relaxed);
                    error.get_or_insert(e);
                }
            }
            if last_flush.elapsed() > Duration::from_millis(500) {
                journal.flush().map_err(io)?;
                last_flush = Instant::now();
            }
            if last_report.elapsed() > Duration::from_millis(100) {
                state.elapsed = started.elapsed();
                progress(&state);
                last_report = Instant::now();
            }
        }
        Ok(())
    })?;
    journal.flush().map_err(io)?;
    state.elapsed = started.elapsed();
    progress(&state);
    let summary = write_outputs(c, dir)?;
    if let Some(e) = error {
        return Err(CampaignError::Run(e));
    }
    Ok(Report {
        stopped: state.done < state.total,
        summary,
    })
}

/// Runs `runs` of campaign `c` on one thread and returns their records' frames, as
/// the journal holds them: what a Dask worker does with its chunk (a range of run
/// indices, or on `--resume` the indices its journal lacks).
pub fn run_chunk(c: &Campaign, runs: impl IntoIterator<Item = u64>) -> Result<Vec<u8>, RunError> {
    let steps = envelope_steps(c);
    let stop = AtomicBool::new(false);
    let mut out = Vec::new();
    for k in runs {
        out.extend(crate::journal::frame(&run_record(c, k, &steps, &stop)?));
    }
    Ok(out)
}
