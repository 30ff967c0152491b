//! The checks on a campaign's output directory before anything is written in it:
//! the caller's own (and so is every directory above it), no other campaign writing
//! in it now, and nothing in it that a campaign would replace unless it is a
//! campaign's folder.

use std::fs::File;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use crate::engine::{BASE_DIR, CampaignError, SPEC_COPY};
use crate::journal::JOURNAL;
use crate::lock_file;
use crate::outputs::{FIGURES, RUNS, SUMMARY};

/// The lock file in a campaign's output directory.
pub const LOCK: &str = "campaign.lock";

/// An exclusive hold on a campaign's output directory for as long as it lives: a
/// second campaign (another process, or this one) is refused meanwhile.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
    path: PathBuf,
}

impl DirLock {
    /// The directory, without links: where the campaign writes.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// `dir` without links, if nobody but the caller (and root) can change what it is:
/// the caller's, closed to others' writing, and every directory above it the
/// caller's or root's and closed to others' writing unless sticky (as /tmp is, where
/// no one may rename or remove another's entry). Otherwise another user could put
/// links in it, or swap it or a directory above it for one, while the campaign
/// writes, and send its files over files of the caller's.
pub fn private_dir(dir: &Path) -> Result<PathBuf, CampaignError> {
    let read = |p: &Path, e: std::io::Error| CampaignError::Io(format!("cannot read {}: {e}", p.display()));
    let real = std::fs::canonicalize(dir).map_err(|e| read(dir, e))?;
    // SAFETY: geteuid has no preconditions.
    let euid = unsafe { libc::geteuid() };
    let meta = std::fs::metadata(&real).map_err(|e| read(&real, e))?;
    if meta.uid() != euid || meta.mode() & 0o022 != 0 {
        return Err(CampaignError::OtherCampaign(format!(
            "{} belongs to another user or others may write in it, so links there could send the campaign's files elsewhere: choose an --out of your own that only you can write in",
            real.display()
        )));
    }
    for above in real.ancestors().skip(1) {
        let meta = std::fs::metadata(above).map_err(|e| read(above, e))?;
        let sticky = meta.mode() & 0o1000 != 0;
        if (meta.uid() != euid && meta.uid() != 0) || (meta.mode() & 0o022 != 0 && !sticky) {
            return Err(CampaignError::OtherCampaign(format!(
                "{} is under {}, which another user could change (its owner, or others' writing), so the campaign's files could be sent elsewhere: choose an --out of your own",
                real.display(),
                above.display()
            )));
        }
    }
    Ok(real)
}

/// Takes the lock of `dir` (a [`private_dir`]), or says that another campaign is
/// writing in it.
pub fn lock(dir: PathBuf) -> Result<DirLock, CampaignError> {
    let path = dir.join(LOCK);
    let cannot = |e: &dyn std::fmt::Display| CampaignError::Io(format!("cannot take {}: {e}", path.display()));
    let file = lock_file::open(&path, true).map_err(|e| cannot(&e))?;
    match file.try_lock() {
        Ok(()) => Ok(DirLock { _file: file, path: dir }),
        Err(std::fs::TryLockError::WouldBlock) => Err(CampaignError::OtherCampaign(format!(
            "another campaign is writing in {} now: wait for it to end, or choose another --out",
            dir.display()
        ))),
        Err(std::fs::TryLockError::Error(e)) => Err(cannot(&e)),
    }
}

/// Refuses a directory that is no campaign's folder (it has no spec copy) but holds
/// files a campaign would replace.
pub fn check_nothing_replaced(dir: &Path) -> Result<(), CampaignError> {
    // Both are written by a campaign (a spec of the user's own named spec.toml is not
    // a campaign's folder).
    if dir.join(SPEC_COPY).exists() && dir.join(BASE_DIR).exists() {
        return Ok(());
    }
    let found: Vec<&str> = [JOURNAL, RUNS, SUMMARY, FIGURES]
        .into_iter()
        .filter(|name| std::fs::symlink_metadata(dir.join(name)).is_ok())
        .collect();
    if found.is_empty() {
        return Ok(());
    }
    Err(CampaignError::OtherCampaign(format!(
        "{} holds {} but no campaign's {SPEC_COPY}, so a campaign would replace them: choose another --out, or remove them",
        dir.display(),
        found.join(", ")
    )))
}
