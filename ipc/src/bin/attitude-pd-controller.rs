//! attitude-pd-controller: slews a RigidSpacecraft plant on a plant server to a
//! reference attitude with quaternion-feedback PD control, in lockstep, timing every
//! step's round trip.
//!
//! The last line it prints is exactly
//! `final attitude error: E rad, steps: N, rtt p50: A us, p99: B us`.

use std::fs::File;
use std::io::BufWriter;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use attitude::inertia::tensor;
use attitude::kinematics::quaternion_from_euler313;
use attitude::model::VariableGroup;
use attitude::models;
use attitude_ipc::controller::{PdController, attitude_error_rad};
use attitude_ipc::record::RecordWriter;
use attitude_ipc::service::{ServiceArgs, WaitMode};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use clap::Parser;

/// The model this controller is written for.
const MODEL: &str = "RigidSpacecraft";

/// Slew a rigid spacecraft on an attitude-plant-server with PD control.
#[derive(Debug, Parser)]
#[command(version)]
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
}

fn parse_angles(text: &str, what: &str) -> Result<[f64; 3], String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{what} must be three comma-separated numbers of degrees but is \"{text}\""))?;
    match values.as_slice() {
        [a, b, c] if values.iter().all(|v| v.is_finite()) => Ok([a.to_radians(), b.to_radians(), c.to_radians()]),
        _ => Err(format!(
            "{what} must be three comma-separated finite numbers of degrees but is \"{text}\""
        )),
    }
}

/// The p-quantile of sorted round trips [us]; `None` when there are none.
fn percentile_us(sorted_ns: &[u64], p: f64) -> Option<f64> {
    let n = sorted_ns.len();
    (n > 0).then(|| sorted_ns[((p * n as f64).ceil() as usize).clamp(1, n) - 1] as f64 / 1e3)
}

fn run(args: &Args) -> Result<String, String> {
    let initial = parse_angles(&args.initial_euler313_deg, "--initial-euler313-deg")?;
    let reference_angles = parse_angles(&args.reference_euler313_deg, "--reference-euler313-deg")?;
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
    let entry = models::find(MODEL).ok_or_else(|| format!("the model {MODEL} is not in the catalog"))?;
    let d = entry.description;
    let parameter = |name: &str| match d.find(name) {
        Some((VariableGroup::Parameter, i)) => Ok(d.parameters[i].start),
        _ => Err(format!("the model {MODEL} has no parameter named {name}")),
    };
    // The controller's model of the plant: the catalog defaults, which the plant uses.
    let j = tensor(
        parameter("J_xx")?,
        parameter("J_yy")?,
        parameter("J_zz")?,
        parameter("J_xy")?,
        parameter("J_xz")?,
        parameter("J_yz")?,
    );
    let j_rows = [
        [j[(0, 0)], j[(0, 1)], j[(0, 2)]],
        [j[(1, 0)], j[(1, 1)], j[(1, 2)]],
        [j[(2, 0)], j[(2, 1)], j[(2, 2)]],
    ];
    let reference = quaternion_from_euler313(reference_angles[0], reference_angles[1], reference_angles[2]);
    let control = PdController::new(j_rows, args.natural_frequency, args.damping, reference);

    let q0 = quaternion_from_euler313(initial[0], initial[1], initial[2]);
    let overrides = [
        ("omega_x", 0.0),
        ("omega_y", 0.0),
        ("omega_z", 0.0),
        ("q1", q0[0]),
        ("q2", q0[1]),
        ("q3", q0[2]),
        ("q4", q0[3]),
    ];
    let options = ClientOptions {
        deadline: Duration::from_millis(args.deadline_ms),
        connect_timeout: Duration::try_from_secs_f64(args.connect_timeout)
            .map_err(|_| "--connect-timeout must be a non-negative number of seconds".to_string())?,
        iox2_prefix: args.meet.iox2_prefix.clone(),
        wait: args.wait,
        ..ClientOptions::default()
    };
    let mut client = PlantClient::connect_with(&args.meet.service, options).map_err(|e| e.to_string())?;
    let spec = PlantSpec {
        model: MODEL,
        overrides: overrides.to_vec(),
        ..PlantSpec::default()
    };
    let mut plant = client
        .create_plant(&spec)
        .map_err(|e| format!("creating the plant failed: {e}"))?;
    // Where the controller's variables are, from the layout the server sent back.
    let at = |name: &str| {
        plant
            .layout()
            .output_index(name)
            .ok_or_else(|| format!("the server's {MODEL} has no output named {name}"))
    };
    let omega_at = [at("omega_x")?, at("omega_y")?, at("omega_z")?];
    let q_at = [at("q1")?, at("q2")?, at("q3")?, at("q4")?];

    let mut record = match &args.record {
        Some(path) => {
            let file =
                File::create(path).map_err(|e| format!("the record file {} cannot be created: {e}", path.display()))?;
            let inputs: Vec<&str> = plant.layout().input_names().iter().map(String::as_str).collect();
            let outputs: Vec<&str> = plant.layout().output_names().iter().map(String::as_str).collect();
            let w = RecordWriter::new(BufWriter::new(file), MODEL, &overrides, args.step, &inputs, &outputs)
                .map_err(|e| format!("the record file cannot be written: {e}"))?;
            Some(w)
        }
        None => None,
    };

    let steps = (args.duration / args.step).round() as usize;
    let mut rtt_ns: Vec<u64> = Vec::with_capacity(steps);
    let mut y = [0.0; attitude_ipc::payload::MAX_OUTPUTS];
    let n = plant.outputs().len();
    y[..n].copy_from_slice(plant.outputs());
    for _ in 0..steps {
        let q = q_at.map(|i| y[i]);
        let omega = omega_at.map(|i| y[i]);
        let torque = control.torque(&q, &omega);
        let start = Instant::now();
        let outputs = client
            .step(&mut plant, &torque, args.step)
            .map_err(|e| format!("the step failed: {e}"))?;
        rtt_ns.push(start.elapsed().as_nanos() as u64);
        y[..n].copy_from_slice(outputs);
        if let Some(w) = record.as_mut() {
            w.row(plant.time_s(), &torque, &y[..n])
                .map_err(|e| format!("the record file cannot be written: {e}"))?;
        }
    }
    if let Some(w) = record {
        w.finish()
            .map_err(|e| format!("the record file cannot be written: {e}"))?;
    }
    let _ = client.destroy(plant);

    let error = attitude_error_rad(&reference, &q_at.map(|i| y[i]));
    rtt_ns.sort_unstable();
    Ok(match (percentile_us(&rtt_ns, 0.50), percentile_us(&rtt_ns, 0.99)) {
        (Some(p50), Some(p99)) => {
            format!("final attitude error: {error:.3e} rad, steps: {steps}, rtt p50: {p50:.2} us, p99: {p99:.2} us")
        }
        _ => format!("final attitude error: {error:.3e} rad, steps: 0 (no round trips to time)"),
    })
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
