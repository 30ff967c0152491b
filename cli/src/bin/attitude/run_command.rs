//! `attitude run`: a scenario to CSV and a figure.

use std::io::Write;
use std::path::PathBuf;

use attitude::scenario::{Scenario, run as run_scenario};
use attitude_cli::csv::write_csv;
use attitude_cli::plot::{check_png_path, plot_png};

#[derive(clap::Args)]
pub struct RunArgs {
    /// Built-in scenario name (see `attitude list`) or path to a scenario TOML file.
    scenario: String,
    /// Override a parameter, an equilibrium state or (for the whole run) an input, e.g.
    /// `J_xx=500`, `n_wheels=2`, `flag=true`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Stop time [s].
    #[arg(long, allow_negative_numbers = true)]
    stop_time: Option<f64>,
    /// Output interval [s].
    #[arg(long, allow_negative_numbers = true)]
    output_interval: Option<f64>,
    /// Relative integration tolerance (DP5(4)).
    #[arg(long, allow_negative_numbers = true)]
    tolerance: Option<f64>,
    /// Write CSV to FILE, or `-` for standard output (the default when neither --plot
    /// nor --rerun is given).
    #[arg(long, value_name = "FILE|-")]
    csv: Option<String>,
    /// Draw the scenario's main outputs against time into a PNG.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Write a 3D view of the run (Rerun's .rrd; `rerun FILE.rrd` opens it) through the
    /// Python package: runs `python -m attitude.view` ($ATTITUDE_PYTHON, else python3)
    /// with `attitude[view]` installed.
    #[arg(long, value_name = "FILE.rrd")]
    rerun: Option<PathBuf>,
}

/// `NAME=VALUE`, the value a number or (for a Boolean) `true`/`false`.
pub fn parse_assignment(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set {text}: expected NAME=VALUE"))?;
    if name.trim().is_empty() {
        return Err(format!("--set {text}: expected NAME=VALUE but the name is empty"));
    }
    let value = match value.trim() {
        "true" => 1.0,
        "false" => 0.0,
        v => v
            .parse()
            .map_err(|_| format!("--set {text}: {value} is not a number, true or false"))?,
    };
    Ok((name.trim().to_string(), value))
}

pub fn run(args: RunArgs) -> Result<(), String> {
    let mut scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    for assignment in &args.set {
        let (name, value) = parse_assignment(assignment)?;
        scenario.set(&name, value).map_err(|e| e.to_string())?;
    }
    if let Some(t) = args.stop_time {
        scenario.set_stop_time(t).map_err(|e| e.to_string())?;
    }
    if let Some(dt) = args.output_interval {
        scenario.set_output_interval(dt).map_err(|e| e.to_string())?;
    }
    if let Some(tol) = args.tolerance {
        scenario.set_tolerance(tol).map_err(|e| e.to_string())?;
    }
    if let Some(path) = &args.plot {
        check_png_path(path)?;
    }
    let trajectory = run_scenario(&scenario).map_err(|e| e.to_string())?;
    let csv_target = match (&args.csv, args.plot.is_some() || args.rerun.is_some()) {
        (Some(target), _) => Some(target.as_str()),
        (None, false) => Some("-"),
        (None, true) => None,
    };
    match csv_target {
        Some("-") => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            write_csv(&mut lock, &trajectory)
                .and_then(|_| lock.flush())
                .map_err(|e| format!("cannot write CSV: {e}"))?;
        }
        Some(path) => {
            let file = std::fs::File::create(path).map_err(|e| format!("cannot create {path}: {e}"))?;
            let mut out = std::io::BufWriter::new(file);
            write_csv(&mut out, &trajectory)
                .and_then(|_| out.flush())
                .map_err(|e| format!("cannot write {path}: {e}"))?;
            eprintln!("wrote {} rows to {path}", trajectory.rows.len());
        }
        None => {}
    }
    if let Some(path) = &args.plot {
        let title = if scenario.title.is_empty() {
            scenario.name.clone()
        } else {
            scenario.title.clone()
        };
        plot_png(path, &title, &trajectory, &scenario.plot)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.rerun {
        write_rerun(&args, path)?;
    }
    Ok(())
}

/// The run's 3D view into `path`, by the Python package: it runs the same scenario
/// with the same overrides on the same engine (so the numbers are this run's, bit
/// for bit) and logs it with the Rerun SDK.
fn write_rerun(args: &RunArgs, path: &std::path::Path) -> Result<(), String> {
    let python = std::env::var_os("ATTITUDE_PYTHON").unwrap_or_else(|| "python3".into());
    let mut command = std::process::Command::new(&python);
    command.args(["-m", "attitude.view", &args.scenario]);
    for assignment in &args.set {
        command.arg(format!("--set={assignment}"));
    }
    let options = [
        ("--stop-time", args.stop_time),
        ("--output-interval", args.output_interval),
        ("--tolerance", args.tolerance),
    ];
    for (option, value) in options {
        if let Some(v) = value {
            command.arg(format!("{option}={v:?}"));
        }
    }
    command.arg("--rrd").arg(path);
    let shown = python.to_string_lossy().into_owned();
    let status = command.status().map_err(|e| {
        format!(
            "--rerun needs Python with the attitude package (pip install './python[view]'): cannot run {shown}: {e}"
        )
    })?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "--rerun: `{shown} -m attitude.view` failed ({status}); it needs the attitude package with its view extra (pip install './python[view]')"
        ))
    }
}
