//! Each user's own iceoryx2 session: a private root directory and a private prefix,
//! so that another user can neither read nor block it.
//!
//! iceoryx2 0.10 keeps its files in two places: the root directory (`/tmp/iceoryx2/`
//! by default: node and service records, event sockets) and `/dev/shm` (shared memory,
//! named by the prefix). Shared by default between users, that lets one user break
//! another: once root has created `/tmp/iceoryx2` (mode 0750) a non-root server fails
//! with "InternalError"; and the prefix's `...global_mgmt` segment is created 0666,
//! so any user can truncate it, after which every process of the prefix hangs in
//! node creation.
//!
//! So each user gets:
//! - a **root** of its own, `$XDG_RUNTIME_DIR/attitude-iox2` when that is a private
//!   directory of this user short enough for iceoryx2's event sockets in it (a Unix
//!   socket path holds 107 bytes), else `/tmp/attitude-iox2-<uid>`; created 0700 and checked
//!   (a directory, not a link, owned by this user, closed to others) before every use;
//! - a **prefix** of its own, `attitude_iox2v0_10_u<uid>_<token>_`, where the token is
//!   random, drawn once and kept in the root (readable by this user only), so that no
//!   other user can create files under it before this user does.
//!
//! Every user can list /dev/shm, so the prefix is no secret once the session's first
//! segment exists, and anyone may create files there. Of all of iceoryx2's names only
//! the management segment's (`<prefix>..._node.<version>.global_mgmt`) is known in
//! advance: every other name carries an iceoryx2 unique id (creation time in
//! nanoseconds, process id, counter) that nobody can predict, and a name in use
//! cannot be taken over (/dev/shm is sticky). So before a node is created only the
//! management segment is checked ([`check_segments`]): it must be this user's and
//! whole. Another user's file under the prefix of any other name is ignored: it can
//! never be one iceoryx2 opens, and refusing it would let anyone block the session
//! with one `touch`. A foreign or damaged management segment of the user's own
//! session makes [`user_session`] draw a new token (once for all of the user's
//! processes, under a lock), so the session moves rather than stops; with an explicit
//! prefix the sentence says what to do. After a node is created the management
//! segment is made 0600 ([`make_segments_private`]). One gap stays: between iceoryx2
//! making the segment 0666 and this crate making it 0600 (once per prefix), a user
//! watching /dev/shm could open it; the random token keeps the name unknown until then.

use std::fs;
use std::io::Write;
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// The iceoryx2 version this crate is built for, in prefixes (never mix versions on one prefix).
pub const IOX2_VERSION_TAG: &str = "iox2v0_10";

/// Where a session's files live.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Session {
    /// The iceoryx2 root directory (ends with `/`).
    pub root: PathBuf,
    /// The iceoryx2 prefix of /dev/shm names.
    pub prefix: String,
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

/// This user's private root directory: under `$XDG_RUNTIME_DIR` if that is this
/// user's and closed to others, else in /tmp with the uid in its name.
pub fn default_root() -> PathBuf {
    let uid = euid();
    if let Some(dir) = std::env::var_os("XDG_RUNTIME_DIR").map(PathBuf::from)
        && fs::symlink_metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid && m.mode() & 0o077 == 0)
        && sockets_fit(&dir.join("attitude-iox2"), &user_prefix("00000000"))
    {
        return dir.join("attitude-iox2");
    }
    PathBuf::from(format!("/tmp/attitude-iox2-{uid}"))
}

/// Longest path of a Unix-domain socket (`sun_path` holds 108 bytes with the NUL).
const SOCKET_PATH_MAX: usize = 107;
/// What iceoryx2 appends to the root and the prefix for an event's socket: a 128-bit
/// id in decimal (up to 39 digits) and `.event`.
const EVENT_SOCKET_TAIL: usize = 39 + ".event".len();

/// Whether iceoryx2's event sockets of `prefix` in `root` have paths a Unix socket
/// takes (a longer one fails deep in iceoryx2 as "ResourceCreationFailed").
fn sockets_fit(root: &Path, prefix: &str) -> bool {
    socket_path_len(root, prefix) <= SOCKET_PATH_MAX
}

fn socket_path_len(root: &Path, prefix: &str) -> usize {
    root.as_os_str().len() + 1 + prefix.len() + EVENT_SOCKET_TAIL
}

/// Refuses a session whose event sockets would not fit, with what to do.
fn check_socket_room(root: &Path, prefix: &str) -> Result<(), String> {
    if sockets_fit(root, prefix) {
        return Ok(());
    }
    Err(format!(
        "the session directory {} and the prefix {prefix} make iceoryx2 event socket paths of up to {} bytes but a Unix socket path holds {SOCKET_PATH_MAX}; set XDG_RUNTIME_DIR to a shorter directory or choose a shorter --iox2-prefix",
        root.display(),
        socket_path_len(root, prefix)
    ))
}

/// Creates `root` (mode 0700) if missing and checks it is this user's private
/// directory; the error is a sentence without its period saying what to do.
pub fn ensure_private_dir(root: &Path) -> Result<(), String> {
    match fs::DirBuilder::new().mode(0o700).create(root) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => {
            return Err(format!(
                "the session directory {} cannot be created ({e}); set XDG_RUNTIME_DIR to a directory of yours",
                root.display()
            ));
        }
    }
    let m = fs::symlink_metadata(root)
        .map_err(|e| format!("the session directory {} cannot be read ({e})", root.display()))?;
    let uid = euid();
    if !m.is_dir() {
        return Err(format!(
            "{} is not a directory (a link or a file is in its place); remove it so a private session directory can be made",
            root.display()
        ));
    }
    if m.uid() != uid {
        return Err(format!(
            "the session directory {} belongs to uid {} but this process runs as uid {uid}, so another user could read or block the session; remove it or set XDG_RUNTIME_DIR",
            root.display(),
            m.uid()
        ));
    }
    if m.mode() & 0o077 != 0 {
        // Ours, but open: close it (we made it, or an older run with another umask did).
        fs::set_permissions(root, fs::Permissions::from_mode(0o700))
            .map_err(|e| format!("the session directory {} cannot be made private ({e})", root.display()))?;
    }
    Ok(())
}

/// This user's session: the private root and the prefix with this user's token
/// (drawn and stored in the root on first use).
pub fn user_session() -> Result<Session, String> {
    let root = default_root();
    ensure_private_dir(&root)?;
    let mut token = session_token(&root)?;
    // A new token's management segment does not exist yet, so one draw normally
    // suffices; a few allow for an attacker who guesses right (it cannot).
    for _ in 0..4 {
        if check_segments(&user_prefix(&token)).is_ok() {
            break;
        }
        token = replace_token(&root, &token)?;
    }
    check_socket_room(&root, &user_prefix(&token))?;
    Ok(Session {
        prefix: user_prefix(&token),
        root: with_slash(root),
    })
}

fn user_prefix(token: &str) -> String {
    format!("attitude_{IOX2_VERSION_TAG}_u{}_{token}_", euid())
}

/// A session with an explicit prefix (tests, and installations that choose their own)
/// in this user's private root.
pub fn session_with_prefix(prefix: &str) -> Result<Session, String> {
    let root = default_root();
    ensure_private_dir(&root)?;
    check_socket_room(&root, prefix)?;
    Ok(Session {
        root: with_slash(root),
        prefix: prefix.to_string(),
    })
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
    let lock_path = root.join("prefix-token.lock");
    let lock = fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .mode(0o600)
        .open(&lock_path)
        .map_err(|e| format!("the session lock {} cannot be opened ({e})", lock_path.display()))?;
    lock.lock()
        .map_err(|e| format!("the session lock {} cannot be taken ({e})", lock_path.display()))?;
    let current = read_token(&path)?;
    if current != old {
        return Ok(current);
    }
    let tmp = write_new_token_file(root)?;
    fs::rename(&tmp, &path).map_err(|e| format!("the session token {} cannot be replaced ({e})", path.display()))?;
    read_token(&path)
}

/// A fresh random token in a new private file of `root`; returns its path.
fn write_new_token_file(root: &Path) -> Result<PathBuf, String> {
    let mut bytes = [0u8; 4];
    let mut urandom = fs::File::open("/dev/urandom").map_err(|e| format!("/dev/urandom cannot be read ({e})"))?;
    std::io::Read::read_exact(&mut urandom, &mut bytes).map_err(|e| format!("/dev/urandom cannot be read ({e})"))?;
    let token = format!("{:08x}", u32::from_le_bytes(bytes));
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

/// Checks the management segment of `prefix` in /dev/shm, the one file of the prefix
/// whose name is known before it exists: it must belong to this user and not be
/// empty. Other files of the prefix are not looked at (see the module's text). The
/// error says what to do.
pub fn check_segments(prefix: &str) -> Result<(), String> {
    let uid = euid();
    let Ok(entries) = fs::read_dir("/dev/shm") else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if !(name.starts_with(prefix) && name.ends_with(MANAGEMENT_SUFFIX)) {
            continue;
        }
        let Ok(m) = fs::symlink_metadata(e.path()) else {
            continue;
        };
        if m.uid() != uid {
            return Err(format!(
                "/dev/shm/{name} belongs to uid {} but the session of prefix {prefix} is uid {uid}'s, so another user could block it; choose another --iox2-prefix (the default session moves to a new prefix by itself)",
                m.uid()
            ));
        }
        // iceoryx2 creates the segment empty and write-only and makes it readable once
        // it is whole: an empty write-only segment is another process's being created.
        let being_created = m.mode() & 0o444 == 0;
        if !m.is_file() || (m.len() == 0 && !being_created) {
            return Err(format!(
                "/dev/shm/{name} is empty or not a file (it was truncated), which would make every process of this session hang; stop them and remove that file"
            ));
        }
    }
    Ok(())
}

/// How the name of iceoryx2's management segment of a prefix ends.
const MANAGEMENT_SUFFIX: &str = ".global_mgmt";

/// Makes this user's /dev/shm files of `prefix` readable and writable by this user
/// only (iceoryx2 creates the management segment 0666).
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

/// Removes what iceoryx2 leaves of a prefix after its last process is gone (the
/// management segment, which iceoryx2 keeps by design). Only call it when no process
/// uses the prefix any more.
pub fn remove_prefix_leftovers(prefix: &str) {
    let uid = euid();
    let Ok(entries) = fs::read_dir("/dev/shm") else { return };
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().starts_with(prefix)
            && fs::symlink_metadata(e.path()).is_ok_and(|m| m.uid() == uid)
        {
            let _ = fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
