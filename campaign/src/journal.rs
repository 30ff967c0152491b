//! The journal: every finished run's record, appended as it finishes, so that an
//! interrupted campaign keeps what it did and `--resume` runs only the rest.
//!
//! `DIR/journal.bin` is a sequence of frames: the payload's length (u32, little
//! endian), its FNV-1a 64 checksum (u64) and the record's bytes. A frame torn by a
//! crash mid-write fails its length or checksum and ends the journal there; the
//! runs after it are run again. The order of frames is the order runs finished in,
//! which the outputs do not depend on: they sort by run index.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::record::RunRecord;

/// The journal's file name in a campaign's output directory.
pub const JOURNAL: &str = "journal.bin";

/// FNV-1a over 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        hash ^= u64::from(*b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// A record in its frame.
pub fn frame(record: &RunRecord) -> Vec<u8> {
    let payload = record.to_bytes();
    let mut out = Vec::with_capacity(payload.len() + 12);
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&fnv1a64(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// The records of a sequence of frames up to the first torn or corrupt one, and the
/// length of the valid prefix in bytes.
pub fn read_frames(bytes: &[u8]) -> (Vec<RunRecord>, usize) {
    let mut records = Vec::new();
    let mut at = 0;
    while bytes.len() - at >= 12 {
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize;
        let sum = u64::from_le_bytes(bytes[at + 4..at + 12].try_into().expect("8 bytes"));
        let Some(payload) = bytes.get(at + 12..at + 12 + len) else {
            break;
        };
        if fnv1a64(payload) != sum {
            break;
        }
        let Ok(record) = RunRecord::from_bytes(payload) else {
            break;
        };
        records.push(record);
        at += 12 + len;
    }
    (records, at)
}

/// The journal of a campaign's output directory, open for appending.
pub struct Journal {
    out: BufWriter<std::fs::File>,
    path: PathBuf,
}

impl Journal {
    /// Opens `dir`'s journal: a new, empty one, or (`resume`) the existing one cut
    /// after its last whole frame, with the records it holds.
    pub fn open(dir: &Path, resume: bool) -> std::io::Result<(Journal, Vec<RunRecord>)> {
        let path = dir.join(JOURNAL);
        let records = if resume && path.exists() {
            let bytes = std::fs::read(&path)?;
            let (records, valid) = read_frames(&bytes);
            let file = std::fs::OpenOptions::new().write(true).open(&path)?;
            file.set_len(valid as u64)?;
            records
        } else {
            std::fs::write(&path, [])?;
            Vec::new()
        };
        let file = std::fs::OpenOptions::new().append(true).open(&path)?;
        Ok((
            Journal {
                out: BufWriter::new(file),
                path,
            },
            records,
        ))
    }

    /// Appends one record.
    pub fn append(&mut self, record: &RunRecord) -> std::io::Result<()> {
        self.out.write_all(&frame(record))
    }

    /// Appends frames as they came (from a worker).
    pub fn append_frames(&mut self, frames: &[u8]) -> std::io::Result<()> {
        self.out.write_all(frames)
    }

    /// Writes what is buffered to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()?;
        self.out.get_ref().sync_data()
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Every record of `dir`'s journal (up to a torn frame).
pub fn read_journal(dir: &Path) -> std::io::Result<Vec<RunRecord>> {
    Ok(read_frames(&std::fs::read(dir.join(JOURNAL))?).0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(run: u64) -> RunRecord {
        RunRecord {
            run,
            values: vec![run as f64],
            metrics: vec![],
            failure: None,
            envelope: vec![],
        }
    }

    #[test]
    fn a_torn_or_corrupt_frame_ends_the_journal() {
        let mut bytes: Vec<u8> = (0..3).flat_map(|k| frame(&record(k))).collect();
        let whole = bytes.len();
        assert_eq!(read_frames(&bytes).0.len(), 3);
        bytes.extend_from_slice(&frame(&record(3))[..10]);
        let (records, valid) = read_frames(&bytes);
        assert_eq!((records.len(), valid), (3, whole));
        let mut flipped = bytes.clone();
        flipped[whole - 1] ^= 1;
        assert_eq!(read_frames(&flipped).0.len(), 2);
    }
}
