//! Splitting an utterance into lowercase words with their character columns (nom 8).

use nom::{
    IResult, Parser,
    bytes::complete::{take_while, take_while1},
};

use super::error::LanguageError;

/// At most this many words are parsed; longer input is [`LanguageError::TooLong`].
pub const MAX_WORDS: usize = 40;

/// Where a word or phrase is in the original utterance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Span {
    /// Byte offset of the first character.
    pub start: usize,
    /// Byte offset one past the last character.
    pub end: usize,
    /// 1-based character column of the first character.
    pub column: usize,
}

/// One word of an utterance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Token {
    /// Lowercased text (curly apostrophes made straight).
    pub text: String,
    /// Where it is in the utterance.
    pub span: Span,
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '\'' || c == '\u{2019}'
}

/// Punctuation, symbols, emoji and their joiners separate words; only control characters
/// (and the replacement character) are refused. `&` is a word of its own ("and").
fn is_separator(c: char) -> bool {
    c.is_whitespace() || !(c.is_alphanumeric() || c.is_control() || c == '&' || c == '\u{fffd}')
}

fn separators(i: &str) -> IResult<&str, &str> {
    take_while(is_separator).parse(i)
}

/// A word starts with a letter or digit; inner apostrophes belong to it.
fn word(i: &str) -> IResult<&str, &str> {
    let (rest, first) = take_while1(char::is_alphanumeric).parse(i)?;
    let (rest, more) = take_while(is_word_char).parse(rest)?;
    Ok((rest, &i[..first.len() + more.len()]))
}

/// Words of "not" typed without their last "t" ("Jus' sit tight, don' move"): split as the
/// words with it are. Only these: "goin'" or "sittin'" end the same way.
const CLIPPED_NOT: &[&str] = &[
    "don'", "won'", "can'", "didn'", "doesn'", "isn'", "aren'", "wasn'", "weren'", "couldn'", "wouldn'", "shouldn'",
    "haven'", "hasn'", "ain'",
];

/// Whether a word is the number of a clock or of a timeline's step, an optional `z` (Zulu
/// time) after it ("14", "30", "02z").
pub(crate) fn is_time_number(word: &str) -> bool {
    let digits = word.strip_suffix('z').unwrap_or(word);
    !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit())
}

/// Split `input` into words. Splits a trailing "n't" off ("isn't" → "is", "n't"), and a
/// trailing "'s" ("it's" → "it", "'s"). Errors on a
/// character that is neither part of a word nor punctuation, and on more than [`MAX_WORDS`]
/// words.
pub fn tokenize(input: &str) -> Result<Vec<Token>, LanguageError> {
    let mut tokens = Vec::new();
    let mut rest = input;
    let mut column = 1;
    loop {
        let before = rest;
        if let Ok((r, sep)) = separators(rest) {
            column += sep.chars().count();
            rest = r;
        }
        if rest.is_empty() {
            return Ok(tokens);
        }
        let start = input.len() - rest.len();
        // A word (or "&") past the last one understood.
        if tokens.len() >= MAX_WORDS && rest.starts_with(|c: char| c == '&' || c.is_alphanumeric()) {
            let words = tokens.len() + input[start..].split_whitespace().count();
            return Err(LanguageError::TooLong {
                words,
                limit: MAX_WORDS,
            });
        }
        // "kibo & harmony", "destiny && harmony connected?": "&" (or "&&") is "and".
        if let Some(r) = rest.strip_prefix('&') {
            let r = r.strip_prefix('&').unwrap_or(r);
            let len = rest.len() - r.len();
            tokens.push(Token {
                text: "and".to_string(),
                span: Span {
                    start,
                    end: start + len,
                    column,
                },
            });
            column += len;
            rest = r;
            continue;
        }
        match word(rest) {
            Ok((r, w)) => {
                let text = w.to_lowercase().replace('\u{2019}', "'");
                let text = text.trim_end_matches('\'').to_string();
                let chars = w.chars().count();
                let cs: Vec<char> = w.chars().collect();
                // "isn't" → "is" "n't"; "laptop's", "it's" → "laptop" "'s", "it" "'s".
                let apostrophe = |c: char| matches!(c, '\'' | '\u{2019}');
                let suffix = if chars > 3
                    && matches!(cs[chars - 3], 'n' | 'N')
                    && apostrophe(cs[chars - 2])
                    && matches!(cs[chars - 1], 't' | 'T')
                {
                    Some((3, "n't"))
                } else if chars > 2 && apostrophe(cs[chars - 2]) && matches!(cs[chars - 1], 's' | 'S') {
                    Some((2, "'s"))
                } else if chars > 3
                    && apostrophe(cs[chars - 1])
                    && !apostrophe(cs[chars - 2])
                    && CLIPPED_NOT.contains(&format!("{text}'").as_str())
                {
                    // "don' move": "don't" with its "t" left off.
                    Some((2, "n't"))
                } else {
                    None
                };
                match suffix {
                    Some((k, suffix)) => {
                        let stem_chars = chars - k;
                        let stem_bytes: usize = cs[..stem_chars].iter().map(|c| c.len_utf8()).sum();
                        let stem = w[..stem_bytes].to_lowercase();
                        tokens.push(Token {
                            text: stem,
                            span: Span {
                                start,
                                end: start + stem_bytes,
                                column,
                            },
                        });
                        tokens.push(Token {
                            text: suffix.to_string(),
                            span: Span {
                                start: start + stem_bytes,
                                end: start + w.len(),
                                column: column + stem_chars,
                            },
                        });
                    }
                    None => tokens.push(Token {
                        text,
                        span: Span {
                            start,
                            end: start + w.len(),
                            column,
                        },
                    }),
                }
                column += chars;
                rest = r;
            }
            Err(_) => {
                let ch = rest.chars().next().unwrap_or('\u{fffd}');
                return Err(LanguageError::InvalidCharacter { ch, column });
            }
        }
        if rest.len() == before.len() {
            // No progress is impossible (a separator or a word was consumed), but never loop.
            return Ok(tokens);
        }
    }
}

/// Split a lexicon phrase into words the way [`tokenize`] splits input (errors become no words).
pub fn phrase_words(phrase: &str) -> Vec<String> {
    // A split-off suffix on its own ("'s", as tokenize splits "it's"), also inside a phrase
    // ("'s been stowed in").
    let suffix = |w: &str| {
        w.strip_prefix('\'')
            .is_some_and(|r| !r.is_empty() && r.chars().all(char::is_alphanumeric))
    };
    let mut out = Vec::new();
    for w in phrase.split_whitespace() {
        if suffix(w) {
            out.push(w.to_lowercase());
        } else {
            match tokenize(w) {
                Ok(ts) => out.extend(ts.into_iter().map(|t| t.text)),
                Err(_) => return Vec::new(),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<(String, usize)> {
        tokenize(s)
            .unwrap()
            .into_iter()
            .map(|t| (t.text, t.span.column))
            .collect()
    }

    #[test]
    fn columns_are_characters_and_nt_splits() {
        assert_eq!(
            words("No, it isn't."),
            [("no".into(), 1), ("it".into(), 5), ("is".into(), 8), ("n't".into(), 10)]
        );
        assert_eq!(words("é kibo"), [("é".into(), 1), ("kibo".into(), 3)]);
        assert_eq!(words("u.s. lab"), [("u".into(), 1), ("s".into(), 3), ("lab".into(), 6)]);
        assert_eq!(
            words("'kibo' node_2"),
            [("kibo".into(), 2), ("node".into(), 8), ("2".into(), 13)]
        );
        assert!(words("").is_empty());
        // A "not" typed without its "t" splits as with it; a dropped "g" stays one word.
        assert_eq!(
            words("don' move"),
            [("do".into(), 1), ("n't".into(), 3), ("move".into(), 6)]
        );
        assert_eq!(words("goin' on"), [("goin".into(), 1), ("on".into(), 7)]);
    }

    #[test]
    fn bad_characters_and_long_input() {
        assert_eq!(
            tokenize("go \u{7}"),
            Err(LanguageError::InvalidCharacter { ch: '\u{7}', column: 4 })
        );
        // Symbols and emoji separate words; "&" is "and".
        assert_eq!(words("ya 👍 $5"), [("ya".into(), 1), ("5".into(), 7)]);
        assert_eq!(
            words("kibo && node 2"),
            [
                ("kibo".into(), 1),
                ("and".into(), 6),
                ("node".into(), 9),
                ("2".into(), 14)
            ]
        );
        assert!(matches!(
            tokenize(&"a ".repeat(MAX_WORDS + 1)),
            Err(LanguageError::TooLong { .. })
        ));
        assert_eq!(tokenize(&"a ".repeat(MAX_WORDS)).unwrap().len(), MAX_WORDS);
    }
}
