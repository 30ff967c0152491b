//! The campaign file: TOML, read into a checked [`Campaign`].
//!
//! ```toml
//! name = "pd_slew"                 # names the campaign in titles and the summary
//! scenario = "ex13_2"              # a built-in scenario or a scenario file (relative to this file)
//! runs = 1000                      # runs 0 .. runs-1
//! seed = 42                        # run k draws from the counter-based stream (seed, k)
//! stop_time = 60.0                 # s, optional: over the scenario's
//! step = 0.01                      # s, optional: the communication step, at which the loop samples,
//!                                  #   holds, and the metrics sample (default the scenario's output interval)
//! tolerance = 1e-10                # optional: DP5(4)'s relative tolerance over the scenario's
//!
//! [set]                            # optional: nominal values over the scenario's, by name
//! J_xx = 4200.0
//!
//! [controller]                     # optional: closes the loop by variable names; one of
//! catalog = "AttitudePdController" #   catalog = a controller of the catalog,
//! # fmu = "pd.fmu"                 #   fmu = a co-simulation FMU (FMI 2.0 or 3.0), relative to this file,
//! # command = "my-controller --service {service} --iox2-prefix {prefix} --plant {plant}"
//!                                  #   command = an external controller process, started per run
//! # timeout = 60.0                 # s, command only: a run's process is killed (and the run fails) after this
//! parameters = { omega_n = 0.3 }   # controller parameters by name (catalog and fmu only)
//!
//! [[dispersion]]                   # a plant parameter, state or input by name, or a
//! variable = "omega_x"             #   controller parameter as controller.NAME
//! distribution = "normal"          # normal (mean, sigma), uniform (low, high),
//! sigma = 0.05                     #   truncated_normal (mean, sigma, low, high); mean defaults to 0
//! relative = false                 # x is added to the nominal (false) or scales it: nominal (1 + x)
//!
//! [[dispersion]]
//! kind = "attitude"                # the nominal attitude turned about a random axis (uniform
//! angle = { distribution = "uniform", low = 0.0, high = 0.2 }   # on the sphere) by this angle [rad]
//!
//! [[dispersion]]
//! kind = "inertia"                 # the tensor J_xx .. J_yz (prefix = "J") as principal moments
//! moments = { distribution = "normal", sigma = 0.05, relative = true }   # each drawn so
//! axes = { distribution = "normal", sigma = 0.01 }   # that every body is physical, and the
//!                                  #   principal axes turned about a random axis by this angle [rad]
//!
//! [[metric]]
//! name = "settling"                # a column of runs.parquet
//! variable = "attitude_error"      # an input, state or output of the plant, or attitude_error: the
//!                                  #   short-way angle of the attitude from the controller's reference [rad]
//! kind = "settling_time"           # final, min, max, max_abs, settling_time, integral,
//! bound = 0.01                     #   integral_abs, integral_square; settling_time needs the bound
//! window = [0.0, 60.0]             # optional, s: the part of the run the metric looks at
//!
//! [[requirement]]
//! metric = "settling"
//! max = 30.0                       # the metric must be <= max and/or >= min
//!
//! [output]
//! envelopes = ["omega_x", "attitude_error"]   # variables drawn as percentile envelopes
//! envelope_points = 121            # samples of each over the run (default 121)
//! envelope_runs = 1000             # the envelopes are drawn from the first runs (default 1000)
//! worst = 10                       # the worst runs summary.json lists (default 10)
//! ```
//!
//! `command` is split into words at white space (single or double quotes group; no
//! shell runs it: write `sh -c '...'` for one), a program with a `/` relative to this
//! file. In every word `{service}`, `{prefix}`, `{plant}` (the plant's handle),
//! `{model}`, `{step}`, `{stop}` (the stop time), `{run}` and `{nominal:PARAMETER}`
//! (a plant parameter's nominal value) are replaced, numbers written so they read
//! back as the same f64 (`{{` and `}}` write a brace); the process also finds them in its environment as
//! `ATTITUDE_SERVICE`, `ATTITUDE_IOX2_PREFIX`, `ATTITUDE_PLANT`, `ATTITUDE_MODEL`,
//! `ATTITUDE_STEP`, `ATTITUDE_STOP` and `ATTITUDE_RUN`. It attaches to the plant
//! (`attitude_ipc::Client::attach`, or `attitude-pd-controller --plant {plant}`),
//! steps it by `step` from t = 0 to the stop time, sending every plant input each
//! step (or none, to keep those it sent or set), and exits 0; anything else fails the run with a sentence (see
//! [`crate::process`]). The plant is created with the run's dispersed values, which
//! are read back after the process's first step as in process; the controller's
//! parameters are its own (in its command): `parameters` and `controller.NAME`
//! dispersions are refused, since nothing could read them back from another
//! process, and so is an input schedule (the process sends every input). At the
//! stop time the inputs observed are those the process last sent; `attitude_error`
//! is measured from the identity.
//!
//! Refused when read, each with one sentence: TOML errors by line and column, unknown
//! fields, names neither the plant nor the controller has, a dispersion of an output
//! or of a variable that is not Real, two dispersions of one variable, distributions
//! without their parameters, a stop time that is not a whole number of steps, an
//! input schedule whose edges do not fall on communication points, metrics without
//! their bound and requirements naming no metric.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use attitude::format::Short;
use attitude::scenario::{Scenario, ScenarioError};

use crate::controller::ControllerSpec;
use crate::dispersion::Dispersion;
use crate::metric::{Metric, Requirement};
use crate::plan::Plan;

/// The most runs a campaign may have: run indices stay exact in an f64 and in the
/// counter of the random stream.
pub const MAX_RUNS: u64 = 1 << 40;

/// Why a campaign file cannot be read or checked.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The text is not valid TOML of the campaign format.
    #[error("the campaign is not valid: {0}")]
    Format(String),
    /// A value is out of its range or names something that does not exist.
    #[error("{0}")]
    Invalid(String),
    /// The scenario cannot be read or its values are refused.
    #[error("the scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

/// `[controller]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControllerFile {
    pub catalog: Option<String>,
    pub fmu: Option<String>,
    pub command: Option<String>,
    pub timeout: Option<f64>,
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
}

/// A distribution as written: `{ distribution = "normal", sigma = 0.1, relative = true }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DistributionFile {
    pub distribution: String,
    pub mean: Option<f64>,
    pub sigma: Option<f64>,
    pub low: Option<f64>,
    pub high: Option<f64>,
    pub relative: Option<bool>,
}

/// One `[[dispersion]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DispersionFile {
    pub kind: Option<String>,
    pub variable: Option<String>,
    pub distribution: Option<String>,
    pub mean: Option<f64>,
    pub sigma: Option<f64>,
    pub low: Option<f64>,
    pub high: Option<f64>,
    pub relative: Option<bool>,
    pub angle: Option<DistributionFile>,
    pub moments: Option<DistributionFile>,
    pub axes: Option<DistributionFile>,
    pub prefix: Option<String>,
}

/// One `[[metric]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MetricFile {
    pub name: String,
    pub variable: String,
    pub kind: String,
    pub bound: Option<f64>,
    pub window: Option<[f64; 2]>,
}

/// One `[[requirement]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RequirementFile {
    pub name: Option<String>,
    pub metric: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// `[output]` as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputFile {
    #[serde(default)]
    pub envelopes: Vec<String>,
    pub envelope_points: Option<usize>,
    pub envelope_runs: Option<u64>,
    pub worst: Option<usize>,
}

/// A campaign file as written, before it is checked.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    name: String,
    scenario: String,
    runs: u64,
    seed: u64,
    stop_time: Option<f64>,
    step: Option<f64>,
    tolerance: Option<f64>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    controller: Option<ControllerFile>,
    #[serde(default)]
    dispersion: Vec<DispersionFile>,
    #[serde(default)]
    metric: Vec<MetricFile>,
    #[serde(default)]
    requirement: Vec<RequirementFile>,
    #[serde(default)]
    output: OutputFile,
}

/// What the campaign writes beside the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpec {
    /// Variables drawn as percentile envelopes over time.
    pub envelopes: Vec<String>,
    /// Samples of each envelope over the run.
    pub envelope_points: usize,
    /// Runs 0 .. envelope_runs record the envelopes' samples.
    pub envelope_runs: u64,
    /// How many of the worst runs the summary lists.
    pub worst: usize,
}

/// A campaign checked against its scenario, plant and controller.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// The campaign's name.
    pub name: String,
    /// Number of runs.
    pub runs: u64,
    /// The seed of every run's stream.
    pub seed: u64,
    /// The nominal scenario, with the campaign's stop time, tolerance and `[set]`.
    pub scenario: Scenario,
    /// The communication step \[s\].
    pub step: f64,
    /// The loop's controller, if any.
    pub controller: Option<ControllerSpec>,
    /// The dispersions, in file order.
    pub dispersions: Vec<Dispersion>,
    /// The metrics, in file order.
    pub metrics: Vec<Metric>,
    /// The requirements, in file order.
    pub requirements: Vec<Requirement>,
    /// What is written beside the runs.
    pub output: OutputSpec,
    /// Where each run's values come from and where they go, derived from the above.
    pub plan: Plan,
    /// The file's text, as read (kept beside the results, for `rerun` and `--resume`).
    pub text: String,
    /// The directory relative paths of the file are taken from.
    pub base_dir: PathBuf,
}

/// A TOML error as one line, "line L, column C: message".
fn one_line(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    let Some(span) = e.span() else { return message };
    let before = text.get(..span.start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!("line {line}, column {column}: {message}")
}

/// A `[set]` value as the f64 the core carries (true = 1, false = 0).
fn set_value(name: &str, value: &toml::Value) -> Result<f64, SpecError> {
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
        .or_else(|| value.as_bool().map(|b| if b { 1.0 } else { 0.0 }))
        .ok_or_else(|| SpecError::Invalid(format!("set.{name} must be a number or a Boolean")))
}

/// The scenario called `name` (built in, or a file relative to `base_dir`).
fn load_scenario(name: &str, base_dir: &Path) -> Result<Scenario, SpecError> {
    if attitude::scenario::builtin(name).is_some() {
        return Ok(Scenario::load(name)?);
    }
    let path = base_dir.join(name);
    Ok(Scenario::load(&path.to_string_lossy())?)
}

/// The communication step: given, or the scenario's output interval; the stop time a
/// whole number of them.
fn check_step(step: Option<f64>, scenario: &Scenario) -> Result<f64, SpecError> {
    let step = step.unwrap_or(scenario.output_interval);
    if !(step.is_finite() && step > 0.0) {
        return Err(SpecError::Invalid(format!(
            "step must be a positive finite number of seconds but is {}",
            Short(step)
        )));
    }
    let steps = scenario.stop_time / step;
    if (steps - steps.round()).abs() > 1e-9 * steps.max(1.0) || steps.round() < 1.0 {
        return Err(SpecError::Invalid(format!(
            "the stop time {} s is not a whole number of steps of {} s",
            Short(scenario.stop_time),
            Short(step)
        )));
    }
    if steps > 1e9 {
        return Err(SpecError::Invalid(format!(
            "{} steps of {} s make a run longer than the 1e9 steps a campaign may take",
            Short(steps),
            Short(step)
        )));
    }
    for change in &scenario.schedule {
        let k = change.time / step;
        if (k - k.round()).abs() > 1e-9 * k.max(1.0) {
            return Err(SpecError::Invalid(format!(
                "the scenario's input schedule changes an input at {} s, between communication steps of {} s",
                Short(change.time),
                Short(step)
            )));
        }
    }
    Ok(step)
}

/// `[output]`, checked: the envelope variables are the plant's (or attitude_error).
fn check_output(file: OutputFile) -> Result<OutputSpec, SpecError> {
    let envelope_points = file.envelope_points.unwrap_or(121);
    if !(2..=10_000).contains(&envelope_points) {
        return Err(SpecError::Invalid(format!(
            "output.envelope_points must be 2 to 10000 but is {envelope_points}"
        )));
    }
    Ok(OutputSpec {
        envelopes: file.envelopes,
        envelope_points,
        envelope_runs: file.envelope_runs.unwrap_or(1000),
        worst: file.worst.unwrap_or(10),
    })
}

impl Campaign {
    /// Reads and checks a campaign from its TOML text; relative paths in it (a
    /// scenario file, an FMU) are taken from `base_dir`.
    pub fn from_toml(text: &str, base_dir: &Path) -> Result<Campaign, SpecError> {
        let file: CampaignFile = toml::from_str(text).map_err(|e| SpecError::Format(one_line(text, &e)))?;
        if !(1..=MAX_RUNS).contains(&file.runs) {
            return Err(SpecError::Invalid(format!(
                "runs must be 1 to {MAX_RUNS} but is {}",
                file.runs
            )));
        }
        let mut scenario = load_scenario(&file.scenario, base_dir)?;
        if let Some(t) = file.stop_time {
            scenario.set_stop_time(t)?;
        }
        if let Some(rtol) = file.tolerance {
            scenario.set_tolerance(rtol)?;
        }
        for (name, value) in &file.set {
            scenario.set(name, set_value(name, value)?)?;
        }
        let step = check_step(file.step, &scenario)?;
        let controller = file
            .controller
            .map(|c| ControllerSpec::from_file(c, &scenario, base_dir))
            .transpose()?;
        let dispersions = Dispersion::from_files(&file.dispersion, &scenario, controller.as_ref())?;
        let metrics = file
            .metric
            .iter()
            .map(|m| Metric::from_file(m, &scenario, controller.as_ref()))
            .collect::<Result<Vec<_>, _>>()?;
        let requirements = Requirement::from_files(&file.requirement, &metrics)?;
        let output = check_output(file.output)?;
        let plan = Plan::new(&scenario, &dispersions, &metrics, &output, controller.as_ref())?;
        Ok(Campaign {
            name: file.name,
            runs: file.runs,
            seed: file.seed,
            scenario,
            step,
            controller,
            dispersions,
            metrics,
            requirements,
            output,
            plan,
            text: text.to_string(),
            base_dir: base_dir.to_path_buf(),
        })
    }

    /// Reads and checks the campaign file at `path`.
    pub fn load(path: &Path) -> Result<Campaign, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let base = if base.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            base
        };
        Campaign::from_toml(&text, &base)
    }

    /// The number of communication steps of a run.
    pub fn steps(&self) -> u64 {
        (self.scenario.stop_time / self.step).round() as u64
    }

    /// The time of communication point `k` \[s\]: k steps, by multiplication so that
    /// no rounding accumulates; the last is the stop time itself.
    pub fn time_of(&self, k: u64) -> f64 {
        if k >= self.steps() {
            self.scenario.stop_time
        } else {
            k as f64 * self.step
        }
    }
}
