//! The plant service of one run: the plant server's wire protocol (the step and
//! control services of `attitude-ipc`, its doorbell and its clients' wake events) on
//! a service name and iceoryx2 prefix drawn at random for the run, so nobody else
//! can find it, answered by the run itself ([`Answer`]). Its node, services and
//! /dev/shm files are gone when it is dropped.
//!
//! Why not the `attitude-ipc` server on a thread: its plants belong to the client
//! that created them (a request of any other client for the handle is answered as
//! one for no plant, by design), it steps a plant to `t + h` where the campaign's
//! loop steps to `k h`, so the runs could not equal the in-process ones bit for
//! bit, and it stops on SIGINT only. The run answers the same requests over the
//! same payloads, so any client of the plant server (Rust, C, C++, Python) can be a
//! campaign's controller.

use std::hash::BuildHasher;
use std::time::{Duration, SystemTime};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use attitude_ipc::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse, Wake};
use attitude_ipc::service::{
    ControlServerPort, StepServerPort, control_service_name, create_node, limits, server_wake_name, step_service_name,
    wake_service_name,
};
use attitude_ipc::session::{IOX2_VERSION_TAG, euid, remove_prefix_leftovers, session_with_prefix};

use crate::lock_file;

/// Clients one run's service takes: the controller's (a step and a control port
/// each), with room for a controller that reconnects.
const CLIENTS: usize = 4;
/// Nodes one run's service takes.
const NODES: usize = 8;
/// Wake events of blocking clients the service notifies.
const WAKERS: usize = 4;
/// Requests of each service answered in one turn: a controller that sends without
/// pause cannot keep the run's loop from looking at its timeout and the stop flag.
const TURN: usize = 64;

/// What answers a run's requests.
pub trait Answer {
    /// Answers a step-service request of the client port `client` (iceoryx2's id of
    /// it); `response` comes filled by [`StepResponse::answering`].
    fn step(&mut self, client: u128, request: &StepRequest, response: &mut StepResponse);
    /// Answers a control-service request; `response` comes filled by
    /// [`ControlResponse::answering`].
    fn control(&mut self, request: &ControlRequest, response: &mut ControlResponse);
}

/// A number nobody can predict (std's keyed SipHash, its key from the operating
/// system's random source, over the time and a counter).
pub fn unpredictable() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    std::collections::hash_map::RandomState::new().hash_one((
        nanos,
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed),
    ))
}

/// How the prefix of every campaign run's service of this user begins; the campaign's
/// process id (in hex) and a random token of 8 hex digits follow, each ended by `_`.
/// The `r` (for run) is not a hex digit, so no plant server session prefix
/// (`attitude_iox2v0_10_u<uid>_<8 hex digits>_`) can ever be taken for a campaign's.
fn campaign_stem() -> String {
    format!("attitude_{IOX2_VERSION_TAG}_u{}_r", euid())
}

/// The run prefix of /dev/shm file `name` when it has exactly the shape of a
/// campaign run's (`stem`, 1 to 8 hex digits of the campaign's process id, `_`, 8 hex
/// digits, `_`); any other file is not a campaign's and is never touched.
fn campaign_prefix_of<'a>(name: &'a str, stem: &str) -> Option<&'a str> {
    let rest = name.strip_prefix(stem)?;
    let (pid_hex, rest) = rest.split_once('_')?;
    let token = rest.get(..9)?;
    let hex = |s: &str| s.bytes().all(|b| b.is_ascii_hexdigit());
    if !(1..=8).contains(&pid_hex.len()) || !hex(pid_hex) || !token.ends_with('_') || !hex(&token[..8]) {
        return None;
    }
    Some(&name[..stem.len() + pid_hex.len() + 1 + 9])
}

/// The liveness lock of the run service of prefix `prefix`: the run holds a shared
/// `flock` on it for as long as its service lives, so a cleanup that can take it
/// exclusively knows the run is gone, in any PID namespace that shares this /dev/shm
/// (a process id says nothing across namespaces: there it may be nobody's, or
/// another campaign's).
fn liveness_lock_path(prefix: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(format!("/dev/shm/{prefix}alive.lock"))
}

/// Takes the liveness lock of prefix `prefix` (shared), again if a cleanup removed
/// its file meanwhile (the descriptor would then lock a file nobody else can open).
fn hold_liveness_lock(prefix: &str) -> Result<std::fs::File, String> {
    use std::os::unix::fs::MetadataExt;
    let path = liveness_lock_path(prefix);
    let failed = |e: std::io::Error| format!("the run's lock {} cannot be taken ({e})", path.display());
    loop {
        let file = lock_file::open(&path, true).map_err(failed)?;
        file.lock_shared().map_err(failed)?;
        let held = file.metadata().map_err(failed)?;
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.dev() == held.dev() && m.ino() == held.ino()) {
            return Ok(file);
        }
    }
}

/// Removes the files of run services that are gone (their campaign killed with
/// SIGKILL, say, so it could not remove them; its controllers died with it). A run
/// is gone when its liveness lock can be taken exclusively; a run without a lock
/// file (of an earlier version, or killed before it took one) when no process of its
/// campaign's id lives. Only runs seen in /dev/shm are looked at, where their locks
/// are: a session directory shared by a container with a /dev/shm of its own holds
/// runs whose locks this process cannot see.
fn remove_leftovers_of_dead_campaigns() {
    let stem = campaign_stem();
    let Ok(entries) = std::fs::read_dir("/dev/shm") else {
        return;
    };
    let prefixes: std::collections::BTreeSet<String> = entries
        .flatten()
        .filter_map(|e| campaign_prefix_of(&e.file_name().to_string_lossy(), &stem).map(str::to_string))
        .collect();
    for prefix in prefixes {
        let path = liveness_lock_path(&prefix);
        // Held while the files go, so that no run can take it meanwhile.
        let _lock = match lock_file::open(&path, false) {
            Ok(file) if file.try_lock().is_ok() => Some(file),
            Ok(_) => continue, // the run is alive
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && !campaign_process_lives(&prefix, &stem) => None,
            Err(_) => continue, // alive, not this user's, or a link: not touched
        };
        remove_prefix_leftovers(&prefix);
    }
}

/// Whether a process of the id in run prefix `prefix` lives (in this PID namespace).
fn campaign_process_lives(prefix: &str, stem: &str) -> bool {
    let pid_hex = prefix[stem.len()..].split('_').next().unwrap_or_default();
    let Ok(pid) = i32::from_str_radix(pid_hex, 16) else {
        return true;
    };
    // SAFETY: signal 0 only asks whether the process exists.
    pid <= 0
        || unsafe { libc::kill(pid, 0) } == 0
        || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// What the service owns; dropped before the prefix's files are removed.
struct Ports {
    // Field order is drop order: the ports and events go before the node.
    step: StepServerPort,
    control: ControlServerPort,
    doorbell: Listener<ipc::Service>,
    wakers: Vec<(u64, Option<Notifier<ipc::Service>>)>,
    node: Node<ipc::Service>,
}

/// One run's plant service.
pub struct PlantService {
    ports: Option<Ports>,
    /// Its service name.
    pub service: String,
    /// Its iceoryx2 prefix.
    pub prefix: String,
    /// Its liveness lock, held until its files are gone (fields drop after `drop`).
    _alive: std::fs::File,
}

impl PlantService {
    /// Opens a service of a fresh name in a fresh prefix of this user.
    pub fn open() -> Result<Self, String> {
        // iceoryx2 warns on every node that no config file exists, as the plant
        // server's binaries say: show only errors unless IOX2_LOG_LEVEL asks for more.
        static FIRST: std::sync::Once = std::sync::Once::new();
        FIRST.call_once(|| {
            set_log_level_from_env_or(LogLevel::Error);
            remove_leftovers_of_dead_campaigns();
        });
        // Short: iceoryx2's socket paths must fit 107 bytes with the runtime directory.
        let token = unpredictable() as u32;
        let prefix = format!("{}{:x}_{token:08x}_", campaign_stem(), std::process::id());
        let service = format!("attitude-campaign/{:016x}", unpredictable());
        // Made now so that a failure below still removes what was created.
        // Taken before any other file of the prefix exists (the cleanup relies on it).
        let alive = hold_liveness_lock(&prefix)?;
        let mut opened = PlantService {
            ports: None,
            service,
            prefix,
            _alive: alive,
        };
        opened.ports = Some(open_ports(&opened.service, &opened.prefix)?);
        Ok(opened)
    }

    fn ports(&mut self) -> &mut Ports {
        self.ports.as_mut().expect("the ports live as long as the service")
    }

    /// Answers the requests waiting on either service, at most 64 (`TURN`) of each;
    /// returns whether there were any.
    pub fn answer_waiting(&mut self, answer: &mut dyn Answer) -> bool {
        let mut any = false;
        for _ in 0..TURN {
            let Ok(Some(active)) = self.ports().step.receive() else {
                break;
            };
            any = true;
            let Ok(mut loan) = active.loan_uninit() else { continue };
            let response = loan.payload_mut().write(StepResponse::answering(active.payload()));
            answer.step(active.origin().value(), active.payload(), response);
            // SAFETY: the payload was fully written by `write` above.
            let reply = unsafe { loan.assume_init() };
            let _ = reply.send();
            self.wake(&active.payload().wake);
        }
        for _ in 0..TURN {
            let Ok(Some(active)) = self.ports().control.receive() else {
                break;
            };
            any = true;
            let Ok(mut loan) = active.loan_uninit() else { continue };
            let response = loan.payload_mut().write(ControlResponse::answering(active.payload()));
            answer.control(active.payload(), response);
            // SAFETY: as above.
            let reply = unsafe { loan.assume_init() };
            let _ = reply.send();
            self.wake(&active.payload().wake);
        }
        any
    }

    /// Sleeps until a client rings the doorbell or `timeout` passes.
    pub fn wait(&mut self, timeout: Duration) {
        let _ = self.ports().doorbell.timed_wait(|_| {}, timeout);
    }

    /// Notifies the wake event of a client that blocks, opening it on first use.
    fn wake(&mut self, wake: &Wake) {
        if wake.wake == 0 || wake.client_tag == 0 {
            return;
        }
        // The fields apart, so the service's name is borrowed, not copied, on each request.
        let Some(ports) = self.ports.as_mut() else { return };
        let service = &self.service;
        if !ports.wakers.iter().any(|(tag, _)| *tag == wake.client_tag) {
            if ports.wakers.len() >= WAKERS {
                return;
            }
            let notifier = ServiceName::new(&wake_service_name(service, wake.client_tag))
                .ok()
                .and_then(|name| ports.node.service_builder(&name).event().open().ok())
                .and_then(|event| event.notifier_builder().create().ok());
            ports.wakers.push((wake.client_tag, notifier));
        }
        if let Some((_, Some(notifier))) = ports.wakers.iter().find(|(tag, _)| *tag == wake.client_tag) {
            let _ = notifier.notify();
        }
    }
}

impl Drop for PlantService {
    fn drop(&mut self) {
        drop(self.ports.take());
        remove_prefix_leftovers(&self.prefix);
    }
}

/// The node, both services with their server ports, and the doorbell.
fn open_ports(service: &str, prefix: &str) -> Result<Ports, String> {
    let session = session_with_prefix(prefix)?;
    let node = create_node(&session, "attitude-campaign")?;
    let step = request_response::<StepRequest, StepResponse>(&node, &step_service_name(service))?;
    let control = request_response::<ControlRequest, ControlResponse>(&node, &control_service_name(service))?;
    let doorbell = node
        .service_builder(&name(&server_wake_name(service))?)
        .event()
        .max_notifiers(2 * CLIENTS)
        .max_listeners(2)
        .max_nodes(NODES)
        .create()
        .map_err(|e| format!("the doorbell could not be created ({e:?})"))?
        .listener_builder()
        .create()
        .map_err(|e| format!("the doorbell's listener could not be created ({e:?})"))?;
    Ok(Ports {
        step,
        control,
        doorbell,
        wakers: Vec::with_capacity(WAKERS),
        node,
    })
}

fn name(text: &str) -> Result<ServiceName, String> {
    ServiceName::new(text).map_err(|_| format!("\"{text}\" is not a valid iceoryx2 service name"))
}

/// Creates a request-response service and its server port.
fn request_response<Q: std::fmt::Debug + ZeroCopySend, R: std::fmt::Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    service: &str,
) -> Result<iceoryx2::port::server::Server<ipc::Service, Q, (), R, ()>, String> {
    node.service_builder(&name(service)?)
        .request_response::<Q, R>()
        .max_active_requests_per_client(limits::ACTIVE_REQUESTS_PER_CLIENT)
        .max_response_buffer_size(limits::RESPONSE_BUFFER)
        .max_servers(1)
        .max_clients(CLIENTS)
        .max_nodes(NODES)
        .create()
        .map_err(|e| format!("the service {service} could not be created ({e:?})"))?
        .server_builder()
        .create()
        .map_err(|e| format!("the server port of {service} could not be created ({e:?})"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEM: &str = "attitude_iox2v0_10_u1000_r";

    #[test]
    fn a_campaign_run_file_gives_its_pid_and_prefix() {
        let name = format!("{STEM}1f2e_0badc0de_iox2_abc.service");
        assert_eq!(campaign_prefix_of(&name, STEM), Some(&name[..STEM.len() + 14]));
    }

    #[test]
    fn no_plant_server_session_file_is_taken_for_a_campaigns() {
        // Session tokens are 8 hex digits, the files' names go on after them: none
        // of them may read as a campaign's, whatever digit the token begins with.
        let stem = campaign_stem();
        let session_stem = stem.strip_suffix('r').unwrap();
        for token in ["c0ffee12", "cfffffff", "00000001", "abcdef01"] {
            for rest in ["0badc0de_x", "12345678_iox2_node", "iox2_mgmt"] {
                let name = format!("{session_stem}{token}_{rest}");
                assert_eq!(campaign_prefix_of(&name, &stem), None, "{name}");
            }
        }
    }

    /// The files of a fake run of prefix `prefix`, with its lock held if `alive`.
    fn fake_run(prefix: &str, lock: Option<bool>) -> (Vec<std::path::PathBuf>, Option<std::fs::File>) {
        let files: Vec<_> = ["iox2_a.shm", "iox2_b.dynamic"]
            .iter()
            .map(|rest| std::path::PathBuf::from(format!("/dev/shm/{prefix}{rest}")))
            .collect();
        let held = lock.map(|alive| {
            let file = hold_liveness_lock(prefix).unwrap();
            if !alive {
                drop(file);
                return None;
            }
            Some(file)
        });
        for f in &files {
            std::fs::write(f, b"").unwrap();
        }
        (files, held.flatten())
    }

    /// A campaign in another PID namespace has a process id that is nobody's here:
    /// its run must be taken for alive because its lock is held, whatever its id says.
    #[test]
    fn a_live_runs_files_are_kept_whatever_its_process_id_and_dead_ones_go() {
        let stem = campaign_stem();
        let token = |k: u64| format!("{:08x}", (unpredictable() as u32) ^ k as u32);
        let alive_prefix = format!("{stem}fffffff0_{}_", token(1));
        let dead_prefix = format!("{stem}fffffff1_{}_", token(2));
        let lockless_prefix = format!("{stem}7ffffff2_{}_", token(3));
        let (alive, held) = fake_run(&alive_prefix, Some(true));
        let (dead, _) = fake_run(&dead_prefix, Some(false));
        let (lockless, _) = fake_run(&lockless_prefix, None);
        // A run of an earlier version (no lock) whose campaign lives: this process.
        let earlier_prefix = format!("{stem}{:x}_{}_", std::process::id(), token(4));
        let (earlier, _) = fake_run(&earlier_prefix, None);
        remove_leftovers_of_dead_campaigns();
        let kept = alive.iter().all(|f| f.exists()) && liveness_lock_path(&alive_prefix).exists();
        let earlier_kept = earlier.iter().all(|f| f.exists());
        drop(held);
        remove_prefix_leftovers(&alive_prefix);
        remove_prefix_leftovers(&earlier_prefix);
        assert!(kept, "a live run's files were removed");
        assert!(earlier_kept, "a live lockless run's files were removed");
        for f in dead.iter().chain(&lockless).chain([&liveness_lock_path(&dead_prefix)]) {
            assert!(!f.exists(), "{} was left", f.display());
        }
    }

    #[test]
    fn files_of_another_shape_are_not_a_campaigns() {
        for rest in [
            "_0badc0de_x",
            "12_0badc0d_x",
            "12_0badc0dex",
            "123456789_0badc0de_x",
            "g1_0badc0de_",
        ] {
            let name = format!("{STEM}{rest}");
            assert_eq!(campaign_prefix_of(&name, STEM), None, "{name}");
        }
    }
}
