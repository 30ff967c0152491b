//! `attitude campaign`: a real SIGINT stops a campaign with what finished written,
//! `--resume` finishes it into the same files an uninterrupted campaign writes, and
//! `rerun` gives one run's trajectory.

mod support;

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use support::attitude;

/// A fresh folder under the target directory.
fn folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_BIN_EXE_attitude"))
        .parent()
        .unwrap()
        .join("campaign-cli-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Ex. 13.2 under the PD law with dispersed rates and inertia; `runs` runs of
/// `stop_time` s.
fn spec(runs: u32, stop_time: f64) -> String {
    format!(
        r#"
name = "interrupted"
scenario = "ex13_2"
runs = {runs}
seed = 11
stop_time = {stop_time:?}
step = 0.01

[controller]
catalog = "AttitudePdController"

[[dispersion]]
kind = "inertia"
moments = {{ distribution = "normal", sigma = 0.05, relative = true }}

[[dispersion]]
variable = "omega_y"
distribution = "normal"
sigma = 0.1

[[metric]]
name = "final_rate"
variable = "omega_x"
kind = "final"

[[metric]]
name = "settling"
variable = "attitude_error"
kind = "settling_time"
bound = 0.01

[[requirement]]
metric = "settling"
max = 21.0

[output]
envelopes = ["omega_x"]
"#
    )
}

fn file_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut names = vec!["runs.parquet".to_string(), "summary.json".to_string()];
    let mut figures: Vec<String> = std::fs::read_dir(dir.join("figures"))
        .unwrap()
        .map(|e| format!("figures/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    figures.sort();
    names.extend(figures);
    names
        .into_iter()
        .map(|n| (n.clone(), std::fs::read(dir.join(&n)).unwrap()))
        .collect()
}

#[test]
fn ctrl_c_stops_with_what_finished_and_resume_writes_what_one_go_writes() {
    let dir = folder("interrupt");
    let path = dir.join("spec.toml");
    // 240 runs of 300 s (30,000 steps each): some seconds of work, so the signal
    // lands while runs are going on.
    std::fs::write(&path, spec(240, 300.0)).unwrap();
    let out = dir.join("out");
    let exe = env!("CARGO_BIN_EXE_attitude");
    let child = Command::new(exe)
        .args(["campaign", path.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first runs to reach the journal, then send a real SIGINT.
    let started = Instant::now();
    let journal = out.join("journal.bin");
    while std::fs::metadata(&journal).map_or(0, |m| m.len()) == 0 {
        assert!(started.elapsed() < Duration::from_secs(120), "no run finished in 120 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success(),
        "a stopped campaign is not a success: {stderr}"
    );
    let line = stderr.lines().last().unwrap_or_default();
    assert!(line.starts_with("attitude: stopped after "), "{stderr}");
    assert!(line.contains("--resume finishes it"), "{line}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let done = summary["runs_done"].as_u64().unwrap();
    assert!(done > 0 && done < 240, "{done} runs done");
    assert_eq!(summary["complete"], serde_json::json!(false));
    assert!(out.join("runs.parquet").exists());
    // --resume runs only the rest.
    let (ok, stdout, stderr) = attitude(&[
        "campaign",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.starts_with("interrupted: 240 of 240 runs, "), "{stdout}");
    // One go, on one thread, writes the same bytes.
    let whole = dir.join("whole");
    let (ok, _, stderr) = attitude(&[
        "campaign",
        path.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
        "--threads",
        "1",
    ]);
    assert!(ok, "{stderr}");
    let (resumed, at_once) = (file_bytes(&out), file_bytes(&whole));
    assert_eq!(resumed.len(), at_once.len());
    for ((name, a), (_, b)) in resumed.iter().zip(&at_once) {
        assert!(a == b, "{name} differs after --resume");
    }
}

#[test]
fn another_campaigns_folder_is_refused_with_and_without_resume() {
    let dir = folder("other");
    let (a, b) = (dir.join("a.toml"), dir.join("b.toml"));
    std::fs::write(&a, spec(4, 1.0)).unwrap();
    std::fs::write(&b, spec(5, 1.0)).unwrap();
    let out = dir.join("out");
    let (ok, _, stderr) = attitude(&["campaign", a.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = attitude(&[
        "campaign",
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ]);
    assert!(!ok);
    assert!(stderr.contains("holds another campaign"), "{stderr}");
    // Starting there afresh would replace a's results: refused too, a's files kept.
    let before = std::fs::read(out.join("runs.parquet")).unwrap();
    let (ok, _, stderr) = attitude(&["campaign", b.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        stderr.contains("holds another campaign") && stderr.contains("choose another --out"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), before);
    // a itself may be written again: the same bytes.
    let (ok, _, stderr) = attitude(&["campaign", a.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), before);
}

#[test]
fn an_out_that_is_no_campaigns_folder_anyones_or_in_use_is_refused() {
    let dir = folder("out-checks");
    let a = dir.join("a.toml");
    std::fs::write(&a, spec(4, 1.0)).unwrap();
    let run = |out: &Path| attitude(&["campaign", a.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    // A folder of the user's own with a summary.json of theirs, and no spec.toml.
    let theirs = dir.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    std::fs::write(theirs.join("summary.json"), b"{\"mine\": 1}").unwrap();
    let (ok, _, stderr) = run(&theirs);
    assert!(
        !ok && stderr.contains("holds summary.json but no campaign's spec.toml"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(theirs.join("summary.json")).unwrap(), b"{\"mine\": 1}");
    // A folder anyone may write in: links there could send the files elsewhere.
    let open = dir.join("open");
    std::fs::create_dir_all(&open).unwrap();
    std::fs::set_permissions(&open, std::os::unix::fs::PermissionsExt::from_mode(0o777)).unwrap();
    let (ok, _, stderr) = run(&open);
    assert!(!ok && stderr.contains("others may write in it"), "{stderr}");
    // Group-writable too: a member could swap a file for a link while it runs.
    std::fs::set_permissions(&open, std::os::unix::fs::PermissionsExt::from_mode(0o770)).unwrap();
    let (ok, _, stderr) = run(&open);
    assert!(!ok && stderr.contains("others may write in it"), "{stderr}");
    // Under a directory others may write in (not sticky): it could be swapped.
    std::fs::set_permissions(&open, std::os::unix::fs::PermissionsExt::from_mode(0o777)).unwrap();
    let below = open.join("below");
    std::fs::create_dir_all(&below).unwrap();
    let (ok, _, stderr) = run(&below);
    assert!(!ok && stderr.contains("which another user could change"), "{stderr}");
    let (ok, _, stderr) = attitude(&["campaign", "rerun", below.to_str().unwrap(), "--run", "0"]);
    assert!(!ok && stderr.contains("which another user could change"), "{stderr}");
    // A spec of the user's own named spec.toml does not make a folder a campaign's.
    let own = dir.join("own");
    std::fs::create_dir_all(own.join("figures")).unwrap();
    std::fs::write(own.join("spec.toml"), spec(4, 1.0)).unwrap();
    let (ok, _, stderr) = attitude(&[
        "campaign",
        own.join("spec.toml").to_str().unwrap(),
        "--out",
        own.to_str().unwrap(),
    ]);
    assert!(
        !ok && stderr.contains("holds figures but no campaign's spec.toml"),
        "{stderr}"
    );
    // A folder another campaign is writing in now.
    let marker = format!("299.{}7", std::process::id());
    let busy = folder("out-busy");
    let mut first = start_sleepers(&busy, &marker);
    let (ok, _, stderr) = run(&busy.join("out"));
    let _ = first.kill();
    let _ = first.wait();
    assert!(!ok && stderr.contains("another campaign is writing in"), "{stderr}");
    assert!(eventually(|| processes_with(&marker) == 0), "controllers left running");
}

#[test]
fn rerun_writes_one_runs_trajectory_as_the_campaign_ran_it() {
    let dir = folder("rerun");
    let path = dir.join("spec.toml");
    std::fs::write(&path, spec(6, 5.0)).unwrap();
    let out = dir.join("out");
    let (ok, stdout, stderr) = attitude(&["campaign", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("pass rate (95 % Clopper-Pearson interval):"),
        "{stdout}"
    );
    let (ok, _, stderr) = attitude(&["campaign", "rerun", out.to_str().unwrap(), "--run", "4"]);
    assert!(ok, "{stderr}");
    let csv = std::fs::read_to_string(out.join("run-4.csv")).unwrap();
    assert!(out.join("run-4.png").exists());
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').map(|h| h.trim_matches('"')).collect();
    assert_eq!(header[0], "time");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 501);
    let omega_x = header.iter().position(|h| *h == "omega_x").unwrap();
    let records = attitude_campaign::journal::read_journal(&out).unwrap();
    let record = records.iter().find(|r| r.run == 4).unwrap();
    assert_eq!(
        rows[500][omega_x].to_bits(),
        record.metrics[0].to_bits(),
        "the CSV's last omega_x is run 4's final_rate"
    );
    let (ok, _, stderr) = attitude(&["campaign", "rerun", out.to_str().unwrap(), "--run", "6"]);
    assert!(
        !ok && stderr.trim() == "attitude: the campaign has runs 0 to 5, not 6",
        "{stderr}"
    );
}

#[test]
fn a_campaign_that_cannot_be_read_is_refused_in_one_line() {
    let dir = folder("refused");
    let path = dir.join("bad.toml");
    std::fs::write(&path, spec(4, 1.0).replace("seed = 11", "seed = 11\nrunz = 3")).unwrap();
    let (ok, _, stderr) = attitude(&[
        "campaign",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("unknown field `runz`") && stderr.contains("line 6, column 1"),
        "{stderr}"
    );
    let (ok, _, stderr) = attitude(&["campaign", "missing.toml", "--out", "x"]);
    assert!(
        !ok && stderr.starts_with("attitude: missing.toml: cannot read missing.toml"),
        "{stderr}"
    );
}

/// A campaign of 4 runs whose controller process only sleeps (marked by `marker` in
/// its command line) and never steps: what a stop finds running.
fn sleeping_controllers(marker: &str) -> String {
    format!(
        r#"
name = "sleepers"
scenario = "ex13_2"
runs = 4
seed = 1
stop_time = 1.0
step = 0.01

[controller]
command = "sleep {marker}"
timeout = 60.0
"#
    )
}

/// The processes whose command line holds `marker`.
fn processes_with(marker: &str) -> usize {
    std::fs::read_dir("/proc")
        .unwrap()
        .flatten()
        .filter(|e| {
            std::fs::read(e.path().join("cmdline"))
                .is_ok_and(|line| String::from_utf8_lossy(&line).replace('\0', " ").contains(marker))
        })
        .count()
}

/// The /dev/shm files of the run services of the campaign process `pid`.
fn shm_files_of(pid: u32) -> Vec<String> {
    let tag = format!("_r{pid:x}_");
    std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with("attitude_") && n.contains(&tag))
        .collect()
}

/// Waits up to 10 s for `done`.
fn eventually(mut done: impl FnMut() -> bool) -> bool {
    let deadline = Instant::now() + Duration::from_secs(10);
    while !done() {
        if Instant::now() > deadline {
            return false;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    true
}

/// Starts the sleepers' campaign and waits for both of its controller processes.
fn start_sleepers(dir: &Path, marker: &str) -> std::process::Child {
    let path = dir.join("spec.toml");
    std::fs::write(&path, sleeping_controllers(marker)).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_attitude"))
        .args(["campaign", path.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .args(["--threads", "2"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(
        eventually(|| processes_with(marker) == 2),
        "the controllers did not start"
    );
    child
}

#[test]
fn sigterm_and_sighup_stop_a_campaign_as_ctrl_c_does_and_sigkill_leaves_nothing_running() {
    for (signal, n) in [("-TERM", 1), ("-HUP", 2)] {
        let dir = folder(&format!("signal-{n}"));
        let marker = format!("299.{}{n}", std::process::id());
        let child = start_sleepers(&dir, &marker);
        let pid = child.id();
        assert!(
            !shm_files_of(pid).is_empty(),
            "the run services' files are where this test looks"
        );
        assert!(
            Command::new("kill")
                .args([signal, &pid.to_string()])
                .status()
                .unwrap()
                .success()
        );
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        let line = stderr.lines().last().unwrap_or_default();
        assert!(
            line.starts_with("attitude: stopped after 0 of 4 runs"),
            "{signal}: {stderr}"
        );
        assert!(
            eventually(|| processes_with(&marker) == 0),
            "{signal}: controllers left running"
        );
        assert_eq!(shm_files_of(pid), Vec::<String>::new(), "{signal}: files left");
    }
    // SIGKILL cannot be handled: the controllers die with the campaign (the kernel
    // kills them), and the next campaign removes the files it left.
    let dir = folder("signal-kill");
    let marker = format!("299.{}9", std::process::id());
    let mut child = start_sleepers(&dir, &marker);
    let pid = child.id();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        eventually(|| processes_with(&marker) == 0),
        "SIGKILL: controllers left running"
    );
    assert!(!shm_files_of(pid).is_empty(), "SIGKILL leaves the files");
    // A live plant server session of this user whose token begins with a hex digit
    // that could read as a campaign's pid: the cleanup must never take its files.
    let session_file = PathBuf::from(format!(
        "/dev/shm/attitude_iox2v0_10_u{}_cfffffff_0badc0de_live",
        std::fs::metadata("/proc/self").unwrap().uid()
    ));
    std::fs::write(&session_file, b"").unwrap();
    let next = folder("signal-next");
    let marker = format!("299.{}0", std::process::id());
    let after = start_sleepers(&next, &marker);
    assert_eq!(
        shm_files_of(pid),
        Vec::<String>::new(),
        "the next campaign removed them"
    );
    let untouched = session_file.exists();
    let _ = std::fs::remove_file(&session_file);
    assert!(untouched, "the cleanup removed a plant server session's file");
    assert!(
        Command::new("kill")
            .args(["-TERM", &after.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let _ = after.wait_with_output();
    assert!(eventually(|| processes_with(&marker) == 0));
}

#[test]
fn rerun_of_a_run_that_failed_before_its_first_point_says_why() {
    let dir = folder("rerun-failed");
    let path = dir.join("spec.toml");
    let spec = sleeping_controllers("x").replace("command = \"sleep x\"", "command = \"false\"");
    std::fs::write(&path, spec.replace("runs = 4", "runs = 2")).unwrap();
    let out = dir.join("out");
    let (ok, _, stderr) = attitude(&["campaign", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "a campaign whose runs fail still completes: {stderr}");
    let (ok, _, stderr) = attitude(&["campaign", "rerun", out.to_str().unwrap(), "--run", "1"]);
    assert!(!ok);
    let line = stderr.lines().last().unwrap_or_default();
    assert!(
        line.starts_with(
            "attitude: run 1 failed at t = 0 s: the controller process exited with status 1 after 0 of 100 steps"
        ) && line.ends_with("it has no points to draw"),
        "{stderr}"
    );
}
