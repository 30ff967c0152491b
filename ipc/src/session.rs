//! Each user's own iceoryx2 session: a private root directory and a private prefix,
//! so that another user can neither read nor block it.
//!
//! iceoryx2 0.10 keeps its files in two places: the root directory (`/tmp/iceoryx2/`
//! by default: node and service records, event sockets) and `/dev/shm` (shared memory,
//! named by the prefix). Shared by default between users, that lets one user break
//! another: once root has created `/tmp/iceoryx2` (mode 0750) a non-root server fails
//! with "InternalError"; and the prefix's `...global_mgmt` segment is made 0666, so
//! any user can hold it open and later scribble on it or truncate it, after which
//! every process of the prefix fails or hangs in node creation.
//!
//! So each user gets:
//! - a **root** of its own ([`default_root`], `session/root.rs`): under
//!   `$XDG_RUNTIME_DIR`, or else a directory with a random name that only the user's
//!   home directory names; created 0700 and checked (a directory, not a link, owned
//!   by this user, closed to others) before every use;
//! - a **prefix** of its own, `attitude_iox2v0_10_u<uid>_<token>_`, where the token is
//!   random, drawn once and kept in the root (readable by this user only), so that no
//!   other user can create files under it before this user does;
//! - a **management segment** that is never open to another user, not for an instant
//!   ([`management`]): this crate makes it, 0600 from the start, before iceoryx2
//!   would make it 0666, and checks it whole before every node is created.
//!
//! Every user can list /dev/shm, so the prefix is no secret once the session's first
//! segment exists, and anyone may create files there. Of all of iceoryx2's names only
//! the management segment's is known in advance: every other name carries an
//! iceoryx2 unique id (creation time in nanoseconds, process id, counter) that nobody
//! can predict, a name in use cannot be taken over (/dev/shm is sticky), and iceoryx2
//! makes those files 0600 (0700 for directories) itself. Another user's file under
//! the prefix of any other name is ignored: it can never be one iceoryx2 opens, and
//! refusing it would let anyone block the session with one `touch`.
//!
//! A management segment that is another user's, open to others, or damaged (the
//! wrong size or version word: truncated or scribbled on) makes [`user_session`]
//! leave the session for a fresh one: it draws a new token (once for all of the
//! user's processes, under a lock) and says why in [`Session::moved`], naming the
//! file; a running server follows within a second (`crate::server`). A segment being
//! created by another process of the session is waited for, never taken for damaged.
//! With an explicit prefix the sentence says what to do instead.

pub mod management;
mod root;

use std::fs;
use std::io::Write;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

use crate::message::Quoted;
pub use management::Damage;
use root::check_socket_room;
pub use root::{POINTER_FILE, default_root, ensure_private_dir};

/// The iceoryx2 version this crate is built for, in prefixes (never mix versions on one prefix).
pub const IOX2_VERSION_TAG: &str = "iox2v0_10";

/// Where a session's files live.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Session {
    /// The iceoryx2 root directory (ends with `/`).
    pub root: PathBuf,
    /// The iceoryx2 prefix of /dev/shm names.
    pub prefix: String,
    /// Why the user's default session left the one it was in for this one (a
    /// sentence's phrase naming the damaged file), if it just did.
    pub moved: Option<String>,
}

/// The effective user id.
pub fn euid() -> u32 {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc_geteuid() }
}

unsafe extern "C" {
    #[link_name = "geteuid"]
    fn libc_geteuid() -> u32;
}

/// This user's session: the private root and the prefix with this user's token
/// (drawn and stored in the root on first use), its management segment made or
/// found whole; a damaged one is left for a fresh token ([`Session::moved`] says why).
pub fn user_session() -> Result<Session, String> {
    let root = default_root()?;
    ensure_private_dir(&root)?;
    let mut token = session_token(&root)?;
    let mut moved = None;
    // A fresh token's segment does not exist yet, so one move normally suffices; a
    // few allow for an attacker who guesses right (it cannot).
    for _ in 0..4 {
        let prefix = user_prefix(&token);
        check_socket_room(&root, &prefix)?;
        match management::prepare(&prefix) {
            Ok(()) => {
                return Ok(Session {
                    prefix,
                    root: with_slash(root),
                    moved,
                });
            }
            Err(damage) => {
                moved = Some(damage.to_string());
                token = replace_token(&root, &token)?;
            }
        }
    }
    Err(format!(
        "{}, and so were the segments of three fresh sessions; look at /dev/shm",
        moved.unwrap_or_default()
    ))
}

/// The prefix of this user's session of token `token`.
fn user_prefix(token: &str) -> String {
    format!("attitude_{IOX2_VERSION_TAG}_u{}_{token}_", euid())
}

/// A session with an explicit prefix (tests, and installations that choose their own)
/// in this user's private root, its management segment made or found whole.
pub fn session_with_prefix(prefix: &str) -> Result<Session, String> {
    let root = default_root()?;
    ensure_private_dir(&root)?;
    check_socket_room(&root, prefix)?;
    management::prepare(prefix).map_err(|damage| {
        format!("{damage}; stop the processes of this prefix and remove that file, or choose another --iox2-prefix")
    })?;
    Ok(Session {
        root: with_slash(root),
        prefix: prefix.to_string(),
        moved: None,
    })
}

/// Why `session`, a user's default session, is no longer the one its processes
/// find, if it is not: its management segment damaged (the phrase names the file),
/// or its token replaced by another process of this user (which may have found the
/// damage first). A server asks this now and then and moves when there is a reason.
pub fn why_left(session: &Session) -> Option<String> {
    if let Err(damage) = management::prepare(&session.prefix) {
        return Some(damage.to_string());
    }
    let root = session.root.as_path();
    let in_force = read_token(&root.join("prefix-token")).is_ok_and(|t| user_prefix(&t) == session.prefix);
    (!in_force).then(|| "another process of this user replaced its token".to_string())
}

fn with_slash(mut root: PathBuf) -> PathBuf {
    root.push("");
    root
}

fn valid_token(t: &str) -> bool {
    t.len() == 8 && t.bytes().all(|b| b.is_ascii_hexdigit())
}

/// The token stored in `root/prefix-token`, drawn from /dev/urandom on first use.
fn session_token(root: &Path) -> Result<String, String> {
    let path = root.join("prefix-token");
    if let Ok(text) = fs::read_to_string(&path) {
        let t = text.trim();
        if valid_token(t) {
            return Ok(t.to_string());
        }
    }
    let tmp = write_new_token_file(root)?;
    // hard_link fails if the token exists already: then the other process's wins.
    let _ = fs::hard_link(&tmp, &path);
    let _ = fs::remove_file(&tmp);
    read_token(&path)
}

/// Replaces the token `old` (whose management segment another user took or damaged)
/// by a new one, unless another process of this user already did; returns the token
/// now in force. The lock makes every process that finds `old` bad agree on one.
fn replace_token(root: &Path, old: &str) -> Result<String, String> {
    let path = root.join("prefix-token");
    let _lock = take_lock(&root.join("prefix-token.lock"))?;
    let current = read_token(&path)?;
    if current != old {
        return Ok(current);
    }
    let tmp = write_new_token_file(root)?;
    fs::rename(&tmp, &path).map_err(|e| format!("the session token {} cannot be replaced ({e})", path.display()))?;
    read_token(&path)
}

/// Opens (0600, made if missing) and exclusively locks the file `path`, so that the
/// processes of this user change the session one at a time; the lock is held
/// until the file returned is dropped.
fn take_lock(path: &Path) -> Result<fs::File, String> {
    let shown = || Quoted(&path.to_string_lossy()).to_string();
    let lock = fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .mode(0o600)
        .open(path)
        .map_err(|e| format!("the session lock {} cannot be opened ({e})", shown()))?;
    lock.lock()
        .map_err(|e| format!("the session lock {} cannot be taken ({e})", shown()))?;
    Ok(lock)
}

/// `n` random bytes from /dev/urandom in hexadecimal.
fn random_hex(n: usize) -> Result<String, String> {
    let mut bytes = [0u8; 16];
    let bytes = &mut bytes[..n.min(16)];
    let mut urandom = fs::File::open("/dev/urandom").map_err(|e| format!("/dev/urandom cannot be read ({e})"))?;
    std::io::Read::read_exact(&mut urandom, bytes).map_err(|e| format!("/dev/urandom cannot be read ({e})"))?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// A fresh random token in a new private file of `root`; returns its path.
fn write_new_token_file(root: &Path) -> Result<PathBuf, String> {
    let token = random_hex(4)?;
    let tmp = root.join(format!("prefix-token.{}.{token}", std::process::id()));
    let mut f = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(&tmp)
        .map_err(|e| format!("the session token {} cannot be written ({e})", tmp.display()))?;
    writeln!(f, "{token}").map_err(|e| format!("the session token cannot be written ({e})"))?;
    Ok(tmp)
}

fn read_token(path: &Path) -> Result<String, String> {
    let text =
        fs::read_to_string(path).map_err(|e| format!("the session token {} cannot be read ({e})", path.display()))?;
    let t = text.trim();
    if valid_token(t) {
        Ok(t.to_string())
    } else {
        Err(format!("the session token {} is damaged; remove it", path.display()))
    }
}

/// Makes this user's /dev/shm files of `prefix` readable and writable by this user
/// only: a net under [`management`], for a segment some other program of this user
/// (not of this crate) made 0666.
pub fn make_segments_private(prefix: &str) {
    let uid = euid();
    let Ok(entries) = fs::read_dir("/dev/shm") else { return };
    for e in entries.flatten() {
        if !e.file_name().to_string_lossy().starts_with(prefix) {
            continue;
        }
        if let Ok(m) = fs::symlink_metadata(e.path())
            && m.uid() == uid
            && m.is_file()
            && m.mode() & 0o077 != 0
        {
            let _ = fs::set_permissions(e.path(), fs::Permissions::from_mode(0o600));
        }
    }
}

/// Shows only iceoryx2's errors unless `IOX2_LOG_LEVEL` asks for more. iceoryx2 warns
/// on every start that no config file was loaded; the binaries, the C library and
/// the Python package call this so that the warning does not end every controller's
/// standard error (a campaign quotes its last lines when a run fails).
pub fn quiet_iceoryx2_warnings() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
}

/// Removes what iceoryx2 leaves of a prefix after its last process is gone: the
/// management segment, which iceoryx2 keeps by design, and what a killed process
/// leaves (its /dev/shm segments and, in this user's session directory, its event
/// sockets, service records and node records). Only files of this user are removed,
/// and symbolic links are removed, never followed. Only call it when no process uses
/// the prefix any more.
pub fn remove_prefix_leftovers(prefix: &str) {
    remove_files_of_prefix(Path::new("/dev/shm"), prefix);
    if let Ok(root) = default_root() {
        remove_files_of_prefix(&root, prefix);
        remove_files_of_prefix(&root.join("services"), prefix);
        remove_node_records_of_prefix(&root.join("nodes"), prefix);
    }
}

/// Removes this user's entries of `dir` whose names begin with `prefix`.
fn remove_files_of_prefix(dir: &Path, prefix: &str) -> bool {
    let uid = euid();
    let Ok(entries) = fs::read_dir(dir) else { return false };
    let mut removed = false;
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().starts_with(prefix)
            && fs::symlink_metadata(e.path()).is_ok_and(|m| m.uid() == uid && !m.is_dir())
        {
            removed |= fs::remove_file(e.path()).is_ok();
        }
    }
    removed
}

/// Removes the prefix's node records: `nodes/<prefix>*` and, in each node's
/// directory `nodes/<id>/`, its `<prefix>*` files, with the directory once empty.
fn remove_node_records_of_prefix(nodes: &Path, prefix: &str) {
    remove_files_of_prefix(nodes, prefix);
    let uid = euid();
    let Ok(entries) = fs::read_dir(nodes) else { return };
    for e in entries.flatten() {
        let is_own_dir = fs::symlink_metadata(e.path()).is_ok_and(|m| m.is_dir() && m.uid() == uid);
        if is_own_dir && remove_files_of_prefix(&e.path(), prefix) {
            // Fails, as it should, while the directory holds another prefix's files.
            let _ = fs::remove_dir(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A killed process leaves event sockets, service and node records in the
    /// session directory beside its /dev/shm segments: all of them go.
    #[test]
    fn a_dead_prefixs_files_go_from_dev_shm_and_from_the_session_directory() {
        let root = default_root().unwrap();
        ensure_private_dir(&root).unwrap();
        let prefix = format!("attitude_leftovers_{}_", random_hex(4).unwrap());
        let node_dir = root.join("nodes").join(format!("9{}", random_hex(4).unwrap()));
        fs::create_dir_all(&node_dir).unwrap();
        fs::create_dir_all(root.join("services")).unwrap();
        let other = node_dir.join("attitude_someone_else_node.details");
        let files = [
            PathBuf::from(format!("/dev/shm/{prefix}mgmt")),
            root.join(format!("{prefix}123.event")),
            root.join("services").join(format!("{prefix}abc.service")),
            root.join("nodes").join(format!("{prefix}1.node_monitor")),
            node_dir.join(format!("{prefix}2.port_tag")),
        ];
        for f in &files {
            fs::write(f, b"").unwrap();
        }
        remove_prefix_leftovers(&prefix);
        let left: Vec<_> = files.iter().filter(|f| f.exists()).collect();
        assert!(left.is_empty(), "left: {left:?}");
        assert!(!node_dir.exists(), "the emptied node directory was left");
        // A node directory that holds another prefix's files stays, with them.
        fs::create_dir_all(&node_dir).unwrap();
        fs::write(&other, b"").unwrap();
        fs::write(&files[4], b"").unwrap();
        remove_prefix_leftovers(&prefix);
        let kept = other.exists() && !files[4].exists();
        let _ = fs::remove_dir_all(&node_dir);
        assert!(kept, "another prefix's node record was touched");
    }

    #[test]
    fn the_session_is_private_and_stable() {
        let a = user_session().unwrap();
        let b = user_session().unwrap();
        assert_eq!(a, b);
        assert!(a.prefix.contains(&format!("_u{}_", euid())));
        let m = fs::symlink_metadata(&a.root).unwrap();
        assert_eq!(m.mode() & 0o777, 0o700);
        let token = fs::symlink_metadata(a.root.join("prefix-token")).unwrap();
        assert_eq!(token.mode() & 0o077, 0);
    }

    /// A long prefix was named in full before the advice, so a reply's 256-byte
    /// sentence ended "...and the prefix [cut]." without saying what to do.
    #[test]
    fn a_prefix_too_long_is_refused_with_its_advice_whole_in_a_replys_sentence() {
        let prefix = format!("attitude_{}_", "p".repeat(200));
        let e = session_with_prefix(&prefix).unwrap_err();
        let mut field = [0u8; crate::payload::MESSAGE_LEN];
        let cut = crate::message::write_sentence(&mut field, format_args!("{e}"));
        let m = String::from_utf8_lossy(&field).trim_end_matches('\0').to_string();
        assert!(
            !cut && m.contains("choose a shorter --iox2-prefix") && m.ends_with('.'),
            "{m}"
        );
        assert!(
            m.contains("...") && m.contains("bytes)"),
            "the prefix was not shortened: {m}"
        );
    }

    #[test]
    fn a_link_in_place_of_the_root_is_refused() {
        let dir = std::env::temp_dir().join(format!("attitude-session-test-{}", std::process::id()));
        let _ = fs::remove_file(&dir);
        std::os::unix::fs::symlink("/tmp", &dir).unwrap();
        let e = ensure_private_dir(&dir).unwrap_err();
        assert!(e.contains("not a directory"), "{e}");
        fs::remove_file(&dir).unwrap();
    }
}
