//! The checks on a campaign's output directory before anything is written in it:
//! the caller's own, no other campaign writing in it now, and nothing in it that a
//! campaign would replace unless it is a campaign's folder.

use std::fs::File;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::Path;

use crate::engine::{CampaignError, SPEC_COPY};
use crate::journal::JOURNAL;
use crate::outputs::{FIGURES, RUNS, SUMMARY};

/// The lock file in a campaign's output directory.
pub const LOCK: &str = "campaign.lock";

/// An exclusive hold on a campaign's output directory for as long as it lives: a
/// second campaign (another process, or this one) is refused meanwhile.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

/// Refuses a directory another user owns or any user may write in: every file of
/// the campaign would be written where they can put links to files of the caller's.
pub fn check_owner(dir: &Path) -> Result<(), CampaignError> {
    let meta = std::fs::metadata(dir).map_err(|e| CampaignError::Io(format!("cannot read {}: {e}", dir.display())))?;
    // SAFETY: geteuid has no preconditions.
    let euid = unsafe { libc::geteuid() };
    if meta.uid() != euid || meta.mode() & 0o002 != 0 {
        return Err(CampaignError::OtherCampaign(format!(
            "{} belongs to another user or anyone may write in it, so links there could send the campaign's files elsewhere: choose an --out of your own",
            dir.display()
        )));
    }
    Ok(())
}

/// Takes the directory's lock, or says that another campaign is writing in it.
pub fn lock(dir: &Path) -> Result<DirLock, CampaignError> {
    use std::os::fd::AsRawFd;
    let path = dir.join(LOCK);
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .mode(0o600)
        .custom_flags(libc::O_NOFOLLOW)
        .open(&path)
        .map_err(|e| CampaignError::Io(format!("cannot take {}: {e}", path.display())))?;
    // SAFETY: flock on a descriptor `file` owns.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
        return Err(CampaignError::OtherCampaign(format!(
            "another campaign is writing in {} now: wait for it to end, or choose another --out",
            dir.display()
        )));
    }
    Ok(DirLock { _file: file })
}

/// Refuses a directory that is no campaign's folder (it has no spec copy) but holds
/// files a campaign would replace.
pub fn check_nothing_replaced(dir: &Path) -> Result<(), CampaignError> {
    if dir.join(SPEC_COPY).exists() {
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
