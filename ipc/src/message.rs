//! Error sentences for fixed-size message fields: the one place where a phrase
//! becomes a sentence.
//!
//! The plant table, like the model core, writes phrases: lowercase, without a final
//! period, so that one can continue another after a colon ("plant 3 of the batch:
//! the step ... was undone: ..."). Writing a phrase into a message field makes it a
//! sentence, once: its first letter capitalised and exactly one period at the end.
//! It is formatted into a scratch buffer four times the field's size, then fitted: if
//! it is too long it is cut at the last word boundary before the limit and marked
//! `[cut]`, so it never ends mid-number. Nothing here allocates; numbers in phrases
//! are printed with the core's [`attitude::format::Short`], which does (a refusal's
//! path only: a request that succeeds writes no sentence).

use core::fmt::{self, Write};

use attitude::format::Short;

use crate::payload::MESSAGE_LEN;

/// A text from elsewhere (the model core's error messages) with every long number in
/// it printed short: a run of number characters longer than 24 bytes that parses as
/// an f64 is printed as [`Short`].
pub struct Relay<'a>(pub &'a str);

impl fmt::Display for Relay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = self.0;
        let bytes = text.as_bytes();
        let is_number_byte = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'-' | b'+');
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i].is_ascii_digit() || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
                let start = i;
                i += 1;
                while i < bytes.len() && is_number_byte(bytes[i]) {
                    i += 1;
                }
                let token = &text[start..i];
                match token.parse::<f64>() {
                    Ok(v) if token.len() > 24 => write!(f, "{}", Short(v))?,
                    _ => f.write_str(token)?,
                }
            } else {
                let start = i;
                while i < bytes.len() && !bytes[i].is_ascii_digit() && bytes[i] != b'-' {
                    i += 1;
                }
                if i == start {
                    i += 1;
                }
                f.write_str(&text[start..i])?;
            }
        }
        Ok(())
    }
}

/// Text from elsewhere (a name a client sent, a prefix given on a command line) in a
/// sentence: in double quotes, with quotes, backslashes and every character that is
/// not printable (a newline, ESC, a direction override) escaped as Rust writes them
/// (`\n`, `\u{1b}`), so that nothing a client sends reaches a log line raw.
/// Allocation-free.
pub struct Quoted<'a>(pub &'a str);

impl fmt::Display for Quoted<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "\"{}\"", self.0.escape_debug())
    }
}

/// As [`Quoted`], with the middle of a text longer than `.1` characters left out
/// (`"attitude_aaaa...zzzz_" (80 bytes)`), so that a long name cannot push what a
/// sentence says to do past the end of its field.
pub struct Elided<'a>(pub &'a str, pub usize);

impl fmt::Display for Elided<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Elided(text, keep) = *self;
        let n = text.chars().count();
        if n <= keep {
            return Quoted(text).fmt(f);
        }
        let head: usize = text.chars().take(keep / 2).map(char::len_utf8).sum();
        let tail: usize = text.chars().rev().take(keep - keep / 2).map(char::len_utf8).sum();
        write!(
            f,
            "\"{}...{}\" ({} bytes)",
            text[..head].escape_debug(),
            text[text.len() - tail..].escape_debug(),
            text.len()
        )
    }
}

/// `n thing` or `n things`.
pub struct Count(pub usize, pub &'static str);

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Count(n, noun) = *self;
        if n == 1 {
            write!(f, "1 {noun}")
        } else {
            write!(f, "{n} {noun}s")
        }
    }
}

/// Marks a message that was cut to fit its field.
pub const CUT_MARK: &str = " [cut]";

/// Scratch space for formatting: a message longer than this is cut here first.
const SCRATCH: usize = 4 * MESSAGE_LEN;

struct Scratch {
    bytes: [u8; SCRATCH],
    len: usize,
    overflowed: bool,
    /// Write control characters as escapes (a sentence is one line, whatever a
    /// phrase holds; every client text in it is [`Quoted`] already).
    escape_controls: bool,
}

impl Scratch {
    fn push(&mut self, c: char) {
        let mut tmp = [0u8; 4];
        let encoded = c.encode_utf8(&mut tmp).as_bytes();
        if self.len + encoded.len() > SCRATCH {
            self.overflowed = true;
            return;
        }
        self.bytes[self.len..self.len + encoded.len()].copy_from_slice(encoded);
        self.len += encoded.len();
    }
}

impl Write for Scratch {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for c in s.chars() {
            if self.escape_controls && c.is_control() {
                c.escape_default().for_each(|e| self.push(e));
            } else {
                self.push(c);
            }
        }
        Ok(())
    }
}

/// Writes the phrase `args` into `field` as one sentence: its first letter made
/// upper case (an ASCII letter; a phrase starting with a name such as `J_xx` or a
/// digit stays as it is), trailing periods and spaces trimmed and one period put at
/// the end; a text too long for the field is cut at a word boundary and marked
/// [`CUT_MARK`]. Returns whether it was cut.
pub fn write_sentence(field: &mut [u8; MESSAGE_LEN], args: fmt::Arguments<'_>) -> bool {
    write_text(field, args, true)
}

/// Writes `args` into `field` as it is (a Describe line), cut at a character boundary
/// if it does not fit. Returns whether it was cut.
pub fn write_line(field: &mut [u8; MESSAGE_LEN], args: fmt::Arguments<'_>) -> bool {
    write_text(field, args, false)
}

fn write_text(field: &mut [u8; MESSAGE_LEN], args: fmt::Arguments<'_>, sentence: bool) -> bool {
    let mut s = Scratch {
        bytes: [0; SCRATCH],
        len: 0,
        overflowed: false,
        escape_controls: sentence,
    };
    let _ = s.write_fmt(args);
    if sentence {
        capitalise_first(&mut s.bytes[..s.len]);
    }
    // The scratch holds whole characters only (and capitalising changes one ASCII
    // byte), so it is valid UTF-8.
    let text = core::str::from_utf8(&s.bytes[..s.len]).unwrap_or("");
    let text = if sentence {
        text.trim_end_matches(['.', ' '])
    } else {
        text
    };
    let end = if sentence { "." } else { "" };
    field.fill(0);
    if !s.overflowed && text.len() + end.len() <= MESSAGE_LEN {
        field[..text.len()].copy_from_slice(text.as_bytes());
        field[text.len()..text.len() + end.len()].copy_from_slice(end.as_bytes());
        return false;
    }
    let room = MESSAGE_LEN - CUT_MARK.len() - end.len();
    let mut cut = floor_char_boundary(text, room);
    if sentence {
        // Back up to a word boundary so no number or name is cut in half.
        if let Some(space) = text[..cut].rfind(' ') {
            cut = space;
        }
    }
    let kept = text[..cut].trim_end_matches([',', ';', ':', '.', ' ']);
    let mut at = 0;
    for part in [kept, CUT_MARK, end] {
        field[at..at + part.len()].copy_from_slice(part.as_bytes());
        at += part.len();
    }
    true
}

/// Upper-cases the first byte of a phrase if it is an ASCII lowercase letter that
/// starts a plain word (letters only): "the step" becomes "The step", while a
/// variable name such as `omega_x` or `q1` is left as it is.
fn capitalise_first(text: &mut [u8]) {
    let is_word_byte = |b: &u8| b.is_ascii_alphanumeric() || *b == b'_';
    let word_end = text.iter().position(|b| !is_word_byte(b)).unwrap_or(text.len());
    let plain_word = text[..word_end].iter().all(u8::is_ascii_alphabetic);
    if plain_word && let Some(first) = text.first_mut() {
        first.make_ascii_uppercase();
    }
}

fn floor_char_boundary(text: &str, index: usize) -> usize {
    if index >= text.len() {
        return text.len();
    }
    (0..=index).rev().find(|i| text.is_char_boundary(*i)).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::message_str;

    fn sentence(args: fmt::Arguments<'_>) -> (String, bool) {
        let mut field = [0u8; MESSAGE_LEN];
        let cut = write_sentence(&mut field, args);
        (message_str(&field).to_string(), cut)
    }

    #[test]
    fn long_numbers_in_a_relayed_text_are_printed_short() {
        let long = format!("the quaternion ({}, 0, -{}) is bad", 1e-300, 2.5e-301);
        assert_eq!(Relay(&long).to_string(), "the quaternion (1e-300, 0, -2.5e-301) is bad");
        assert_eq!(
            Relay("x-1 at t = 0.25 s, 12 steps").to_string(),
            "x-1 at t = 0.25 s, 12 steps"
        );
    }

    #[test]
    fn a_phrase_becomes_a_sentence_once_and_names_keep_their_case() {
        let s = |args| sentence(args).0;
        assert_eq!(s(format_args!("the step was undone")), "The step was undone.");
        assert_eq!(
            s(format_args!("plant 3 of the batch: the step was undone.")),
            "Plant 3 of the batch: the step was undone."
        );
        assert_eq!(s(format_args!("it, then")), "It, then.");
        assert_eq!(s(format_args!("omega_x is not finite")), "omega_x is not finite.");
        assert_eq!(s(format_args!("q1 is not finite")), "q1 is not finite.");
        assert_eq!(
            s(format_args!("RigidSpacecraft takes 3 inputs")),
            "RigidSpacecraft takes 3 inputs."
        );
        assert_eq!(s(format_args!("\"x\" is not a name")), "\"x\" is not a name.");
        let mut field = [0u8; MESSAGE_LEN];
        write_line(&mut field, format_args!("omega_x\trad/s"));
        assert_eq!(message_str(&field), "omega_x\trad/s");
    }

    #[test]
    fn a_message_is_one_sentence_even_when_cut() {
        assert_eq!(
            sentence(format_args!("It failed: the value is wrong.")),
            ("It failed: the value is wrong.".into(), false)
        );
        assert_eq!(sentence(format_args!("It failed: {}..", "x")).0, "It failed: x.");
        let long = format!(
            "Values {}",
            (0..200)
                .map(|i| format!("{}", 1.0 / (i as f64 + 3.0)))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let (m, cut) = sentence(format_args!("{long}"));
        assert!(cut && m.len() <= MESSAGE_LEN && m.ends_with(" [cut]."), "{m}");
        // The last number before the mark is whole.
        let last = m.trim_end_matches(" [cut].").rsplit(' ').next().unwrap();
        assert!(long.split(' ').any(|w| w == last), "{last} was cut mid-number");
        let (m, _) = sentence(format_args!("{}", "é".repeat(300)));
        assert!(m.len() <= MESSAGE_LEN && m.ends_with('.'));
    }

    #[test]
    fn client_text_is_quoted_and_no_control_character_reaches_a_sentence() {
        let name = "Rigid\nSpacecraft\u{1b}[31m\"";
        let (m, _) = sentence(format_args!("there is no model named {} in the catalog", Quoted(name)));
        assert_eq!(
            m,
            "There is no model named \"Rigid\\nSpacecraft\\u{1b}[31m\\\"\" in the catalog."
        );
        assert!(!m.chars().any(char::is_control), "{m:?}");
        // Even a phrase that forgot to quote cannot break the line.
        let (m, _) = sentence(format_args!("a\nb\u{1b}c\td"));
        assert!(!m.chars().any(char::is_control), "{m:?}");
        let long = "x".repeat(100);
        assert_eq!(Elided(&long, 8).to_string(), "\"xxxx...xxxx\" (100 bytes)");
        assert_eq!(Elided("short", 8).to_string(), "\"short\"");
    }

    #[test]
    fn counts_agree() {
        assert_eq!(Count(1, "plant").to_string(), "1 plant");
        assert_eq!(Count(2, "plant").to_string(), "2 plants");
        assert_eq!(Count(0, "input").to_string(), "0 inputs");
    }
}
