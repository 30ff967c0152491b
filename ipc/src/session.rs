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
//!   directory of this user, else `/tmp/attitude-iox2-<uid>`; created 0700 and checked
//!   (a directory, not a link, owned by this user, closed to others) before every use;
//! - a **prefix** of its own, `attitude_iox2v0_10_u<uid>_<token>_`, where the token is
//!   random, drawn once and kept in the root (readable by this user only), so that no
//!   other user can create files under it before this user does.
//!
//! After a node is created its `...global_mgmt` segment is made 0600
//! ([`make_segments_private`]), and before a node is created every file of the prefix
//! in /dev/shm is checked to belong to this user and the management segment to be
//! whole ([`check_segments`]), so a damaged session is reported in a sentence that
//! says what to remove instead of hanging. One gap stays: between iceoryx2 making the
//! segment 0666 and this crate making it 0600 (microseconds, once per prefix), a user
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
    {
        return dir.join("attitude-iox2");
    }
    PathBuf::from(format!("/tmp/attitude-iox2-{uid}"))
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
    let token = session_token(&root)?;
    Ok(Session { prefix: format!("attitude_{IOX2_VERSION_TAG}_u{}_{token}_", euid()), root: with_slash(root) })
}

/// A session with an explicit prefix (tests, and installations that choose their own)
/// in this user's private root.
pub fn session_with_prefix(prefix: &str) -> Result<Session, String> {
    let root = default_root();
    ensure_private_dir(&root)?;
    Ok(Session { root: with_slash(root), prefix: prefix.to_string() })
}

fn with_slash(mut root: PathBuf) -> PathBuf {
    root.push("");
    root
}

/// The token stored in `root/prefix-token`, drawn from /dev/urandom on first use.
fn session_token(root: &Path) -> Result<String, String> {
    let path = root.join("prefix-token");
    let valid = |t: &str| t.len() == 8 && t.bytes().all(|b| b.is_ascii_hexdigit());
    if let Ok(text) = fs::read_to_string(&path) {
        let t = text.trim();
        if valid(t) {
            return Ok(t.to_string());
        }
    }
    let mut bytes = [0u8; 4];
    let mut urandom = fs::File::open("/dev/urandom").map_err(|e| format!("/dev/urandom cannot be read ({e})"))?;
    std::io::Read::read_exact(&mut urandom, &mut bytes).map_err(|e| format!("/dev/urandom cannot be read ({e})"))?;
    let token = format!("{:08x}", u32::from_le_bytes(bytes));
    // Write-then-rename so two processes starting together agree on one token.
    let tmp = root.join(format!("prefix-token.{}", std::process::id()));
    let mut f = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(&tmp)
        .map_err(|e| format!("the session token {} cannot be written ({e})", tmp.display()))?;
    writeln!(f, "{token}").map_err(|e| format!("the session token cannot be written ({e})"))?;
    drop(f);
    // hard_link fails if the token exists already: then the other process's wins.
    let _ = fs::hard_link(&tmp, &path);
    let _ = fs::remove_file(&tmp);
    let text =
        fs::read_to_string(&path).map_err(|e| format!("the session token {} cannot be read ({e})", path.display()))?;
    let t = text.trim();
    if valid(t) {
        Ok(t.to_string())
    } else {
        Err(format!("the session token {} is damaged; remove it", path.display()))
    }
}

/// Checks every /dev/shm file of `prefix`: each must belong to this user, and the
/// management segment must not be empty. The error says which file to remove.
pub fn check_segments(prefix: &str) -> Result<(), String> {
    let uid = euid();
    let Ok(entries) = fs::read_dir("/dev/shm") else { return Ok(()) };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if !name.starts_with(prefix) {
            continue;
        }
        let Ok(m) = fs::symlink_metadata(e.path()) else { continue };
        if m.uid() != uid {
            return Err(format!(
                "/dev/shm/{name} belongs to uid {} but the session of prefix {prefix} is uid {uid}'s, so another user could block it; have root remove that file or choose another --iox2-prefix",
                m.uid()
            ));
        }
        if name.ends_with(".global_mgmt") && m.len() == 0 {
            return Err(format!(
                "/dev/shm/{name} is empty (it was truncated), which would make every process of this session hang; stop them and remove that file"
            ));
        }
    }
    Ok(())
}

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
