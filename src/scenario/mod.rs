//! Scenarios as data: a model, parameter values, an initial state, a piecewise-constant
//! input schedule, a stop time and an output interval, written in TOML.
//!
//! ```toml
//! name = "ex13_4"
//! model = "RigidSpacecraft"
//! stop_time = 10.0          # s
//! output_interval = 0.01    # s
//! tolerance = 1e-10         # optional relative tolerance (DP5(4))
//! mode_states = ["u", "alpha"]  # optional: the states `attitude modes` linearises (default all)
//! # integrator = { method = "rk4", max_step = 0.001 }   # optional
//! [parameters]             # Real, Integer (n_wheels = 2) or Boolean (true/false)
//! J_xx = 400.0
//! [initial]                 # the equilibrium (trim): states by name; attitude also as Euler angles:
//! omega_x = 0.0             # euler_313 / euler_321 = [psi, theta, phi] in rad,
//! euler_313 = [0.0, 1.5707963267948966, 0.0]   # or euler_313_deg / euler_321_deg
//! [disturbance]             # optional: added to the [initial] states at t = 0
//! omega_z = 1e-5
//! [[inputs]]                # from `at` (s) on, the named inputs take these values
//! at = 0.0
//! M_x = 1000.0
//! [[plot]]                  # panels of `attitude run --plot`
//! variables = ["omega_x", "omega_y", "omega_z"]
//! unit = "deg/s"            # optional display unit: deg or deg/s for angles and rates, km for lengths
//! label = "Body rate"       # optional text of the vertical axis
//! time_range = [0.0, 2.0]   # optional: only this part of the run (s)
//! # x = "h"                 # optional: against this variable instead of time (x_unit, x_label)
//! [[plot]]
//! variables = ["T_rot", "H_norm"]
//! relative = true           # optional: (v - v(0)) / |v(0)| instead of v
//! ```
//!
//! An input keeps its value until a later entry names it; each `at` is an exact
//! breakpoint the integrator stops on, so a step in the input lands on its edge.
//!
//! Refused when read, each with one sentence: TOML errors (as "line L, column C:
//! ..."), unknown names, values a variable cannot take, the attitude given twice
//! (Euler angles and q1..q4, or two sets of angles), a `tolerance` with `rk4` or a
//! `max_step` with `dopri5`, more than [`MAX_ROWS`] output rows, more than
//! [`MAX_PANELS`] plot panels, an empty panel, a plotted parameter (a
//! run does not record them) and a display unit the variable cannot be shown in.
//!
//! The equilibrium and the disturbance are kept apart, so `attitude modes`
//! linearises at the equilibrium while `attitude run` starts from the disturbed
//! state: the equilibrium is the `[initial]` state with the inputs at their defaults
//! (or held by `--set`); the `[disturbance]` and the `[[inputs]]` schedule are what
//! a run adds to it.
//!
//! Files, each using only those before it: the errors ([`ScenarioError`]), the
//! built-in examples ([`BUILTIN`]), the `[[plot]]` panel specification
//! ([`PlotPanel`]), the output times ([`output_times`]), the checked scenario
//! ([`Scenario`]) and its overrides, the TOML reader ([`Scenario::from_toml`], one
//! function per section) and the runner ([`run`]).

mod builtin;
mod definition;
mod error;
mod output_times;
mod plot_panel;
mod run;
mod toml_file;

pub use builtin::{BUILTIN, builtin};
pub use definition::{InputChange, Scenario};
pub use error::ScenarioError;
pub use output_times::{MAX_ROWS, output_times};
pub use plot_panel::{MAX_PANELS, PlotPanel, display_scale};
pub use run::{Column, Trajectory, columns, equilibrium_plant, initial_plant, run, run_rows};
