//! The two traits over a simulator: [`Plant`], the object-safe stepping face every
//! adapter drives, and [`Linearize`], its exact linearisation.

use super::{PlantError, PlantSnapshot};
use crate::integrator::{Method, Stats};
use crate::jacobian::Linearization;
use crate::model::{ModeShape, ModelDescription};

/// The object-safe stepping face of a simulator, which every adapter drives: set
/// the time, the state, the inputs and the parameters, advance, read the outputs,
/// save and restore. Its linearisation is the subtrait [`Linearize`].
///
/// Values are in the units of their variables (SI, angles in radians) and slices in
/// the order of the model's description, each variable's frame as its description
/// states. Slices are as long as the description says (the adapters size their
/// buffers from it). A method that can fail refuses a slice of another length with
/// [`PlantError::WrongLength`]; the two reads that cannot fail, [`Plant::outputs`] and
/// [`Plant::all_outputs`], panic instead, as a slice copy of the wrong length does.
pub trait Plant: Send {
    /// The model's description.
    fn description(&self) -> &'static ModelDescription;
    /// Current time \[s\].
    fn time(&self) -> f64;
    /// Sets the current time \[s\] (an FMU's start time).
    fn set_time(&mut self, time: f64) -> Result<(), PlantError>;
    /// Current state, in description order.
    fn state(&self) -> &[f64];
    /// Replaces the state; checks it is finite and admissible.
    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError>;
    /// Replaces the state as an integrator moving it continuously does (Model
    /// Exchange: the importer's solver): checked as [`Plant::set_state`], but the
    /// unwrapped-angle reference stays, so the angles continue from the last
    /// [`Plant::outputs`] instead of starting again in (-pi, pi].
    fn set_state_continuous(&mut self, state: &[f64]) -> Result<(), PlantError>;
    /// Sets one state by index; the state as a whole is checked by
    /// [`Plant::check_state`] or at the next step.
    fn set_state_value(&mut self, index: usize, value: f64) -> Result<(), PlantError>;
    /// Says why the current state cannot be stepped from (a zero quaternion, say, or a
    /// point where a derivative or an output is not finite or the model panics),
    /// without changing it: for adapters that check an initial condition set one
    /// component at a time before the first step. Allocates (it is for set-up).
    fn check_state(&self) -> Result<(), PlantError>;
    /// Starts a run from the current state: checks it as [`Plant::check_state`] does
    /// and projects it onto its manifold now instead of at the first step, so a
    /// non-unit attitude quaternion (not near zero) is normalised and the state and
    /// the outputs at the start are those of the unit quaternion, the attitude it
    /// points along. For adapters, once an initial condition set one component at a
    /// time is complete; on an error the plant is unchanged. Allocates (it is for set-up).
    fn start_from_state(&mut self) -> Result<(), PlantError>;
    /// Current inputs, in description order.
    fn inputs(&self) -> &[f64];
    /// Replaces all inputs.
    fn set_inputs(&mut self, inputs: &[f64]) -> Result<(), PlantError>;
    /// Sets one input by index.
    fn set_input(&mut self, index: usize, value: f64) -> Result<(), PlantError>;
    /// Current parameters, in description order.
    fn parameters(&self) -> &[f64];
    /// Sets one parameter by index. It takes effect, after the whole set is checked,
    /// at [`Plant::apply_parameters`] or at the next step, whichever comes first.
    fn set_parameter(&mut self, index: usize, value: f64) -> Result<(), PlantError>;
    /// Checks the parameter set and makes it take effect; on error the previous set
    /// stays in effect and the new values stay pending.
    fn apply_parameters(&mut self) -> Result<(), PlantError>;
    /// Sets a parameter, a state or an input by name.
    fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), PlantError>;
    /// Chooses the integrator.
    fn set_method(&mut self, method: Method) -> Result<(), PlantError>;
    /// The integrator in use.
    fn method(&self) -> Method;
    /// Advances exactly to `t_end` \[s\] with the inputs held; on any failure the plant
    /// is as it was. The first step after the time, the state, an input or a
    /// parameter was set from outside is accepted only if every output at `t_end` is
    /// finite (it evaluates them, so reading them next costs nothing); later steps
    /// leave the outputs to the read.
    fn advance_to(&mut self, t_end: f64) -> Result<(), PlantError>;
    /// Advances toward `t_end` \[s\] as [`Plant::advance_to`] does, but by at most
    /// `budget` internal integrator steps (accepted and rejected) in this call: the
    /// answer says whether it reached `t_end` (then it is committed exactly as
    /// `advance_to(t_end)` would have left it, bit for bit) or paused. Calling it again
    /// with the same `t_end` continues a paused advance; the slices together take the
    /// very steps one `advance_to` takes, so they fail where it would fail, and a
    /// failure leaves the plant as it was before the first slice.
    ///
    /// While paused the plant shows the point it started from (time, state, outputs,
    /// snapshot). The paused advance is dropped by [`Plant::cancel_advance`], by any
    /// call that changes the time, the state, the inputs, the parameters or the
    /// method, and by an advance to another end. Allocates nothing.
    fn advance_within(&mut self, t_end: f64, budget: u64) -> Result<Advance, PlantError>;
    /// Drops a paused [`Plant::advance_within`], if any: the plant is as before it began.
    fn cancel_advance(&mut self);
    /// Advances by `h` \[s\]: `advance_to(time + h)`.
    fn step(&mut self, h: f64) -> Result<(), PlantError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(PlantError::StepNotForward {
                time: self.time(),
                end: self.time() + h,
            });
        }
        self.advance_to(self.time() + h)
    }
    /// Writes the calculated outputs (unwrapped angles continue from the last call:
    /// read them at least every half turn, or they lose whole turns).
    ///
    /// They are evaluated at the current point unless a step already did (the first
    /// step from a point set from outside checks that they are finite and refuses
    /// otherwise). At a point [`Plant::check_state`] refuses, some may not be finite
    /// (NaN where the model panicked).
    ///
    /// # Panics
    /// If `y` is not exactly as long as the model's calculated outputs.
    fn outputs(&mut self, y: &mut [f64]);
    /// Writes the calculated outputs at the current time, state and inputs with the
    /// angles unwrapped against the reference the last [`Plant::outputs`] call left,
    /// without moving that reference: a pure function of (t, x, u, p) between two
    /// `outputs` calls (Model Exchange evaluates outputs this way).
    fn peek_outputs(&self, y: &mut [f64]);
    /// Writes the state and then the calculated outputs: every value FMI calls an output.
    ///
    /// # Panics
    /// If `y` is not exactly as long as the states and calculated outputs together.
    fn all_outputs(&mut self, y: &mut [f64]) {
        let d = self.description();
        let n = d.states.len();
        assert_eq!(
            y.len(),
            n + d.outputs.len(),
            "{} has {n} states and {} calculated outputs but the buffer for them holds {}",
            d.name,
            d.outputs.len(),
            y.len()
        );
        y[..n].copy_from_slice(self.state());
        self.outputs(&mut y[n..]);
    }
    /// Writes dx/dt at the current time, state and inputs, with the parameters in
    /// effect (applying pending ones first), or says which is not finite. Changes
    /// nothing else.
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), PlantError>;
    /// Work the integrator has done.
    fn stats(&self) -> Stats;
    /// Everything that determines the future of this plant.
    fn snapshot(&self) -> PlantSnapshot;
    /// Restores a snapshot of a plant of the same model.
    fn restore(&mut self, snapshot: &PlantSnapshot) -> Result<(), PlantError>;
}

/// How far one slice of [`Plant::advance_within`] took an advance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Advance {
    /// The advance reached its end and is committed.
    Reached,
    /// The budget ran out first; the advance waits for the next call.
    Paused {
        /// The time the integration has reached \[s\] (the plant still shows the
        /// time it started from).
        internal_time_s: f64,
        /// Internal steps the advance has taken so far.
        internal_steps: u64,
    },
}

/// The exact linearisation of a plant about its current point, from dual numbers:
/// what the FMU's partial derivatives and the modal analysis read.
///
/// Every catalog plant offers it beside [`Plant`]: the catalog builds a
/// `Box<dyn Linearize>`, which coerces to a `Box<dyn Plant>` where only stepping is
/// needed. The derivatives apply pending parameters first; nothing else changes.
pub trait Linearize: Plant {
    /// The exact linearisation (dual numbers) at the current time, state and inputs:
    /// A, B of the derivatives and C, D of the calculated outputs; refused, naming
    /// the state, where an entry of A or B is not finite. A row of C or D is not
    /// finite where its output has no derivative (theta_313 = acos(C33) at C33 = 1).
    fn linearize(&mut self) -> Result<Linearization, PlantError>;
    /// One exact directional derivative at the current point: for a direction
    /// (`seed_state`, `seed_inputs`) writes d(dx/dt) into `d_derivatives` and d(y) of
    /// the calculated outputs into `d_outputs` (not finite for an output without a
    /// derivative at the point; refused where d(dx/dt) is not). Allocates nothing.
    fn directional_derivative(
        &mut self,
        seed_state: &[f64],
        seed_inputs: &[f64],
        d_derivatives: &mut [f64],
        d_outputs: &mut [f64],
    ) -> Result<(), PlantError>;
    /// The model's name for a linear mode about the current point, if it has one.
    fn mode_name(&self, mode: &ModeShape) -> Option<&'static str>;
}
