//! Where a user's session directory is, and the checks that keep it the user's.
//!
//! With `XDG_RUNTIME_DIR` set to a private directory of the user (as a login
//! session sets it), the directory is `$XDG_RUNTIME_DIR/attitude-iox2`. Otherwise no
//! fixed name in a shared /tmp will do (another user could make it first, and /tmp's
//! sticky bit would keep the user from removing it), and a directory under the home
//! directory has too long a path for iceoryx2's event sockets in many homes (a Unix
//! socket path holds 107 bytes). So the directory is `/tmp/aiox2-<random>` (made 0700
//! by this user, its name drawn from /dev/urandom), and its path is kept in
//! `$HOME/.attitude-iox2-session` (0600), which only this user can write: the other
//! processes of the user read it there. Should another user ever hold that path
//! (after /tmp was emptied at a reboot, say), a new directory is drawn and the file
//! rewritten, so no other user can predict the session's place or take it. The home
//! directory must be this user's and closed to others' writing.

use std::fs;
use std::io::Write;
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

use super::{euid, random_hex, take_lock, user_prefix};
use crate::message::{Elided, Quoted};

/// This user's private session directory: under `$XDG_RUNTIME_DIR` if that is this
/// user's and closed to others, else the one `$HOME/.attitude-iox2-session` names
/// (drawn and named there on first use). The error says what to set.
pub fn default_root() -> Result<PathBuf, String> {
    let uid = euid();
    if let Some(dir) = std::env::var_os("XDG_RUNTIME_DIR").map(PathBuf::from)
        && fs::symlink_metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid && m.mode() & 0o077 == 0)
        && sockets_fit(&dir.join("attitude-iox2"), &user_prefix("00000000"))
    {
        return Ok(dir.join("attitude-iox2"));
    }
    drawn_root()
}

/// The file in the home directory that names the drawn session directory.
pub const POINTER_FILE: &str = ".attitude-iox2-session";

/// The session directory `$HOME/.attitude-iox2-session` names, drawn anew (and the
/// file written) when there is none or another user holds the one it names.
fn drawn_root() -> Result<PathBuf, String> {
    let home = private_home()?;
    let pointer = home.join(POINTER_FILE);
    if let Some(root) = read_pointer(&pointer)
        && is_private_dir(&root)
    {
        return Ok(root);
    }
    // Draw under a lock, so that every process of the user agrees on one.
    let lock_path = home.join(format!("{POINTER_FILE}.lock"));
    let _lock = take_lock(&lock_path)?;
    if let Some(root) = read_pointer(&pointer)
        && is_private_dir(&root)
    {
        return Ok(root);
    }
    let root = draw_dir()?;
    let tmp = home.join(format!("{POINTER_FILE}.{}", std::process::id()));
    let written = fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .mode(0o600)
        .open(&tmp)
        .and_then(|mut f| writeln!(f, "{}", root.display()))
        .and_then(|()| fs::rename(&tmp, &pointer));
    written.map_err(|e| {
        format!(
            "the session's place cannot be kept in {} ({e}); set XDG_RUNTIME_DIR to a private directory of yours",
            Quoted(&pointer.to_string_lossy())
        )
    })?;
    Ok(root)
}

/// The home directory, if it is this user's and no other user may write in it.
fn private_home() -> Result<PathBuf, String> {
    let home = std::env::var_os("HOME").map(PathBuf::from).filter(|h| h.is_absolute());
    let ours = home
        .as_ref()
        .and_then(|h| fs::metadata(h).ok())
        .is_some_and(|m| m.is_dir() && m.uid() == euid() && m.mode() & 0o022 == 0);
    match (home, ours) {
        (Some(home), true) => Ok(home),
        (home, _) => Err(format!(
            "there is no private place for the session: XDG_RUNTIME_DIR is not a private directory of yours and HOME ({}) is not a directory of yours that only you may write; set XDG_RUNTIME_DIR or HOME to one",
            home.map_or_else(|| "unset".to_string(), |h| Elided(&h.to_string_lossy(), 48).to_string())
        )),
    }
}

/// The directory a pointer file names, if it is a readable file of this user's
/// holding an absolute path.
fn read_pointer(pointer: &Path) -> Option<PathBuf> {
    let m = fs::symlink_metadata(pointer).ok()?;
    if !(m.is_file() && m.uid() == euid()) {
        return None;
    }
    let text = fs::read_to_string(pointer).ok()?;
    let root = PathBuf::from(text.trim());
    root.is_absolute().then_some(root)
}

/// A new directory `/tmp/aiox2-<random>`, made 0700 (another name is drawn if the
/// name is taken).
fn draw_dir() -> Result<PathBuf, String> {
    for _ in 0..8 {
        let root = PathBuf::from(format!("/tmp/aiox2-{}", random_hex(5)?));
        match fs::DirBuilder::new().mode(0o700).create(&root) {
            Ok(()) => {
                ensure_private_dir(&root)?;
                return Ok(root);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => {
                return Err(format!(
                    "a session directory cannot be made in /tmp ({e}); set XDG_RUNTIME_DIR"
                ));
            }
        }
    }
    Err("no free name for a session directory was found in /tmp; set XDG_RUNTIME_DIR".into())
}

/// Whether `root` is a directory (not a link) of this user closed to others.
fn is_private_dir(root: &Path) -> bool {
    fs::symlink_metadata(root).is_ok_and(|m| m.is_dir() && m.uid() == euid() && m.mode() & 0o077 == 0)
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

/// Refuses a session whose event sockets would not fit, with what to do first (the
/// names, which may be long, last and shortened, so the advice is never cut off).
pub(super) fn check_socket_room(root: &Path, prefix: &str) -> Result<(), String> {
    if sockets_fit(root, prefix) {
        return Ok(());
    }
    Err(format!(
        "iceoryx2's event socket paths would be {} bytes, over the {SOCKET_PATH_MAX} a Unix socket takes; choose a shorter --iox2-prefix or set XDG_RUNTIME_DIR to a shorter directory (prefix {}, directory {})",
        socket_path_len(root, prefix),
        Elided(prefix, 20),
        Elided(&root.to_string_lossy(), 20)
    ))
}

/// Creates `root` (mode 0700) if missing and checks it is this user's private
/// directory; the error is a sentence without its period saying what to do.
pub fn ensure_private_dir(root: &Path) -> Result<(), String> {
    let shown = || Elided(&root.to_string_lossy(), 64).to_string();
    match fs::DirBuilder::new().mode(0o700).create(root) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => {
            return Err(format!(
                "the session directory {} cannot be created ({e}); set XDG_RUNTIME_DIR to a directory of yours",
                shown()
            ));
        }
    }
    let m =
        fs::symlink_metadata(root).map_err(|e| format!("the session directory {} cannot be read ({e})", shown()))?;
    let uid = euid();
    if !m.is_dir() {
        return Err(format!(
            "{} is not a directory (a link or a file is in its place); remove it so a private session directory can be made",
            shown()
        ));
    }
    if m.uid() != uid {
        return Err(format!(
            "the session directory {} belongs to uid {} but this process runs as uid {uid}, so another user could read or block the session; remove it or set XDG_RUNTIME_DIR",
            shown(),
            m.uid()
        ));
    }
    if m.mode() & 0o077 != 0 {
        // Ours, but open: close it (we made it, or an older run with another umask did).
        fs::set_permissions(root, fs::Permissions::from_mode(0o700))
            .map_err(|e| format!("the session directory {} cannot be made private ({e})", shown()))?;
    }
    Ok(())
}
