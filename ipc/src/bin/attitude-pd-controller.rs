//! attitude-pd-controller: slews a RigidSpacecraft plant on a plant server to a
//! reference attitude with the catalog's quaternion-feedback PD controller
//! (`AttitudePdController`), in lockstep, timing every step's round trip.
//!
//! With `--plant HANDLE` it drives a plant it did not create (the handle an
//! `attitude campaign` hands its external controller, with the campaign's `--step`
//! and the stop time as `--duration`): it attaches, steps from the plant's time to
//! the duration, and leaves the plant to its creator; `--parameter NAME=VALUE`
//! sets a controller parameter (the nominal inertia the gains are scaled with, say)
//! over the plant's start values.
//!
//! The last line it prints is exactly
//! `final attitude error: E rad, steps: N, rtt p50: A us, p99: B us`.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use attitude::kinematics::quaternion_from_euler313;
use attitude_ipc::controller::{CatalogController, attitude_error_rad};
use attitude_ipc::record::RecordWriter;
use attitude_ipc::service::{ServiceArgs, WaitMode};
use attitude_ipc::{ClientOptions, PlantClient, PlantHandle, PlantSpec};
use clap::Parser;

/// The model this controller is written for, and the catalog controller it uses.
const MODEL: &str = "RigidSpacecraft";
const CONTROLLER: &str = "AttitudePdController";

/// Slew a rigid spacecraft on an attitude-plant-server with PD control.
#[derive(Debug, Parser)]
#[command(version)]
// clap prints these doc comments as --help, where a unit in brackets ("[s]") must read
// as written, not escaped for rustdoc, which takes it for a link.
#[allow(rustdoc::broken_intra_doc_links)]
struct Args {
    #[command(flatten)]
    meet: ServiceArgs,
    /// Initial attitude as 3-1-3 Euler angles PSI,THETA,PHI [deg]; the body starts at rest.
    #[arg(
        long,
        value_name = "PSI,THETA,PHI",
        default_value = "40,60,30",
        allow_hyphen_values = true
    )]
    initial_euler313_deg: String,
    /// Reference attitude as 3-1-3 Euler angles PSI,THETA,PHI [deg].
    #[arg(
        long,
        value_name = "PSI,THETA,PHI",
        default_value = "0,0,0",
        allow_hyphen_values = true
    )]
    reference_euler313_deg: String,
    /// Closed-loop natural frequency [rad/s].
    #[arg(long, default_value_t = 0.6)]
    natural_frequency: f64,
    /// Closed-loop damping ratio [1].
    #[arg(long, default_value_t = 0.9)]
    damping: f64,
    /// Simulated time [s].
    #[arg(long, default_value_t = 30.0)]
    duration: f64,
    /// Communication step [s].
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Write every step (time, inputs, all outputs) to this CSV file.
    #[arg(long, value_name = "FILE")]
    record: Option<std::path::PathBuf>,
    /// Give up on a response after this many milliseconds (at least 1).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..))]
    deadline_ms: u64,
    /// How to wait for each response: busy-poll, blocking or hybrid.
    #[arg(long, value_enum, default_value_t = WaitMode::BusyPoll)]
    wait: WaitMode,
    /// Wait this many seconds for the server to appear.
    #[arg(long, default_value_t = 10.0)]
    connect_timeout: f64,
    /// Drive the existing plant of this handle (created by another client, which
    /// lets this one drive it) instead of creating one; the initial attitude is the plant's.
    #[arg(long, value_name = "HANDLE")]
    plant: Option<u64>,
    /// A controller parameter NAME=VALUE, set after the plant's values and the gains
    /// (repeatable).
    #[arg(long = "parameter", value_name = "NAME=VALUE")]
    parameters: Vec<String>,
}

/// Connects, creates the plant at rest at the initial attitude, slews it, summarises.
fn run(args: &Args) -> Result<String, String> {
    let q0 = quaternion(&args.initial_euler313_deg, "--initial-euler313-deg")?;
    let reference = quaternion(&args.reference_euler313_deg, "--reference-euler313-deg")?;
    check_times(args)?;
    let overrides = [
        ("omega_x", 0.0),
        ("omega_y", 0.0),
        ("omega_z", 0.0),
        ("q1", q0[0]),
        ("q2", q0[1]),
        ("q3", q0[2]),
        ("q4", q0[3]),
    ];
    let mut client = PlantClient::connect_with(&args.meet.service, client_options(args)?).map_err(|e| e.to_string())?;
    let mut plant = match args.plant {
        Some(handle) => client
            .attach(handle, MODEL)
            .map_err(|e| format!("attaching to plant {handle} failed: {e}"))?,
        None => {
            let spec = PlantSpec {
                overrides: overrides.to_vec(),
                ..PlantSpec::model(MODEL)
            };
            client
                .create_plant(&spec)
                .map_err(|e| format!("creating the plant failed: {e}"))?
        }
    };
    let extra = parameters(&args.parameters)?;
    let mut settings = vec![
        ("omega_n", args.natural_frequency),
        ("zeta", args.damping),
        ("q1_ref", reference[0]),
        ("q2_ref", reference[1]),
        ("q3_ref", reference[2]),
        ("q4_ref", reference[3]),
    ];
    settings.extend(extra.iter().map(|(n, v)| (n.as_str(), *v)));
    let mut controller = CatalogController::for_plant(CONTROLLER, &plant, &settings).map_err(|e| e.to_string())?;
    let mut record = args
        .record
        .as_deref()
        .map(|path| {
            // An attached plant was created by another client with what it chose.
            let sent: &[(&str, f64)] = if args.plant.is_some() { &[] } else { &overrides };
            open_record(path, &plant, sent, args.step)
        })
        .transpose()?;
    let rtt_ns = slew(args, &mut client, &mut plant, &mut controller, record.as_mut())?;
    if let Some(w) = record {
        w.finish().map_err(record_error)?;
    }
    let q = ["q1", "q2", "q3", "q4"].map(|n| plant.output(n).unwrap_or(f64::NAN));
    if args.plant.is_none() {
        let _ = client.destroy(plant);
    }
    Ok(summary(attitude_error_rad(&reference, &q), rtt_ns))
}

/// `--parameter NAME=VALUE` options as pairs.
fn parameters(options: &[String]) -> Result<Vec<(String, f64)>, String> {
    options
        .iter()
        .map(|o| {
            o.split_once('=')
                .and_then(|(n, v)| Some((n.trim().to_string(), v.trim().parse::<f64>().ok()?)))
                .ok_or_else(|| format!("--parameter must be NAME=VALUE with a number but is \"{o}\""))
        })
        .collect()
}

fn check_times(args: &Args) -> Result<(), String> {
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(format!(
            "--step must be a positive number of seconds but is {}",
            args.step
        ));
    }
    if !(args.duration.is_finite() && args.duration >= 0.0) {
        return Err(format!(
            "--duration must be a non-negative number of seconds but is {}",
            args.duration
        ));
    }
    Ok(())
}

/// Steps the plant over the duration with the controller's torque held over each
/// step; returns every round trip \[ns\].
fn slew(
    args: &Args,
    client: &mut PlantClient,
    plant: &mut PlantHandle,
    controller: &mut CatalogController,
    mut record: Option<&mut RecordWriter<BufWriter<File>>>,
) -> Result<Vec<u64>, String> {
    // An attached plant may not start at 0: step from its time to the duration.
    let steps = ((args.duration - plant.time_s()) / args.step).round().max(0.0) as usize;
    let mut rtt_ns = Vec::with_capacity(steps.min(1 << 20));
    let mut torque = vec![0.0; plant.layout().n_inputs()];
    for _ in 0..steps {
        controller
            .command(plant.outputs(), &mut torque)
            .map_err(|e| e.to_string())?;
        let start = Instant::now();
        client
            .step(plant, &torque, args.step)
            .map_err(|e| format!("the step failed: {e}"))?;
        rtt_ns.push(start.elapsed().as_nanos() as u64);
        if let Some(w) = record.as_mut() {
            w.row(plant.time_s(), &torque, plant.outputs()).map_err(record_error)?;
        }
    }
    Ok(rtt_ns)
}

fn client_options(args: &Args) -> Result<ClientOptions, String> {
    Ok(ClientOptions {
        deadline: Duration::from_millis(args.deadline_ms),
        connect_timeout: Duration::try_from_secs_f64(args.connect_timeout)
            .map_err(|_| "--connect-timeout must be a non-negative number of seconds".to_string())?,
        iox2_prefix: args.meet.iox2_prefix.clone(),
        wait: args.wait,
        ..ClientOptions::default()
    })
}

/// The attitude quaternion of three comma-separated 3-1-3 Euler angles \[deg\].
fn quaternion(text: &str, what: &str) -> Result<[f64; 4], String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{what} must be three comma-separated numbers of degrees but is \"{text}\""))?;
    match values.as_slice() {
        [a, b, c] if values.iter().all(|v| v.is_finite()) => {
            Ok(quaternion_from_euler313(a.to_radians(), b.to_radians(), c.to_radians()))
        }
        _ => Err(format!(
            "{what} must be three comma-separated finite numbers of degrees but is \"{text}\""
        )),
    }
}

fn open_record(
    path: &Path,
    plant: &PlantHandle,
    overrides: &[(&str, f64)],
    step_s: f64,
) -> Result<RecordWriter<BufWriter<File>>, String> {
    let file = File::create(path).map_err(|e| format!("the record file {} cannot be created: {e}", path.display()))?;
    let inputs: Vec<&str> = plant.layout().input_names().iter().map(String::as_str).collect();
    let outputs: Vec<&str> = plant.layout().output_names().iter().map(String::as_str).collect();
    RecordWriter::new(BufWriter::new(file), MODEL, overrides, step_s, &inputs, &outputs).map_err(record_error)
}

fn record_error(e: std::io::Error) -> String {
    format!("the record file cannot be written: {e}")
}

/// The last line: the final error and the round trips' median and 99th percentile.
fn summary(error_rad: f64, mut rtt_ns: Vec<u64>) -> String {
    rtt_ns.sort_unstable();
    let n = rtt_ns.len();
    let percentile_us = |p: f64| rtt_ns[((p * n as f64).ceil() as usize).clamp(1, n) - 1] as f64 / 1e3;
    if n == 0 {
        return format!("final attitude error: {error_rad:.3e} rad, steps: 0 (no round trips to time)");
    }
    format!(
        "final attitude error: {error_rad:.3e} rad, steps: {n}, rtt p50: {:.2} us, p99: {:.2} us",
        percentile_us(0.50),
        percentile_us(0.99)
    )
}

fn main() -> ExitCode {
    // iceoryx2 warns on every start that no config file exists; show only errors
    // unless IOX2_LOG_LEVEL asks for more.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    match run(&args) {
        Ok(summary) => {
            println!("{summary}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("attitude-pd-controller: {e}.");
            ExitCode::FAILURE
        }
    }
}
