//! Many runs of one model at once: every core, the GIL released, each run written
//! into its own slice of one array, so the numbers are the same whatever the thread
//! count (each run is the scenario runner's, alone).

use std::num::NonZeroUsize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use attitude::scenario::{self, Scenario, ScenarioError, columns, run_rows};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;

use crate::errors::{scenario_error, with_context};

/// The base of every run: the catalog model called `name` at its defaults and
/// default experiment, or the scenario called `name` (built in, or a TOML file).
fn base_scenario(name: &str) -> Result<Scenario, ScenarioError> {
    if attitude::models::find(name).is_some() {
        Scenario::new(name)
    } else {
        Scenario::load(name)
    }
}

/// The columns of a run's row (after `time`) that the batch keeps: those called
/// `outputs`, else the states and calculated outputs.
fn kept_columns(s: &Scenario, outputs: Option<&[String]>) -> PyResult<Vec<usize>> {
    let d = s.model.description;
    let names: Vec<String> = columns(d).into_iter().skip(1).map(|c| c.name).collect();
    match outputs {
        None => Ok((d.inputs.len()..names.len()).collect()),
        Some(wanted) => wanted
            .iter()
            .map(|w| {
                names
                    .iter()
                    .position(|n| n == w)
                    .ok_or_else(|| PyKeyError::new_err(format!("{} has no input, state or output named {w}", d.name)))
            })
            .collect(),
    }
}

/// One run's work: its values and where its rows go.
struct Run<'a> {
    values: &'a [f64],
    rows: &'a mut [f64],
}

/// Runs `base` with `names` set to `values` and writes the kept columns of each row
/// into `rows` (rows after a failure stay NaN); the error's sentence if it fails.
fn run_one(base: &Scenario, names: &[String], kept: &[usize], run: Run<'_>) -> Result<(), ScenarioError> {
    let mut s = base.clone();
    for (name, value) in names.iter().zip(run.values) {
        s.set(name, *value)?;
    }
    let width = kept.len();
    let mut at = 0;
    run_rows(&s, |_, inputs, values| {
        if let Some(row) = run.rows.get_mut(at..at + width) {
            for (slot, &k) in row.iter_mut().zip(kept) {
                *slot = if k < inputs.len() {
                    inputs[k]
                } else {
                    values[k - inputs.len()]
                };
            }
        }
        at += width;
    })
}

/// Runs the `n` rows of `values` with `threads` threads taking runs in index order;
/// per run, its error if it failed. With `stop_on_error`, no run starts after a
/// failure (every run before the first failure still completes, so the first
/// failing index is the same whatever the thread count).
#[allow(clippy::too_many_arguments)] // The batch's parts, each used once.
fn run_all(
    base: &Scenario,
    names: &[String],
    kept: &[usize],
    values: &[f64],
    n: usize,
    out: &mut [f64],
    threads: usize,
    stop_on_error: bool,
) -> Vec<Option<ScenarioError>> {
    let k = names.len();
    let per_run = out.len() / n;
    let work = Mutex::new(out.chunks_mut(per_run).enumerate().map(|(i, rows)| {
        (
            i,
            Run {
                values: &values[i * k..(i + 1) * k],
                rows,
            },
        )
    }));
    let failed = AtomicBool::new(false);
    let errors: Mutex<Vec<Option<ScenarioError>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.min(n) {
            scope.spawn(|| {
                loop {
                    if stop_on_error && failed.load(Ordering::Acquire) {
                        break;
                    }
                    let next = work.lock().unwrap_or_else(|p| p.into_inner()).next();
                    let Some((i, run)) = next else { break };
                    if let Err(e) = run_one(base, names, kept, run) {
                        failed.store(true, Ordering::Release);
                        errors.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(e);
                    }
                }
            });
        }
    });
    errors.into_inner().unwrap_or_else(|p| p.into_inner())
}

/// The number of threads a batch uses: `threads`, else every core.
fn thread_count(threads: Option<usize>) -> PyResult<usize> {
    match threads {
        Some(0) => Err(PyValueError::new_err("a batch needs at least one thread")),
        Some(t) => Ok(t),
        None => Ok(std::thread::available_parallelism().map_or(1, NonZeroUsize::get)),
    }
}

/// A batch's rows, `[N, T, n_out]`, and per run None or its error's sentence.
type Batch<'py> = (Bound<'py, PyArray3<f64>>, Vec<Option<String>>);

/// Runs `values.shape[0]` runs of `model` in parallel; see `attitude.simulate_batch`.
/// Returns the `[N, T, n_out]` array and, per run, None or its error's sentence.
#[pyfunction]
#[pyo3(signature = (model, values, names, stop_time=None, dt=None, *, outputs=None, tolerance=None, threads=None, on_error="raise"))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one per setting.
pub fn simulate_batch<'py>(
    py: Python<'py>,
    model: &str,
    values: PyReadonlyArray2<'py, f64>,
    names: Vec<String>,
    stop_time: Option<f64>,
    dt: Option<f64>,
    outputs: Option<Vec<String>>,
    tolerance: Option<f64>,
    threads: Option<usize>,
    on_error: &str,
) -> PyResult<Batch<'py>> {
    let stop_on_error = match on_error {
        "raise" => true,
        "record" => false,
        other => {
            return Err(PyValueError::new_err(format!(
                "on_error must be \"raise\" or \"record\", not {other:?}"
            )));
        }
    };
    let mut base = base_scenario(model).map_err(scenario_error)?;
    if let Some(t) = stop_time {
        base.set_stop_time(t).map_err(scenario_error)?;
    }
    if let Some(dt) = dt {
        base.set_output_interval(dt).map_err(scenario_error)?;
    }
    if let Some(tol) = tolerance {
        base.set_tolerance(tol).map_err(scenario_error)?;
    }
    let shape = values.shape();
    let (n, k) = (shape[0], shape[1]);
    if k != names.len() {
        return Err(PyValueError::new_err(format!(
            "values has {k} columns but {} names were given",
            names.len()
        )));
    }
    for (k, name) in names.iter().enumerate() {
        if names[..k].contains(name) {
            return Err(PyValueError::new_err(format!(
                "{name} is named twice in names, so one of its columns would be overwritten by the other"
            )));
        }
        check_settable(&base, name)?;
    }
    let kept = kept_columns(&base, outputs.as_deref())?;
    let t = scenario::output_times(base.stop_time, base.output_interval)
        .map_err(scenario_error)?
        .len();
    let mut out = crate::buffer::filled(&[n, t, kept.len()], f64::NAN, "the batch")?;
    let mut copied = crate::buffer::filled(&[n, k], 0.0, "the batch's values")?;
    for (slot, &v) in copied.iter_mut().zip(values.as_array().iter()) {
        *slot = v;
    }
    let values = copied;
    let threads = thread_count(threads)?;
    let per_run = t * kept.len();
    let (out, errors) = py.detach(|| {
        let errors = if n == 0 || per_run == 0 {
            (0..n).map(|_| None).collect()
        } else {
            run_all(&base, &names, &kept, &values, n, &mut out, threads, stop_on_error)
        };
        (out, errors)
    });
    let sentences: Vec<Option<String>> = errors.iter().map(|e| e.as_ref().map(ToString::to_string)).collect();
    if stop_on_error && let Some((i, e)) = errors.into_iter().enumerate().find_map(|(i, e)| e.map(|e| (i, e))) {
        return Err(with_context(py, scenario_error(e), &format!("run {i}")));
    }
    let array = PyArray1::from_vec(py, out).reshape([n, t, kept.len()])?;
    Ok((array, sentences))
}

/// Refuses a name `attitude.simulate_batch` cannot set (an output, an unknown name)
/// with the scenario's own sentence, before any run starts.
fn check_settable(base: &Scenario, name: &str) -> PyResult<()> {
    let d = base.model.description;
    let variable = d.variables().find(|p| p.variable.name == name);
    match base.clone().set(name, variable.map_or(0.0, |p| p.variable.start)) {
        Ok(()) => Ok(()),
        Err(e) if variable.is_none() => Err(PyKeyError::new_err(e.to_string())),
        Err(e) => Err(scenario_error(e)),
    }
}

/// The times [s] a run to `stop_time` with rows every `dt` writes its rows at (and
/// `simulate_batch` its `T` rows): k dt below the stop time, then the stop time.
#[pyfunction]
pub fn output_times<'py>(py: Python<'py>, stop_time: f64, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let times = scenario::output_times(stop_time, dt).map_err(scenario_error)?;
    Ok(PyArray1::from_vec(py, times))
}
