//! The Rust examples (`examples/*.rs`), built by the tests and run beside a server as
//! a user would run them: on the default service `attitude/plant`, in a session of
//! their own (a private `XDG_RUNTIME_DIR`, so no other test's server is in the way;
//! the test asserts the session is the private one, not the shared fallback).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use attitude_ipc::session::{IOX2_VERSION_TAG, euid, remove_prefix_leftovers};
use common::{ProcessGuard, SERVER};

/// target/release (or target/debug), where the test binaries are.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// The example `name`, built by cargo if it is not built yet or older than its source.
fn example(name: &str) -> PathBuf {
    let exe = profile_dir().join("examples").join(name);
    let source = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(format!("{name}.rs"));
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if modified(&exe).is_none() || modified(&exe) < modified(&source) {
        let mut build = Command::new(env!("CARGO"));
        build.args(["build", "--quiet", "-p", "attitude-ipc", "--example", name]);
        if profile_dir().ends_with("release") {
            build.arg("--release");
        }
        assert!(build.status().unwrap().success(), "the example {name} does not build");
    }
    exe
}

/// A session of its own: a private runtime directory, removed at the end.
struct Session(PathBuf);

impl Session {
    fn new() -> Self {
        // Short: iceoryx2's event sockets live below it, and a socket path holds 107
        // bytes (a longer one and the session falls back to the shared /tmp root).
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("aix-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir(&dir).unwrap();
        std::fs::set_permissions(&dir, std::os::unix::fs::PermissionsExt::from_mode(0o700)).unwrap();
        Session(dir)
    }

    fn command(&self, program: &Path) -> Command {
        let mut c = Command::new(program);
        c.env("XDG_RUNTIME_DIR", &self.0);
        c
    }

    /// A server on the default service, serving when this returns. Nothing else
    /// starts in the session before: a process that looked at the session while the
    /// server was still creating it could take it for damaged and leave it.
    fn server(&self) -> ProcessGuard {
        let log_path = self.0.join("server.log");
        let log = std::fs::File::create(&log_path).unwrap();
        let child = self
            .command(Path::new(SERVER))
            .args(["--exit-after-idle", "60"])
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .expect("the server starts");
        let mut guard = ProcessGuard::of(child);
        let start = Instant::now();
        loop {
            let log = std::fs::read_to_string(&log_path).unwrap_or_default();
            if log.contains("serving on") {
                self.assert_private();
                return guard;
            }
            let exited = guard.child.as_mut().unwrap().try_wait().unwrap();
            assert!(
                exited.is_none() && start.elapsed() < Duration::from_secs(20),
                "the server did not start: {log}"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Asserts the server's session is below this runtime directory.
    fn assert_private(&self) {
        let root = self.0.join("attitude-iox2");
        assert!(
            root.join("prefix-token").exists(),
            "the session is not in {}",
            root.display()
        );
    }

    fn run(&self, program: &Path, args: &[&str]) -> Output {
        self.command(program).args(args).output().unwrap()
    }
}

impl Drop for Session {
    /// Runs after the server's guard (declared later, dropped first): removes what
    /// iceoryx2 keeps of the session's prefix, then the directory.
    fn drop(&mut self) {
        let token = std::fs::read_to_string(self.0.join("attitude-iox2/prefix-token")).unwrap_or_default();
        if !token.trim().is_empty() {
            let prefix = format!("attitude_{IOX2_VERSION_TAG}_u{}_{}_", euid(), token.trim());
            remove_prefix_leftovers(&prefix);
        }
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn stdout_of(name: &str, out: &Output) -> String {
    assert!(
        out.status.success(),
        "{name} failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The time [s] and the rate [rad/s] of a line `... t = T s, |omega| = W rad/s ...`.
fn time_and_rate(line: &str) -> (f64, f64) {
    let number_after = |key: &str| -> f64 {
        let rest = line
            .split_once(key)
            .unwrap_or_else(|| panic!("no {key:?} in {line:?}"))
            .1;
        rest.split(' ').next().unwrap().parse().unwrap()
    };
    (number_after("t = "), number_after("|omega| = "))
}

/// RigidSpacecraft's body rate at its defaults [rad/s]: (0.1, -0.2, 0.5).
const DEFAULT_RATE: f64 = 0.5477;

#[test]
fn minimal_controller_damps_the_rates() {
    let session = Session::new();
    let _server = session.server();
    let text = stdout_of("minimal_controller", &session.run(&example("minimal_controller"), &[]));
    // 10 s of M = -K omega with K = 2000 N.m.s and J of at most 8500 kg.m2: the rate
    // falls by e^(-10 K / J) or more, below a tenth of the start.
    let (t, rate) = time_and_rate(text.trim());
    assert!((t - 10.0).abs() < 1e-9 && rate < 0.1 * DEFAULT_RATE, "{text}");
}

#[test]
fn batch_step_damps_every_plant_of_the_formation() {
    let session = Session::new();
    let _server = session.server();
    let text = stdout_of("batch_step", &session.run(&example("batch_step"), &[]));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    for (k, line) in lines.iter().enumerate() {
        let (t, rate) = time_and_rate(line);
        assert!(line.starts_with(&format!("plant {k}: ")), "{line}");
        assert!((t - 10.0).abs() < 1e-9 && rate < 0.1 * DEFAULT_RATE, "{line}");
    }
}

#[test]
fn save_restore_continues_bit_for_bit() {
    let session = Session::new();
    let _server = session.server();
    let text = stdout_of("save_restore", &session.run(&example("save_restore"), &[]));
    assert!(text.contains("restored in the same plant, bit for bit: true"), "{text}");
    assert!(text.contains("restored in another plant, bit for bit: true"), "{text}");
    assert!(text.contains("both end at t = 2"), "{text}");
}

#[test]
fn telemetry_monitor_follows_a_controllers_steps() {
    let session = Session::new();
    let _server = session.server();
    let monitor = session
        .command(&example("telemetry_monitor"))
        .arg("50")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut monitor = ProcessGuard::of(monitor);
    // The server publishes only while someone subscribes (it looks every millisecond):
    // keep stepping until the monitor has its samples.
    let controller = example("minimal_controller");
    let start = Instant::now();
    let out = loop {
        stdout_of("minimal_controller", &session.run(&controller, &[]));
        if let Ok(Some(_)) = monitor.child.as_mut().unwrap().try_wait() {
            break monitor.child.take().unwrap().wait_with_output().unwrap();
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the monitor never got its samples"
        );
    };
    let text = stdout_of("telemetry_monitor", &out);
    let samples: Vec<&str> = text.lines().filter(|l| l.starts_with("plant ")).collect();
    assert_eq!(samples.len(), 50, "{text}");
    assert!(
        samples
            .iter()
            .all(|l| l.contains("(RigidSpacecraft)") && l.contains("omega_x = ")),
        "{text}"
    );
    assert!(
        text.trim_end().ends_with("50 samples received, 0 lost") || text.contains("50 samples received"),
        "{text}"
    );
}
