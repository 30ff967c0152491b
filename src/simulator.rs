//! The stepping engine: a model, its state and an integrator, advanced exactly to
//! t + h with inputs held over the step.
//!
//! Every adapter (FMU, plant server, command line) drives models through the
//! object-safe [`Plant`] trait, implemented once by [`Simulator`] for every [`Model`].
//! A step allocates nothing, is deterministic, and leaves the plant exactly as it was
//! when it fails, whether by bad arguments, a non-finite result or a panicking model.

use std::panic::{AssertUnwindSafe, catch_unwind};

use num_dual::Dual64;

use crate::format::Short;
use crate::integrator::{
    Dopri5, Dopri5Memory, IntegrationError, MAX_RELATIVE_TOLERANCE, MIN_RELATIVE_TOLERANCE, Method, RightHandSide, Rk4,
    StateArray, Stats,
};
use crate::jacobian::{Linearization, linearize};
use crate::kinematics::unwrap_angle;
use crate::model::{
    ModeShape, Model, ModelDescription, ParameterError, ParameterSet, ValueError, Variable, VariableGroup,
};

/// The largest magnitude a saved unwrapped angle may have [rad]: 2^50, where the
/// spacing of f64 values is 0.25 rad.
const MAX_UNWRAPPED_ANGLE: f64 = 1_125_899_906_842_624.0;

/// Default relative tolerance when a caller gives none.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// Why a plant refused a call. The plant is unchanged whenever one is returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A value given for a variable is NaN or infinite.
    #[error("the value {} for {name} is not finite", Short(*value))]
    NonFiniteValue {
        /// Variable name.
        name: String,
        /// The rejected value.
        value: f64,
    },
    /// A finite value the variable cannot take: a fraction for an Integer, 2 for a
    /// Boolean, a value outside the declared range.
    #[error("the value {} for {name} is {reason}", Short(*value))]
    InvalidValue {
        /// Variable name.
        name: String,
        /// The rejected value.
        value: f64,
        /// Why.
        reason: ValueError,
    },
    /// A slice had the wrong number of values.
    #[error("expected {expected} values for the {what} but got {got}")]
    WrongLength {
        /// Which group of values.
        what: &'static str,
        /// Length the model needs.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An index past the end of a group of variables.
    #[error("there is no {what} number {index}; the model has {len}")]
    IndexOutOfRange {
        /// Which group.
        what: &'static str,
        /// The index asked for.
        index: usize,
        /// How many there are.
        len: usize,
    },
    /// The model has no variable of that name.
    #[error("the model {model} has no variable named {name}")]
    UnknownVariable {
        /// Model name.
        model: &'static str,
        /// The name asked for.
        name: String,
    },
    /// The variable exists but cannot be set.
    #[error("{name} is an output of {model} and cannot be set")]
    NotSettable {
        /// Model name.
        model: &'static str,
        /// Variable name.
        name: String,
    },
    /// The parameters are not physically admissible.
    #[error("{0}")]
    Parameter(#[from] ParameterError),
    /// The state is not admissible (a zero quaternion, say).
    #[error("{0}")]
    InvalidState(String),
    /// The integration tolerance or step cannot be used.
    #[error("{0}")]
    InvalidMethod(MethodError),
    /// The target time is not after the current time.
    #[error("the step must end after the current time {} s, but it ends at {} s", Short(*time), Short(*end))]
    StepNotForward {
        /// Current time [s].
        time: f64,
        /// Requested end time [s].
        end: f64,
    },
    /// The integration failed.
    #[error("{0}")]
    Integration(#[from] IntegrationError),
    /// The model panicked while stepping or being evaluated.
    #[error("the model panicked at t = {} s: {message}", Short(*time))]
    ModelPanicked {
        /// Time at the start of the step [s].
        time: f64,
        /// The panic message.
        message: String,
    },
}

/// Why an integrator setting cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MethodError {
    /// A tolerance or step that is zero, negative or not finite.
    #[error("the integrator setting {} is not a positive finite number", Short(*.0))]
    NotPositive(f64),
    /// A relative tolerance below what double precision can resolve.
    #[error("the relative tolerance {} is below {}, so no step in double precision can meet it", Short(*rtol), Short(*min))]
    ToleranceTooSmall {
        /// The tolerance asked for.
        rtol: f64,
        /// The smallest one accepted ([`MIN_RELATIVE_TOLERANCE`]).
        min: f64,
    },
    /// A relative tolerance above 1, which is no accuracy at all.
    #[error("the relative tolerance {} is above {}: a relative error that large is no accuracy at all", Short(*rtol), Short(*max))]
    ToleranceTooLarge {
        /// The tolerance asked for.
        rtol: f64,
        /// The largest one accepted ([`MAX_RELATIVE_TOLERANCE`]).
        max: f64,
    },
}

/// Everything that determines a plant's future, as plain data (for FMU snapshots).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantSnapshot {
    /// Model name, checked on restore.
    pub model: String,
    /// Time [s].
    pub time: f64,
    /// State vector.
    pub state: Vec<f64>,
    /// Input vector.
    pub inputs: Vec<f64>,
    /// Parameter vector.
    pub parameters: Vec<f64>,
    /// Integrator and its settings.
    pub method: Method,
    /// DP5(4) controller memory.
    pub dopri5: Dopri5Memory,
    /// Last unwrapped value of every output (None before the first evaluation).
    pub angle_reference: Option<Vec<f64>>,
}

/// The object-safe stepping face of a simulator, which every adapter drives: set
/// the time, the state, the inputs and the parameters, advance, read the outputs,
/// save and restore. Its linearisation is the subtrait [`Linearize`].
///
/// Slices are as long as the description says (the adapters size their buffers from
/// it). A method that can fail refuses a slice of another length with
/// [`PlantError::WrongLength`]; the two reads that cannot fail, [`Plant::outputs`] and
/// [`Plant::all_outputs`], panic instead, as a slice copy of the wrong length does.
pub trait Plant: Send {
    /// The model's description.
    fn description(&self) -> &'static ModelDescription;
    /// Current time [s].
    fn time(&self) -> f64;
    /// Sets the current time [s] (an FMU's start time).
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
    /// Advances exactly to `t_end` [s] with the inputs held; on any failure the plant
    /// is as it was. The first step after the time, the state, an input or a
    /// parameter was set from outside is accepted only if every output at `t_end` is
    /// finite (it evaluates them, so reading them next costs nothing); later steps
    /// leave the outputs to the read.
    fn advance_to(&mut self, t_end: f64) -> Result<(), PlantError>;
    /// Advances by `h` [s]: `advance_to(time + h)`.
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

enum Integrator<V: StateArray> {
    Dopri5(Dopri5<V>),
    Rk4(Rk4),
}

/// A model with its parameters, state, inputs and integrator.
pub struct Simulator<M: Model> {
    model: M,
    parameters: Vec<f64>,
    data: M::Data,
    time: f64,
    state: M::State,
    inputs: Vec<f64>,
    method: Method,
    integrator: Integrator<M::State>,
    /// f(time, state, inputs) is in the integrator's first stage.
    derivative_current: bool,
    /// Parameters were set but not yet checked and applied.
    parameters_pending: bool,
    /// The state was checked and projected since it was last set from outside (a
    /// state the integrator produced needs neither), so a step can skip both.
    state_verified: bool,
    backup_state: M::State,
    /// The calculated outputs before unwrapping, at the current time, state, inputs
    /// and parameters when `outputs_current` says so.
    raw_outputs: Vec<f64>,
    outputs_current: bool,
    /// The outputs were found finite at the end of a step since the time, the
    /// state, an input or a parameter was last set from outside. Until then a step
    /// evaluates them and is refused where one is not finite; after it, a step
    /// leaves them to the read, so a step costs what the integration costs.
    outputs_vetted: bool,
    angle_reference: Vec<f64>,
    has_angle_reference: bool,
    dual: DualScratch,
}

/// Dual-number copies of the state, inputs, derivatives and outputs, allocated once
/// so that a directional derivative allocates nothing.
struct DualScratch {
    x: Vec<Dual64>,
    u: Vec<Dual64>,
    dx: Vec<Dual64>,
    y: Vec<Dual64>,
}

impl DualScratch {
    fn new(d: &ModelDescription) -> Self {
        let zeros = |n: usize| vec![Dual64::from_re(0.0); n];
        DualScratch {
            x: zeros(d.states.len()),
            u: zeros(d.inputs.len()),
            dx: zeros(d.states.len()),
            y: zeros(d.outputs.len()),
        }
    }
}

fn check_finite(name: &str, value: f64) -> Result<(), PlantError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlantError::NonFiniteValue {
            name: name.to_string(),
            value,
        })
    }
}

fn check_length(what: &'static str, expected: usize, got: usize) -> Result<(), PlantError> {
    if expected == got {
        Ok(())
    } else {
        Err(PlantError::WrongLength { what, expected, got })
    }
}

/// A value checked against its variable: finite, of its type, in its range.
fn check_value(v: &Variable, value: f64) -> Result<(), PlantError> {
    match v.check_value(value) {
        Ok(()) => Ok(()),
        Err(ValueError::NotFinite) => Err(PlantError::NonFiniteValue {
            name: v.name.to_string(),
            value,
        }),
        Err(reason) => Err(PlantError::InvalidValue {
            name: v.name.to_string(),
            value,
            reason,
        }),
    }
}

fn check_index(what: &'static str, index: usize, len: usize) -> Result<(), PlantError> {
    if index < len {
        Ok(())
    } else {
        Err(PlantError::IndexOutOfRange { what, index, len })
    }
}

fn check_method(method: Method) -> Result<(), PlantError> {
    let setting = match method {
        Method::Dopri5 { rtol } => rtol,
        Method::Rk4 { max_step } => max_step,
    };
    if !(setting.is_finite() && setting > 0.0) {
        return Err(PlantError::InvalidMethod(MethodError::NotPositive(setting)));
    }
    if let Method::Dopri5 { rtol } = method
        && rtol < MIN_RELATIVE_TOLERANCE
    {
        return Err(PlantError::InvalidMethod(MethodError::ToleranceTooSmall {
            rtol,
            min: MIN_RELATIVE_TOLERANCE,
        }));
    }
    if let Method::Dopri5 { rtol } = method
        && rtol > MAX_RELATIVE_TOLERANCE
    {
        return Err(PlantError::InvalidMethod(MethodError::ToleranceTooLarge {
            rtol,
            max: MAX_RELATIVE_TOLERANCE,
        }));
    }
    Ok(())
}

/// Every number of a snapshot is finite and the step-size memory is one DP5(4) can
/// continue from; the error names the first field that is not.
fn check_snapshot_values(d: &ModelDescription, s: &PlantSnapshot) -> Result<(), PlantError> {
    check_finite("the snapshot's time", s.time)?;
    let groups = [
        (d.states, &s.state),
        (d.inputs, &s.inputs),
        (d.parameters, &s.parameters),
    ];
    for (vars, values) in groups {
        for (v, x) in vars.iter().zip(values.iter()) {
            check_finite(v.name, *x)?;
        }
    }
    if let Some(reference) = &s.angle_reference {
        for (v, x) in d.outputs.iter().zip(reference) {
            check_finite(&format!("the angle reference of {}", v.name), *x)?;
            // Beyond 2^50 rad an f64 cannot tell a quarter turn from the next, so no
            // angle unwrapped from one read to the next gets there.
            if v.unwrapped_angle && x.abs() > MAX_UNWRAPPED_ANGLE {
                return Err(PlantError::InvalidState(format!(
                    "the saved value {} rad of {} is beyond what an unwrapped angle can reach",
                    Short(*x),
                    v.name
                )));
            }
        }
    }
    let m = s.dopri5;
    if !(m.next_step.is_finite() && m.next_step >= 0.0) {
        return Err(PlantError::InvalidState(format!(
            "the snapshot's next step size {} s is not a finite number >= 0",
            Short(m.next_step)
        )));
    }
    check_finite("the snapshot's step-size controller memory", m.ln_previous_error)?;
    Ok(())
}

/// The message of a caught panic's payload (`&str` or `String`), for error sentences.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// The model's data for `parameters`, its panic (at `time` [s]) an error.
fn model_data<M: Model>(model: &M, parameters: &[f64], time: f64) -> Result<M::Data, PlantError> {
    Ok(guarded(time, || model.data(&M::Parameters::from_values(parameters)))??)
}

/// The model's verdict on state `x`, its panic (at `time` [s]) an error.
fn model_check_state<M: Model>(model: &M, x: &[f64], time: f64) -> Result<(), PlantError> {
    guarded(time, || model.check_state(x))?.map_err(PlantError::InvalidState)
}

/// Runs one evaluation of the model, turning a panic into an error.
fn guarded<T>(time: f64, f: impl FnOnce() -> T) -> Result<T, PlantError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| PlantError::ModelPanicked {
        time,
        message: panic_message(payload.as_ref()),
    })
}

impl<M: Model> Simulator<M> {
    /// A simulator at the model's defaults, at t = 0, with DP5(4) at the default tolerance.
    pub fn new(model: M) -> Result<Self, PlantError> {
        let d = model.description();
        let parameters = d.default_parameters();
        for (v, p) in d.parameters.iter().zip(&parameters) {
            check_value(v, *p)?;
        }
        let data = model_data(&model, &parameters, d.default_experiment.start_time)?;
        debug_assert_eq!(
            M::State::LEN,
            d.states.len(),
            "declare_model! makes the State type one entry per state"
        );
        let mut state = M::State::zeros();
        state.as_mut().copy_from_slice(&d.default_state());
        model_check_state(&model, state.as_ref(), d.default_experiment.start_time)?;
        let method = Method::Dopri5 {
            rtol: d.default_experiment.tolerance,
        };
        check_method(method)?;
        Ok(Simulator {
            integrator: Self::build_integrator(d, method),
            model,
            parameters,
            data,
            time: d.default_experiment.start_time,
            inputs: d.default_inputs(),
            method,
            derivative_current: false,
            parameters_pending: false,
            state_verified: false,
            backup_state: state,
            raw_outputs: vec![0.0; d.outputs.len()],
            outputs_current: false,
            outputs_vetted: false,
            angle_reference: vec![0.0; d.outputs.len()],
            has_angle_reference: false,
            dual: DualScratch::new(d),
            state,
        })
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The data derived from the current parameters.
    pub fn data(&self) -> &M::Data {
        &self.data
    }

    fn build_integrator(d: &ModelDescription, method: Method) -> Integrator<M::State> {
        match method {
            Method::Dopri5 { rtol } => {
                let mut atol = M::State::zeros();
                for (a, v) in atol.as_mut().iter_mut().zip(d.states) {
                    *a = rtol * v.nominal;
                }
                Integrator::Dopri5(Dopri5::new(rtol, atol))
            }
            Method::Rk4 { max_step } => Integrator::Rk4(Rk4::new(d.states.len(), max_step)),
        }
    }

    /// The time or an input changed: the stored derivative and outputs are stale,
    /// and the next step checks the outputs again.
    fn point_changed(&mut self) {
        self.derivative_current = false;
        self.outputs_current = false;
        self.outputs_vetted = false;
    }

    fn state_changed(&mut self) {
        self.point_changed();
        self.has_angle_reference = false;
        self.state_verified = false;
    }

    /// Evaluates the calculated outputs at the current point into `raw_outputs`,
    /// refusing a panic or a value that is not finite. Allocates nothing.
    fn evaluate_outputs(&mut self) -> Result<(), PlantError> {
        let d = self.model.description();
        let Simulator {
            model,
            data,
            time,
            state,
            inputs,
            raw_outputs,
            ..
        } = self;
        let inputs: &[f64] = inputs;
        guarded(*time, || {
            model.outputs(data, *time, state.as_ref(), inputs, raw_outputs)
        })?;
        if let Some(i) = raw_outputs.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteOutput {
                name: d.outputs[i].name,
                time: *time,
            }
            .into());
        }
        self.outputs_current = true;
        Ok(())
    }

    /// Says why the current point cannot be stepped from or read: the model refuses
    /// the state, or a derivative or an output there is not finite (or panics).
    /// Allocates the outputs' scratch, so it is for set-up, not for a step.
    fn check_point(&self) -> Result<(), PlantError> {
        Self::check_point_of(&self.model, &self.data, self.time, self.state.as_ref(), &self.inputs)
    }

    /// [`Self::check_point`] at a point given apart from the plant's own (a snapshot's).
    fn check_point_of(model: &M, data: &M::Data, time: f64, x: &[f64], u: &[f64]) -> Result<(), PlantError> {
        let d = model.description();
        model_check_state(model, x, time)?;
        let mut dx = M::State::zeros();
        guarded(time, || model.derivatives(data, time, x, u, dx.as_mut()))?;
        if let Some(i) = dx.as_ref().iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteRate {
                name: d.states[i].name,
                time,
            }
            .into());
        }
        let mut y = vec![0.0; d.outputs.len()];
        guarded(time, || model.outputs(data, time, x, u, &mut y))?;
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteOutput {
                name: d.outputs[i].name,
                time,
            }
            .into());
        }
        Ok(())
    }

    fn try_advance(&mut self, t_end: f64) -> Result<(), PlantError> {
        if M::State::LEN == 0 {
            // Nothing to integrate (a controller's pure output map): time only moves.
            return Ok(());
        }
        let Simulator {
            model,
            data,
            inputs,
            state,
            integrator,
            time,
            derivative_current,
            ..
        } = self;
        let k1_valid = *derivative_current;
        let inputs: &[f64] = inputs;
        let mut rhs = ModelStages {
            model: &*model,
            data: &*data,
            inputs,
        };
        match integrator {
            Integrator::Dopri5(ig) => ig.advance(&mut rhs, *time, state, t_end, k1_valid)?,
            Integrator::Rk4(ig) => ig.advance(&mut rhs, *time, state.as_mut(), t_end)?,
        }
        Ok(())
    }
}

/// A model's derivatives with its data and held inputs, as the integrator's stages
/// call them: inlined into every stage, whatever the model's size.
struct ModelStages<'a, M: Model> {
    model: &'a M,
    data: &'a M::Data,
    inputs: &'a [f64],
}

impl<M: Model> RightHandSide for ModelStages<'_, M> {
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model.derivatives(self.data, t, x, self.inputs, dx);
    }
}

impl<M: Model> Plant for Simulator<M> {
    fn description(&self) -> &'static ModelDescription {
        self.model.description()
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn set_time(&mut self, time: f64) -> Result<(), PlantError> {
        check_finite("time", time)?;
        self.time = time;
        self.point_changed();
        Ok(())
    }

    fn state(&self) -> &[f64] {
        self.state.as_ref()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("states", d.states.len(), state.len())?;
        for (v, x) in d.states.iter().zip(state) {
            check_finite(v.name, *x)?;
        }
        model_check_state(&self.model, state, self.time)?;
        self.state.as_mut().copy_from_slice(state);
        self.state_changed();
        Ok(())
    }

    fn set_state_continuous(&mut self, state: &[f64]) -> Result<(), PlantError> {
        let reference = self.has_angle_reference;
        self.set_state(state)?;
        self.has_angle_reference = reference;
        Ok(())
    }

    fn set_state_value(&mut self, index: usize, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        check_index("state", index, d.states.len())?;
        check_finite(d.states[index].name, value)?;
        // A single component may leave the state inadmissible until the others are set
        // (a quaternion set one element at a time), so it is checked when stepping.
        self.state.as_mut()[index] = value;
        self.state_changed();
        Ok(())
    }

    fn check_state(&self) -> Result<(), PlantError> {
        self.check_point()
    }

    fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    fn set_inputs(&mut self, inputs: &[f64]) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("inputs", d.inputs.len(), inputs.len())?;
        for (v, u) in d.inputs.iter().zip(inputs) {
            check_value(v, *u)?;
        }
        // Compare bits: an unchanged input keeps the first-same-as-last derivative valid.
        if self.inputs.iter().zip(inputs).any(|(a, b)| a.to_bits() != b.to_bits()) {
            self.inputs.copy_from_slice(inputs);
            self.point_changed();
        }
        Ok(())
    }

    fn set_input(&mut self, index: usize, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        check_index("input", index, d.inputs.len())?;
        check_value(&d.inputs[index], value)?;
        if self.inputs[index].to_bits() != value.to_bits() {
            self.inputs[index] = value;
            self.point_changed();
        }
        Ok(())
    }

    fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    fn set_parameter(&mut self, index: usize, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        check_index("parameter", index, d.parameters.len())?;
        check_value(&d.parameters[index], value)?;
        // Checked as a whole by apply_parameters (or the next step): a tensor set one
        // entry at a time may pass through inadmissible values on the way.
        if self.parameters[index].to_bits() != value.to_bits() {
            self.parameters[index] = value;
            self.parameters_pending = true;
        }
        Ok(())
    }

    fn apply_parameters(&mut self) -> Result<(), PlantError> {
        if self.parameters_pending {
            self.data = model_data(&self.model, &self.parameters, self.time)?;
            self.parameters_pending = false;
            self.state_changed();
        }
        Ok(())
    }

    fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        match d.find(name) {
            Some((VariableGroup::Parameter, i)) => self.set_parameter(i, value),
            Some((VariableGroup::State, i)) => self.set_state_value(i, value),
            Some((VariableGroup::Input, i)) => self.set_input(i, value),
            Some((VariableGroup::Output, _)) => Err(PlantError::NotSettable {
                model: d.name,
                name: name.to_string(),
            }),
            None => Err(PlantError::UnknownVariable {
                model: d.name,
                name: name.to_string(),
            }),
        }
    }

    fn set_method(&mut self, method: Method) -> Result<(), PlantError> {
        check_method(method)?;
        self.integrator = Self::build_integrator(self.model.description(), method);
        self.method = method;
        self.derivative_current = false;
        Ok(())
    }

    fn method(&self) -> Method {
        self.method
    }

    fn advance_to(&mut self, t_end: f64) -> Result<(), PlantError> {
        if !(t_end.is_finite() && t_end > self.time) {
            return Err(PlantError::StepNotForward {
                time: self.time,
                end: t_end,
            });
        }
        self.apply_parameters()?;
        if !self.state_verified {
            model_check_state(&self.model, self.state.as_ref(), self.time)?;
            // A state set one component at a time (a quaternion) is projected once
            // here, on a copy so that a panic in the projection changes nothing.
            let mut projected = self.state;
            if guarded(self.time, || self.model.project(projected.as_mut()))? {
                self.state = projected;
                self.derivative_current = false;
            }
            self.state_verified = true;
        }
        // Keep what a failed step must restore; copies, not allocations.
        self.backup_state = self.state;
        let backup_memory = match &self.integrator {
            Integrator::Dopri5(ig) => ig.memory,
            Integrator::Rk4(_) => Dopri5Memory::default(),
        };
        let start = self.time;
        let advanced = guarded(start, || {
            self.try_advance(t_end)?;
            self.time = t_end;
            // Renormalise; a projected state invalidates the stored derivative.
            self.derivative_current = !self.model.project(self.state.as_mut());
            Ok(())
        });
        self.outputs_current = false;
        let mut result = advanced.and_then(|advanced: Result<(), PlantError>| advanced);
        // The first step from a point set from outside is accepted only where every
        // output is finite (a parameter of 1e300 can make one infinite while the
        // states stay finite); the outputs it evaluates are the ones read next.
        if result.is_ok() && !self.outputs_vetted {
            result = self.evaluate_outputs();
            self.outputs_vetted = result.is_ok();
        }
        if result.is_err() {
            self.state = self.backup_state;
            if let Integrator::Dopri5(ig) = &mut self.integrator {
                ig.memory = backup_memory;
            }
            self.time = start;
            self.derivative_current = false;
            self.outputs_current = false;
        }
        result
    }

    fn outputs(&mut self, y: &mut [f64]) {
        let d = self.model.description();
        let n = d.outputs.len();
        assert_eq!(
            y.len(),
            n,
            "{} has {n} calculated outputs but the buffer for them holds {}",
            d.name,
            y.len()
        );
        if !self.outputs_current
            && let Err(PlantError::ModelPanicked { .. }) = self.evaluate_outputs()
        {
            // Only at a point check_state refuses; NaN rather than a half-written set.
            self.raw_outputs.fill(f64::NAN);
        }
        for i in 0..n {
            let raw = self.raw_outputs[i];
            let value = if d.outputs[i].unwrapped_angle && self.has_angle_reference {
                unwrap_angle(self.angle_reference[i], raw)
            } else {
                raw
            };
            self.angle_reference[i] = value;
            y[i] = value;
        }
        self.has_angle_reference = true;
    }

    fn peek_outputs(&self, y: &mut [f64]) {
        let d = self.model.description();
        assert_eq!(
            y.len(),
            d.outputs.len(),
            "{} has {} calculated outputs but the buffer for them holds {}",
            d.name,
            d.outputs.len(),
            y.len()
        );
        if self.outputs_current {
            y.copy_from_slice(&self.raw_outputs);
        } else if guarded(self.time, || {
            self.model
                .outputs(&self.data, self.time, self.state.as_ref(), &self.inputs, y)
        })
        .is_err()
        {
            // Only at a point check_state refuses; NaN rather than a half-written set.
            y.fill(f64::NAN);
        }
        if self.has_angle_reference {
            for i in 0..d.outputs.len() {
                if d.outputs[i].unwrapped_angle {
                    y[i] = unwrap_angle(self.angle_reference[i], y[i]);
                }
            }
        }
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("derivatives", d.states.len(), dx.len())?;
        self.apply_parameters()?;
        let Simulator {
            model,
            data,
            time,
            state,
            inputs,
            ..
        } = self;
        let inputs: &[f64] = inputs;
        guarded(*time, || model.derivatives(data, *time, state.as_ref(), inputs, dx))?;
        match dx.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(IntegrationError::NonFiniteRate {
                name: d.states[i].name,
                time: self.time,
            }
            .into()),
            None => Ok(()),
        }
    }

    fn stats(&self) -> Stats {
        match &self.integrator {
            Integrator::Dopri5(ig) => ig.stats,
            Integrator::Rk4(ig) => ig.stats,
        }
    }

    fn snapshot(&self) -> PlantSnapshot {
        PlantSnapshot {
            model: self.model.description().name.to_string(),
            time: self.time,
            state: self.state.as_ref().to_vec(),
            inputs: self.inputs.clone(),
            parameters: self.parameters.clone(),
            method: self.method,
            dopri5: match &self.integrator {
                Integrator::Dopri5(ig) => ig.memory,
                Integrator::Rk4(_) => Dopri5Memory::default(),
            },
            angle_reference: self.has_angle_reference.then(|| self.angle_reference.clone()),
        }
    }

    fn restore(&mut self, s: &PlantSnapshot) -> Result<(), PlantError> {
        let d = self.model.description();
        if s.model != d.name {
            return Err(PlantError::InvalidState(format!(
                "the snapshot is of model {} but this plant is {}",
                s.model, d.name
            )));
        }
        check_length("states", d.states.len(), s.state.len())?;
        check_length("inputs", d.inputs.len(), s.inputs.len())?;
        check_length("parameters", d.parameters.len(), s.parameters.len())?;
        check_length(
            "outputs",
            d.outputs.len(),
            s.angle_reference.as_ref().map_or(d.outputs.len(), Vec::len),
        )?;
        check_snapshot_values(d, s)?;
        for (v, p) in d
            .parameters
            .iter()
            .zip(&s.parameters)
            .chain(d.inputs.iter().zip(&s.inputs))
        {
            check_value(v, *p)?;
        }
        check_method(s.method)?;
        s.dopri5.check().map_err(PlantError::InvalidState)?;
        let data = model_data(&self.model, &s.parameters, s.time)?;
        // A snapshot that passes every check above can still describe a point the
        // plant could never have reached (outputs that overflow); refuse it now
        // rather than at the next step.
        Self::check_point_of(&self.model, &data, s.time, &s.state, &s.inputs)?;
        self.data = data;
        self.parameters.copy_from_slice(&s.parameters);
        self.parameters_pending = false;
        self.set_method(s.method)?;
        if let Integrator::Dopri5(ig) = &mut self.integrator {
            ig.memory = s.dopri5;
        }
        self.time = s.time;
        self.state.as_mut().copy_from_slice(&s.state);
        self.inputs.copy_from_slice(&s.inputs);
        self.point_changed();
        self.state_verified = false;
        match &s.angle_reference {
            Some(r) => {
                self.angle_reference.copy_from_slice(r);
                self.has_angle_reference = true;
            }
            None => self.has_angle_reference = false,
        }
        Ok(())
    }
}

impl<M: Model> Linearize for Simulator<M> {
    fn linearize(&mut self) -> Result<Linearization, PlantError> {
        self.apply_parameters()?;
        let d = self.model.description();
        let Simulator {
            model,
            data,
            time,
            state,
            inputs,
            ..
        } = self;
        let lin = guarded(*time, || linearize(model, data, *time, state.as_ref(), inputs))?;
        // A row of A or B that is not finite would reach an eigenvalue solver as NaN
        // (which need not return); name the first one instead. C and D keep theirs:
        // an output can lack a derivative where the dynamics have one.
        let bad_row = |m: &nalgebra::DMatrix<f64>| (0..m.nrows()).find(|&i| m.row(i).iter().any(|v| !v.is_finite()));
        if let Some(i) = bad_row(&lin.a).or_else(|| bad_row(&lin.b)) {
            return Err(IntegrationError::NonFiniteSensitivity {
                name: d.states[i].name,
                time: *time,
            }
            .into());
        }
        Ok(lin)
    }

    fn directional_derivative(
        &mut self,
        seed_state: &[f64],
        seed_inputs: &[f64],
        d_derivatives: &mut [f64],
        d_outputs: &mut [f64],
    ) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("state seeds", d.states.len(), seed_state.len())?;
        check_length("input seeds", d.inputs.len(), seed_inputs.len())?;
        check_length("derivative sensitivities", d.states.len(), d_derivatives.len())?;
        check_length("output sensitivities", d.outputs.len(), d_outputs.len())?;
        for seed in seed_state.iter().chain(seed_inputs) {
            check_finite("seed", *seed)?;
        }
        self.apply_parameters()?;
        let Simulator {
            model,
            data,
            time,
            state,
            inputs,
            dual,
            ..
        } = self;
        for (xd, (x, s)) in dual.x.iter_mut().zip(state.as_ref().iter().zip(seed_state)) {
            *xd = Dual64::new(*x, *s);
        }
        for (ud, (u, s)) in dual.u.iter_mut().zip(inputs.iter().zip(seed_inputs)) {
            *ud = Dual64::new(*u, *s);
        }
        let t = Dual64::from_re(*time);
        guarded(*time, || {
            model.derivatives(data, t, &dual.x, &dual.u, &mut dual.dx);
            model.outputs(data, t, &dual.x, &dual.u, &mut dual.y);
        })?;
        for (out, v) in d_derivatives.iter_mut().zip(&dual.dx) {
            *out = v.eps;
        }
        for (out, v) in d_outputs.iter_mut().zip(&dual.y) {
            *out = v.eps;
        }
        if let Some(i) = d_derivatives.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteSensitivity {
                name: d.states[i].name,
                time: *time,
            }
            .into());
        }
        Ok(())
    }

    fn mode_name(&self, mode: &ModeShape) -> Option<&'static str> {
        // A name is a courtesy: a model that panics naming a mode gets none.
        catch_unwind(AssertUnwindSafe(|| self.model.mode_name(&self.data, mode))).unwrap_or(None)
    }
}
