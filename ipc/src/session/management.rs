//! iceoryx2's management segment of a prefix, made by this crate before iceoryx2
//! would make it, so that it is never open to another user, and checked whole before
//! every node is created.
//!
//! iceoryx2 0.10.0 creates `/dev/shm/<prefix><type hash>_node.<version>.global_mgmt`
//! (16 bytes: its version word, then the counter that numbers every node of the
//! prefix) write-only, initialises it, and then makes it 0666 with `fchmod`, which no
//! umask restrains: between that and any later `chmod` another user watching
//! /dev/shm could open it and keep the descriptor, and scribbling on it through that
//! descriptor stops every later process of the session (`UnableToGenerateUniqueNodeId`).
//! iceoryx2 only opens a segment that exists, so this crate creates it first, in
//! iceoryx2's own way (write-only while being written, readable once whole) but 0600
//! from the first instant; iceoryx2 then opens it as its own.
//!
//! A segment that exists is judged only once it is whole: one that is write-only is
//! being created by another process of the session (a process that starts while
//! the server creates the session waits for it, rather than taking it for damaged),
//! and is judged stuck after [`CREATION_TIMEOUT`]. `tests/management_segment.rs`
//! pins the name, size and version word against iceoryx2 itself.

use std::fmt;
use std::fs;
use std::io::{ErrorKind, Read, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use super::euid;
use crate::message::Quoted;

/// What follows the prefix in the segment's name: the SHA-1 of iceoryx2's type name
/// of the segment's contents, `node`, iceoryx2's version and the suffix.
pub const MANAGEMENT_NAME: &str = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5_node.0_10_0.global_mgmt";
/// iceoryx2's version as its first word holds it (major << 32 | minor << 16 | patch).
pub const VERSION_WORD: u64 = 10 << 16;
/// The segment's size \[bytes\]: the version word, the node counter and padding.
pub const MANAGEMENT_LEN: u64 = 16;
/// How long a segment may stay write-only (being created) before it is judged stuck
/// (iceoryx2 allows its creation 1 s).
pub const CREATION_TIMEOUT: Duration = Duration::from_secs(2);

/// The path of the management segment of `prefix`.
pub fn management_path(prefix: &str) -> PathBuf {
    PathBuf::from(format!("/dev/shm/{prefix}{MANAGEMENT_NAME}"))
}

/// Why the management segment of a session cannot be used; each names the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Damage {
    /// It belongs to another user.
    Foreign {
        /// The file.
        path: String,
        /// Its owner.
        uid: u32,
    },
    /// It is not a regular file.
    NotAFile {
        /// The file.
        path: String,
    },
    /// Its mode lets other users open it, so one may hold it open.
    OpenToOthers {
        /// The file.
        path: String,
        /// Its permission bits.
        mode: u32,
    },
    /// It is not 16 bytes long (truncated or overwritten).
    WrongSize {
        /// The file.
        path: String,
        /// Its size \[bytes\].
        len: u64,
    },
    /// Its first word is not iceoryx2 0.10.0's version (overwritten, or made by a
    /// process of another iceoryx2 version).
    WrongVersion {
        /// The file.
        path: String,
        /// The word found.
        found: u64,
    },
    /// It stayed write-only longer than [`CREATION_TIMEOUT`]: its creator died.
    StuckInCreation {
        /// The file.
        path: String,
    },
    /// It cannot be read or created.
    Unusable {
        /// The file.
        path: String,
        /// Why, as the operating system says.
        cause: String,
    },
}

impl fmt::Display for Damage {
    /// A phrase (no period) naming the file and what is wrong with it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Damage::Foreign { path, uid } => write!(
                f,
                "the management segment {} belongs to uid {uid}, not to uid {}, so another user could block the session",
                Quoted(path),
                euid()
            ),
            Damage::NotAFile { path } => write!(f, "the management segment {} is not a regular file", Quoted(path)),
            Damage::OpenToOthers { path, mode } => write!(
                f,
                "the management segment {} is open to other users (mode {mode:04o}), so one may hold it open and damage it",
                Quoted(path)
            ),
            Damage::WrongSize { path, len: 0 } => write!(
                f,
                "the management segment {} is empty (it was truncated), which makes every new process of the session fail",
                Quoted(path)
            ),
            Damage::WrongSize { path, len } => write!(
                f,
                "the management segment {} is damaged: it holds {len} bytes where iceoryx2's holds {MANAGEMENT_LEN} (it was truncated or overwritten)",
                Quoted(path)
            ),
            Damage::WrongVersion { path, found } => write!(
                f,
                "the management segment {} is damaged: it begins with {found:#x} where iceoryx2 0.10.0 writes {VERSION_WORD:#x} (it was overwritten, or a process of another iceoryx2 version made it)",
                Quoted(path)
            ),
            Damage::StuckInCreation { path } => write!(
                f,
                "the management segment {} has stayed half-made for {} s, so the process creating it died",
                Quoted(path),
                CREATION_TIMEOUT.as_secs()
            ),
            Damage::Unusable { path, cause } => {
                write!(f, "the management segment {} cannot be used ({cause})", Quoted(path))
            }
        }
    }
}

/// Makes sure the management segment of `prefix` exists, whole and this user's
/// alone: creates it (0600 from the first instant) if there is none, waits for one
/// that another process of the session is creating, and says what is wrong with any
/// other.
pub fn prepare(prefix: &str) -> Result<(), Damage> {
    let path = management_path(prefix);
    let name = path.display().to_string();
    let start = Instant::now();
    loop {
        let m = match fs::symlink_metadata(&path) {
            Ok(m) => m,
            Err(e) if e.kind() == ErrorKind::NotFound => match create(&path) {
                Ok(()) => return Ok(()),
                // Another process of the session made it just now: judge theirs.
                Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(unusable(&name, &e)),
            },
            Err(e) => return Err(unusable(&name, &e)),
        };
        if m.uid() != euid() {
            return Err(Damage::Foreign {
                path: name,
                uid: m.uid(),
            });
        }
        if !m.is_file() {
            return Err(Damage::NotAFile { path: name });
        }
        // Write-only: being created by another process of this session.
        if m.mode() & 0o444 == 0 {
            if start.elapsed() > CREATION_TIMEOUT {
                return Err(Damage::StuckInCreation { path: name });
            }
            std::thread::sleep(Duration::from_millis(1));
            continue;
        }
        return judge(&path, name, &m);
    }
}

/// Says what is wrong with a whole segment of this user, if anything.
fn judge(path: &std::path::Path, name: String, m: &fs::Metadata) -> Result<(), Damage> {
    if m.mode() & 0o077 != 0 {
        return Err(Damage::OpenToOthers {
            path: name,
            mode: m.mode() & 0o7777,
        });
    }
    if m.len() != MANAGEMENT_LEN {
        return Err(Damage::WrongSize {
            path: name,
            len: m.len(),
        });
    }
    let mut word = [0u8; 8];
    // A link cannot have taken the file's place since it was looked at: /dev/shm is
    // sticky and the file is this user's.
    let read = fs::File::open(path).and_then(|mut f| f.read_exact(&mut word));
    match read {
        Err(e) if e.kind() == ErrorKind::UnexpectedEof => Err(Damage::WrongSize { path: name, len: 0 }),
        Err(e) => Err(unusable(&name, &e)),
        Ok(()) if u64::from_ne_bytes(word) != VERSION_WORD => Err(Damage::WrongVersion {
            path: name,
            found: u64::from_ne_bytes(word),
        }),
        Ok(()) => Ok(()),
    }
}

/// Creates the segment as iceoryx2 would, but private: write-only while it is
/// written (so iceoryx2 and [`prepare`] wait for it), then 0600. `create_new`
/// (`O_EXCL`) never follows a link.
fn create(path: &std::path::Path) -> std::io::Result<()> {
    let mut f = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o200)
        .open(path)?;
    let mut contents = [0u8; MANAGEMENT_LEN as usize];
    contents[..8].copy_from_slice(&VERSION_WORD.to_ne_bytes());
    f.write_all(&contents)?;
    f.set_permissions(fs::Permissions::from_mode(0o600))
}

fn unusable(name: &str, e: &std::io::Error) -> Damage {
    Damage::Unusable {
        path: name.to_string(),
        cause: e.to_string(),
    }
}
