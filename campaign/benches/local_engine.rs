//! The local engine against the work it runs: `cargo bench -p attitude-campaign
//! --bench local_engine [-- RUNS]`.
//!
//! campaigns/benchmark.toml (10,000 closed loops of RigidSpacecraft under the PD
//! law, 60 s at 10 ms) is run twice: its runs one after another on one thread,
//! each alone (the loop, its metrics, nothing written: 10,000 single runs), and as a
//! campaign on every core (journal, runs.parquet, summary.json, figures). The target
//! is the campaign within 1.1x of the single runs' time divided by the cores.
//! Each phase's CPU time (user + system, of this process) is printed beside its
//! wall time: on a machine shared with other work the wall times say how much of
//! the cores the phase got, the CPU times what the engine costs beyond the runs.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use attitude_campaign::Campaign;
use attitude_campaign::engine::run_local;
use attitude_campaign::observe::{envelope_steps, run_record};

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or("?".into(), |l| {
        l.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    })
}

/// CPU time this process has used so far \[s\]: user + system, every thread.
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_SELF, &mut usage);
        usage
    };
    let seconds = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut c = Campaign::load(&root.join("campaigns/benchmark.toml")).unwrap();
    if let Some(runs) = std::env::args().skip(1).find_map(|a| a.parse::<u64>().ok()) {
        c.runs = runs;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "{} runs of {} steps, {cores} cores, load average {}",
        c.runs,
        c.steps(),
        load_average()
    );
    let steps = envelope_steps(&c);
    let stop = AtomicBool::new(false);
    let (started, cpu_started) = (Instant::now(), cpu_seconds());
    for k in 0..c.runs {
        std::hint::black_box(run_record(&c, k, &steps, &stop).unwrap());
    }
    let single = started.elapsed().as_secs_f64();
    let single_cpu = cpu_seconds() - cpu_started;
    println!(
        "single runs, one after another: {single:.3} s, CPU {single_cpu:.3} s ({:.1} us a run, {:.0} ns a step), load average {}",
        1e6 * single / c.runs as f64,
        1e9 * single / (c.runs * c.steps()) as f64,
        load_average()
    );
    let dir = root.join("target/bench-campaign");
    let _ = std::fs::remove_dir_all(&dir);
    let (started, cpu_started) = (Instant::now(), cpu_seconds());
    let report = run_local(&c, &dir, 0, false, &stop, &mut |_| {}).unwrap();
    let campaign = started.elapsed().as_secs_f64();
    let campaign_cpu = cpu_seconds() - cpu_started;
    let ideal = single / cores as f64;
    println!(
        "campaign on {cores} threads: {campaign:.3} s, {:.3}x the single runs' time / {cores} = {ideal:.3} s; \
         CPU {campaign_cpu:.3} s, {:.3}x the single runs' CPU; load average {}",
        campaign / ideal,
        campaign_cpu / single_cpu,
        load_average()
    );
    println!("{}", report.summary.text());
}
