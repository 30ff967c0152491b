//! `attitude`: run the chapter's examples as scenarios, print CSV, draw figures,
//! compute principal axes, design impulsive maneuvers, evaluate the atmosphere and
//! gravity, and package the models as FMUs.

mod atmosphere_command;
mod campaign_command;
mod docs_command;
mod fmu_package;
mod gravity_command;
mod inertia_command;
mod maneuver_command;
mod modes_command;
mod run_command;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "attitude",
    version,
    about = "Attitude-dynamics plants: scenarios, figures, inertia, FMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in scenarios and the models.
    List,
    /// Run a built-in scenario or a scenario file, writing CSV and/or a figure.
    Run(run_command::RunArgs),
    /// Principal moments and axes C_p of an inertia tensor (eq. 13.31), optionally
    /// moved to another point by the parallel-axes theorem first.
    Inertia(inertia_command::InertiaArgs),
    /// Design an impulsive maneuver in closed form: spin-axis (eq. 13.60-13.64) or
    /// rest-to-rest (eq. 13.56-13.59).
    #[command(subcommand_required = true)]
    Maneuver(maneuver_command::ManeuverArgs),
    /// U.S. Standard Atmosphere 1976 at geometric altitudes [m]: temperature, pressure,
    /// density, speed of sound.
    Atmosphere(atmosphere_command::AtmosphereArgs),
    /// Oblate-Earth gravity (zonal J2-J4) at a radius [m] and geocentric latitude [deg]:
    /// g_c (down) and g_delta (north).
    Gravity(gravity_command::GravityArgs),
    /// Write FMI 2.0 / 3.0 FMUs (Model Exchange and Co-Simulation) of every model and
    /// controller, closed loops as SSP packages, cross-check artifacts (after `cargo build --release --workspace`).
    Fmu(fmu_package::FmuArgs),
    /// Linear modes of a scenario's model about its equilibrium: eigenvalues, natural
    /// frequency, damping, period, time constant and settling time, named where the
    /// model can tell.
    Modes(modes_command::ModesArgs),
    /// Write the models' reference pages (docs/models/<Model>.md) from their declarations.
    Docs(docs_command::DocsArgs),
    /// A Monte Carlo campaign: dispersed runs of a scenario, open or closed loop, on
    /// every core, into runs.parquet, summary.json and figures; `rerun` one run again.
    Campaign(campaign_command::CampaignArgs),
}

fn list() {
    println!("Scenarios:");
    for (name, text) in attitude::scenario::BUILTIN {
        let title = attitude::scenario::Scenario::from_toml(text)
            .map(|s| s.title)
            .unwrap_or_else(|e| format!("(invalid: {e})"));
        println!("  {name:<10} {title}");
    }
    println!("Models:");
    for e in attitude::models::CATALOG {
        let d = e.description;
        println!(
            "  {:<18} {} states, {} inputs, {} parameters, {} outputs",
            d.name,
            d.states.len(),
            d.inputs.len(),
            d.parameters.len(),
            d.outputs.len()
        );
    }
}

/// A usage error as one line, "attitude: <what clap says>; see <command> --help", with
/// clap's own kind of exit status (help and version print as clap prints them).
fn parse() -> Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    Cli::try_parse().map_err(|e| match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            // Help that cannot be written to standard output (`attitude --help | true`)
            // fails as a command's output does, rather than vanishing with status 0.
            if let Err(why) = e.print()
                && !e.use_stderr()
            {
                eprintln!("attitude: cannot write to standard output: {why}");
                return ExitCode::FAILURE;
            }
            ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
        }
        _ => {
            // clap's first paragraph is the error (a list of missing arguments runs
            // on over indented lines); usage and tips follow a blank line.
            let text = e.render().to_string();
            let paragraph: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let what = paragraph.join(" ");
            let what = what.trim_start_matches("error:").trim();
            eprintln!("attitude: {what}; see {} --help", command_path());
            ExitCode::from(2)
        }
    })
}

/// "attitude run", "attitude maneuver spin-axis": the subcommands named on the
/// command line, for pointing at the right --help.
fn command_path() -> String {
    use clap::CommandFactory;
    let mut command = Cli::command();
    let mut path = vec!["attitude".to_string()];
    for arg in std::env::args().skip(1) {
        let Some(sub) = command.find_subcommand(&arg).cloned() else {
            break;
        };
        path.push(arg);
        command = sub;
    }
    path.join(" ")
}

fn dispatch(command: Command) -> Result<(), String> {
    match command {
        Command::List => {
            list();
            Ok(())
        }
        Command::Run(args) => run_command::run(args),
        Command::Inertia(args) => inertia_command::run(args),
        Command::Maneuver(args) => maneuver_command::run(args),
        Command::Atmosphere(args) => atmosphere_command::run(args),
        Command::Gravity(args) => gravity_command::run(args),
        Command::Fmu(args) => fmu_package::run(args),
        Command::Modes(args) => modes_command::run(args),
        Command::Docs(args) => docs_command::run(args),
        Command::Campaign(args) => campaign_command::run(args),
    }
}

/// What `println!` panics with when standard output is closed or full.
const STDOUT_FAILURE: &str = "failed printing to stdout";

fn is_stdout_failure(payload: &(dyn std::any::Any + Send)) -> bool {
    attitude::simulator::panic_message(payload).starts_with(STDOUT_FAILURE)
}

/// Runs `command`, turning a failed write to standard output (`attitude fmu | head`
/// closes the pipe; `println!` then panics) into the one-line error every other
/// failure is, instead of a panic message and a backtrace.
fn with_stdout_failures_as_errors(command: impl FnOnce() -> Result<(), String>) -> Result<(), String> {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !is_stdout_failure(info.payload()) {
            default_hook(info);
        }
    }));
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(command)).unwrap_or_else(|payload| {
        if !is_stdout_failure(payload.as_ref()) {
            std::panic::resume_unwind(payload);
        }
        let why = attitude::simulator::panic_message(payload.as_ref());
        Err(format!(
            "cannot write to standard output{}",
            why.strip_prefix(STDOUT_FAILURE).unwrap_or_default()
        ))
    })
}

fn main() -> ExitCode {
    let cli = match parse() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    match with_stdout_failures_as_errors(|| dispatch(cli.command)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("attitude: {message}");
            ExitCode::FAILURE
        }
    }
}
