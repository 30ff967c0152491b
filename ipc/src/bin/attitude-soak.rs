//! attitude-soak: a plant server and several controller processes stepping plants
//! at a fixed rate for a long time, to show that no step is lost, every step equals
//! the in-process result bit for bit, and memory stays flat.
//!
//! `attitude-soak --duration 600` is the 10-minute soak (16 plants at 1 kHz by 4
//! controller processes, the defaults); the tests run `--duration 30`. It starts
//! `attitude-plant-server` (the binary beside this one) on a service of its own,
//! then `--controllers` copies of itself in the controller role. Each controller
//! holds its share of the plants and an in-process twin of each, and every period
//! steps all its plants in one batch request (sleeping until the tick, never
//! spinning), comparing each plant's outputs with its twin's. A tick that starts more than one period
//! late counts as missed (the step is still done: none is skipped). The report ends
//! with one line:
//! `soak: P plants at R Hz by C controllers for D s: S steps of S scheduled, M missed ticks, ...`
//!
//! `--floor` measures what the machine itself allows: the same controller processes
//! only sleep to their ticks, with no server, plants or twins, so their missed ticks
//! and worst lateness are the operating system's and the hypervisor's, a floor no
//! server or client design goes below. Its line is
//! `soak floor: C processes sleeping to R Hz ticks for D s, nothing else: M missed ticks of T, worst lateness W us`.

use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use attitude::models;
use attitude::simulator::Plant;
use attitude_ipc::payload::{MAX_BATCH, MAX_BULK_VALUES};
use attitude_ipc::service::WaitMode;
use attitude_ipc::{ClientOptions, PlantClient, PlantHandle, PlantSpec};
use clap::{Parser, ValueEnum};

/// Soak the plant server: controllers stepping plants at a fixed rate.
#[derive(Debug, Parser)]
#[command(version)]
// clap prints these doc comments as --help, where a unit in brackets ("[us]") must read
// as written, not escaped for rustdoc, which takes it for a link.
#[allow(rustdoc::broken_intra_doc_links)]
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
    /// The server's spin before it blocks (hybrid) or yields (busy-poll) [us].
    #[arg(long, default_value_t = 200.0)]
    server_spin_us: f64,
    /// The model of every plant (a catalog name).
    #[arg(long, default_value = "RigidSpacecraft")]
    model: String,
    /// Measure the machine's floor instead: the controllers only sleep to their ticks.
    #[arg(long)]
    floor: bool,
    /// Internal: run as controller number K on SERVICE.
    #[arg(long, num_args = 2, value_names = ["K", "SERVICE"], hide = true)]
    controller: Vec<String>,
}

/// What one controller counted, sent to the soak as one line of its standard output.
#[derive(Debug, Default)]
struct Tally {
    steps: u64,
    missed: u64,
    mismatches: u64,
    worst_late_us: u64,
    /// Resident memory a fifth of the way in and at the end \[kB\].
    rss_kb: (u64, u64),
}

impl Tally {
    fn line(&self, index: usize) -> String {
        format!(
            "controller {index}: steps {} missed {} mismatches {} worst_late_us {} rss_kb {} {}",
            self.steps, self.missed, self.mismatches, self.worst_late_us, self.rss_kb.0, self.rss_kb.1
        )
    }

    fn parse(line: &str) -> Tally {
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
        Tally {
            steps: num(3),
            missed: num(5),
            mismatches: num(7),
            worst_late_us: num(9),
            rss_kb: (num(11), num(12)),
        }
    }
}

/// Resident memory of process `pid` \[kB\].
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

/// A plant on the server and its in-process twin, with the twin's outputs.
struct Pair {
    number: usize,
    plant: PlantHandle,
    twin: Box<dyn Plant>,
    twin_outputs: Vec<f64>,
}

/// The controller role of `--floor`: sleeps to every tick, doing nothing else.
fn idle_controller(args: &Args, index: usize) -> String {
    let period = Duration::from_secs_f64(1.0 / args.rate_hz);
    let ticks = (args.duration * args.rate_hz).round() as u64;
    let mut tally = Tally::default();
    let start = Instant::now();
    for k in 0..ticks {
        let late = sleep_until(start + period * (k as u32));
        tally.worst_late_us = tally.worst_late_us.max(late.as_micros() as u64);
        tally.missed += u64::from(late > period);
    }
    tally.line(index)
}

/// The controller role: steps its share of the plants every period, each beside its twin.
fn controller(args: &Args, index: usize, service: &str) -> Result<String, String> {
    if args.floor {
        return Ok(idle_controller(args, index));
    }
    let options = ClientOptions {
        wait: args.wait,
        deadline: Duration::from_secs(2),
        ..ClientOptions::default()
    };
    let mut client = PlantClient::connect_with(service, options).map_err(|e| e.to_string())?;
    let share = (0..args.plants).filter(|p| p % args.controllers == index);
    let mut pairs = share
        .map(|number| create_pair(&mut client, &args.model, number))
        .collect::<Result<Vec<_>, _>>()?;
    let period = Duration::from_secs_f64(1.0 / args.rate_hz);
    let ticks = (args.duration * args.rate_hz).round() as u64;
    let mut tally = Tally::default();
    let per_batch = batch_size(&pairs);
    let start = Instant::now();
    for k in 0..ticks {
        let late = sleep_until(start + period * (k as u32));
        tally.worst_late_us = tally.worst_late_us.max(late.as_micros() as u64);
        tally.missed += u64::from(late > period);
        for batch in pairs.chunks_mut(per_batch) {
            tally.mismatches += step_batch(&mut client, batch, k, period.as_secs_f64())?;
            tally.steps += batch.len() as u64;
        }
        if k == ticks / 5 {
            tally.rss_kb.0 = rss_kb(std::process::id()).unwrap_or(0);
        }
    }
    for pair in pairs {
        let _ = client.destroy(pair.plant);
    }
    tally.rss_kb.1 = rss_kb(std::process::id()).unwrap_or(0);
    Ok(tally.line(index))
}

fn create_pair(client: &mut PlantClient, model: &str, number: usize) -> Result<Pair, String> {
    let plant = client
        .create_plant(&PlantSpec::model(model))
        .map_err(|e| e.to_string())?;
    let mut twin = models::create_plant(model)
        .ok_or("the model is not in the catalog")?
        .map_err(|e| e.to_string())?;
    twin.apply_parameters().map_err(|e| e.to_string())?;
    let mut twin_outputs = vec![0.0; plant.layout().n_outputs()];
    twin.all_outputs(&mut twin_outputs);
    Ok(Pair {
        number,
        plant,
        twin,
        twin_outputs,
    })
}

/// Sleeps until `due` (without spinning: a spinning controller takes a core from the
/// server and the other controllers); returns how late it woke.
fn sleep_until(due: Instant) -> Duration {
    let now = Instant::now();
    if due > now {
        std::thread::sleep(due - now);
    }
    Instant::now().saturating_duration_since(due)
}

/// Plants per batch request: all of a controller's, as many as one request carries.
fn batch_size(pairs: &[Pair]) -> usize {
    let widest = pairs
        .iter()
        .map(|p| p.plant.layout().n_outputs().max(p.plant.layout().n_inputs()))
        .max()
        .unwrap_or(1)
        .max(1);
    (MAX_BULK_VALUES / widest).clamp(1, MAX_BATCH)
}

/// Steps the plants of `batch` in one request, and their twins, with the inputs of
/// tick `k`; returns how many differ from their twin in any bit.
fn step_batch(client: &mut PlantClient, batch: &mut [Pair], k: u64, h: f64) -> Result<u64, String> {
    let inputs: Vec<Vec<f64>> = batch
        .iter()
        .map(|p| inputs(p.plant.layout().n_inputs(), p.number, k))
        .collect();
    let views: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
    let mut plants: Vec<&mut PlantHandle> = batch.iter_mut().map(|p| &mut p.plant).collect();
    client
        .batch_step(&mut plants, &views, h)
        .map_err(|e| format!("tick {k}: {e}"))?;
    let mut differing = 0;
    for (pair, u) in batch.iter_mut().zip(&inputs) {
        pair.twin.set_inputs(u).map_err(|e| e.to_string())?;
        pair.twin.step(h).map_err(|e| e.to_string())?;
        pair.twin.all_outputs(&mut pair.twin_outputs);
        let same = pair
            .plant
            .outputs()
            .iter()
            .zip(&pair.twin_outputs)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        differing += u64::from(!same);
    }
    Ok(differing)
}

/// A child process that is stopped (SIGTERM, then SIGKILL) when dropped.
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

/// The command-line name of a waiting mode.
fn wait_name(mode: WaitMode) -> String {
    mode.to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_string())
}

/// The soak: a server, the controllers, and the report of what they counted.
fn run(args: &Args) -> Result<String, String> {
    if !(args.duration > 0.0 && args.rate_hz > 0.0 && args.controllers > 0 && args.plants >= args.controllers) {
        return Err("--duration and --rate-hz must be positive and --plants at least --controllers".into());
    }
    let me = std::env::current_exe().map_err(|e| e.to_string())?;
    let service = format!("attitude/soak/{}", std::process::id());
    if args.floor {
        return floor(&me, args, &service);
    }
    let server = start_server(&me, &service, args)?;
    drop(PlantClient::connect(&service).map_err(|e| e.to_string())?);
    let controllers = (0..args.controllers)
        .map(|k| start_controller(&me, args, k, &service))
        .collect::<Result<Vec<_>, _>>()?;
    std::thread::sleep(Duration::from_secs_f64(args.duration / 5.0));
    let server_early = rss_kb(server.0.id()).unwrap_or(0);
    // Sample the server just before the first controller ends.
    std::thread::sleep(Duration::from_secs_f64((args.duration * 0.8 - 1.0).max(0.0)));
    let server_late = rss_kb(server.0.id()).unwrap_or(0);
    let (tallies, failures): (Vec<_>, Vec<_>) =
        controllers.into_iter().enumerate().map(finish).partition(Result::is_ok);
    if !failures.is_empty() {
        return Err(failures
            .into_iter()
            .filter_map(Result::err)
            .collect::<Vec<_>>()
            .join("; "));
    }
    let tallies: Vec<Tally> = tallies.into_iter().filter_map(Result::ok).collect();
    Ok(report(args, &tallies, (server_early, server_late)))
}

/// `--floor`: the controller processes alone, sleeping to their ticks.
fn floor(me: &std::path::Path, args: &Args, service: &str) -> Result<String, String> {
    let controllers = (0..args.controllers)
        .map(|k| start_controller(me, args, k, service))
        .collect::<Result<Vec<_>, _>>()?;
    let tallies = controllers
        .into_iter()
        .enumerate()
        .map(finish)
        .collect::<Result<Vec<_>, _>>()?;
    let ticks = (args.duration * args.rate_hz).round() as u64 * args.controllers as u64;
    Ok(format!(
        "soak floor: {} sleeping to {} Hz ticks for {} s, nothing else: {} missed ticks of {ticks}, \
         worst lateness {} us",
        match args.controllers {
            1 => "1 process".to_string(),
            n => format!("{n} processes"),
        },
        args.rate_hz,
        args.duration,
        tallies.iter().map(|t| t.missed).sum::<u64>(),
        tallies.iter().map(|t| t.worst_late_us).max().unwrap_or(0),
    ))
}

fn start_server(me: &std::path::Path, service: &str, args: &Args) -> Result<Killed, String> {
    let server_bin = me.with_file_name("attitude-plant-server");
    Command::new(&server_bin)
        .args(["--service", service, "--wait", &wait_name(args.server_wait)])
        .args(["--spin-us", &args.server_spin_us.to_string(), "--exit-after-idle", "30"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map(Killed)
        .map_err(|e| format!("{} cannot be started: {e}", server_bin.display()))
}

fn start_controller(me: &std::path::Path, args: &Args, k: usize, service: &str) -> Result<Killed, String> {
    let (duration, controllers) = (args.duration.to_string(), args.controllers.to_string());
    let (plants, rate) = (args.plants.to_string(), args.rate_hz.to_string());
    Command::new(me)
        .args(["--duration", &duration, "--controllers", &controllers])
        .args(["--plants", &plants, "--rate-hz", &rate, "--model", &args.model])
        .args(["--wait", &wait_name(args.wait), "--controller", &k.to_string(), service])
        .args(args.floor.then_some("--floor"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map(Killed)
        .map_err(|e| e.to_string())
}

/// Waits for controller `k` and reads its tally; a failure is its sentence.
fn finish((k, mut c): (usize, Killed)) -> Result<Tally, String> {
    let out = c.0.stdout.take().ok_or("no controller output")?;
    let mut line = String::new();
    BufReader::new(out).read_line(&mut line).map_err(|e| e.to_string())?;
    let status = c.0.wait().map_err(|e| e.to_string())?;
    let mut err = String::new();
    if let Some(mut e) = c.0.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    match status.success() {
        true => Ok(Tally::parse(&line)),
        false => Err(format!("controller {k} failed: {}", err.trim().trim_end_matches('.'))),
    }
}

/// The closing line.
fn report(args: &Args, tallies: &[Tally], (server_early, server_late): (u64, u64)) -> String {
    let sum = |f: fn(&Tally) -> u64| tallies.iter().map(f).sum::<u64>();
    let worst = tallies.iter().map(|t| t.worst_late_us).max().unwrap_or(0);
    let growth = tallies
        .iter()
        .map(|t| t.rss_kb.1 as i64 - t.rss_kb.0 as i64)
        .max()
        .unwrap_or(0);
    let scheduled = (args.duration * args.rate_hz).round() as u64 * args.plants as u64;
    format!(
        "soak: {} plants at {} Hz by {} controllers for {} s: {} steps of {scheduled} scheduled, {} missed ticks \
         (started more than a period late), worst lateness {worst} us, {} steps differing from in process, \
         server RSS {server_early} kB -> {server_late} kB, largest controller RSS growth {growth} kB",
        args.plants,
        args.rate_hz,
        args.controllers,
        args.duration,
        sum(|t| t.steps),
        sum(|t| t.missed),
        sum(|t| t.mismatches),
    )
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
