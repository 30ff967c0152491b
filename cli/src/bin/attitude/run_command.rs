//! `attitude run`: a scenario to CSV and a figure.

use std::io::Write;
use std::path::PathBuf;

use attitude::scenario::{Scenario, run as run_scenario};
use attitude_cli::csv::write_csv;
use attitude_cli::plot::plot_png;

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
    /// Write CSV to FILE, or `-` for standard output (the default when no --plot is given).
    #[arg(long, value_name = "FILE|-")]
    csv: Option<String>,
    /// Draw the scenario's main outputs against time into a PNG.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

/// `NAME=VALUE`, the value a number or (for a Boolean) `true`/`false`.
pub fn parse_assignment(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set {text}: expected NAME=VALUE"))?;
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
    let trajectory = run_scenario(&scenario).map_err(|e| e.to_string())?;
    let csv_target = match (&args.csv, &args.plot) {
        (Some(target), _) => Some(target.as_str()),
        (None, None) => Some("-"),
        (None, Some(_)) => None,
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
    Ok(())
}
