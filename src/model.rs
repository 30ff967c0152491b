//! What a model is: a description the adapters read, and a derivative function.
//!
//! A model file holds physics only. Its variables are declared once, with
//! [`crate::declare_model!`], which writes the [`ModelDescription`] the FMU, the
//! plant server and the command line read, a `Parameters` struct the physics reads
//! by name, index constants (`state::omega_x`) and the fixed-size state type. None of
//! the adapters knows any model by name.
//!
//! Every value travels as an `f64` through the core and the [`crate::Plant`] slices:
//! an [`VariableType::Integer`] variable holds an integral value and a
//! [`VariableType::Boolean`] one 0.0 or 1.0; [`Variable::check_value`] says whether a
//! value is one the variable can take.

use crate::format::Short;
use crate::inertia::InertiaError;
use crate::scalar::Scalar;

/// The type of a variable, as importers see it (FMI Real/Integer/Boolean).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum VariableType {
    /// A real number (`f64`); the only type a state can have.
    Real,
    /// A 32-bit signed integer, carried as an integral `f64`.
    Integer,
    /// A Boolean, carried as 0.0 (false) or 1.0 (true).
    Boolean,
}

impl VariableType {
    /// "Real", "Integer" or "Boolean": the FMI 2 element name, and for messages.
    pub const fn name(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer => "Integer",
            VariableType::Boolean => "Boolean",
        }
    }

    /// `value` written as this type's literal in XML (FMI model descriptions, SSP
    /// parameter sets): Real in full (`{:?}` reads back to the same bits), Integer
    /// without a fraction, Boolean as `true`/`false`.
    pub fn literal(self, value: f64) -> String {
        match self {
            VariableType::Real => format!("{value:?}"),
            VariableType::Integer => format!("{}", value as i64),
            VariableType::Boolean => (value != 0.0).to_string(),
        }
    }
}

/// One named scalar of a model: a parameter, an input, a state or an output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// ASCII `snake_case` name, the one importers rely on (set by `declare_model!`).
    pub name: &'static str,
    /// Unit in FMI/Modelica notation (`rad/s`, `N.m`, `kg.m2`, see [`crate::units`]);
    /// `"1"` for dimensionless.
    pub unit: &'static str,
    /// One sentence saying what the variable is, with its frame.
    pub description: &'static str,
    /// Default value: start value of a parameter, input or state; 0 for an output.
    pub start: f64,
    /// Typical magnitude, used to scale the absolute integration tolerance of a state.
    pub nominal: f64,
    /// The variable is an angle that is unwrapped continuously from one evaluation to the next.
    pub unwrapped_angle: bool,
    /// Real, Integer or Boolean.
    pub ty: VariableType,
    /// Smallest admissible value (`-inf` when unbounded), in the variable's unit.
    pub min: f64,
    /// Largest admissible value (`+inf` when unbounded), in the variable's unit.
    pub max: f64,
}

impl Variable {
    const fn of_type(ty: VariableType, unit: &'static str, start: f64, description: &'static str) -> Self {
        Variable {
            name: "",
            unit,
            description,
            start,
            nominal: 1.0,
            unwrapped_angle: false,
            ty,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
        }
    }

    /// A real variable in `unit` with default `start`; `declare_model!` names it.
    pub const fn real(unit: &'static str, start: f64, description: &'static str) -> Self {
        Variable::of_type(VariableType::Real, unit, start, description)
    }

    /// An integer variable (dimensionless) with default `start`.
    pub const fn integer(start: i32, description: &'static str) -> Self {
        Variable::of_type(VariableType::Integer, "1", start as f64, description)
    }

    /// A Boolean variable with default `start`.
    pub const fn boolean(start: bool, description: &'static str) -> Self {
        Variable::of_type(VariableType::Boolean, "1", if start { 1.0 } else { 0.0 }, description)
    }

    /// The same variable called `name`.
    pub const fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    /// The same variable, unwrapped continuously instead of wrapped into (-pi, pi].
    pub const fn unwrapped(mut self) -> Self {
        self.unwrapped_angle = true;
        self
    }

    /// The same variable with another nominal magnitude.
    pub const fn with_nominal(mut self, nominal: f64) -> Self {
        self.nominal = nominal;
        self
    }

    /// The same variable restricted to `min ..= max` (either may be infinite).
    pub const fn with_range(mut self, min: f64, max: f64) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// Says why `value` is not one this variable can take: not finite, not an
    /// integer, not 0 or 1 for a Boolean, or outside `min ..= max`.
    pub fn check_value(&self, value: f64) -> Result<(), ValueError> {
        if !value.is_finite() {
            return Err(ValueError::NotFinite);
        }
        match self.ty {
            VariableType::Real => {}
            VariableType::Integer if value.fract() != 0.0 || value.abs() > i32::MAX as f64 => {
                return Err(ValueError::NotInteger);
            }
            VariableType::Integer => {}
            VariableType::Boolean if value != 0.0 && value != 1.0 => return Err(ValueError::NotBoolean),
            VariableType::Boolean => {}
        }
        if value < self.min || value > self.max {
            return Err(ValueError::OutOfRange {
                min: self.min,
                max: self.max,
            });
        }
        Ok(())
    }
}

/// Why a value is not one a variable can take ([`Variable::check_value`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// NaN or infinite.
    #[error("not finite")]
    NotFinite,
    /// An Integer variable given a fractional or out-of-range value.
    #[error("not a 32-bit integer")]
    NotInteger,
    /// A Boolean variable given something other than 0 or 1.
    #[error("not a Boolean (0 or 1)")]
    NotBoolean,
    /// Outside the variable's declared range.
    #[error("{}", range_text(*min, *max))]
    OutOfRange {
        /// Smallest admissible value.
        min: f64,
        /// Largest admissible value.
        max: f64,
    },
}

/// "below its minimum 0", "above its maximum 4" or "outside the range [1, 4]".
fn range_text(min: f64, max: f64) -> String {
    match (min.is_finite(), max.is_finite()) {
        (true, false) => format!("below its minimum {}", Short(min)),
        (false, true) => format!("above its maximum {}", Short(max)),
        _ => format!("outside the range [{}, {}]", Short(min), Short(max)),
    }
}

/// The experiment a model runs with when nobody sets anything.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// Start time \[s\].
    pub start_time: f64,
    /// Stop time \[s\].
    pub stop_time: f64,
    /// Preferred communication step \[s\].
    pub step_size: f64,
    /// Relative integration tolerance.
    pub tolerance: f64,
}

/// Everything an adapter needs to know about a model, as static data.
#[derive(Debug, Clone, Copy)]
pub struct ModelDescription {
    /// Model name, a C identifier (it becomes the FMU's `modelIdentifier`).
    pub name: &'static str,
    /// One paragraph saying what the model is, with the chapter's equation numbers.
    pub description: &'static str,
    /// The model's reference text in Markdown: its equations, the chapter's numbers it
    /// reproduces, and where it differs from the chapter and why (for `attitude docs`).
    pub documentation: &'static str,
    /// Parameters, fixed for a run.
    pub parameters: &'static [Variable],
    /// Inputs, held constant over each communication step.
    pub inputs: &'static [Variable],
    /// Continuous states; also outputs with an exact initial value.
    pub states: &'static [Variable],
    /// Calculated outputs (invariants, angles, flags).
    pub outputs: &'static [Variable],
    /// The experiment that reproduces the model's default example.
    pub default_experiment: DefaultExperiment,
    /// What a 3D view of the model shows ([`crate::view::ModelView::NONE`] when it
    /// declares nothing).
    pub view: crate::view::ModelView,
}

/// Which group of a model's variables a name belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariableGroup {
    /// A parameter.
    Parameter,
    /// An input.
    Input,
    /// A state.
    State,
    /// A calculated output.
    Output,
}

impl VariableGroup {
    /// The one order of the groups in every adapter: FMU value references, the plant
    /// server's layout and Describe index, CSV columns (which leave parameters out)
    /// and the reference pages all count parameters, then inputs, states, outputs.
    pub const ORDER: [VariableGroup; 4] = [
        VariableGroup::Parameter,
        VariableGroup::Input,
        VariableGroup::State,
        VariableGroup::Output,
    ];

    /// "parameter", "input", "state" or "output": for messages and documents.
    pub const fn name(self) -> &'static str {
        match self {
            VariableGroup::Parameter => "parameter",
            VariableGroup::Input => "input",
            VariableGroup::State => "state",
            VariableGroup::Output => "output",
        }
    }
}

/// A variable with its place in the model: its index over all groups (in
/// [`VariableGroup::ORDER`]), its group and its index in that group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Index over all variables, in [`VariableGroup::ORDER`].
    pub index: usize,
    /// The group.
    pub group: VariableGroup,
    /// Index within the group.
    pub index_in_group: usize,
    /// The variable.
    pub variable: &'static Variable,
}

impl ModelDescription {
    /// Finds a variable by name in every group, returning its group and index in it.
    pub fn find(&self, name: &str) -> Option<(VariableGroup, usize)> {
        self.variables()
            .find(|p| p.variable.name == name)
            .map(|p| (p.group, p.index_in_group))
    }

    /// The variables of one group.
    pub fn group(&self, group: VariableGroup) -> &'static [Variable] {
        match group {
            VariableGroup::Parameter => self.parameters,
            VariableGroup::Input => self.inputs,
            VariableGroup::State => self.states,
            VariableGroup::Output => self.outputs,
        }
    }

    /// How many variables the model has, over all groups.
    pub fn variable_count(&self) -> usize {
        VariableGroup::ORDER.iter().map(|g| self.group(*g).len()).sum()
    }

    /// The index over all groups of variable `index_in_group` of `group`.
    pub fn index_of(&self, group: VariableGroup, index_in_group: usize) -> usize {
        let before: usize = VariableGroup::ORDER
            .iter()
            .take_while(|g| **g != group)
            .map(|g| self.group(*g).len())
            .sum();
        before + index_in_group
    }

    /// The variable at `index` over all groups, if there is one. No allocation.
    pub fn locate(&self, index: usize) -> Option<Placed> {
        let mut i = index;
        for group in VariableGroup::ORDER {
            let vars = self.group(group);
            if i < vars.len() {
                return Some(Placed {
                    index,
                    group,
                    index_in_group: i,
                    variable: &vars[i],
                });
            }
            i -= vars.len();
        }
        None
    }

    /// Every variable in [`VariableGroup::ORDER`], with its place.
    pub fn variables(&self) -> impl Iterator<Item = Placed> + '_ {
        (0..self.variable_count()).map(move |i| self.locate(i).expect("index below the count"))
    }

    /// Default parameter values, in description order.
    pub fn default_parameters(&self) -> Vec<f64> {
        self.parameters.iter().map(|v| v.start).collect()
    }

    /// Default initial state, in description order.
    pub fn default_state(&self) -> Vec<f64> {
        self.states.iter().map(|v| v.start).collect()
    }

    /// Default inputs, in description order.
    pub fn default_inputs(&self) -> Vec<f64> {
        self.inputs.iter().map(|v| v.start).collect()
    }

    /// A 64-bit fingerprint of everything an importer depends on (names, types,
    /// units, starts, ranges, order), so that a changed interface gets a new FMI GUID.
    pub fn fingerprint(&self) -> u64 {
        // FNV-1a: stable across platforms and Rust versions, unlike `DefaultHasher`.
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |bytes: &[u8]| {
            for b in bytes {
                hash ^= u64::from(*b);
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
            hash ^= 0xff;
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        };
        feed(self.name.as_bytes());
        for group in VariableGroup::ORDER {
            feed(group.name().as_bytes());
            for v in self.group(group) {
                feed(v.name.as_bytes());
                feed(v.unit.as_bytes());
                feed(&[v.ty as u8, u8::from(v.unwrapped_angle)]);
                for x in [v.start, v.min, v.max, v.nominal] {
                    feed(&x.to_bits().to_le_bytes());
                }
            }
        }
        hash
    }
}

/// Why a model cannot run with a parameter set ([`Model::data`] refuses it): one
/// variant per cause, each naming the parameters at fault.
///
/// The variables' declared ranges are checked before the model sees the values, so
/// these are the conditions a range cannot state: strictly positive, a unit vector, a
/// positive-definite tensor, parameters that contradict one another.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// A parameter that must be positive (a mass, a length, an area, a speed) is zero
    /// or negative.
    #[error("{name} must be positive but is {}", Short(*value))]
    NotPositive {
        /// The parameter, as the sentence names it.
        name: &'static str,
        /// Its value, in its unit.
        value: f64,
    },
    /// A parameter outside the range the model's equations are written for.
    #[error("{name} must be {range} but is {}", Short(*value))]
    OutOfRange {
        /// The parameter, as the sentence names it.
        name: &'static str,
        /// The admissible range in words ("> 0 rad/s", "1 to 4").
        range: &'static str,
        /// Its value, in its unit.
        value: f64,
    },
    /// Parameters of which each must be positive and one is not, named together.
    #[error("{0}")]
    NotAllPositive(String),
    /// A reference quaternion that is no rotation: zero, or too short to normalise.
    #[error(
        "{name} ({}, {}, {}, {}) is not a rotation",
        Short(quaternion[0]),
        Short(quaternion[1]),
        Short(quaternion[2]),
        Short(quaternion[3])
    )]
    NotARotation {
        /// The quaternion, as the sentence names it.
        name: &'static str,
        /// Its components [q1, q2, q3, q4] (vector part first).
        quaternion: [f64; 4],
    },
    /// A direction that must be given as a unit vector is not one.
    #[error("{name} has length {}; it must be a unit vector", Short(*length))]
    NotAUnitVector {
        /// The direction ("the spin axis of wheel 2").
        name: String,
        /// Its length \[1\].
        length: f64,
    },
    /// A direction given as a vector too short to normalise.
    #[error("{name} is not a direction")]
    NotADirection {
        /// The direction ("the spin axis of wheel 2").
        name: String,
    },
    /// The inertia tensor is one no body has.
    #[error("{0}")]
    Inertia(#[from] InertiaError),
    /// The inertia tensor of one part of a model with several (a spacecraft and its
    /// rotor) is one no body has.
    #[error("{part}: {error}")]
    PartInertia {
        /// The part ("spacecraft").
        part: &'static str,
        /// What is wrong with its tensor.
        error: InertiaError,
    },
    /// The inertia tensor of a part that all six entries zero leave out (a rotor)
    /// is one no body has.
    #[error("{part}: {error} (all six zero for no {part})")]
    OptionalPartInertia {
        /// The part ("rotor").
        part: &'static str,
        /// What is wrong with its tensor.
        error: InertiaError,
    },
    /// An inertia tensor that passes the checks but cannot be inverted (its
    /// determinant underflows).
    #[error("{tensor} is singular")]
    SingularInertia {
        /// The tensor ("the inertia tensor", "the rotor inertia tensor").
        tensor: &'static str,
    },
    /// The equations are singular at the equilibrium the parameters give (a trim at
    /// a pole, a vertical climb); the sentence says where.
    #[error("{0}")]
    Singular(&'static str),
    /// Parameters that each pass their own check but contradict one another (a
    /// rotor damper without a rotor, wheel axes that span no three dimensions).
    #[error("{0}")]
    Inconsistent(String),
}

/// Why a model refuses a state as an initial condition ([`Model::check_state`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// An attitude quaternion too far from unit norm to normalise: zero, nearly so,
    /// or not finite.
    #[error(
        "the attitude quaternion ({}, {}, {}, {}) has norm {}; it must be a unit quaternion",
        Short(quaternion[0]),
        Short(quaternion[1]),
        Short(quaternion[2]),
        Short(quaternion[3]),
        Short(*norm)
    )]
    NotARotation {
        /// Its components [q1, q2, q3, q4] (vector part first).
        quaternion: [f64; 4],
        /// Its norm \[1\].
        norm: f64,
    },
    /// The state of one part of a model with several (a rotor) is refused.
    #[error("{part}: {error}")]
    Part {
        /// The part ("rotor").
        part: &'static str,
        /// Why its state is refused.
        error: Box<StateError>,
    },
    /// An altitude below the lowest the standard atmosphere covers (-5 km).
    #[error("the altitude {} m is below the standard atmosphere's -5 km", Short(*altitude))]
    BelowAtmosphere {
        /// The altitude \[m\].
        altitude: f64,
    },
    /// A speed the equations divide by that is zero or negative.
    #[error("the speed {} m/s is not positive", Short(*speed))]
    SpeedNotPositive {
        /// The speed [m/s].
        speed: f64,
    },
    /// A relative speed change u that leaves no forward speed (v = v_e (1 + u) <= 0).
    #[error("the {name} u = {} leaves no forward speed", Short(*u))]
    NoForwardSpeed {
        /// What the model calls u ("relative speed change").
        name: &'static str,
        /// Its value \[1\].
        u: f64,
    },
}

/// A Rust type a parameter can be read as: `f64` (Real), `i32` (Integer) or `bool`
/// (Boolean). Values have been checked against their variable before conversion.
pub trait ParameterValue: Copy {
    /// The variable type this Rust type stands for.
    const TYPE: VariableType;
    /// Converts a checked value.
    fn from_value(value: f64) -> Self;
}

impl ParameterValue for f64 {
    const TYPE: VariableType = VariableType::Real;
    fn from_value(value: f64) -> Self {
        value
    }
}

impl ParameterValue for i32 {
    const TYPE: VariableType = VariableType::Integer;
    fn from_value(value: f64) -> Self {
        value as i32
    }
}

impl ParameterValue for bool {
    const TYPE: VariableType = VariableType::Boolean;
    fn from_value(value: f64) -> Self {
        value != 0.0
    }
}

/// The struct `declare_model!` writes for a model's parameters, one named field each.
pub trait ParameterSet: Copy + std::fmt::Debug + Send + Sync + 'static {
    /// Reads the fields from values in description order (checked, as many as declared).
    fn from_values(values: &[f64]) -> Self;
}

/// What `declare_model!` writes for a model: its description, its parameter struct
/// and its state type, all from one declaration.
pub trait ModelVariables {
    /// The static description.
    const DESCRIPTION: &'static ModelDescription;
    /// The parameters as a struct with one named field each.
    type Parameters: ParameterSet;
    /// The state vector, `[f64; N]` with N the number of declared states.
    type State: crate::integrator::StateArray;
}

/// A linear mode, for a model to name: its eigenvalue and how much each state takes
/// part in it.
#[derive(Debug, Clone, Copy)]
pub struct ModeShape<'a> {
    /// Real part of the eigenvalue [1/s].
    pub re: f64,
    /// Imaginary part of the eigenvalue, >= 0 for the pair's representative [rad/s].
    pub im: f64,
    /// |v_i| of the eigenvector, scaled so the largest is 1, per state of the
    /// description (0 for states held out of the linearisation).
    pub participation: &'a [f64],
}

/// Physics of one model: data derived from the parameters, a derivative function and
/// an output function, all written over a generic scalar.
///
/// Slices are laid out in the order of the model's [`ModelDescription`]. Implementations
/// must not allocate in `derivatives` or `outputs`: they run on the stepping hot path.
pub trait Model: ModelVariables + Send + Sync + 'static {
    /// Values computed once from the parameters (an inverse inertia tensor, say).
    type Data: Clone + Send + Sync + 'static;

    /// The static description of this model.
    fn description(&self) -> &'static ModelDescription {
        Self::DESCRIPTION
    }

    /// Checks the parameters and derives the model's data from them.
    fn data(&self, parameters: &Self::Parameters) -> Result<Self::Data, ParameterError>;

    /// Writes dx/dt at time `t` \[s\] for state `x` and inputs `u` held constant.
    ///
    /// Implementations are marked `#[inline(always)]`: the integrator calls this
    /// in each of its seven stages, and where the compiler leaves it a call, every
    /// stage stores the state for the model to load straight back (a store-forward
    /// stall), which measured 30-45% of a step (BENCHMARKS.md).
    fn derivatives<S: Scalar>(&self, data: &Self::Data, t: S, x: &[S], u: &[S], dx: &mut [S]);

    /// Writes the calculated outputs (not the states) at time `t` \[s\].
    fn outputs<S: Scalar>(&self, data: &Self::Data, t: S, x: &[S], u: &[S], y: &mut [S]);

    /// Projects a state back onto its manifold (a quaternion onto unit norm) after
    /// integration. Returns whether the state changed.
    fn project(&self, _x: &mut [f64]) -> bool {
        false
    }

    /// Says why a state cannot be used as an initial condition, if it cannot.
    fn check_state(&self, _x: &[f64]) -> Result<(), StateError> {
        Ok(())
    }

    /// The name of a linear mode of this model about its current point ("nutation",
    /// "pitch libration", "phugoid" ...), where the model can tell.
    fn mode_name(&self, _data: &Self::Data, _mode: &ModeShape) -> Option<&'static str> {
        None
    }
}
