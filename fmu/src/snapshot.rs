//! The byte format of a serialized FMU state. bincode appears in this module only,
//! so the payload encoding can be swapped without touching anything else.
//!
//! Layout (little endian):
//!
//! | offset    | size | content                                          |
//! |-----------|------|--------------------------------------------------|
//! | 0         | 8    | magic `ATTFMUS\0`                                |
//! | 8         | 4    | format version (u32)                             |
//! | 12        | 4    | GUID length g (u32)                              |
//! | 16        | g    | model GUID, ASCII                                |
//! | 16+g      | 8    | payload length p (u64)                           |
//! | 24+g      | p    | payload: [`Saved`], bincode 2 standard           |
//! | 24+g+p    | 8    | checksum: FNV-1a 64 of every byte before (u64)   |
//!
//! The total size is exactly 32 + g + p; anything else is refused. The checksum
//! catches a state damaged in storage or transit: the payload's own checks catch
//! values no instance could hold, but not a bit that turns one plausible rate into
//! another, and FNV-1a changes whenever one byte does, so no single flipped bit
//! (nor byte) anywhere is accepted. States of an earlier format (version 2 and 3
//! have no checksum) are refused by their version.

use crate::fmu_state::Saved;
use crate::guid::{FNV_OFFSET_BASIS, fnv1a};

/// First bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"ATTFMUS\0";
/// Bumped whenever [`Saved`], its encoding or the framing around it changes.
pub const FORMAT_VERSION: u32 = 4;
/// Bytes of the framing: magic, version, GUID length, payload length, checksum.
const FRAMING: usize = 32;
/// Largest payload accepted (bytes): far above any model's state, and it bounds
/// what a corrupted length prefix can make the decoder allocate.
const LIMIT: usize = 16 * 1024 * 1024;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_little_endian().with_limit::<LIMIT>()
}

/// The checksum of the bytes before it.
fn checksum(bytes: &[u8]) -> u64 {
    fnv1a(FNV_OFFSET_BASIS, bytes)
}

/// Serializes a saved state of the model with GUID `guid`.
pub fn serialize(guid: &str, saved: &Saved) -> Result<Vec<u8>, String> {
    let payload =
        bincode::serde::encode_to_vec(saved, config()).map_err(|e| format!("the FMU state cannot be encoded ({e})"))?;
    let mut out = Vec::with_capacity(FRAMING + guid.len() + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&checksum(&out).to_le_bytes());
    Ok(out)
}

fn take<'a>(bytes: &'a [u8], at: usize, n: usize, what: &str) -> Result<&'a [u8], String> {
    bytes.get(at..at + n).ok_or_else(|| {
        format!(
            "expected at least {} bytes to hold the {what} of the serialized FMU state but the size was {}",
            at + n,
            bytes.len()
        )
    })
}

/// Reads a serialized state, checking it was made by this format for the model
/// with GUID `guid` and arrived unchanged. The error is the phrase to log.
pub fn deserialize(guid: &str, bytes: &[u8]) -> Result<Saved, String> {
    check_format(bytes)?;
    let g = u32::from_le_bytes(take(bytes, 12, 4, "GUID length")?.try_into().expect("4 bytes")) as usize;
    let p = u64::from_le_bytes(take(bytes, 16 + g, 8, "payload length")?.try_into().expect("8 bytes"));
    // Checked: a corrupt length must not wrap around to the right size.
    let expected = p.checked_add((FRAMING + g) as u64);
    if expected != Some(bytes.len() as u64) {
        let expected = expected.map_or("more than 2^64".to_string(), |n| n.to_string());
        return Err(format!(
            "expected a serialized FMU state of {expected} bytes but the size was {}",
            bytes.len()
        ));
    }
    check_checksum(bytes)?;
    check_guid(guid, bytes)?;
    decode(&bytes[24 + g..bytes.len() - 8])
}

/// The last eight bytes are the checksum of all before them.
fn check_checksum(bytes: &[u8]) -> Result<(), String> {
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let stored = u64::from_le_bytes(tail.try_into().expect("8 bytes"));
    let actual = checksum(body);
    if stored != actual {
        return Err(format!(
            "expected the serialized FMU state's checksum {actual:#018x} but it holds {stored:#018x}: the state was damaged or altered after it was written"
        ));
    }
    Ok(())
}

/// The magic and the format version.
fn check_format(bytes: &[u8]) -> Result<(), String> {
    let magic = take(bytes, 0, 8, "header")?;
    if magic != MAGIC {
        return Err(format!(
            "expected the serialized FMU state to start with {:?} but it starts with {:?}",
            MAGIC, magic
        ));
    }
    let version = u32::from_le_bytes(take(bytes, 8, 4, "format version")?.try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(format!(
            "expected serialized FMU state format version {FORMAT_VERSION} but it was {version}"
        ));
    }
    Ok(())
}

/// The GUID field: its length, then its bytes.
fn check_guid(guid: &str, bytes: &[u8]) -> Result<(), String> {
    let g = u32::from_le_bytes(take(bytes, 12, 4, "GUID length")?.try_into().expect("4 bytes")) as usize;
    if g != guid.len() {
        return Err(format!(
            "expected a serialized FMU state of the model with GUID {guid} but its GUID field is {g} bytes long, not {}",
            guid.len()
        ));
    }
    let found = take(bytes, 16, g, "GUID")?;
    if found != guid.as_bytes() {
        // Printed escaped: a corrupt state may hold any bytes there.
        let shown: String = String::from_utf8_lossy(found)
            .chars()
            .flat_map(char::escape_default)
            .take(60)
            .collect();
        return Err(format!(
            "expected a serialized FMU state of the model with GUID {guid} but it is of \"{shown}\""
        ));
    }
    Ok(())
}

/// The payload, which must decode from exactly its bytes.
fn decode(payload: &[u8]) -> Result<Saved, String> {
    let (saved, used): (Saved, usize) = bincode::serde::decode_from_slice(payload, config())
        .map_err(|e| format!("the serialized FMU state cannot be decoded ({e})").replace(". ", "; "))?;
    if used != payload.len() {
        return Err(format!(
            "expected a payload of {} bytes in the serialized FMU state but it decoded from {used}",
            payload.len()
        ));
    }
    Ok(saved)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Saved {
        let mut plant = (attitude::models::CATALOG[0].create)().unwrap();
        plant.step(0.25).unwrap();
        let mut outputs = vec![0.0; plant.description().outputs.len()];
        plant.outputs(&mut outputs);
        Saved {
            standard: 2,
            interface: crate::interface::Interface::CoSimulation,
            machine_state: 32,
            start_time: 0.0,
            stop_time: Some(3.5),
            outputs,
            outputs_valid: true,
            plant: plant.snapshot(),
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = sample();
        let bytes = serialize("{guid}", &s).unwrap();
        assert_eq!(&bytes[..8], &MAGIC);
        assert_eq!(deserialize("{guid}", &bytes).unwrap(), s);
    }

    #[test]
    fn wrong_guid_size_magic_and_version_are_refused_with_one_sentence() {
        let bytes = serialize("{guid}", &sample()).unwrap();
        let check = |r: Result<Saved, String>, needle: &str| {
            let e = crate::log::sentence(&r.unwrap_err());
            assert!(e.contains(needle), "{e}");
            assert!(e.ends_with('.') && !e.trim_end_matches('.').contains(". "), "{e}");
        };
        check(deserialize("{other!}", &bytes), "GUID field is 6 bytes long, not 8");
        check(deserialize("{guix}", &bytes), "it is of \"{guid}\"");
        check(
            deserialize("{guid}", &bytes[..bytes.len() - 1]),
            "bytes but the size was",
        );
        let mut longer = bytes.clone();
        longer.push(0);
        check(deserialize("{guid}", &longer), "bytes but the size was");
        check(deserialize("{guid}", &bytes[..5]), "at least 8 bytes");
        let mut bad = bytes.clone();
        bad[0] = b'X';
        check(deserialize("{guid}", &bad), "start with");
        let mut bad = bytes.clone();
        bad[8] = 99;
        check(deserialize("{guid}", &bad), "format version 4 but it was 99");
        // A payload cut short, with a header and a checksum that agree with the cut:
        // the decoder refuses.
        let g = "{guid}".len();
        let mut cut = bytes[..bytes.len() - 18].to_vec();
        let p = (cut.len() - 24 - g) as u64;
        cut[16 + g..24 + g].copy_from_slice(&p.to_le_bytes());
        cut.extend_from_slice(&checksum(&cut).to_le_bytes());
        check(deserialize("{guid}", &cut), "cannot be decoded");
        // A payload length so large that the total wraps around to the (short) size.
        let mut wrap = bytes[..28 + g].to_vec();
        let p = (wrap.len() as u64).wrapping_sub((FRAMING + g) as u64);
        wrap[16 + g..24 + g].copy_from_slice(&p.to_le_bytes());
        check(deserialize("{guid}", &wrap), "of more than 2^64 bytes");
    }

    #[test]
    fn a_changed_byte_fails_the_checksum_and_an_old_format_its_version() {
        let bytes = serialize("{guid}", &sample()).unwrap();
        let g = "{guid}".len();
        for at in [24 + g, bytes.len() / 2, bytes.len() - 9, bytes.len() - 1] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x08;
            let e = deserialize("{guid}", &bad).unwrap_err();
            assert!(e.contains("checksum") && e.contains("damaged"), "byte {at}: {e}");
        }
        // Format 3, as written before the checksum: the same bytes without it.
        let mut old = bytes[..bytes.len() - 8].to_vec();
        old[8..12].copy_from_slice(&3u32.to_le_bytes());
        let e = deserialize("{guid}", &old).unwrap_err();
        assert!(e.contains("format version 4 but it was 3"), "{e}");
    }
}
