//! What every refusal must be: one line, short, with its numbers printed short.

use attitude::format::Short;

/// The numbers written in `text`: maximal runs of digits with their sign, decimal
/// point and exponent, as they appear.
fn numbers(text: &str) -> Vec<&str> {
    let bytes = text.as_bytes();
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts =
            bytes[i].is_ascii_digit() || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (bytes[i - 1].is_ascii_alphabetic() || bytes[i - 1] == b'_');
        if !starts || after_word {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        while i < bytes.len() {
            let c = bytes[i];
            let exponent_sign = (c == b'-' || c == b'+') && matches!(bytes[i - 1], b'e' | b'E');
            let exponent =
                (c == b'e' || c == b'E') && bytes.get(i + 1).is_some_and(|n| n.is_ascii_digit() || *n == b'-');
            if c.is_ascii_digit() || c == b'.' || exponent || exponent_sign {
                i += 1;
            } else {
                break;
            }
        }
        // A full stop that ends the sentence is not the number's.
        let token = text[start..i].trim_end_matches('.');
        // Words that run on into letters (a unit such as "kg", "2nd") are not numbers.
        if !bytes.get(i).is_some_and(u8::is_ascii_alphabetic) {
            found.push(token);
        }
    }
    found
}

/// Asserts that `message` is one line of reasonable length whose every number is
/// printed as `attitude::format::Short` prints it (no 300-digit expansions, no
/// `7.500000e3`).
pub fn assert_sentence(context: &str, message: &str) {
    assert!(
        !message.trim().is_empty() && !message.contains('\n'),
        "{context}: not one line: {message:?}"
    );
    assert!(message.len() < 400, "{context}: too long: {message}");
    for token in numbers(message) {
        if let Ok(v) = token.parse::<f64>() {
            let integer = !token.contains(['.', 'e', 'E']) && token.trim_start_matches('-').len() <= 12;
            // Short rounds a long expansion to ten significant digits, `{:.9e}`.
            let rounded = token
                .split_once('e')
                .is_some_and(|(m, _)| m.split_once('.').is_some_and(|(_, f)| f.len() == 9));
            assert!(
                integer || rounded || Short(v).to_string() == token,
                "{context}: {token} is not printed short in: {message}"
            );
        }
    }
}
