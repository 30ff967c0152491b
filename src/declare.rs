//! `declare_model!`: the one place a model declares its variables.
//!
//! From one list per group it writes, in the model's module:
//! - `DESCRIPTION`, the [`crate::model::ModelDescription`] every adapter reads;
//! - `Parameters`, a struct with one field per parameter, typed `f64`, `i32` or
//!   `bool`, so the physics reads `p.J_xx` rather than `p[0]`;
//! - index modules `parameter`, `input`, `state`, `output` with one constant per
//!   variable (`state::omega_x`) and `COUNT`;
//! - `State = [f64; state::COUNT]`, so the state length is never written by hand;
//! - the [`crate::model::ModelVariables`] impl for the model type;
//! - the model's [`crate::view::ModelView`], from its optional `view` block.
//!
//! A parameter's declared Rust type must agree with its variable's type: the check
//! is a compile-time assertion.
//!
//! ```ignore
//! attitude::declare_model! {
//!     model: Lag,
//!     name: "Lag",
//!     description: "First-order lag dx/dt = (u - x)/tau.",
//!     documentation: "",
//!     default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-10 },
//!     parameters { tau: f64 = Variable::real("s", 0.5, "Time constant") }
//!     inputs { u = Variable::real("1", 0.0, "Input") }
//!     states { x = Variable::real("1", 1.0, "State") }
//!     outputs { y = Variable::real("1", 0.0, "Twice the state") }
//! }
//! ```
//!
//! A model with an attitude adds, after its outputs, what a 3D view shows (see
//! [`crate::view`]): the reference frame, which way its z axis is drawn (`Up` or
//! `Down`), the attitude (`Quaternion(q1, q2, q3, q4)`, `Euler321(phi,
//! theta, psi)` or `Pitch(theta)`) and vectors in `Body` or `Reference` axes, each
//! named by its three component variables:
//!
//! ```ignore
//!     view {
//!         reference_frame: "inertial frame",
//!         reference_z: Up,
//!         attitude: Quaternion(q1, q2, q3, q4),
//!         vectors { omega: Body(omega_x, omega_y, omega_z), H: Reference(H_ref_x, H_ref_y, H_ref_z) }
//!     }
//! ```

/// Declares a model's variables once; see the [module documentation](crate::declare).
#[macro_export]
macro_rules! declare_model {
    (
        model: $model:ty,
        name: $name:literal,
        description: $description:expr,
        documentation: $documentation:expr,
        default_experiment: $experiment:expr,
        parameters { $( $p:ident : $pty:ty = $pvar:expr ),* $(,)? }
        inputs { $( $u:ident = $uvar:expr ),* $(,)? }
        states { $( $x:ident = $xvar:expr ),* $(,)? }
        outputs { $( $y:ident = $yvar:expr ),* $(,)? }
        $( view {
            reference_frame: $frame:expr,
            reference_z: $z:ident,
            attitude: $attitude:ident ( $( $a:ident ),* $(,)? ),
            vectors { $( $vector:ident : $vframe:ident ( $vx:ident, $vy:ident, $vz:ident ) ),* $(,)? } $(,)?
        } )?
    ) => {
        /// The model's variables and default experiment, as every adapter reads them.
        pub static DESCRIPTION: $crate::model::ModelDescription = $crate::model::ModelDescription {
            name: $name,
            description: $description,
            documentation: $documentation,
            parameters: &[ $( ($pvar).named(stringify!($p)) ),* ],
            inputs: &[ $( ($uvar).named(stringify!($u)) ),* ],
            states: &[ $( ($xvar).named(stringify!($x)) ),* ],
            outputs: &[ $( ($yvar).named(stringify!($y)) ),* ],
            default_experiment: $experiment,
            view: $crate::__model_view!($( { $frame } $z $attitude ( $( $a ),* ) { $( $vector : $vframe ( $vx, $vy, $vz ) ),* } )?),
        };

        /// The model's parameters by name, in their units (see `DESCRIPTION`).
        #[allow(non_snake_case, missing_docs)]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Parameters {
            $( pub $p: $pty, )*
        }

        impl $crate::model::ParameterSet for Parameters {
            #[allow(unused_variables)]
            fn from_values(values: &[f64]) -> Self {
                Parameters { $( $p: <$pty as $crate::model::ParameterValue>::from_value(values[parameter::$p]), )* }
            }
        }

        $crate::__variable_indices!(parameter, "parameter", $($p),*);
        $crate::__variable_indices!(input, "input", $($u),*);
        $crate::__variable_indices!(state, "state", $($x),*);
        $crate::__variable_indices!(output, "calculated output", $($y),*);

        /// The state vector: one entry per declared state.
        pub type State = [f64; state::COUNT];

        impl $crate::model::ModelVariables for $model {
            const DESCRIPTION: &'static $crate::model::ModelDescription = &DESCRIPTION;
            type Parameters = Parameters;
            type State = State;
        }

        // A parameter's Rust type and its variable's type agree; states are real; the
        // view names declared variables only.
        const _: () = {
            #[allow(dead_code)]
            const DECLARED: &[&str] = &[$(stringify!($p),)* $(stringify!($u),)* $(stringify!($x),)* $(stringify!($y),)*];
            $( $( assert!(
                $crate::declare::declares(DECLARED, stringify!($a)),
                concat!("the view's attitude names ", stringify!($a), ", which is not a variable of the model"),
            ); )*
            $( assert!(
                $crate::declare::declares(DECLARED, stringify!($vx))
                    && $crate::declare::declares(DECLARED, stringify!($vy))
                    && $crate::declare::declares(DECLARED, stringify!($vz)),
                concat!("the view's vector ", stringify!($vector), " names a variable the model does not declare"),
            ); )* )?
            $( assert!(
                ($pvar).ty as u8 == <$pty as $crate::model::ParameterValue>::TYPE as u8,
                concat!("the Rust type of parameter ", stringify!($p), " does not match its variable type"),
            ); )*
            $( assert!(
                ($xvar).ty as u8 == $crate::model::VariableType::Real as u8,
                concat!("state ", stringify!($x), " must be Real"),
            ); )*
        };
    };
}

/// What a model shows in a 3D view (used by [`declare_model!`]): nothing when it
/// declares no `view` block.
#[doc(hidden)]
#[macro_export]
macro_rules! __model_view {
    () => {
        $crate::view::ModelView::NONE
    };
    (
        { $frame:expr } $z:ident $attitude:ident ( $( $a:ident ),* )
        { $( $vector:ident : $vframe:ident ( $vx:ident, $vy:ident, $vz:ident ) ),* }
    ) => {
        $crate::view::ModelView {
            reference_frame: $frame,
            reference_z: $crate::view::ReferenceZ::$z,
            attitude: $crate::__view_attitude!($attitude $( $a )*),
            vectors: &[ $( $crate::view::ViewVector {
                name: stringify!($vector),
                frame: $crate::view::VectorFrame::$vframe,
                components: [stringify!($vx), stringify!($vy), stringify!($vz)],
            } ),* ],
        }
    };
}

/// A view's attitude from its kind and variable names (used by [`declare_model!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __view_attitude {
    (Quaternion $q1:ident $q2:ident $q3:ident $q4:ident) => {
        $crate::view::ViewAttitude::Quaternion([stringify!($q1), stringify!($q2), stringify!($q3), stringify!($q4)])
    };
    (Euler321 $phi:ident $theta:ident $psi:ident) => {
        $crate::view::ViewAttitude::Euler321([stringify!($phi), stringify!($theta), stringify!($psi)])
    };
    (Pitch $pitch:ident) => {
        $crate::view::ViewAttitude::Pitch(stringify!($pitch))
    };
}

/// Index constants of one group of variables (used by [`declare_model!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __variable_indices {
    ($module:ident, $what:literal, $($name:ident),*) => {
        #[doc = concat!("Index of each ", $what, " in its group, in declaration order.")]
        #[allow(non_upper_case_globals, dead_code, missing_docs)]
        pub mod $module {
            const NAMES: &[&str] = &[$(stringify!($name)),*];
            $( pub const $name: usize = $crate::declare::position(NAMES, stringify!($name)); )*
            /// How many there are.
            pub const COUNT: usize = NAMES.len();
        }
    };
}

/// The index of `name` in `names`, at compile time (used by [`declare_model!`]); a
/// name declared twice fails the build.
#[doc(hidden)]
pub const fn position(names: &[&str], name: &str) -> usize {
    let mut found = usize::MAX;
    let mut i = 0;
    while i < names.len() {
        if same(names[i].as_bytes(), name.as_bytes()) {
            assert!(found == usize::MAX, "a variable name is declared twice");
            found = i;
        }
        i += 1;
    }
    assert!(found != usize::MAX, "the name is not declared");
    found
}

/// Whether `name` is one of `names`, at compile time (used by [`declare_model!`] to
/// check that a view names declared variables only).
#[doc(hidden)]
pub const fn declares(names: &[&str], name: &str) -> bool {
    let mut i = 0;
    while i < names.len() {
        if same(names[i].as_bytes(), name.as_bytes()) {
            return true;
        }
        i += 1;
    }
    false
}

const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}
