//! attitude-plant-server: serves every catalog model over iceoryx2 until SIGINT/SIGTERM.
//!
//! Started without arguments it serves on the default service in the user's own
//! session, where `attitude-pd-controller` started without arguments finds it. With
//! `--zenoh-listen` (a build with the `zenoh` feature) it also serves controllers on
//! other hosts over Zenoh.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use attitude_ipc::plants::Limits;
use attitude_ipc::server::{ServerOptions, StopReason, ZenohServerOptions, serve};
use attitude_ipc::service::{ServiceArgs, WaitMode, limits};
use clap::Parser;

/// Serve attitude-dynamics plants over iceoryx2 (request-response, with telemetry).
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    #[command(flatten)]
    meet: ServiceArgs,
    /// Most controllers connected at once.
    #[arg(long, default_value_t = limits::DEFAULT_CLIENTS, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=limits::MAX_CLIENTS as u64))]
    max_clients: usize,
    /// Most plants alive at once.
    #[arg(long, default_value_t = 1024)]
    max_plants: usize,
    /// Most plants one controller may hold at once.
    #[arg(long, default_value_t = 256)]
    max_plants_per_client: usize,
    /// Longest step one request may ask for [s] (bounds the work of one request).
    // The doc comment is the --help text: "[s]" stays as written, not escaped for rustdoc.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, default_value_t = 10.0)]
    max_step_s: f64,
    /// Most internal integrator steps the plants of one batch request may take
    /// together; the rest of the batch is refused unstepped (bounds a batch's work).
    #[arg(long, default_value_t = 1_000_000)]
    max_batch_steps: u64,
    /// Most internal integrator steps one step request (and one plant of a batch) may
    /// take, its work budget, stated in every reply; a step that needs more is refused
    /// unstepped. At most the integrator's own bound of a million.
    #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    max_request_steps: u64,
    /// Tightest integration tolerance a plant may use.
    #[arg(long, default_value_t = 1e-14)]
    min_rtol: f64,
    /// How to wait for requests: busy-poll (lowest latency, one core), blocking (no
    /// CPU when idle, clients ring a doorbell) or hybrid (spin, then block).
    #[arg(long, value_enum, default_value_t = WaitMode::Hybrid)]
    wait: WaitMode,
    /// Spin this many microseconds after the last request before blocking (hybrid) or
    /// yielding the CPU between polls (busy-poll).
    #[arg(long, default_value_t = 200.0, value_name = "US")]
    spin_us: f64,
    /// Exit cleanly after this many seconds without a request (for tests and scripts).
    #[arg(long, value_name = "SECONDS")]
    exit_after_idle: Option<f64>,
    /// Do not publish telemetry.
    #[arg(long)]
    no_telemetry: bool,
    #[command(flatten)]
    zenoh: ZenohArgs,
}

/// Serving controllers on other hosts over Zenoh (a server built with the `zenoh`
/// feature).
#[derive(Debug, clap::Args)]
struct ZenohArgs {
    /// Also serve controllers on other hosts over Zenoh, listening on this endpoint
    /// (tcp/ADDRESS:PORT, tls/ADDRESS:PORT or quic/ADDRESS:PORT; repeat for several).
    #[arg(long = "zenoh-listen", value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// The file of user:password lines (one per line) a Zenoh client must match.
    #[arg(long = "zenoh-credentials", value_name = "FILE")]
    credentials: Option<PathBuf>,
    /// The server's TLS certificate (PEM), for tls/ and quic/ endpoints.
    #[arg(long = "zenoh-tls-certificate", value_name = "FILE")]
    tls_certificate: Option<PathBuf>,
    /// The private key of that certificate (PEM).
    #[arg(long = "zenoh-tls-private-key", value_name = "FILE")]
    tls_private_key: Option<PathBuf>,
    /// Take Zenoh sessions without user and password (only where everyone on the
    /// network may drive plants).
    #[arg(long = "zenoh-anonymous")]
    anonymous: bool,
}

impl ZenohArgs {
    /// The Zenoh options, if any endpoint was given; Zenoh options without one are
    /// refused rather than ignored.
    fn options(&self) -> Result<Option<ZenohServerOptions>, String> {
        let others = self.credentials.is_some()
            || self.tls_certificate.is_some()
            || self.tls_private_key.is_some()
            || self.anonymous;
        if self.listen.is_empty() {
            return match others {
                true => Err("--zenoh-credentials, --zenoh-tls-* and --zenoh-anonymous need --zenoh-listen".into()),
                false => Ok(None),
            };
        }
        Ok(Some(ZenohServerOptions {
            listen: self.listen.clone(),
            credentials: self.credentials.clone(),
            tls_certificate: self.tls_certificate.clone(),
            tls_private_key: self.tls_private_key.clone(),
            anonymous: self.anonymous,
        }))
    }
}

fn seconds(value: f64, what: &str) -> Result<Duration, String> {
    Duration::try_from_secs_f64(value)
        .map_err(|_| format!("{what} must be a non-negative number of seconds but is {value}"))
}

fn options(args: &Args) -> Result<ServerOptions, String> {
    let mut options = ServerOptions::new(&args.meet.service);
    options.iox2_prefix = args.meet.iox2_prefix.clone();
    options.max_clients = args.max_clients;
    if !(args.max_step_s.is_finite() && args.max_step_s > 0.0) {
        return Err(format!(
            "--max-step-s must be a positive number of seconds but is {}",
            args.max_step_s
        ));
    }
    if !(args.min_rtol.is_finite() && args.min_rtol > 0.0) {
        return Err(format!("--min-rtol must be a positive number but is {}", args.min_rtol));
    }
    if args.max_plants == 0 || args.max_plants_per_client == 0 {
        return Err("--max-plants and --max-plants-per-client must be at least 1".into());
    }
    options.limits = Limits {
        max_plants: args.max_plants,
        max_plants_per_client: args.max_plants_per_client,
        max_step_s: args.max_step_s,
        min_rtol: args.min_rtol,
        max_batch_steps: args.max_batch_steps,
        max_request_steps: args.max_request_steps,
        ..Limits::default()
    };
    options.wait = args.wait;
    options.spin = seconds(args.spin_us / 1e6, "--spin-us")?;
    options.exit_after_idle = args
        .exit_after_idle
        .map(|s| seconds(s, "--exit-after-idle"))
        .transpose()?;
    options.telemetry = !args.no_telemetry;
    options.zenoh = args.zenoh.options()?;
    Ok(options)
}

fn main() -> ExitCode {
    // iceoryx2 warns on every start that no config file exists; show only errors
    // unless IOX2_LOG_LEVEL asks for more.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    let options = match options(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("attitude-plant-server: {e}.");
            return ExitCode::from(2);
        }
    };
    let zenoh = options
        .zenoh
        .as_ref()
        .map(|z| format!(", Zenoh on {}", z.listen.join(" ")))
        .unwrap_or_default();
    let ready = |session: &attitude_ipc::session::Session| {
        if let Some(why) = &session.moved {
            eprintln!("attitude-plant-server: {why}; the session moved to a fresh prefix.");
        }
        eprintln!(
            "attitude-plant-server: serving on service {:?} (iceoryx2 0.10, prefix {}, up to {} clients, wait {:?}{zenoh})",
            options.service, session.prefix, options.max_clients, options.wait
        )
    };
    match serve(&options, ready) {
        Ok((reason, stats)) => {
            let why = match reason {
                StopReason::Signal => "on a signal",
                StopReason::Idle => "after being idle",
            };
            eprintln!(
                "attitude-plant-server: stopped {why}; {} requests, {} unsendable responses, {} dead nodes cleaned up, {} plants of departed clients destroyed, {} telemetry samples.",
                stats.requests, stats.send_failures, stats.cleanups, stats.orphans_released, stats.telemetry_samples
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("attitude-plant-server: {e}.");
            ExitCode::FAILURE
        }
    }
}
