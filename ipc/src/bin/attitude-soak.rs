//! attitude-soak: a plant server and several controller processes stepping plants
//! at a fixed rate for a long time, to show that no step is lost, every step equals
//! the in-process result bit for bit, and memory stays flat.
//!
//! `attitude-soak --duration 600` is the 10-minute soak (16 plants at 1 kHz by 4
//! controller processes, the defaults); the tests run `--duration 30`. It starts
//! `attitude-plant-server` (the binary beside this one) on a service of its own,
//! then `--controllers` copies of itself in the controller role. Each controller
//! holds its share of the plants and an in-process twin of each, and every period
//! steps every plant once (sleeping until shortly before the tick, then spinning),
//! comparing the outputs with the twin's. A tick that starts more than one period
//! late counts as missed (the step is still done: none is skipped). The report ends
//! with one line:
//! `soak: P plants at R Hz by C controllers for D s: S steps of S scheduled, M missed ticks, ...`

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use attitude::models;
use attitude_ipc::service::WaitMode;
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use clap::Parser;

/// Soak the plant server: controllers stepping plants at a fixed rate.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Seconds to run.
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Controller processes.
    #[arg(long, default_value_t = 4)]
    controllers: usize,
    /// Plants in all (shared out among the controllers).
    #[arg(long, default_value_t = 16)]
    plants: usize,
    /// Steps per second of every plant.
    #[arg(long, default_value_t = 1000.0)]
    rate_hz: f64,
    /// How the controllers wait for responses.
    #[arg(long, value_enum, default_value_t = WaitMode::Hybrid)]
    wait: WaitMode,
    /// How the server waits for requests.
    #[arg(long, value_enum, default_value_t = WaitMode::Hybrid)]
    server_wait: WaitMode,
    /// The model of every plant (a catalog name).
    #[arg(long, default_value = "RigidSpacecraft")]
    model: String,
    /// Internal: run as controller number K on SERVICE.
    #[arg(long, num_args = 2, value_names = ["K", "SERVICE"], hide = true)]
    controller: Vec<String>,
}

/// Resident memory of process `pid` [kB].
fn rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
}

/// Small, changing inputs for plant `p` at tick `k` (any model: generic).
fn inputs(n: usize, p: usize, k: u64) -> Vec<f64> {
    (0..n)
        .map(|i| 1e-3 * ((k as f64 * 1e-3 + p as f64 + i as f64) * 0.7).sin())
        .collect()
}

fn controller(args: &Args, index: usize, service: &str) -> Result<String, String> {
    let share: Vec<usize> = (0..args.plants).filter(|p| p % args.controllers == index).collect();
    let options = ClientOptions {
        wait: args.wait,
        deadline: Duration::from_secs(2),
        ..ClientOptions::default()
    };
    let mut client = PlantClient::connect_with(service, options).map_err(|e| e.to_string())?;
    let mut plants = Vec::new();
    let mut twins = Vec::new();
    for _ in &share {
        plants.push(
            client
                .create_plant(&PlantSpec::model(&args.model))
                .map_err(|e| e.to_string())?,
        );
        let mut twin = models::create_plant(&args.model)
            .ok_or("the model is not in the catalog")?
            .map_err(|e| e.to_string())?;
        twin.apply_parameters().map_err(|e| e.to_string())?;
        let mut y = vec![0.0; plants[0].layout().n_outputs()];
        twin.all_outputs(&mut y);
        twins.push((twin, y));
    }
    let period = Duration::from_secs_f64(1.0 / args.rate_hz);
    let h = period.as_secs_f64();
    let ticks = (args.duration * args.rate_hz).round() as u64;
    let (mut steps, mut missed, mut mismatches, mut worst_late) = (0u64, 0u64, 0u64, Duration::ZERO);
    let start = Instant::now();
    let pid = std::process::id();
    let mut rss_early = None;
    for k in 0..ticks {
        let due = start + period * (k as u32);
        // Sleep until shortly before the tick, then spin to it.
        let now = Instant::now();
        if due > now + Duration::from_micros(300) {
            std::thread::sleep(due - now - Duration::from_micros(300));
        }
        while Instant::now() < due {
            std::hint::spin_loop();
        }
        let late = Instant::now() - due;
        worst_late = worst_late.max(late);
        if late > period {
            missed += 1;
        }
        for (j, plant) in plants.iter_mut().enumerate() {
            let u = inputs(plant.layout().n_inputs(), share[j], k);
            let got = client
                .step(plant, &u, h)
                .map_err(|e| format!("step {k} of plant {}: {e}", share[j]))?;
            let (twin, y) = &mut twins[j];
            twin.set_inputs(&u).map_err(|e| e.to_string())?;
            twin.step(h).map_err(|e| e.to_string())?;
            twin.all_outputs(y);
            if got.iter().zip(y.iter()).any(|(a, b)| a.to_bits() != b.to_bits()) {
                mismatches += 1;
            }
            steps += 1;
        }
        if k == ticks / 5 {
            rss_early = rss_kb(pid);
        }
    }
    for p in plants {
        let _ = client.destroy(p);
    }
    Ok(format!(
        "controller {index}: steps {steps} missed {missed} mismatches {mismatches} worst_late_us {} rss_kb {} {}",
        worst_late.as_micros(),
        rss_early.unwrap_or(0),
        rss_kb(pid).unwrap_or(0)
    ))
}

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            let _ = Command::new("kill").args(["-TERM", &self.0.id().to_string()]).status();
            let deadline = Instant::now() + Duration::from_secs(3);
            while Instant::now() < deadline && matches!(self.0.try_wait(), Ok(None)) {
                std::thread::sleep(Duration::from_millis(10));
            }
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

fn run(args: &Args) -> Result<String, String> {
    if !(args.duration > 0.0 && args.rate_hz > 0.0 && args.controllers > 0 && args.plants >= args.controllers) {
        return Err("--duration and --rate-hz must be positive and --plants at least --controllers".into());
    }
    let me = std::env::current_exe().map_err(|e| e.to_string())?;
    let server_bin = me.with_file_name("attitude-plant-server");
    let service = format!("attitude/soak/{}", std::process::id());
    let wait_name = |w: WaitMode| match w {
        WaitMode::BusyPoll => "busy-poll",
        WaitMode::Blocking => "blocking",
        WaitMode::Hybrid => "hybrid",
    };
    let server = Command::new(&server_bin)
        .args([
            "--service",
            &service,
            "--wait",
            wait_name(args.server_wait),
            "--spin-us",
            "200",
            "--exit-after-idle",
            "30",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("{} cannot be started: {e}", server_bin.display()))?;
    let server = Killed(server);
    drop(PlantClient::connect(&service).map_err(|e| e.to_string())?);
    let server_pid = server.0.id();
    let mut children = Vec::new();
    for k in 0..args.controllers {
        let child = Command::new(&me)
            .args([
                "--duration",
                &args.duration.to_string(),
                "--controllers",
                &args.controllers.to_string(),
            ])
            .args([
                "--plants",
                &args.plants.to_string(),
                "--rate-hz",
                &args.rate_hz.to_string(),
                "--model",
                &args.model,
            ])
            .args(["--wait", wait_name(args.wait), "--controller", &k.to_string(), &service])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| e.to_string())?;
        children.push(Killed(child));
    }
    std::thread::sleep(Duration::from_secs_f64(args.duration / 5.0));
    let server_early = rss_kb(server_pid).unwrap_or(0);
    let (mut steps, mut missed, mut mismatches, mut worst, mut growth) = (0u64, 0u64, 0u64, 0u64, 0i64);
    let mut failures = Vec::new();
    let mut server_late = 0;
    for (k, mut c) in children.into_iter().enumerate() {
        if k == 0 {
            // Sample the server just before the first controller ends.
            let remaining = args.duration * 0.8 - 1.0;
            if remaining > 0.0 {
                std::thread::sleep(Duration::from_secs_f64(remaining));
            }
            server_late = rss_kb(server_pid).unwrap_or(0);
        }
        let out = c.0.stdout.take().ok_or("no controller output")?;
        let mut line = String::new();
        BufReader::new(out).read_line(&mut line).map_err(|e| e.to_string())?;
        let status = c.0.wait().map_err(|e| e.to_string())?;
        let mut err = String::new();
        if let Some(mut e) = c.0.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut e, &mut err);
        }
        if !status.success() {
            failures.push(format!("controller {k} failed: {}", err.trim()));
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
        steps += num(3);
        missed += num(5);
        mismatches += num(7);
        worst = worst.max(num(9));
        growth = growth.max(num(12) as i64 - num(11) as i64);
    }
    let scheduled = (args.duration * args.rate_hz).round() as u64 * args.plants as u64;
    if !failures.is_empty() {
        return Err(failures.join("; "));
    }
    Ok(format!(
        "soak: {} plants at {} Hz by {} controllers for {} s: {steps} steps of {scheduled} scheduled, {missed} missed ticks \
         (started more than a period late), worst lateness {worst} us, {mismatches} steps differing from in process, \
         server RSS {server_early} kB -> {server_late} kB, largest controller RSS growth {growth} kB",
        args.plants, args.rate_hz, args.controllers, args.duration
    ))
}

fn main() -> ExitCode {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    let result = match args.controller.as_slice() {
        [k, service] => match k.parse() {
            Ok(k) => controller(&args, k, service),
            Err(_) => Err("the controller number is not a number".into()),
        },
        _ => run(&args),
    };
    match result {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("attitude-soak: {e}.");
            ExitCode::FAILURE
        }
    }
}
