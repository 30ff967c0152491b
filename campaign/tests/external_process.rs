//! The external controller process: the shipped `attitude-pd-controller`, started
//! per run with `--plant`, flies the same runs as the catalog's PD law in process,
//! bit for bit; commands that fail, do not exist, or hang are failed runs with their
//! sentences; a stop kills the process.

mod common;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use attitude_campaign::engine::run_local;
use attitude_campaign::journal::Journal;
use attitude_campaign::record::RunRecord;
use attitude_campaign::{Campaign, SpecError};
use common::{campaign, out_dir, profile_dir, run};

/// The PD controller binary, built beside the tests (the workspace build makes it).
fn pd_controller() -> PathBuf {
    let path = profile_dir().join("attitude-pd-controller");
    assert!(
        path.exists(),
        "{} is missing: build it with cargo build --release -p attitude-ipc",
        path.display()
    );
    path
}

/// A short closed loop of Ex. 13.2 with dispersed inertia, rates and attitude, and
/// `controller` as its `[controller]` table.
fn spec(runs: u64, controller: &str) -> String {
    format!(
        r#"
name = "external"
scenario = "ex13_2"
runs = {runs}
seed = 11
stop_time = 2.0
step = 0.02

[controller]
{controller}

[[dispersion]]
kind = "inertia"
moments = {{ distribution = "normal", sigma = 0.05, relative = true }}
axes = {{ distribution = "normal", sigma = 0.02 }}

[[dispersion]]
variable = "omega_x"
distribution = "normal"
sigma = 0.05

[[dispersion]]
kind = "attitude"
angle = {{ distribution = "uniform", low = 0.0, high = 0.5 }}

[[metric]]
name = "final_error"
variable = "attitude_error"
kind = "final"

[[metric]]
name = "peak_rate"
variable = "omega_x"
kind = "max_abs"

[[metric]]
name = "torque_effort"
variable = "M_y"
kind = "integral_square"
window = [0.0, 1.0]
"#
    )
}

/// The PD binary's command line driving the campaign's plant, with the catalog
/// law's gains, reference and nominal inertia.
fn pd_argv() -> String {
    let inertia = ["J_xx", "J_yy", "J_zz", "J_xy", "J_xz", "J_yz"]
        .map(|n| format!("--parameter {n}={{nominal:{n}}}"))
        .join(" ");
    format!(
        "{} --service {{service}} --iox2-prefix {{prefix}} --plant {{plant}} --step {{step}} --duration {{stop}} --natural-frequency 0.6 --damping 0.9 {inertia}",
        pd_controller().display()
    )
}

/// `[controller] command` of [`pd_argv`].
fn pd_command() -> String {
    format!("command = \"{}\"", pd_argv())
}

fn records(dir: &std::path::Path) -> Vec<RunRecord> {
    let (_, mut done) = Journal::open(dir, true).unwrap();
    done.sort_by_key(|r| r.run);
    done
}

#[test]
fn the_pd_controller_process_flies_the_catalog_laws_runs_bit_for_bit() {
    let catalog = campaign(&spec(
        4,
        r#"catalog = "AttitudePdController"
parameters = { omega_n = 0.6, zeta = 0.9 }"#,
    ));
    let external = campaign(&spec(4, &pd_command()));
    let (a, b) = (out_dir("external-catalog"), out_dir("external-process"));
    run(&catalog, &a, 2);
    run(&external, &b, 2);
    let (ra, rb) = (records(&a), records(&b));
    assert_eq!(rb.len(), 4);
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!(y.failure, None, "run {}", y.run);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x.values), bits(&y.values), "run {}: values", x.run);
        assert_eq!(
            bits(&x.metrics),
            bits(&y.metrics),
            "run {}: metrics {:?} {:?}",
            x.run,
            x.metrics,
            y.metrics
        );
        assert!(y.metrics.iter().all(|m| m.is_finite()));
    }
}

/// Runs `command` as a 2-run campaign and returns each run's failure.
fn failures_of(command: &str, timeout: Option<f64>) -> Vec<Option<String>> {
    let timeout = timeout.map_or(String::new(), |t| format!("timeout = {t}"));
    let c = campaign(&spec(2, &format!("command = '{command}'\n{timeout}")));
    let dir = out_dir(&format!("external-{}", command.len()));
    run(&c, &dir, 2);
    records(&dir).into_iter().map(|r| r.failure).collect()
}

#[test]
fn a_command_that_fails_is_a_failed_run_with_its_sentence_and_stderr() {
    for failure in failures_of(r#"sh -c "echo the controller gave up >&2; exit 3""#, None) {
        let f = failure.expect("a failed run");
        assert!(f.contains("exited with status 3 after 0 of 100 steps"), "{f}");
        assert!(f.ends_with("its standard error ends: the controller gave up"), "{f}");
    }
    for failure in failures_of("/nonexistent/controller --plant {plant}", None) {
        let f = failure.expect("a failed run");
        assert!(f.contains("/nonexistent/controller could not be started"), "{f}");
    }
    for failure in failures_of("true", None) {
        let f = failure.expect("a failed run");
        assert!(
            f.contains("exited after 0 of 100 steps, before the stop time 2 s"),
            "{f}"
        );
    }
}

#[test]
fn a_command_that_hangs_is_killed_after_its_timeout() {
    let started = Instant::now();
    for failure in failures_of("sleep 1000", Some(0.5)) {
        let f = failure.expect("a failed run");
        assert!(f.contains("still running after the timeout of 0.5 s"), "{f}");
    }
    assert!(started.elapsed() < Duration::from_secs(30));
}

#[test]
fn a_controller_stepping_by_another_step_fails_its_run() {
    let command = pd_command().replace("--step {step}", "--step 0.01");
    let c = campaign(&spec(1, &command));
    let dir = out_dir("external-wrong-step");
    run(&c, &dir, 1);
    let f = records(&dir)[0].failure.clone().expect("a failed run");
    assert!(
        f.starts_with("at t = 0 s: the controller stepped by 0.01 s, but the campaign's communication step is 0.02 s"),
        "{f}"
    );
}

/// The processes called `name` whose parent is this test process.
fn children(name: &str) -> Vec<String> {
    let me = std::process::id().to_string();
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: the comm may hold spaces, so split after its ')'.
        let after = stat.rsplit_once(") ").map_or("", |(_, rest)| rest);
        if after.split_whitespace().nth(1) == Some(me.as_str()) && stat.contains(&format!("({name})")) {
            found.push(stat);
        }
    }
    found
}

#[test]
fn a_stop_kills_the_controller_processes_and_resume_finishes_the_campaign() {
    // Each run's controller waits a while before it attaches, so the stop finds them running.
    let command = format!(r#"command = """sh -c 'sleep 0.4; exec "$0" "$@"' {}""""#, pd_argv());
    let c = campaign(&spec(3, &command));
    let dir = out_dir("external-stop");
    let stop = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(Duration::from_millis(150));
            stop.store(true, Ordering::Relaxed);
        });
        let report = run_local(&c, &dir, 2, false, &stop, &mut |_| {}).unwrap();
        assert!(report.stopped);
    });
    assert!(records(&dir).is_empty());
    // Other tests of this process run `sleep` and the PD controller at the same time.
    assert!(children("sh").is_empty(), "processes left: {:?}", children("sh"));
    let report = run_local(&c, &dir, 2, true, &AtomicBool::new(false), &mut |_| {}).unwrap();
    assert!(!report.stopped);
    let done = records(&dir);
    assert_eq!(done.len(), 3);
    assert!(done.iter().all(|r| r.failure.is_none()), "{:?}", done[0].failure);
}

#[test]
fn what_a_controller_process_cannot_take_is_refused_when_read() {
    let refuse = |controller: &str, extra: &str| -> String {
        let text = format!("{}{extra}", spec(1, controller));
        match Campaign::from_toml(&text, std::path::Path::new(".")) {
            Err(SpecError::Invalid(e)) => e,
            other => panic!("{:?}", other.map(|c| c.name)),
        }
    };
    let e = refuse("command = 'ctl'\nparameters = { omega_n = 0.3 }", "");
    assert!(e.contains("takes its parameters in its command"), "{e}");
    let e = refuse(
        "command = 'ctl'",
        "\n[[dispersion]]\nvariable = \"controller.zeta\"\ndistribution = \"normal\"\nsigma = 0.1\n",
    );
    assert!(e.contains("cannot be read back from another process"), "{e}");
    let e = refuse("command = 'ctl {handle}'", "");
    assert!(e.contains("{handle} is not a placeholder"), "{e}");
    let e = refuse("catalog = \"AttitudePdController\"\ntimeout = 3.0", "");
    assert!(e.contains("needs command"), "{e}");
    for (timeout, shown) in [
        ("0.0", "0.0"),
        ("-1.0", "-1.0"),
        ("nan", "NaN"),
        ("1e300", "1e300"),
        ("1e-300", "1e-300"),
    ] {
        let e = refuse(&format!("command = 'ctl'\ntimeout = {timeout}"), "");
        assert!(
            e.contains("controller.timeout must be from 0.001 s to 1e7 s") && e.ends_with(&format!("but is {shown}")),
            "{e}"
        );
    }
}

#[test]
fn a_controller_that_blocks_on_its_wake_event_is_woken_after_each_answer() {
    for wait in ["blocking", "hybrid"] {
        let command = pd_command().replace("--plant {plant}", &format!("--plant {{plant}} --wait {wait}"));
        let c = campaign(&spec(2, &command));
        let dir = out_dir(&format!("external-{wait}"));
        run(&c, &dir, 1);
        for r in records(&dir) {
            assert_eq!(r.failure, None, "{wait}, run {}", r.run);
        }
    }
}

/// `ipc/examples/c/campaign_rate_damper.c`, compiled with gcc against the header and
/// `libattitude_ipc.so` the workspace build made.
fn c_rate_damper() -> PathBuf {
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let lib_dir = profile_dir();
    assert!(lib_dir.join("libattitude_ipc.so").exists(), "build the workspace first");
    let out_dir = lib_dir.join("campaign-tests");
    std::fs::create_dir_all(&out_dir).unwrap();
    let exe = out_dir.join("campaign_rate_damper");
    let status = std::process::Command::new("gcc")
        .args(["-O2", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(workspace.join("ipc/include"))
        .arg(workspace.join("ipc/examples/c/campaign_rate_damper.c"))
        .arg("-o")
        .arg(&exe)
        .arg(format!("-L{}", lib_dir.display()))
        .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
        .arg("-lattitude_ipc")
        .status()
        .expect("gcc runs");
    assert!(status.success(), "gcc failed on campaign_rate_damper.c");
    exe
}

/// Ex. 13.2's tumbling body with dispersed inertia and rates, 4 s, and `controller`
/// as its `[controller]` table (none: open loop).
fn tumbling(controller: Option<&str>) -> String {
    let controller = controller.map_or(String::new(), |c| format!("[controller]\n{c}\n"));
    format!(
        r#"
name = "tumbling"
scenario = "ex13_2"
runs = 3
seed = 5
stop_time = 4.0
step = 0.02
{controller}
[[dispersion]]
kind = "inertia"
moments = {{ distribution = "normal", sigma = 0.05, relative = true }}
axes = {{ distribution = "normal", sigma = 0.02 }}

[[dispersion]]
variable = "omega_y"
distribution = "normal"
sigma = 0.05

[[metric]]
name = "final_rate_x"
variable = "omega_x"
kind = "final"

[[metric]]
name = "final_rate_y"
variable = "omega_y"
kind = "final"

[[metric]]
name = "final_rate_z"
variable = "omega_z"
kind = "final"

[[metric]]
name = "peak_error"
variable = "attitude_error"
kind = "max_abs"
"#
    )
}

#[test]
fn a_c_controller_attaches_through_the_c_abi_and_flies_its_runs() {
    let exe = c_rate_damper();
    let command = |gain: f64| {
        format!(
            "command = '{} --gain {gain} --inertia {{nominal:J_xx}},{{nominal:J_yy}},{{nominal:J_zz}}'",
            exe.display()
        )
    };
    let (open, idle, damped) = (out_dir("c-open"), out_dir("c-idle"), out_dir("c-damped"));
    run(&campaign(&tumbling(None)), &open, 2);
    run(&campaign(&tumbling(Some(&command(0.0)))), &idle, 2);
    run(&campaign(&tumbling(Some(&command(2.0)))), &damped, 2);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for ((o, i), d) in records(&open).iter().zip(&records(&idle)).zip(&records(&damped)) {
        assert_eq!((&i.failure, &d.failure), (&None, &None), "run {}", o.run);
        // No torque from C is the open loop, bit for bit.
        assert_eq!(bits(&o.values), bits(&i.values), "run {}", o.run);
        assert_eq!(bits(&o.metrics), bits(&i.metrics), "run {}", o.run);
        // Rate damping at 2 /s for 4 s takes the rates (their 1-norm) down by far more than half.
        let one_norm = |m: &[f64]| m[..3].iter().map(|w| w.abs()).sum::<f64>();
        let (open_rate, damped_rate) = (one_norm(&o.metrics), one_norm(&d.metrics));
        assert!(
            damped_rate < 0.2 * open_rate,
            "run {}: {damped_rate} against {open_rate}",
            o.run
        );
    }
}

/// The processes whose command line holds `marker`, wherever their parent is.
fn processes_with(marker: &str) -> Vec<String> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(line) = std::fs::read(entry.path().join("cmdline")) else {
            continue;
        };
        let line = String::from_utf8_lossy(&line).replace('\0', " ");
        // A zombie has an empty command line: it is gone but for its parent's reaping.
        if line.contains(marker) {
            found.push(format!("{}: {line}", entry.file_name().to_string_lossy()));
        }
    }
    found
}

#[test]
fn what_a_controller_started_does_not_outlive_its_run() {
    // The controller starts a long sleep in the background (in its process group),
    // then steps the plant to the stop time and exits 0: the run passes, and the
    // sleep is killed with the group when the run ends.
    let marker = format!("77.{}", std::process::id());
    let command = format!(r#"command = 'sh -c "sleep {marker} & exec {}"'"#, pd_argv());
    let c = campaign(&spec(2, &command));
    let dir = out_dir("external-orphans");
    run(&c, &dir, 2);
    let done = records(&dir);
    assert!(done.iter().all(|r| r.failure.is_none()), "{:?}", done[0].failure);
    let deadline = Instant::now() + Duration::from_secs(5);
    while !processes_with(&marker).is_empty() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        processes_with(&marker).is_empty(),
        "left running: {:?}",
        processes_with(&marker)
    );
}
