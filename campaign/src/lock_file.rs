//! The campaign's lock files (a run's liveness lock, an output directory's lock):
//! opened without following a link, made 0600 when created, and refused unless this
//! user owns them. They are locked with the standard library's advisory locks
//! (`flock` on Linux, which holds across PID namespaces).

use std::fs::File;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::Path;

/// Opens the lock file `path` of this user; `create` makes it if missing.
pub(crate) fn open(path: &Path, create: bool) -> std::io::Result<File> {
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(create)
        .truncate(false)
        .mode(0o600)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)?;
    if file.metadata()?.uid() != attitude_ipc::session::euid() {
        return Err(std::io::Error::from(std::io::ErrorKind::PermissionDenied));
    }
    Ok(file)
}
