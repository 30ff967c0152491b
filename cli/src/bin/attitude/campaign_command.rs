//! `attitude campaign SPEC.toml --out DIR`: a Monte Carlo campaign on every core,
//! with a progress bar on a terminal, Ctrl-C stopping it with what finished written
//! and `--resume` finishing it, or (`--dask ADDRESS`) on a Dask cluster through the
//! Python package; `attitude campaign rerun DIR --run K`: one run's
//! full trajectory as CSV and a figure.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use attitude::scenario::PlotPanel;
use attitude_campaign::engine::{Progress, run_local};
use attitude_campaign::{Campaign, rerun};
use attitude_cli::csv::write_csv;
use attitude_cli::plot::{check_png_path, plot_png};

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct CampaignArgs {
    #[command(subcommand)]
    command: Option<CampaignCommand>,
    /// The campaign file (TOML; the format is documented in the README and in
    /// attitude_campaign::spec).
    #[arg(required = true)]
    spec: Option<PathBuf>,
    /// Directory for the results: runs.parquet, summary.json, figures/, and the
    /// journal that --resume continues from.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Finish an interrupted campaign in --out: run only what its journal lacks.
    #[arg(long)]
    resume: bool,
    /// Run on the Dask cluster of this scheduler (tcp://HOST:8786), in chunks of
    /// about a second of work, through the Python package: `$ATTITUDE_PYTHON` (or
    /// python3) with `attitude` and `distributed` installed, as on the workers.
    #[arg(long, value_name = "ADDRESS", conflicts_with = "threads")]
    dask: Option<String>,
}

#[derive(clap::Subcommand)]
enum CampaignCommand {
    /// Run one run of a finished campaign again, writing its full trajectory.
    Rerun(RerunArgs),
}

#[derive(clap::Args)]
struct RerunArgs {
    /// The campaign's results directory.
    dir: PathBuf,
    /// The run's index.
    #[arg(long)]
    run: u64,
    /// CSV file (default DIR/run-K.csv), `-` for standard output.
    #[arg(long, value_name = "FILE|-")]
    csv: Option<String>,
    /// Figure (default DIR/run-K.png).
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

/// "1234/10000 runs  512.3 runs/s  3 failed  ETA 17 s", behind a bar of `width`.
fn progress_line(p: &Progress, width: usize) -> String {
    let share = p.done as f64 / p.total.max(1) as f64;
    let filled = ((share * width as f64) as usize).min(width);
    let rate = p.done_now as f64 / p.elapsed.as_secs_f64().max(1e-9);
    let eta = if rate > 0.0 {
        format!("{:.0} s", (p.total - p.done) as f64 / rate)
    } else {
        "-".into()
    };
    format!(
        "[{}{}] {}/{} runs  {:.1} runs/s  {} failed  ETA {eta}",
        "=".repeat(filled),
        " ".repeat(width - filled),
        p.done,
        p.total,
        rate,
        p.failed
    )
}

fn run_campaign(args: CampaignArgs) -> Result<(), String> {
    let (Some(spec), Some(out)) = (args.spec, args.out) else {
        return Err("attitude campaign needs SPEC.toml and --out DIR".into());
    };
    let campaign = Campaign::load(&spec).map_err(|e| format!("{}: {e}", spec.display()))?;
    if let Some(address) = &args.dask {
        return run_on_dask(&spec, &out, address, args.resume);
    }
    let stop = attitude_campaign::interrupt::stop_on_signals();
    let terminal = std::io::stderr().is_terminal();
    let mut show = |p: &Progress| {
        if terminal {
            eprint!("\r{}\x1b[K", progress_line(p, 30));
            let _ = std::io::stderr().flush();
        }
    };
    let report = run_local(&campaign, &out, args.threads, args.resume, stop, &mut show);
    if terminal {
        eprintln!();
    }
    let report = report.map_err(|e| e.to_string())?;
    print!("{}", report.summary.text());
    println!("wrote {}", out.display());
    if report.stopped {
        return Err(format!(
            "stopped after {} of {} runs; what finished is in {}, and --resume finishes it",
            report.summary.runs_done,
            report.summary.runs,
            out.display()
        ));
    }
    Ok(())
}

/// Runs the campaign on a Dask cluster through the Python package's driver
/// (`python -m attitude.campaign`), which prints the same summary and writes the
/// same files; its exit status is this command's.
fn run_on_dask(spec: &Path, out: &Path, address: &str, resume: bool) -> Result<(), String> {
    let python = std::env::var_os("ATTITUDE_PYTHON").unwrap_or_else(|| "python3".into());
    let mut command = std::process::Command::new(&python);
    command
        .args(["-m", "attitude.campaign"])
        .arg(spec)
        .arg("--out")
        .arg(out);
    command.args(["--dask", address]);
    if resume {
        command.arg("--resume");
    }
    let status = command.status().map_err(|e| {
        format!(
            "--dask runs the campaign through the Python package, but {} cannot be started: {e}; \
             set ATTITUDE_PYTHON to a Python with attitude and distributed installed",
            python.to_string_lossy()
        )
    })?;
    match status.code() {
        Some(0) => Ok(()),
        // The driver has said why; its status is the command's.
        Some(code) => std::process::exit(code),
        None => Err(format!(
            "the Dask driver ({}) was killed by a signal",
            python.to_string_lossy()
        )),
    }
}

/// The scenario's figure panels, or the plant's first three states where it has none.
fn panels(campaign: &Campaign) -> Vec<PlotPanel> {
    if !campaign.scenario.plot.is_empty() {
        return campaign.scenario.plot.clone();
    }
    let states = campaign.scenario.model.description.states;
    vec![PlotPanel {
        variables: states.iter().take(3).map(|v| v.name.to_string()).collect(),
        unit: None,
        relative: false,
        label: None,
        x: None,
        x_unit: None,
        x_label: None,
        time_range: None,
    }]
}

fn run_rerun(mut args: RerunArgs) -> Result<(), String> {
    // The folder's command runs and its files are written as the caller: only in a
    // folder nobody else can change.
    args.dir = attitude_campaign::out_dir::private_dir(&args.dir).map_err(|e| e.to_string())?;
    let campaign = rerun::campaign_in(&args.dir).map_err(|e| format!("{}: {e}", args.dir.display()))?;
    let plot = args
        .plot
        .clone()
        .unwrap_or_else(|| args.dir.join(format!("run-{}.png", args.run)));
    check_png_path(&plot)?;
    let (trajectory, failure) = rerun::rerun(&campaign, args.run).map_err(|e| e.to_string())?;
    let csv = args
        .csv
        .unwrap_or_else(|| args.dir.join(format!("run-{}.csv", args.run)).display().to_string());
    if csv == "-" {
        let stdout = std::io::stdout();
        let mut lock = stdout.lock();
        write_csv(&mut lock, &trajectory)
            .and_then(|()| lock.flush())
            .map_err(|e| format!("cannot write CSV: {e}"))?;
    } else {
        let file = std::fs::File::create(&csv).map_err(|e| format!("cannot create {csv}: {e}"))?;
        let mut out = std::io::BufWriter::new(file);
        write_csv(&mut out, &trajectory)
            .and_then(|()| out.flush())
            .map_err(|e| format!("cannot write {csv}: {e}"))?;
        eprintln!("wrote {} rows to {csv}", trajectory.rows.len());
    }
    // A run that failed before its first point has nothing to draw: its reason is the news.
    if trajectory.rows.is_empty()
        && let Some(why) = &failure
    {
        return Err(format!("run {} failed {why}; it has no points to draw", args.run));
    }
    let title = format!("{}: run {}", campaign.name, args.run);
    plot_png(&plot, &title, &trajectory, &panels(&campaign))?;
    eprintln!("wrote {}", plot.display());
    match failure {
        Some(why) => Err(format!("run {} failed {why}", args.run)),
        None => Ok(()),
    }
}

pub fn run(args: CampaignArgs) -> Result<(), String> {
    match args.command {
        Some(CampaignCommand::Rerun(rerun)) => run_rerun(rerun),
        None => run_campaign(args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn the_progress_line_says_runs_rate_failures_and_time_left() {
        let p = Progress {
            done: 250,
            total: 1000,
            failed: 3,
            done_now: 200,
            elapsed: Duration::from_secs(4),
        };
        assert_eq!(
            progress_line(&p, 8),
            "[==      ] 250/1000 runs  50.0 runs/s  3 failed  ETA 15 s"
        );
    }
}
