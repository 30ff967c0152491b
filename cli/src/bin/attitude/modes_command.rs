//! `attitude modes`: the linear modes of a scenario's model about its equilibrium.

use std::path::PathBuf;

use attitude::analysis::modes::{ModalAnalysis, analyse, state_indices};
use attitude::format::Short;
use attitude::scenario::{Scenario, equilibrium_plant};
use attitude_cli::plot::check_png_path;
use attitude_cli::plot_modes::plot_eigenvalues;

use crate::run_command::parse_assignment;

#[derive(clap::Args)]
pub struct ModesArgs {
    /// Built-in scenario name (see `attitude list`) or path to a scenario TOML file;
    /// its equilibrium ([initial], without the disturbance) is linearised.
    scenario: String,
    /// Override a parameter, an equilibrium state or an input, e.g. `J_xx=500`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Linearise only these states (comma separated), holding the others, e.g. the
    /// body rates of a steady spin whose attitude keeps turning (default: the
    /// scenario's `mode_states`, else all).
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    states: Vec<String>,
    /// Print JSON: {"eigenvalues": [[re, im], ...], "modes": [{"name", "omega_n", "zeta",
    /// "period", "time_constant", "settling_time"}, ...]}.
    #[arg(long)]
    json: bool,
    /// Draw the eigenvalues in the complex plane, with their names, into a PNG.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

pub fn run(args: ModesArgs) -> Result<(), String> {
    let mut scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    for assignment in &args.set {
        let (name, value) = parse_assignment(assignment)?;
        scenario.set(&name, value).map_err(|e| e.to_string())?;
    }
    if let Some(path) = &args.plot {
        check_png_path(path)?;
    }
    let mut plant = equilibrium_plant(&scenario).map_err(|e| e.to_string())?;
    let mut names: Vec<&str> = args.states.iter().map(|s| s.trim()).filter(|s| !s.is_empty()).collect();
    if names.is_empty() {
        // The scenario's own choice: the states that are steady at its equilibrium.
        names = scenario.mode_states.iter().map(String::as_str).collect();
    }
    let selected = if names.is_empty() {
        None
    } else {
        Some(state_indices(plant.as_ref(), &names).map_err(|e| e.to_string())?)
    };
    let analysis = analyse(plant.as_mut(), selected.as_deref()).map_err(|e| format!("{}: {e}", scenario.name))?;
    if args.json {
        println!("{}", json(&analysis));
    } else {
        print!("{}", table(&scenario, &analysis));
    }
    if let Some(path) = &args.plot {
        let title = format!(
            "Eigenvalues of {} ({}) about its equilibrium",
            scenario.name, scenario.model.description.name
        );
        plot_eigenvalues(path, &title, &analysis)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn json(a: &ModalAnalysis) -> String {
    let modes: Vec<serde_json::Value> = a
        .modes
        .iter()
        .map(|m| {
            serde_json::json!({
                "name": m.name,
                "omega_n": m.omega_n,
                "zeta": m.zeta,
                "period": m.period,
                "time_constant": m.time_constant,
                "settling_time": m.settling_time,
            })
        })
        .collect();
    let eigenvalues: Vec<[f64; 2]> = a.eigenvalues.iter().map(|&(re, im)| [re, im]).collect();
    serde_json::json!({ "eigenvalues": eigenvalues, "modes": modes }).to_string()
}

fn table(s: &Scenario, a: &ModalAnalysis) -> String {
    let cell = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| Short(v).to_string());
    let mut out = format!(
        "{} ({}), linearised about its equilibrium in {}:\n",
        s.name,
        s.model.description.name,
        a.states.join(", ")
    );
    out.push_str(&format!(
        "{:<18} {:>24} {:>13} {:>13} {:>13} {:>13} {:>13}\n",
        "mode", "eigenvalue (1/s)", "omega_n rad/s", "zeta", "period s", "time const s", "settling s"
    ));
    for m in &a.modes {
        let eigenvalue = if m.im > 0.0 {
            format!("{} ± {}i", Short(m.re), Short(m.im))
        } else {
            Short(m.re).to_string()
        };
        out.push_str(&format!(
            "{:<18} {:>24} {:>13} {:>13} {:>13} {:>13} {:>13}\n",
            m.name.unwrap_or("-"),
            eigenvalue,
            Short(m.omega_n).to_string(),
            cell(m.zeta),
            cell(m.period),
            cell(m.time_constant),
            cell(m.settling_time)
        ));
    }
    out
}
