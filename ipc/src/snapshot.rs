//! A plant's saved state as the words of a control message, so that a client can
//! keep it, send it back (to the same plant or another of the same model, on this
//! server or a later one) and continue bit for bit.
//!
//! Every word is an f64 and every integer in it is exact (below 2^53), so the words
//! survive any language's float type unchanged. Layout:
//!
//! | words | meaning |
//! |---|---|
//! | 0 | [`MAGIC`] |
//! | 1, 2 | the model's fingerprint, high and low 32 bits |
//! | 3..=6 | numbers of states, inputs, parameters, calculated outputs |
//! | 7 | time \[s\] |
//! | 8, 9 | integrator: 1 = DP5(4) with rtol, 2 = RK4 with its longest step \[s\] |
//! | 10, 11 | DP5(4) memory: next step \[s\], ln of the previous error norm |
//! | 12 | 1 if the angle-unwrapping reference below is set, else 0 |
//! | then | states, inputs, parameters, unwrapping reference (one per output) |
//! | last 2 | FNV-1a checksum of every word before, high and low 32 bits |
//!
//! The checksum catches a snapshot damaged in transit or storage; a snapshot made up
//! on purpose is checked value by value when it is restored.

use attitude::integrator::{Dopri5Memory, Method};
use attitude::model::ModelDescription;
use attitude::simulator::PlantSnapshot;

use attitude::format::Short;

/// First word of every snapshot ("ATS2" in ASCII).
pub const MAGIC: f64 = 0x4154_5332 as f64;
const HEADER: usize = 13;
const TRAILER: usize = 2;

/// Number of words a snapshot of a model with this description takes.
pub fn snapshot_len(d: &ModelDescription) -> usize {
    HEADER + d.states.len() + d.inputs.len() + d.parameters.len() + d.outputs.len() + TRAILER
}

fn split(v: u64) -> [f64; 2] {
    [(v >> 32) as f64, (v & 0xffff_ffff) as f64]
}

fn checksum(words: &[f64]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for w in words {
        for b in w.to_bits().to_le_bytes() {
            hash ^= u64::from(b);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    hash
}

/// Writes `s` into `out` (at least [`snapshot_len`] words); returns the words used.
pub fn encode(d: &ModelDescription, s: &PlantSnapshot, out: &mut [f64]) -> usize {
    let (method, setting) = match s.method {
        Method::Dopri5 { rtol } => (1.0, rtol),
        Method::Rk4 { max_step } => (2.0, max_step),
    };
    let [fp_hi, fp_lo] = split(d.fingerprint());
    let header = [
        MAGIC,
        fp_hi,
        fp_lo,
        d.states.len() as f64,
        d.inputs.len() as f64,
        d.parameters.len() as f64,
        d.outputs.len() as f64,
        s.time,
        method,
        setting,
        s.dopri5.next_step,
        s.dopri5.ln_previous_error,
        if s.angle_reference.is_some() { 1.0 } else { 0.0 },
    ];
    let zeros = vec![0.0; d.outputs.len()];
    let reference = s.angle_reference.as_deref().unwrap_or(&zeros);
    let mut n = 0;
    for part in [&header[..], &s.state, &s.inputs, &s.parameters, reference] {
        out[n..n + part.len()].copy_from_slice(part);
        n += part.len();
    }
    let [c_hi, c_lo] = split(checksum(&out[..n]));
    out[n] = c_hi;
    out[n + 1] = c_lo;
    n + TRAILER
}

/// Reads a snapshot for a plant of the model `d`, or says in a phrase (no period)
/// why it cannot be one.
pub fn decode(d: &ModelDescription, words: &[f64]) -> Result<PlantSnapshot, String> {
    let want = snapshot_len(d);
    if words.len() != want {
        return Err(format!(
            "a snapshot of {} has {want} words but this one has {}",
            d.name,
            words.len()
        ));
    }
    if words[0] != MAGIC {
        return Err("the words are not a plant snapshot (wrong first word)".into());
    }
    let body = &words[..want - TRAILER];
    let [c_hi, c_lo] = split(checksum(body));
    if words[want - 2] != c_hi || words[want - 1] != c_lo {
        return Err("the snapshot's checksum does not match its contents (it was damaged)".into());
    }
    let [fp_hi, fp_lo] = split(d.fingerprint());
    if words[1] != fp_hi || words[2] != fp_lo {
        return Err(format!(
            "the snapshot is of another model or another version of {}",
            d.name
        ));
    }
    let counts = [d.states.len(), d.inputs.len(), d.parameters.len(), d.outputs.len()];
    if words[3..7].iter().zip(counts).any(|(w, n)| *w != n as f64) {
        return Err(format!("the snapshot's variable counts are not those of {}", d.name));
    }
    let (kind, setting) = (words[8], words[9]);
    let method = if kind == 1.0 {
        Method::Dopri5 { rtol: setting }
    } else if kind == 2.0 {
        Method::Rk4 { max_step: setting }
    } else {
        return Err(format!(
            "the snapshot names integrator {} which does not exist",
            Short(kind)
        ));
    };
    let dopri5 = Dopri5Memory {
        next_step: words[10],
        ln_previous_error: words[11],
    };
    if !(dopri5.next_step.is_finite() && dopri5.next_step >= 0.0 && dopri5.ln_previous_error.is_finite()) {
        return Err("the snapshot's integrator memory is not finite".into());
    }
    let has_reference = if words[12] == 0.0 {
        false
    } else if words[12] == 1.0 {
        true
    } else {
        return Err("the snapshot's unwrapping flag is neither 0 nor 1".into());
    };
    let mut at = HEADER;
    let mut take = |n: usize| {
        let part = words[at..at + n].to_vec();
        at += n;
        part
    };
    let state = take(counts[0]);
    let inputs = take(counts[1]);
    let parameters = take(counts[2]);
    let reference = take(counts[3]);
    if let Some(v) = body[HEADER..].iter().find(|v| !v.is_finite()) {
        return Err(format!(
            "the snapshot holds the value {} which is not finite",
            Short(*v)
        ));
    }
    Ok(PlantSnapshot {
        model: d.name.to_string(),
        time: words[7],
        state,
        inputs,
        parameters,
        method,
        dopri5,
        angle_reference: has_reference.then_some(reference),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use attitude::models::CATALOG;

    #[test]
    fn every_catalog_model_round_trips_and_damage_is_caught() {
        for entry in CATALOG {
            let d = entry.description;
            let mut plant = (entry.create)().unwrap();
            let mut y = vec![0.0; d.states.len() + d.outputs.len()];
            plant.step(0.01).unwrap();
            plant.all_outputs(&mut y);
            let s = plant.snapshot();
            let mut words = vec![0.0; snapshot_len(d)];
            assert_eq!(encode(d, &s, &mut words), words.len());
            assert_eq!(decode(d, &words).unwrap(), s, "{}", d.name);
            for i in 0..words.len() {
                let mut damaged = words.clone();
                damaged[i] = f64::from_bits(damaged[i].to_bits() ^ 1);
                assert!(
                    decode(d, &damaged).is_err(),
                    "{}: a flipped bit in word {i} was not caught",
                    d.name
                );
            }
            assert!(decode(d, &words[1..]).is_err());
        }
    }
}
