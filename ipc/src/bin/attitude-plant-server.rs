//! attitude-plant-server: serves every catalog model over iceoryx2 until SIGINT/SIGTERM.
//!
//! Started without arguments it serves on the default service, where
//! `attitude-pd-controller` started without arguments finds it.

use std::process::ExitCode;
use std::time::Duration;

use attitude_ipc::server::{ServerOptions, StopReason, serve};
use attitude_ipc::service::{ServiceArgs, limits};
use clap::Parser;

/// Serve attitude-dynamics plants over an iceoryx2 request-response service.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    #[command(flatten)]
    meet: ServiceArgs,
    /// Most controllers connected at once.
    #[arg(long, default_value_t = limits::DEFAULT_CLIENTS)]
    max_clients: usize,
    /// Most plants alive at once.
    #[arg(long, default_value_t = 1024)]
    max_plants: usize,
    /// Exit cleanly after this many seconds without a request (for tests and scripts).
    #[arg(long, value_name = "SECONDS")]
    exit_after_idle: Option<f64>,
    /// Spin this many milliseconds after the last request before sleeping between polls.
    #[arg(long, default_value_t = 10.0, value_name = "MS")]
    spin_ms: f64,
    /// Sleep between polls when idle, in microseconds.
    #[arg(long, default_value_t = 50.0, value_name = "US")]
    idle_sleep_us: f64,
}

fn seconds(value: f64, what: &str) -> Result<Duration, String> {
    Duration::try_from_secs_f64(value)
        .map_err(|_| format!("{what} must be a non-negative number of seconds but is {value}"))
}

fn main() -> ExitCode {
    // iceoryx2 warns on every start that no config file exists; show only errors
    // unless IOX2_LOG_LEVEL asks for more.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    let mut options = ServerOptions::new(&args.meet.service);
    options.max_clients = args.max_clients.max(1);
    options.max_plants = args.max_plants;
    options.iox2_prefix = args.meet.iox2_prefix.clone();
    let durations = (|| -> Result<(), String> {
        options.exit_after_idle = args.exit_after_idle.map(|s| seconds(s, "--exit-after-idle")).transpose()?;
        options.spin_before_sleep = seconds(args.spin_ms / 1e3, "--spin-ms")?;
        options.idle_sleep = seconds(args.idle_sleep_us / 1e6, "--idle-sleep-us")?;
        Ok(())
    })();
    if let Err(e) = durations {
        eprintln!("attitude-plant-server: {e}.");
        return ExitCode::from(2);
    }
    let ready = || {
        eprintln!(
            "attitude-plant-server: serving on service \"{}\" (iceoryx2 0.10, prefix {}, up to {} clients)",
            args.meet.service, args.meet.iox2_prefix, options.max_clients
        )
    };
    match serve(&options, ready) {
        Ok((reason, stats)) => {
            let why = match reason {
                StopReason::Signal => "on a signal",
                StopReason::Idle => "after being idle",
            };
            eprintln!(
                "attitude-plant-server: stopped {why}; {} requests, {} unsendable responses, {} dead nodes cleaned up, \
                 {} plants of departed clients destroyed",
                stats.requests, stats.send_failures, stats.cleanups, stats.orphans_released
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("attitude-plant-server: {e}.");
            ExitCode::FAILURE
        }
    }
}
