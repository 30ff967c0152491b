//! Helpers shared by the integration tests: unique service names, a server process
//! that is always stopped, and the in-process reference a remote run must equal.
#![allow(dead_code)]

use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use attitude::models;
use attitude::simulator::Plant;

/// The server binary cargo built for these tests.
pub const SERVER: &str = env!("CARGO_BIN_EXE_attitude-plant-server");
/// The controller binary cargo built for these tests.
pub const CONTROLLER: &str = env!("CARGO_BIN_EXE_attitude-pd-controller");
/// The telemetry monitor binary.
pub const MONITOR: &str = env!("CARGO_BIN_EXE_attitude-plant-monitor");

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A service name no other test, concurrent or earlier, uses: pid, counter and time.
pub fn unique_service(tag: &str) -> String {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let t = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos();
    format!("attitude/test/{tag}/{}-{n}-{t}", std::process::id())
}

/// An iceoryx2 prefix of its own, for a test whose outcome depends on nobody else
/// running dead-node cleanup (any process on a prefix cleans up all its dead nodes).
pub fn unique_prefix(tag: &str) -> String {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    format!("attitude_test_{tag}_{}_{n}_", std::process::id())
}

/// Removes what iceoryx2 keeps for a prefix after its last node is gone.
pub fn remove_prefix_leftovers(prefix: &str) {
    attitude_ipc::session::remove_prefix_leftovers(prefix);
}

/// A temporary file path unique like [`unique_service`].
pub fn unique_path(tag: &str, ext: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let t = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos();
    std::env::temp_dir().join(format!("attitude-ipc-{tag}-{}-{n}-{t}.{ext}", std::process::id()))
}

/// A child process that is stopped when the guard drops, even when the test panics:
/// SIGTERM first (so a server removes its iceoryx2 resources), SIGKILL if that fails.
/// The last guard of a server of a test's own `--iox2-prefix` to drop removes what
/// iceoryx2 leaves of that prefix (its management segment stays by design), so the
/// tests leave nothing in /dev/shm.
pub struct ProcessGuard {
    pub child: Option<Child>,
    prefix: Option<String>,
}

/// The `--iox2-prefix` of the servers of this test process that live, with how many.
static SERVER_PREFIXES: std::sync::Mutex<std::collections::BTreeMap<String, usize>> =
    std::sync::Mutex::new(std::collections::BTreeMap::new());

impl ProcessGuard {
    /// Starts a plant server on `service`; it also exits by itself after 60 s idle,
    /// so nothing outlives a test run even if the guard never runs.
    pub fn server(service: &str) -> Self {
        Self::server_with(service, &[])
    }

    /// Starts a plant server on `service` with extra arguments.
    pub fn server_with(service: &str, extra: &[&str]) -> Self {
        // A server that cannot start must fail the test, not leave it waiting.
        let child = Command::new(SERVER)
            .args(["--service", service, "--exit-after-idle", "60"])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the server starts");
        let prefix = extra
            .iter()
            .position(|a| *a == "--iox2-prefix")
            .and_then(|i| extra.get(i + 1));
        match prefix {
            Some(prefix) => Self::of_server_on(child, prefix),
            None => Self::of(child),
        }
    }

    /// Wraps a server process started on iceoryx2 prefix `prefix`.
    pub fn of_server_on(child: Child, prefix: &str) -> Self {
        *SERVER_PREFIXES
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .entry(prefix.to_string())
            .or_default() += 1;
        ProcessGuard {
            child: Some(child),
            prefix: Some(prefix.to_string()),
        }
    }

    /// Wraps any child process.
    pub fn of(child: Child) -> Self {
        ProcessGuard {
            child: Some(child),
            prefix: None,
        }
    }

    /// The process id.
    pub fn id(&self) -> u32 {
        self.child.as_ref().unwrap().id()
    }

    /// Sends SIGTERM and waits up to `timeout`; returns the exit status and stderr.
    pub fn terminate(&mut self, timeout: Duration) -> Option<(ExitStatus, String)> {
        self.signal("-TERM", timeout)
    }

    /// Sends `signal` (`-TERM`, `-INT`) and waits up to `timeout`; returns the exit
    /// status and stderr.
    pub fn signal(&mut self, signal: &str, timeout: Duration) -> Option<(ExitStatus, String)> {
        let mut child = self.child.take()?;
        let _ = Command::new("kill").args([signal, &child.id().to_string()]).status();
        let start = Instant::now();
        let status = loop {
            if let Ok(Some(status)) = child.try_wait() {
                break Some(status);
            }
            if start.elapsed() > timeout {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let mut err = String::new();
        if let Some(mut s) = child.stderr.take() {
            let _ = s.read_to_string(&mut err);
        }
        status.map(|s| (s, err))
    }

    /// SIGKILL, as a crash would.
    pub fn kill_hard(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

impl Drop for ProcessGuard {
    fn drop(&mut self) {
        self.terminate(Duration::from_secs(3));
        let Some(prefix) = self.prefix.take() else { return };
        let mut live = SERVER_PREFIXES.lock().unwrap_or_else(|e| e.into_inner());
        let last = live.get_mut(&prefix).is_some_and(|n| {
            *n -= 1;
            *n == 0
        });
        if last {
            live.remove(&prefix);
            remove_prefix_leftovers(&prefix);
        }
    }
}

/// A plant created in process exactly as the server creates one for these
/// overrides (overrides, apply, whole-state check, first output evaluation), so
/// that every later step must agree bit for bit.
pub fn reference_plant(model: &str, overrides: &[(&str, f64)]) -> (Box<dyn Plant>, Vec<f64>) {
    let mut plant = models::create_plant(model)
        .expect("a catalog model")
        .expect("created at defaults");
    for (name, value) in overrides {
        plant.set_by_name(name, *value).unwrap();
    }
    plant.apply_parameters().unwrap();
    let state = plant.state().to_vec();
    plant.set_state(&state).unwrap();
    let d = plant.description();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    plant.all_outputs(&mut y);
    (plant, y)
}

/// Asserts two output vectors are equal bit for bit, naming the first difference.
pub fn assert_bits_equal(context: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{context}: lengths differ");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            g.to_bits() == w.to_bits(),
            "{context}: output {i} is {g:?} remotely but {w:?} in process"
        );
    }
}
