//! attitude-plant-monitor: follows a plant server's telemetry and prints or records
//! every plant's outputs after every step.
//!
//! It never slows the server down: the topic drops a slow subscriber's oldest
//! samples, and the monitor counts what it lost from the samples' serial numbers.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use attitude::format::Short;
use attitude::models;
use attitude_ipc::service::ServiceArgs;
use attitude_ipc::telemetry::{TelemetryFeed, TelemetrySample};
use clap::Parser;

/// Print or record the outputs a plant server publishes after every step.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    #[command(flatten)]
    meet: ServiceArgs,
    /// Only this plant (its public number, 1 for the server's first plant).
    #[arg(long)]
    plant: Option<u64>,
    /// Stop after this many samples.
    #[arg(long)]
    count: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long, default_value_t = f64::INFINITY)]
    duration: f64,
    /// Write every sample to this CSV file (plant, model, time, then the outputs by
    /// name) instead of printing it.
    #[arg(long, value_name = "FILE")]
    csv: Option<std::path::PathBuf>,
    /// Wait this many seconds for the server's telemetry topic to appear.
    #[arg(long, default_value_t = 10.0)]
    connect_timeout: f64,
    /// Stream the telemetry into a 3D view in Rerun instead (a spawned viewer, or the
    /// .rrd FILE given), through the Python package: runs `python -m attitude.monitor
    /// --rerun` ($ATTITUDE_PYTHON, else python3) with `attitude[view]` installed. A
    /// slow viewer loses samples, counted; the server never waits.
    #[arg(long, value_name = "FILE.rrd", num_args = 0..=1, default_missing_value = "", conflicts_with = "csv")]
    rerun: Option<String>,
}

/// `--rerun`: the Python package's monitor with the same service, plant and limits.
fn run_rerun(args: &Args, rrd: &str) -> Result<String, String> {
    let python = std::env::var_os("ATTITUDE_PYTHON").unwrap_or_else(|| "python3".into());
    let mut command = std::process::Command::new(&python);
    command.args(["-m", "attitude.monitor", "--rerun", "--service", &args.meet.service]);
    if let Some(prefix) = &args.meet.iox2_prefix {
        command.args(["--iox2-prefix", prefix]);
    }
    if let Some(plant) = args.plant {
        command.arg(format!("--plant={plant}"));
    }
    if let Some(count) = args.count {
        command.arg(format!("--count={count}"));
    }
    if args.duration.is_finite() {
        command.arg(format!("--duration={:?}", args.duration));
    }
    command.arg(format!("--connect-timeout={:?}", args.connect_timeout));
    if !rrd.is_empty() {
        command.args(["--rrd", rrd]);
    }
    let shown = python.to_string_lossy().into_owned();
    let status = command.status().map_err(|e| {
        format!(
            "--rerun needs Python with the attitude package (pip install './python[view]'): cannot run {shown}: {e}"
        )
    })?;
    if status.success() {
        Ok("the Rerun monitor ended".to_string())
    } else {
        Err(format!("--rerun: `{shown} -m attitude.monitor` failed ({status})"))
    }
}

fn names_of(model: &str) -> Vec<&'static str> {
    models::find(model).map_or_else(Vec::new, |e| {
        e.description
            .states
            .iter()
            .chain(e.description.outputs)
            .map(|v| v.name)
            .collect()
    })
}

/// Follows the telemetry until the duration, the count or a signal ends it.
fn run(args: &Args) -> Result<String, String> {
    if args.duration.is_nan() || args.duration <= 0.0 {
        return Err(format!(
            "--duration must be a positive number of seconds but is {}",
            args.duration
        ));
    }
    // A negative or NaN timeout waits not at all, an infinite one forever.
    let forever = args.connect_timeout > 0.0;
    let timeout = Duration::try_from_secs_f64(args.connect_timeout).unwrap_or(if forever {
        Duration::MAX
    } else {
        Duration::ZERO
    });
    let feed = TelemetryFeed::open(&args.meet.service, args.meet.iox2_prefix.as_deref(), timeout)
        .map_err(|e| e.to_string())?;
    let mut out = match &args.csv {
        Some(p) => Output::Csv {
            file: BufWriter::new(File::create(p).map_err(|e| format!("{} cannot be created: {e}", p.display()))?),
            header_written: false,
        },
        None => Output::Terminal,
    };
    let (mut seen, mut lost, mut last_sample): (u64, u64, Option<u64>) = (0, 0, None);
    let begun = Instant::now();
    while begun.elapsed().as_secs_f64() < args.duration && args.count.is_none_or(|c| seen < c) {
        if feed.stop_requested() {
            break; // SIGINT/SIGTERM
        }
        let Some(sample) = feed.receive().map_err(|e| e.to_string())? else {
            std::thread::sleep(Duration::from_micros(200));
            continue;
        };
        // Samples are numbered over the whole topic: a gap is what the topic dropped.
        if let Some(prev) = last_sample {
            lost += sample.sample.saturating_sub(prev + 1);
        }
        last_sample = Some(sample.sample);
        if args.plant.is_none_or(|p| p == sample.plant) {
            seen += 1;
            out.write(&sample)?;
        }
    }
    out.finish()?;
    Ok(format!("monitor: {seen} samples received, {lost} lost"))
}

/// Where the samples go: a CSV file, or one line each on the terminal.
enum Output {
    Csv {
        file: BufWriter<File>,
        header_written: bool,
    },
    Terminal,
}

impl Output {
    fn write(&mut self, sample: &TelemetrySample) -> Result<(), String> {
        let names = names_of(sample.model());
        match self {
            Output::Csv { file, header_written } => {
                if !*header_written {
                    write!(file, "plant,model,time_s")
                        .and_then(|_| names.iter().try_for_each(|n| write!(file, ",{n}")))
                        .and_then(|_| writeln!(file))
                        .map_err(|e| e.to_string())?;
                    *header_written = true;
                }
                csv_row(file, sample).map_err(|e| format!("the CSV file cannot be written: {e}"))
            }
            Output::Terminal => {
                let mut line = format!("plant {} {} t = {} s:", sample.plant, sample.model(), Short(sample.t_s));
                for (i, v) in sample.outputs().iter().enumerate() {
                    line.push_str(&format!(" {}={}", names.get(i).unwrap_or(&"?"), Short(*v)));
                }
                // A closed terminal is not the monitor's failure: it stops at its limit.
                let _ = writeln!(std::io::stdout().lock(), "{line}");
                Ok(())
            }
        }
    }

    fn finish(self) -> Result<(), String> {
        match self {
            Output::Csv { mut file, .. } => file.flush().map_err(|e| format!("the CSV file cannot be written: {e}")),
            Output::Terminal => Ok(()),
        }
    }
}

/// One sample as a CSV row, every number exact (`{:?}`).
fn csv_row(w: &mut impl Write, sample: &TelemetrySample) -> std::io::Result<()> {
    write!(w, "{},{},{:?}", sample.plant, sample.model(), sample.t_s)?;
    for v in sample.outputs() {
        write!(w, ",{v:?}")?;
    }
    writeln!(w)
}

fn main() -> ExitCode {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    let outcome = match &args.rerun {
        Some(rrd) => run_rerun(&args, rrd),
        None => run(&args),
    };
    match outcome {
        Ok(summary) => {
            eprintln!("{summary}.");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("attitude-plant-monitor: {e}.");
            ExitCode::FAILURE
        }
    }
}
