//! The external controller process (`[controller] command`): run k's plant is
//! served on a plant service of its own ([`service`]), its controller started as a
//! process with the service and the plant's handle ([`command`], [`child`]), and
//! the run is the lockstep of the two ([`lockstep`]), observed point by point.
//!
//! The run fails with a sentence (recorded; the campaign goes on) when the process
//! cannot be started, exits with another status than 0, exits before it stepped the
//! plant to the stop time, is still running after `[controller] timeout` (it is
//! killed: a controller that hangs, or never attaches, cannot hang the campaign), or
//! steps wrongly (see [`lockstep`]). The last lines of its standard error end the
//! sentence. When the campaign is stopped, or the run ends in any other way, the
//! process is killed.
//!
//! What a process of the same user can still do, and no campaign can prevent: read
//! another run's handle and service from its process's environment and attach first
//! (that run then fails: its own process is refused), or truncate the run's shared
//! memory, which ends the campaign with SIGBUS (its journal keeps what finished, so
//! `--resume` goes on). The isolation is against mistakes; run a controller you do
//! not trust as another user.

pub mod child;
pub mod command;
pub mod lockstep;
pub mod service;

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use attitude::format::Short;
use attitude::simulator::Plant;

use crate::run::{Observer, RunError};
use crate::spec::Campaign;
use child::{ControllerProcess, describe_exit};
use command::{CommandSpec, Meeting};
use lockstep::{End, Lockstep, ReadBack};
use service::{PlantService, unpredictable};

/// How long the service answers requests as they come (spinning) after the last one
/// before it sleeps on its doorbell.
const SPIN: Duration = Duration::from_micros(200);
/// The longest sleep on the doorbell: how often the process and the stop flag are looked at.
const NAP: Duration = Duration::from_millis(1);

/// Runs run `k` of `c` with its plant (set up with the run's values) stepped by the
/// external process of `command`; `read_back` checks the dispersed values after the
/// process's first command. Returns the run's failure, if it failed.
pub fn execute(
    c: &Campaign,
    k: u64,
    command: &CommandSpec,
    plant: Box<dyn Plant>,
    read_back: &mut ReadBack<'_>,
    observer: &mut dyn Observer,
    stop: &AtomicBool,
) -> Result<Option<String>, RunError> {
    let mut service = match PlantService::open() {
        Ok(s) => s,
        Err(e) => return Ok(Some(format!("the run's plant service could not be opened: {e}"))),
    };
    let meeting = Meeting {
        service: service.service.clone(),
        prefix: service.prefix.clone(),
        plant: unpredictable() | 1,
        model: c.scenario.model.description.name,
        step: c.step,
        stop: c.scenario.stop_time,
        run: k,
    };
    let argv = command.argv(&meeting, &c.scenario).map_err(RunError::Setup)?;
    let mut process = match ControllerProcess::start(&argv, &meeting.environment()) {
        Ok(p) => p,
        Err(e) => return Ok(Some(e)),
    };
    let mut lockstep = Lockstep::new(c, plant, meeting.plant, observer, read_back);
    let started = Instant::now();
    let mut last_request = started;
    loop {
        if service.answer_waiting(&mut lockstep) {
            last_request = Instant::now();
        }
        match lockstep.end.take() {
            Some(End::Failed(why)) => {
                process.kill();
                return Ok(Some(with_stderr(why, &process)));
            }
            Some(End::Campaign(e)) => return Err(e),
            None => {}
        }
        if let Some(status) = process.exited() {
            // Requests it sent just before it exited are answered above on the next turn.
            service.answer_waiting(&mut lockstep);
            return Ok(ended(c, &lockstep, status, &process));
        }
        if stop.load(Ordering::Relaxed) {
            return Err(RunError::Stopped);
        }
        if started.elapsed() > command.timeout {
            process.kill();
            let why = format!(
                "at t = {} s: the controller process was still running after the timeout of {} s (after {} of {} steps) and was killed",
                Short(lockstep.time()),
                Short(command.timeout.as_secs_f64()),
                lockstep.steps_taken(),
                c.steps()
            );
            return Ok(Some(with_stderr(why, &process)));
        }
        if last_request.elapsed() < SPIN {
            std::thread::yield_now();
        } else {
            service.wait(NAP);
        }
    }
}

/// The failure (if any) of a run whose process exited with `status`.
fn ended(
    c: &Campaign,
    lockstep: &Lockstep<'_, '_>,
    status: std::process::ExitStatus,
    process: &ControllerProcess,
) -> Option<String> {
    let at = format!("at t = {} s", Short(lockstep.time()));
    let progress = format!("after {} of {} steps", lockstep.steps_taken(), c.steps());
    if !status.success() {
        let why = format!("{at}: the controller process {} {progress}", describe_exit(status));
        return Some(with_stderr(why, process));
    }
    if !lockstep.finished() {
        let why = format!(
            "{at}: the controller process exited {progress}, before the stop time {} s",
            Short(c.scenario.stop_time)
        );
        return Some(with_stderr(why, process));
    }
    None
}

/// `why`, ended by the last lines of the process's standard error if it wrote any.
fn with_stderr(why: String, process: &ControllerProcess) -> String {
    match process.stderr_tail() {
        tail if tail.is_empty() => why,
        tail => format!("{why}; its standard error ends: {tail}"),
    }
}
