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
//!   (before: one `touch` by anyone stopped every new process of the session);
//! - no file of a session is ever open to that user, not for an instant: a watcher of
//!   /dev/shm running as that user never opens one (before: the management segment
//!   was 0666 from iceoryx2's `fchmod` until this crate's `chmod`);
//! - a management segment scribbled on or truncated moves the default session to a
//!   fresh prefix, the server follows and later clients find it (before:
//!   `UnableToGenerateUniqueNodeId` for every later process, or a new token without a
//!   server); a process that starts while the server creates the session waits for it;
//! - with XDG_RUNTIME_DIR unset, a directory another user made first in /tmp takes
//!   nothing (before: `/tmp/attitude-iox2-<uid>` was the session's fixed place).
//!
//! Not run as root, it prints why and passes: creating a user needs root.

mod common;

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use attitude_ipc::session::management::management_path;
use attitude_ipc::session::{IOX2_VERSION_TAG, POINTER_FILE, euid, remove_prefix_leftovers, user_session};
use common::{CONTROLLER, ProcessGuard, SERVER, unique_prefix, unique_service};

/// A user that exists for the test's duration, with a private home directory.
struct ThrowawayUser {
    name: String,
    uid: u32,
    gid: u32,
    bin_dir: PathBuf,
    home: PathBuf,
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
        let (uid, gid) = (id("-u"), id("-g"));
        let home = PathBuf::from(format!("/tmp/attitude-home-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&home).unwrap();
        std::os::unix::fs::chown(&home, Some(uid), Some(gid)).unwrap();
        std::fs::set_permissions(&home, std::fs::Permissions::from_mode(0o700)).unwrap();
        ThrowawayUser {
            uid,
            gid,
            name,
            bin_dir,
            home,
        }
    }

    /// The session directory this user's pointer file names, if any.
    fn session_dir(&self) -> Option<PathBuf> {
        let text = std::fs::read_to_string(self.home.join(POINTER_FILE)).ok()?;
        Some(PathBuf::from(text.trim()))
    }

    /// A command run as this user (no supplementary groups, no XDG_RUNTIME_DIR, its
    /// own home).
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
        .env("HOME", &self.home);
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
        if let Some(dir) = self.session_dir() {
            let _ = std::fs::remove_dir_all(dir);
        }
        let _ = std::fs::remove_dir_all(&self.home);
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
    // Its session directory: drawn, private, and named only in its home.
    let dir = user
        .session_dir()
        .expect("the pointer file names the session directory");
    assert!(
        dir.starts_with("/tmp") && !dir.ends_with(format!("attitude-iox2-{}", user.uid)),
        "{dir:?}"
    );
    let theirs = std::fs::symlink_metadata(&dir).unwrap();
    assert_eq!((theirs.uid(), theirs.mode() & 0o777), (user.uid, 0o700));
    let pointer = std::fs::symlink_metadata(user.home.join(POINTER_FILE)).unwrap();
    assert_eq!((pointer.uid(), pointer.mode() & 0o777), (user.uid, 0o600));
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
    // Another user squats on a prefix's management segment before root uses it.
    let prefix = unique_prefix("squat");
    let squat = management_path(&prefix).display().to_string();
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
    let squat = management_path(&squatted).display().to_string();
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

/// A watcher of /dev/shm, run as another user: on every file created or whose mode
/// changes under a prefix beginning with `argv[1]` it tries to open it for reading
/// and writing at once (what scribbling needs), and prints each file it opened.
const WATCHER: &str = r#"
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/inotify.h>
#include <unistd.h>
int main(int argc, char **argv) {
    int fd = inotify_init1(0);
    if (fd < 0 || inotify_add_watch(fd, "/dev/shm", IN_CREATE | IN_ATTRIB | IN_MODIFY) < 0) return 1;
    printf("watching\n");
    fflush(stdout);
    char buf[65536];
    for (;;) {
        ssize_t n = read(fd, buf, sizeof buf);
        if (n <= 0) return 0;
        for (char *p = buf; p < buf + n;) {
            struct inotify_event *e = (struct inotify_event *)p;
            if (e->len && strncmp(e->name, argv[1], strlen(argv[1])) == 0) {
                char path[512];
                snprintf(path, sizeof path, "/dev/shm/%s", e->name);
                int f = open(path, O_RDWR | O_NONBLOCK);
                if (f >= 0) {
                    printf("opened %s\n", e->name);
                    fflush(stdout);
                    close(f);
                }
            }
            p += sizeof *e + e->len;
        }
    }
}
"#;

/// iceoryx2 made the management segment 0666 with `fchmod` (which no umask
/// restrains) and this crate made it 0600 after the node existed: a user watching
/// /dev/shm opened it in between, every time. Now no file of a session is ever open
/// to another user: servers and clients of fresh prefixes, watched throughout.
#[test]
fn no_file_of_a_session_is_ever_open_to_another_user() {
    if not_root() {
        return;
    }
    let user = ThrowawayUser::create();
    let source = user.bin_dir.join("watcher.c");
    let exe = user.bin_dir.join("watcher");
    std::fs::write(&source, WATCHER).unwrap();
    let built = Command::new("gcc")
        .arg("-O2")
        .arg(&source)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap();
    assert!(built.status.success(), "{}", text(&built));
    std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
    let base = unique_prefix("watched");
    let mut watcher = user
        .command(&exe.display().to_string())
        .arg(&base)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(watcher.stdout.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut out, &mut line).unwrap();
    assert_eq!(line.trim(), "watching");
    for round in 0..8 {
        let prefix = format!("{base}{round}_");
        let service = unique_service("watched");
        let mut server = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
        let client = Command::new(CONTROLLER)
            .args(["--service", &service, "--iox2-prefix", &prefix, "--duration", "0.2"])
            .output()
            .unwrap();
        assert!(client.status.success(), "{}", text(&client));
        server.terminate(Duration::from_secs(5));
        remove_prefix_leftovers(&prefix);
    }
    let _ = watcher.kill();
    let mut opened = String::new();
    std::io::Read::read_to_string(&mut out, &mut opened).unwrap();
    let _ = watcher.wait();
    assert!(
        opened.is_empty(),
        "another user opened files of the sessions:\n{opened}"
    );
}

/// A private runtime directory for a default session of the test's own, removed when
/// dropped with what is left of its sessions. Its path must be short (at most 30
/// bytes with `/attitude-iox2`, for iceoryx2's event sockets in it), else the session
/// silently falls back to the home directory's and the test watches the wrong one:
/// `tag` is one or two characters.
struct OwnDefaultSession {
    runtime: PathBuf,
}

impl OwnDefaultSession {
    fn new(tag: &str) -> Self {
        assert!(
            tag.len() <= 2,
            "a runtime directory tag of {tag:?} makes too long a path"
        );
        let runtime = PathBuf::from(format!("/tmp/at{tag}{}", std::process::id()));
        std::fs::create_dir_all(&runtime).unwrap();
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
        OwnDefaultSession { runtime }
    }

    fn command(&self, program: &str, service: &str) -> Command {
        let mut c = Command::new(program);
        c.env("XDG_RUNTIME_DIR", &self.runtime).args(["--service", service]);
        c
    }

    /// A server of this session on `service`, its standard error kept for the test.
    fn server(&self, service: &str) -> ProcessGuard {
        let server = self
            .command(SERVER, service)
            .args(["--exit-after-idle", "20"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        ProcessGuard::of(server)
    }

    fn token(&self) -> String {
        std::fs::read_to_string(self.runtime.join("attitude-iox2/prefix-token"))
            .unwrap_or_default()
            .trim()
            .to_string()
    }

    fn prefix(&self) -> String {
        format!("attitude_{IOX2_VERSION_TAG}_u{}_{}_", euid(), self.token())
    }
}

impl Drop for OwnDefaultSession {
    fn drop(&mut self) {
        remove_prefix_leftovers(&self.prefix());
        let _ = std::fs::remove_dir_all(&self.runtime);
    }
}

/// Scribbling 0xff over the management segment made every later client and even a
/// restarted server fail with `UnableToGenerateUniqueNodeId`; truncating it sent new
/// clients to a new token where no server was. Now the damage is named, the session
/// moves to a fresh prefix, the server follows, and a new client steps.
#[test]
fn a_damaged_management_segment_moves_the_session_and_the_server_follows() {
    if not_root() {
        return;
    }
    for damage in ["scribbled", "truncated"] {
        let session = OwnDefaultSession::new(&damage[..1]);
        let service = unique_service(damage);
        let mut server = session.server(&service);
        let run = || {
            session
                .command(CONTROLLER, &service)
                .args(["--duration", "0.3"])
                .output()
                .unwrap()
        };
        let first = run();
        assert!(first.status.success(), "{}", text(&first));
        let old = session.prefix();
        let segment = management_path(&old);
        let mut f = std::fs::OpenOptions::new().write(true).open(&segment).unwrap();
        if damage == "scribbled" {
            std::io::Write::write_all(&mut f, &[0xff; 16]).unwrap();
        } else {
            f.set_len(0).unwrap();
        }
        drop(f);
        let again = run();
        let (status, stderr) = server.terminate(Duration::from_secs(5)).expect("the server stops");
        remove_prefix_leftovers(&old);
        assert!(
            again.status.success(),
            "after the segment was {damage}: {}\nserver: {stderr}",
            text(&again)
        );
        assert!(status.success(), "{stderr}");
        assert_ne!(session.prefix(), old, "the session stayed on the {damage} segment");
        assert!(
            stderr.contains(&segment.display().to_string()) && stderr.contains("now serving in prefix"),
            "the server did not name the {damage} segment: {stderr}"
        );
    }
}

/// A process that starts in a fresh session while the server is still creating it
/// must wait for the management segment rather than take it for damaged and replace
/// the token (after which later processes never found the server).
#[test]
fn processes_that_start_with_the_server_of_a_fresh_session_keep_its_token() {
    if not_root() {
        return;
    }
    for round in 0..4 {
        let session = OwnDefaultSession::new(&format!("r{round}"));
        let service = unique_service("race");
        let mut server = session.server(&service);
        let controllers: Vec<_> = (0..6)
            .map(|_| {
                session
                    .command(CONTROLLER, &service)
                    .args(["--duration", "0.2"])
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        let outs: Vec<Output> = controllers.into_iter().map(|c| c.wait_with_output().unwrap()).collect();
        let token = session.token();
        let (_, stderr) = server.terminate(Duration::from_secs(5)).expect("the server stops");
        for out in &outs {
            assert!(out.status.success(), "round {round}: {}\nserver: {stderr}", text(out));
        }
        assert!(
            stderr.contains(&format!("_{token}_")) && !stderr.contains("moved") && !stderr.contains("was left"),
            "round {round}: the session's token changed under its server: {stderr}"
        );
    }
}

/// With XDG_RUNTIME_DIR unset the session's place was `/tmp/attitude-iox2-<uid>`:
/// another user who made that directory first kept the user's server from starting,
/// and /tmp's sticky bit kept the user from removing it. Now the place is drawn at
/// random and named in the user's home, so that directory takes nothing; nor does a
/// directory another user made at the drawn place (after /tmp was emptied, say).
#[test]
fn another_users_directory_in_tmp_does_not_take_the_session() {
    if not_root() {
        return;
    }
    let victim = ThrowawayUser::create();
    let squatter = ThrowawayUser::create();
    let fixed = format!("/tmp/attitude-iox2-{}", victim.uid);
    let out = squatter
        .command("/bin/mkdir")
        .args(["-m", "700", &fixed])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let service = unique_service("tmp-squat");
    let start = |user: &ThrowawayUser| {
        user.command(&user.bin(SERVER))
            .args(["--service", &service, "--exit-after-idle", "0.3"])
            .output()
            .unwrap()
    };
    let first = start(&victim);
    assert!(
        first.status.success(),
        "a directory in /tmp took the session: {}",
        text(&first)
    );
    let drawn = victim.session_dir().expect("a drawn session directory");
    // The squatter makes the drawn place its own while it is gone.
    std::fs::remove_dir_all(&drawn).unwrap();
    let out = squatter
        .command("/bin/mkdir")
        .args(["-m", "700", &drawn.display().to_string()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let again = start(&victim);
    let moved = victim.session_dir().expect("a drawn session directory");
    let _ = std::fs::remove_dir_all(&fixed);
    let _ = std::fs::remove_dir_all(&drawn);
    assert!(
        again.status.success(),
        "the squatted place took the session: {}",
        text(&again)
    );
    assert_ne!(moved, drawn, "the session stayed in the other user's directory");
    let m = std::fs::symlink_metadata(&moved).unwrap();
    assert_eq!((m.uid(), m.mode() & 0o777), (victim.uid, 0o700));
}
