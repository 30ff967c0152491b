//! The external controller process's cost per run against the catalog controller's:
//! `cargo bench -p attitude-campaign --bench external_process [-- RUNS]` (build
//! `attitude-pd-controller` first: `cargo build --release -p attitude-ipc`).
//!
//! campaigns/benchmark.toml's closed loop (RigidSpacecraft, PD law, 60 s at 10 ms)
//! cut to RUNS runs (default 50), one after another on one thread, three ways: with
//! the catalog's PD law in process; with `attitude-pd-controller --plant` started per
//! run (the run's plant service, the process start, its attach, 6,000 lockstep steps);
//! and the latter with a stop time of one step, which leaves the fixed cost of a run
//! (service, process start and exit, attach). Wall time and CPU time (this process and
//! its children, user + system) per run; the machine's load average beside them.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use attitude_campaign::Campaign;
use attitude_campaign::observe::{envelope_steps, run_record};

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or("?".into(), |l| {
        l.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    })
}

/// CPU time of this process and its reaped children so far \[s\]: user + system.
fn cpu_seconds() -> f64 {
    let of = |who| {
        // SAFETY: getrusage writes the struct it is given and nothing else.
        let usage = unsafe {
            let mut usage: libc::rusage = std::mem::zeroed();
            libc::getrusage(who, &mut usage);
            usage
        };
        let seconds = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
        seconds(usage.ru_utime) + seconds(usage.ru_stime)
    };
    of(libc::RUSAGE_SELF) + of(libc::RUSAGE_CHILDREN)
}

/// target/release, where cargo put this benchmark (in deps/) and the PD binary.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the benchmark's path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps")
        .to_path_buf()
}

/// Runs every run of `c` on this thread; prints wall and CPU per run.
fn measure(what: &str, c: &Campaign) -> f64 {
    let steps = envelope_steps(c);
    let stop = AtomicBool::new(false);
    let (started, cpu_started) = (Instant::now(), cpu_seconds());
    for k in 0..c.runs {
        let record = run_record(c, k, &steps, &stop).unwrap();
        assert_eq!(record.failure, None, "{what}, run {k}");
    }
    let wall = started.elapsed().as_secs_f64() / c.runs as f64;
    let cpu = (cpu_seconds() - cpu_started) / c.runs as f64;
    println!(
        "| {what} | {} | {:.2} ms | {:.2} ms |",
        c.steps(),
        1e3 * wall,
        1e3 * cpu
    );
    wall
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let text = std::fs::read_to_string(root.join("campaigns/benchmark.toml")).unwrap();
    let runs = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<u64>().ok())
        .unwrap_or(50);
    let pd = profile_dir().join("attitude-pd-controller");
    assert!(
        pd.exists(),
        "build {} first: cargo build --release -p attitude-ipc",
        pd.display()
    );
    let inertia = ["J_xx", "J_yy", "J_zz", "J_xy", "J_xz", "J_yz"].map(|n| format!("--parameter {n}={{nominal:{n}}}"));
    let command = format!(
        "command = \"{} --service {{service}} --iox2-prefix {{prefix}} --plant {{plant}} --step {{step}} --duration {{stop}} {}\"",
        pd.display(),
        inertia.join(" ")
    );
    let external_text = text.replace("catalog = \"AttitudePdController\"", &command);
    let load = |text: &str, stop: Option<&str>| {
        let mut text = text.replace("runs = 10000", &format!("runs = {runs}"));
        if let Some(stop) = stop {
            text = text.replace("stop_time = 60.0", stop);
        }
        Campaign::from_toml(&text, root.join("campaigns").as_path()).unwrap()
    };
    println!(
        "{runs} runs each, one thread, load average {} at the start",
        load_average()
    );
    println!("| controller | steps a run | wall a run | CPU a run (with the process) |");
    println!("|---|---|---|---|");
    let catalog = measure("catalog AttitudePdController, in process", &load(&text, None));
    let external = measure("attitude-pd-controller process", &load(&external_text, None));
    let fixed = measure(
        "attitude-pd-controller process, one step",
        &load(&external_text, Some("stop_time = 0.01")),
    );
    let steps = 6000.0;
    println!(
        "external over catalog: {:.2} ms a run ({:.2}x); fixed cost {:.2} ms, lockstep {:.2} us a step; load average {} at the end",
        1e3 * (external - catalog),
        external / catalog,
        1e3 * fixed,
        1e6 * (external - fixed - catalog * (steps - 1.0) / steps) / steps,
        load_average()
    );
}
