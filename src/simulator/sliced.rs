//! An advance taken in slices: [`Plant::advance_within`] stops after a budget of
//! internal integrator steps and carries on at the next call, so that one caller can
//! share its time between many plants (a server answering other clients between the
//! slices of a long step). The slices together take exactly the steps one
//! [`Plant::advance_to`] takes, so the end is the same bit for bit; allocation-free.
//!
//! While an advance is paused the plant shows the point it started from (time,
//! state, outputs, snapshot); its own copy of the state moves. It ends when it
//! reaches its end (committed as [`Plant::advance_to`] commits), when it fails (the
//! plant as it was), or when it is dropped: by [`Plant::cancel_advance`], by any
//! call that changes the time, the state, the inputs, the parameters or the method,
//! or by an advance to another end.
//!
//! [`Plant::advance_within`]: super::Plant::advance_within
//! [`Plant::advance_to`]: super::Plant::advance_to
//! [`Plant::cancel_advance`]: super::Plant::cancel_advance

use super::engine::{Integrator, ModelStages, Simulator};
use super::guarded::guarded;
use super::{Advance, PlantError};
use crate::integrator::{Dopri5Cursor, Dopri5Memory, IntegrationError, Rk4Cursor, StateArray};
use crate::model::Model;

/// A paused advance: where it goes, its state and where its integrator stands.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Paused<V: StateArray> {
    /// The end it advances to \[s\].
    t_end: f64,
    /// The state at the integrator's time.
    state: V,
    cursor: Cursor,
    /// What the step-size controller remembered when the advance began, which a
    /// dropped or failed advance puts back.
    pub(super) memory_before: Dopri5Memory,
}

/// Where the integrator of a paused advance stands.
#[derive(Debug, Clone, Copy)]
enum Cursor {
    Dopri5(Dopri5Cursor),
    Rk4(Rk4Cursor),
    /// The state is at the end already (a span too short for the step-size
    /// controller, or a model without states): the next slice commits it.
    AtEnd,
}

impl Cursor {
    /// The time the advance has reached and its internal steps so far.
    fn progress(&self, t_end: f64) -> (f64, u64) {
        match self {
            Cursor::Dopri5(c) => (c.time(), c.steps()),
            Cursor::Rk4(c) => (c.time(), c.steps()),
            Cursor::AtEnd => (t_end, 0),
        }
    }
}

impl<M: Model> Simulator<M> {
    /// The model's stages over its data and held inputs, beside the integrator that
    /// takes them: borrowed apart, so that one can drive the other.
    fn stages_and_integrator(&mut self) -> (ModelStages<'_, M>, &mut Integrator<M::State>) {
        let Simulator {
            model,
            data,
            inputs,
            integrator,
            ..
        } = self;
        let stages = ModelStages {
            model: &*model,
            data: &*data,
            inputs: &inputs[..],
        };
        (stages, integrator)
    }

    /// Whether a paused advance goes to `t_end` (bit for bit), so a call continues it.
    pub(super) fn paused_toward(&self, t_end: f64) -> bool {
        self.paused
            .as_ref()
            .is_some_and(|p| p.t_end.to_bits() == t_end.to_bits())
    }

    /// Drops a paused advance: the controller's memory as before it began, and the
    /// first stage, which it moved on, no longer that of the current point.
    pub(super) fn cancel_paused(&mut self) {
        if let Some(p) = self.paused.take() {
            self.set_memory(p.memory_before);
            self.fresh.advance_begun();
        }
    }

    /// Begins an advance to `t_end` (checked by the caller) as a paused one, without
    /// taking an internal step yet. On a failure the plant is as it was.
    pub(super) fn begin_paused(&mut self, t_end: f64) -> Result<(), PlantError> {
        let memory_before = self.memory();
        let start = self.time;
        let mut state = self.state;
        let k1_valid = self.fresh.derivative_current();
        let (mut rhs, integrator) = self.stages_and_integrator();
        let begun = guarded(start, || -> Result<Cursor, IntegrationError> {
            if M::State::LEN == 0 {
                // Nothing to integrate (a controller's pure output map): time only moves.
                return Ok(Cursor::AtEnd);
            }
            Ok(match integrator {
                Integrator::Dopri5(ig) => ig
                    .begin(&mut rhs, start, &mut state, t_end, k1_valid)?
                    .map_or(Cursor::AtEnd, Cursor::Dopri5),
                Integrator::Rk4(ig) => Cursor::Rk4(ig.begin(start, t_end)?),
            })
        });
        // The first stage is evaluated at the point, or moved on to the end.
        self.fresh.advance_begun();
        match begun.and_then(|r| r.map_err(PlantError::from)) {
            Ok(cursor) => {
                self.paused = Some(Paused {
                    t_end,
                    state,
                    cursor,
                    memory_before,
                });
                Ok(())
            }
            Err(e) => {
                self.set_memory(memory_before);
                Err(e)
            }
        }
    }

    /// Carries the paused advance on by at most `budget` internal steps, and commits
    /// it as [`super::Plant::advance_to`] does once it reaches its end.
    pub(super) fn resume_paused(&mut self, budget: u64) -> Result<Advance, PlantError> {
        let Some(mut p) = self.paused.take() else {
            unreachable!("resume_paused follows begin_paused or finds a paused advance");
        };
        let start = self.time;
        let (mut rhs, integrator) = self.stages_and_integrator();
        let resumed = guarded(start, || -> Result<bool, IntegrationError> {
            match (&mut p.cursor, integrator) {
                (Cursor::Dopri5(c), Integrator::Dopri5(ig)) => ig.resume(&mut rhs, c, &mut p.state, p.t_end, budget),
                (Cursor::Rk4(c), Integrator::Rk4(ig)) => ig.resume(&mut rhs, c, p.state.as_mut(), budget),
                (Cursor::AtEnd, _) => Ok(true),
                _ => unreachable!("set_method drops a paused advance"),
            }
        });
        match resumed.and_then(|r| r.map_err(PlantError::from)) {
            Ok(false) => {
                let (time, steps) = p.cursor.progress(p.t_end);
                self.paused = Some(p);
                Ok(Advance::Paused {
                    internal_time_s: time,
                    internal_steps: steps,
                })
            }
            Ok(true) => {
                self.backup_state = self.state;
                self.state = p.state;
                let arrived = guarded(start, || self.arrive(p.t_end));
                self.settle(start, p.memory_before, arrived.and_then(|projected| projected))?;
                Ok(Advance::Reached)
            }
            Err(e) => {
                self.set_memory(p.memory_before);
                Err(e)
            }
        }
    }
}
