//! A set of state-machine states named in a sentence ("A, B or C"), for the refusal
//! messages of both standards' legality tables.

use std::fmt::Display;

/// The states of `all` whose bit (`bit(state)`) is in `mask`, as "A, B or C" (or
/// "no state").
pub fn describe<S: Copy + Display>(all: &[S], bit: impl Fn(S) -> u32, mask: u32) -> String {
    let names: Vec<String> = all
        .iter()
        .filter(|s| mask & bit(**s) != 0)
        .map(|s| s.to_string())
        .collect();
    match names.len() {
        0 => "no state".to_string(),
        1 => names[0].clone(),
        n => format!("{} or {}", names[..n - 1].join(", "), names[n - 1]),
    }
}
