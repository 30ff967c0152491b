//! Sessions tested with a second user: each user's session is its own.
//!
//! Run as root (as CI is), the test creates a throwaway user and checks that
//! - that user runs its own server and controller although root's `/tmp/iceoryx2`
//!   exists with mode 0750 (before the fix: "InternalError");
//! - that user can neither read root's session directory nor open, truncate or
//!   write any of root's /dev/shm files, and root's loop runs on afterwards;
//! - another user's management segment under an explicit prefix, or a truncated one,
//!   makes the server refuse to start at once with a sentence saying what to do
//!   (before the fix: a hang in node creation, ignoring every timeout);
//! - another user's file of any other name under the prefix blocks nothing, and the
//!   default session moves to a new prefix away from a foreign management segment
//!   (before: one `touch` by anyone stopped every new process of the session).
//!
//! Not run as root, it prints why and passes: creating a user needs root.

mod common;

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use attitude_ipc::session::{IOX2_VERSION_TAG, euid, remove_prefix_leftovers, user_session};
use common::{CONTROLLER, ProcessGuard, SERVER, unique_prefix, unique_service};

/// A user that exists for the test's duration.
struct ThrowawayUser {
    name: String,
    uid: u32,
    gid: u32,
    bin_dir: PathBuf,
}

impl ThrowawayUser {
    fn create() -> Self {
        static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let name = format!("attitude-t{}-{n}", std::process::id());
        let status = Command::new("useradd")
            .args([
                "--no-create-home",
                "--shell",
                "/usr/sbin/nologin",
                "--user-group",
                &name,
            ])
            .status();
        assert!(status.is_ok_and(|s| s.success()), "useradd {name} failed");
        let id = |flag: &str| -> u32 {
            let out = Command::new("id").args([flag, &name]).output().unwrap();
            String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
        };
        // The binaries, where the other user can run them (target/ may be private).
        let bin_dir = PathBuf::from(format!("/tmp/attitude-second-user-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&bin_dir).unwrap();
        std::fs::set_permissions(&bin_dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        for bin in [SERVER, CONTROLLER] {
            let to = bin_dir.join(Path::new(bin).file_name().unwrap());
            std::fs::copy(bin, &to).unwrap();
            std::fs::set_permissions(&to, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        ThrowawayUser {
            uid: id("-u"),
            gid: id("-g"),
            name,
            bin_dir,
        }
    }

    /// A command run as this user (no supplementary groups, no XDG_RUNTIME_DIR).
    fn command(&self, program: &str) -> Command {
        let mut c = Command::new("setpriv");
        c.args([
            format!("--reuid={}", self.uid),
            format!("--regid={}", self.gid),
            "--clear-groups".into(),
            "--".into(),
        ])
        .arg(program)
        .env_remove("XDG_RUNTIME_DIR")
        .env("HOME", "/tmp");
        c
    }

    fn bin(&self, path: &str) -> String {
        self.bin_dir
            .join(Path::new(path).file_name().unwrap())
            .display()
            .to_string()
    }
}

impl Drop for ThrowawayUser {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.bin_dir);
        let _ = std::fs::remove_dir_all(format!("/tmp/attitude-iox2-{}", self.uid));
        if let Ok(d) = std::fs::read_dir("/dev/shm") {
            for e in d.flatten() {
                if std::fs::symlink_metadata(e.path()).is_ok_and(|m| m.uid() == self.uid) {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        let _ = Command::new("userdel").arg(&self.name).stderr(Stdio::null()).status();
        // userdel removes the user's group with it, where the system is set up so.
        let _ = Command::new("groupdel").arg(&self.name).stderr(Stdio::null()).status();
    }
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn not_root() -> bool {
    if euid() != 0 {
        println!(
            "second_user: skipped, because creating a second user needs root and this runs as uid {}",
            euid()
        );
        return true;
    }
    false
}

#[test]
fn another_user_runs_its_own_session_beside_roots_iceoryx2_directory() {
    if not_root() {
        return;
    }
    let user = ThrowawayUser::create();
    // The state that broke non-root servers: root's default iceoryx2 root, 0750.
    let legacy = Path::new("/tmp/iceoryx2");
    let made_legacy = !legacy.exists();
    if made_legacy {
        std::fs::create_dir(legacy).unwrap();
        std::fs::set_permissions(legacy, std::fs::Permissions::from_mode(0o750)).unwrap();
    }
    let service = unique_service("second-user");
    let server = user
        .command(&user.bin(SERVER))
        .args(["--service", &service, "--exit-after-idle", "20"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut server = ProcessGuard::of(server);
    let out = user
        .command(&user.bin(CONTROLLER))
        .args(["--service", &service, "--duration", "2"])
        .output()
        .unwrap();
    let (status, stderr) = server
        .terminate(Duration::from_secs(5))
        .expect("the other user's server stops");
    if made_legacy {
        let _ = std::fs::remove_dir(legacy);
    }
    assert!(
        out.status.success(),
        "the second user's controller failed: {}\nserver: {stderr}",
        text(&out)
    );
    assert!(text(&out).contains("final attitude error"), "{}", text(&out));
    assert!(status.success(), "{stderr}");
    let theirs = std::fs::symlink_metadata(format!("/tmp/attitude-iox2-{}", user.uid)).unwrap();
    assert_eq!((theirs.uid(), theirs.mode() & 0o777), (user.uid, 0o700));
}

#[test]
fn another_user_can_neither_read_nor_block_roots_session() {
    if not_root() {
        return;
    }
    let user = ThrowawayUser::create();
    let service = unique_service("guarded");
    let _server = ProcessGuard::server(&service);
    let run = |args: &[&str]| {
        Command::new(CONTROLLER)
            .args(["--service", &service, "--duration", "1"])
            .args(args)
            .output()
            .unwrap()
    };
    let first = run(&[]);
    assert!(first.status.success(), "{}", text(&first));
    let session = user_session().unwrap();
    let ours: Vec<PathBuf> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&session.prefix))
        .map(|e| e.path())
        .collect();
    assert!(
        ours.iter().any(|p| p.to_string_lossy().ends_with(".global_mgmt")),
        "no management segment in {ours:?}"
    );
    for path in &ours {
        // Files of other tests' nodes come and go on this prefix.
        let Ok(m) = std::fs::metadata(path) else { continue };
        assert_eq!(m.mode() & 0o077, 0, "{} is open to other users", path.display());
        // Opening for writing (what truncation needs) is refused to the other user.
        // Neither command may create the file: other tests' connections on this
        // prefix come and go, and a file created after one is gone would be the
        // other user's own, not root's opened.
        let target = format!("of={}", path.display());
        let out = user
            .command("/bin/dd")
            .args(["if=/dev/null", &target, "conv=nocreat,notrunc", "status=none"])
            .output()
            .unwrap();
        assert!(!out.status.success(), "the other user opened {}", path.display());
        let why = String::from_utf8_lossy(&out.stderr);
        assert!(
            why.contains("ermission denied") || !path.exists(),
            "{}: {why}",
            path.display()
        );
        let out = user
            .command("/usr/bin/truncate")
            .args(["--no-create", "-s", "0", &path.display().to_string()])
            .output()
            .unwrap();
        assert!(
            !out.status.success() || !path.exists(),
            "the other user truncated {}",
            path.display()
        );
    }
    let out = user.command("/bin/ls").arg(&session.root).output().unwrap();
    assert!(!out.status.success(), "the other user listed the session directory");
    let out = user
        .command("/bin/cat")
        .arg(session.root.join("prefix-token"))
        .output()
        .unwrap();
    assert!(!out.status.success(), "the other user read the session token");
    // Root's loop runs on.
    let again = run(&[]);
    assert!(again.status.success(), "{}", text(&again));
}

#[test]
fn a_foreign_or_truncated_segment_is_refused_at_once_with_a_sentence() {
    if not_root() {
        return;
    }
    let user = ThrowawayUser::create();
    // Another user squats on a prefix before root uses it.
    let prefix = unique_prefix("squat");
    let squat = format!("/dev/shm/{prefix}node.0_10_0.global_mgmt");
    let out = user.command("/usr/bin/touch").arg(&squat).output().unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let start = Instant::now();
    let out = Command::new(SERVER)
        .args(["--service", &unique_service("squat"), "--iox2-prefix", &prefix])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && start.elapsed() < Duration::from_secs(5),
        "{err}"
    );
    assert!(
        err.contains(&format!("belongs to uid {}", user.uid))
            && err.contains("another --iox2-prefix")
            && err.trim_end().ends_with('.'),
        "{err}"
    );
    let _ = std::fs::remove_file(&squat);

    // A truncated management segment of root's own.
    let prefix = unique_prefix("truncated");
    let service = unique_service("truncated");
    let mut server = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
    let options = attitude_ipc::ClientOptions {
        iox2_prefix: Some(prefix.clone()),
        ..Default::default()
    };
    drop(attitude_ipc::PlantClient::connect_with(&service, options.clone()).expect("connects"));
    server.terminate(Duration::from_secs(5));
    let mgmt = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| {
            p.file_name().unwrap().to_string_lossy().starts_with(&prefix)
                && p.to_string_lossy().ends_with(".global_mgmt")
        })
        .expect("a management segment");
    std::fs::OpenOptions::new()
        .write(true)
        .open(&mgmt)
        .unwrap()
        .set_len(0)
        .unwrap();
    let start = Instant::now();
    let err = match attitude_ipc::PlantClient::connect_with(&service, options) {
        Ok(_) => panic!("connected through a truncated segment"),
        Err(e) => e.to_string(),
    };
    assert!(
        start.elapsed() < Duration::from_secs(5) && err.contains("is empty") && err.contains("remove"),
        "{err}"
    );
    remove_prefix_leftovers(&prefix);
}

/// The prefix is no secret (anyone can list /dev/shm) and anyone can create files
/// there: every new process of the session refused to start once another user had
/// put any file under its prefix. Only the management segment's name is known before
/// it exists; files of other names can never be ones iceoryx2 opens.
#[test]
fn another_users_file_under_the_prefix_does_not_block_the_session() {
    if not_root() {
        return;
    }
    let user = ThrowawayUser::create();
    let prefix = unique_prefix("junk");
    let service = unique_service("junk");
    let mut server = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
    let run = || {
        Command::new(CONTROLLER)
            .args(["--service", &service, "--iox2-prefix", &prefix, "--duration", "0.5"])
            .output()
            .unwrap()
    };
    let first = run();
    assert!(first.status.success(), "{}", text(&first));
    // Names like iceoryx2's (its data and dynamic segments), and one of no meaning.
    let junk: Vec<String> = [
        "junk",
        "0354a209029e7d094a819e2d4030ea331e6caaf0_1.data",
        "112437a1_2.dynamic",
    ]
    .iter()
    .map(|j| format!("/dev/shm/{prefix}{j}"))
    .collect();
    for path in &junk {
        let out = user.command("/usr/bin/touch").arg(path).output().unwrap();
        assert!(out.status.success(), "{}", text(&out));
    }
    let again = run();
    // A restarted server on the same prefix starts too.
    server.terminate(Duration::from_secs(5));
    let restarted = Command::new(SERVER)
        .args([
            "--service",
            &service,
            "--iox2-prefix",
            &prefix,
            "--exit-after-idle",
            "0.2",
        ])
        .output()
        .unwrap();
    for path in &junk {
        let _ = std::fs::remove_file(path);
    }
    remove_prefix_leftovers(&prefix);
    assert!(
        again.status.success(),
        "another user's file blocked the session: {}",
        text(&again)
    );
    assert!(
        restarted.status.success(),
        "another user's file blocked a server: {}",
        text(&restarted)
    );
}

/// A management segment of another user under the default session's prefix (left
/// once the user's own was removed, at a logout say) blocked the session until root
/// removed it. The default session now draws a new token instead.
#[test]
fn the_default_session_moves_away_from_a_foreign_management_segment() {
    if not_root() {
        return;
    }
    let user = ThrowawayUser::create();
    // A default session of its own: a private XDG_RUNTIME_DIR with a known token (a
    // short path: iceoryx2's event sockets live in it).
    let runtime = PathBuf::from(format!("/tmp/atm-{}", std::process::id()));
    let root = runtime.join("attitude-iox2");
    std::fs::create_dir_all(&root).unwrap();
    for dir in [&runtime, &root] {
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let token_file = root.join("prefix-token");
    std::fs::write(&token_file, "0badc0de\n").unwrap();
    std::fs::set_permissions(&token_file, std::fs::Permissions::from_mode(0o600)).unwrap();
    let squatted = format!("attitude_{IOX2_VERSION_TAG}_u{}_0badc0de_", euid());
    let squat = format!("/dev/shm/{squatted}squat_node.0_10_0.global_mgmt");
    let out = user.command("/usr/bin/touch").arg(&squat).output().unwrap();
    assert!(out.status.success(), "{}", text(&out));

    let service = unique_service("moving");
    let in_session = |program: &str| {
        let mut c = Command::new(program);
        c.env("XDG_RUNTIME_DIR", &runtime).arg("--service").arg(&service);
        c
    };
    let server = in_session(SERVER)
        .args(["--exit-after-idle", "20"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut server = ProcessGuard::of(server);
    let out = in_session(CONTROLLER).args(["--duration", "0.5"]).output().unwrap();
    let stopped = server.terminate(Duration::from_secs(5));
    let token = std::fs::read_to_string(&token_file).unwrap_or_default();
    let _ = std::fs::remove_file(&squat);
    remove_prefix_leftovers(&format!("attitude_{IOX2_VERSION_TAG}_u{}_{}_", euid(), token.trim()));
    let _ = std::fs::remove_dir_all(&runtime);
    let (status, stderr) = stopped.expect("the server stops");
    assert!(
        status.success(),
        "the server did not start beside a foreign management segment: {stderr}"
    );
    assert!(
        out.status.success(),
        "the controller did not run: {}\nserver: {stderr}",
        text(&out)
    );
    assert_ne!(token.trim(), "0badc0de", "the session kept the squatted prefix");
}
