//! The FMI GUID of a model: derived from the description's fingerprint and this
//! crate's version, so a changed interface or a new binary gets a new GUID and the
//! same build always gives the same one, on every platform (FMUs built on several
//! can be merged into one). What the XML derives from the model's code rather than
//! its description, the `<ModelStructure>` dependencies ([`crate::dependencies`]),
//! is identified by the version too.

use attitude::ModelDescription;

/// FNV-1a's 64-bit offset basis: the seed of a plain FNV-1a hash.
pub const FNV_OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a over `bytes`, starting from `seed` (stable across platforms and Rust
/// versions). Each byte is xored in and then multiplied by an odd number, both
/// bijections of the running hash, so two inputs of one length that differ in a
/// single byte always hash apart.
pub fn fnv1a(seed: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(seed, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}`: 122 hashed bits with the RFC 9562
/// version 8 ("custom") and variant bits set, so it reads as a well-formed UUID.
pub fn guid(description: &ModelDescription) -> String {
    let mut input = description.fingerprint().to_le_bytes().to_vec();
    input.extend_from_slice(env!("CARGO_PKG_NAME").as_bytes());
    input.push(b' ');
    input.extend_from_slice(env!("CARGO_PKG_VERSION").as_bytes());
    let hi = fnv1a(FNV_OFFSET_BASIS, &input);
    let lo = fnv1a(0x84222325_cbf29ce4, &input).rotate_left(17) ^ hi.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    let hi = (hi & !0xf000) | 0x8000;
    let lo = (lo & !(0b11 << 62)) | (0b10 << 62);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        hi >> 32,
        (hi >> 16) & 0xffff,
        hi & 0xffff,
        lo >> 48,
        lo & 0xffff_ffff_ffff
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guids_are_well_formed_stable_and_distinct() {
        let catalog = attitude::models::CATALOG;
        let guids: Vec<String> = catalog.iter().map(|e| guid(e.description)).collect();
        for (g, e) in guids.iter().zip(catalog) {
            assert_eq!(g.len(), 38, "{g}");
            let parts: Vec<&str> = g.trim_matches(|c| c == '{' || c == '}').split('-').collect();
            assert_eq!(parts.iter().map(|p| p.len()).collect::<Vec<_>>(), [8, 4, 4, 4, 12]);
            assert!(parts.iter().all(|p| p.chars().all(|c| c.is_ascii_hexdigit())));
            assert_eq!(guid(e.description), *g);
        }
        let mut unique = guids.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), guids.len());
    }
}
