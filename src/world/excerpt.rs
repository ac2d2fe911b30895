//! Short, printable quotes of user text for error messages.

/// The most characters of a token an error message quotes.
pub const MAX_EXCERPT_CHARS: usize = 40;

/// The most characters of another parser's message (e.g. serde_json's, which may quote the
/// input) or of a peer's reply that an error message quotes ([`shortened`]).
pub const MAX_QUOTED_CHARS: usize = 200;

/// `text` as an error message may quote it: at most [`MAX_EXCERPT_CHARS`] characters (then
/// `…`), control characters escaped (`\u{1b}`, `\n`, `\t`), so that a hostile file can neither
/// flood stderr with a megabyte token nor send escape sequences to the terminal.
pub fn excerpt(text: &str) -> String {
    shortened(text, MAX_EXCERPT_CHARS)
}

/// Like [`excerpt`], at most `max_chars` characters (then `…`): for a library's message that
/// quotes the input (e.g. serde_json's "unknown variant `…`"). The limit counts the escaped
/// text, so a run of control characters (each up to six characters escaped, `\u{7f}`) is no
/// longer than a run of letters.
pub fn shortened(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    let mut len = 0;
    let mut one = String::new();
    for c in text.chars() {
        one.clear();
        push_printable(&mut one, c);
        len += one.chars().count();
        if len > max_chars {
            out.push('…');
            break;
        }
        out.push_str(&one);
    }
    out
}

/// `text` with its control characters escaped (`\u{1b}`, `\n`, `\t`), whatever its length.
pub fn printable(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    text.chars().for_each(|c| push_printable(&mut out, c));
    out
}

/// Pushes `c`, escaped if it is a control character.
pub(crate) fn push_printable(out: &mut String, c: char) {
    if c.is_control() {
        out.extend(c.escape_default());
    } else {
        out.push(c);
    }
}

#[cfg(test)]
mod tests {
    use super::excerpt;

    #[test]
    fn excerpts_are_short_and_printable() {
        let cases = [
            ("x", "x"),
            ("a\u{1b}[31mb", "a\\u{1b}[31mb"),
            ("tab\there", "tab\\there"),
            ("é", "é"),
        ];
        for (input, want) in cases {
            assert_eq!(excerpt(input), want, "{input:?}");
        }
        let long = "y".repeat(1_000_000);
        assert_eq!(excerpt(&long), format!("{}…", "y".repeat(40)));
        assert_eq!(excerpt(&"z".repeat(40)), "z".repeat(40));
        // The limit counts what is printed: DEL escapes to six characters (fuzzing, `reply`).
        let dels = excerpt(&"\u{7f}".repeat(1000));
        assert_eq!(dels, format!("{}…", "\\u{7f}".repeat(6)));
        assert!(super::shortened(&"\u{7f}".repeat(1000), 200).chars().count() <= 201);
    }
}
