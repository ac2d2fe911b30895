//! Errors of the language layer: out-of-grammar input, grounding failures, bad grammar files.

use std::fmt;
use std::path::PathBuf;

/// What the parser expected where it failed: descriptions from the grammar files, in the order
/// the grammar tried them. Displays as "a, b, or c".
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Expected(pub Vec<String>);

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.as_slice() {
            [] => write!(f, "nothing more"),
            [one] => write!(f, "{one}"),
            [a, b] => write!(f, "{a} or {b}"),
            [init @ .., last] => write!(f, "{}, or {last}", init.join(", ")),
        }
    }
}

fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref()
        .map(|w| format!(" (did you mean \"{w}\"?)"))
        .unwrap_or_default()
}

/// The candidate closest to `word` by edit distance, if it is close enough to be a typo (one
/// edit in words of up to four letters, two in longer ones, none past forty); ties go to the
/// first in `candidates`' order. Never the word without its first letters: "unconnected" is
/// not a typo of "connected", nor "nonstop" of "stop".
pub(crate) fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let n = word.chars().count();
    if n > 40 {
        return None;
    }
    let limit = if n <= 4 { 1 } else { 2 };
    // Two edits in a short word keep its first letter ("drill" is not a typo of "chill"), and
    // are never most of the word meant ("grand" is not a typo of "gan").
    let first = |c: &str| word.chars().next() == c.chars().next();
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        // (No fewer edits than the lengths differ: most words are skipped unmeasured.)
        if c.chars().count().abs_diff(n) > limit {
            continue;
        }
        let d = strsim::levenshtein(word, c);
        let plausible = d < 2 || (c.chars().count() > 3 && (n >= 7 || first(c)));
        if d > 0 && d <= limit && plausible && !word.ends_with(c) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// Why an utterance was not understood. Columns are 1-based character columns of the input.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LanguageError {
    /// Nothing but whitespace and punctuation.
    #[error("empty sentence: expected {expected}")]
    Empty {
        /// What a sentence may start with.
        expected: Expected,
    },
    /// A character that is neither part of a word nor punctuation.
    #[error("invalid character {ch:?} at column {column}")]
    InvalidCharacter {
        /// The character.
        ch: char,
        /// Its column.
        column: usize,
    },
    /// More words than the parser takes.
    #[error("sentence too long: {words} words, at most {limit} are understood")]
    TooLong {
        /// Words in the input (at least).
        words: usize,
        /// The limit.
        limit: usize,
    },
    /// A word the lexicon does not have.
    #[error("unknown word \"{word}\" at column {column}: expected {expected}{}", did_you_mean(.suggestion))]
    UnknownWord {
        /// The word as written.
        word: String,
        /// Its column.
        column: usize,
        /// What the grammar allows there.
        expected: Expected,
        /// The nearest known word, if one is close (a typo).
        suggestion: Option<String>,
    },
    /// A known word where the grammar does not allow it.
    #[error("unexpected word \"{word}\" at column {column}: expected {expected}")]
    UnexpectedWord {
        /// The word as written.
        word: String,
        /// Its column.
        column: usize,
        /// What the grammar allows there.
        expected: Expected,
    },
    /// The sentence stops before it is complete.
    #[error("incomplete sentence after \"{after}\": expected {expected}")]
    Incomplete {
        /// The input as written (trimmed).
        after: String,
        /// What the grammar allows next.
        expected: Expected,
    },
    /// A noun phrase that names no region or object of this world.
    #[error("\"{phrase}\" at column {column} is not a region or object this world knows{}", match suggestion {
        Some(_) => did_you_mean(suggestion),
        None => format!(" (it knows {known})"),
    })]
    NotInWorld {
        /// The noun phrase as written.
        phrase: String,
        /// Its column.
        column: usize,
        /// The nearest region or object name of the world, if one is close (a typo).
        suggestion: Option<String>,
        /// The world's regions and objects, listed where no name is close.
        known: String,
    },
    /// An order the robot cannot carry out at all ("take a picture", "open the hatch"): it
    /// moves between modules and answers questions.
    #[error(
        "\"{phrase}\" at column {column} is not something i can do: i can go to, visit, patrol or avoid modules, stay in one, and answer questions (say \"help\")"
    )]
    CannotDo {
        /// The phrase as written.
        phrase: String,
        /// Its column.
        column: usize,
    },
    /// A region where an object is needed, a list where one region is needed, and the like.
    #[error("\"{phrase}\" at column {column}: expected {expected}")]
    WrongKind {
        /// The phrase as written.
        phrase: String,
        /// Its column.
        column: usize,
        /// What was needed, e.g. "a region".
        expected: String,
    },
    /// A conditional order the robot cannot follow: it senses only where it is, so it follows
    /// "if you are in A then go to B" and "when you get to A, stay there", and nothing else.
    #[error("i can follow only conditions on where i am with an order to go somewhere (\"if you are in A then go to B\"), not \"{condition}\" (column {column}): give the order itself{}", suggestion.as_ref().map(|s| format!(" (did you mean \"{s}\"?)")).unwrap_or_default())]
    Conditional {
        /// The condition as written ("if you are in kibo").
        condition: String,
        /// Its column.
        column: usize,
        /// The order without its condition, where it is understood on its own.
        suggestion: Option<String>,
    },
    /// "yes it isn't", "no it is".
    #[error("\"{phrase}\" contradicts itself: answer yes or no (did you mean \"yes\", \"no\" or \"i don't know\"?)")]
    Contradiction {
        /// The answer as written.
        phrase: String,
    },
}

/// A grammar directory that could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{}: {reason}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct GrammarError {
    /// The file (or directory).
    pub path: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// What went wrong.
    pub reason: String,
}

/// No phrase the grammar can produce says the symbol (it names something the world lacks, or
/// the templates do not cover it).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot say {what}: {reason}")]
pub struct GenerationError {
    /// The symbol, in words for a log.
    pub what: String,
    /// Why.
    pub reason: String,
}

/// A name that refers to no region of the world (see [`region_id`](crate::language::region_id)).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no region \"{name}\" in this world ({reason}); known names: {known}")]
pub struct RegionNameError {
    /// The name as given (trimmed).
    pub name: String,
    /// Why the grammar did not take it for one region.
    pub reason: LanguageError,
    /// Every region id of the world with its first few names, e.g. `kibo (kibo, jem, …);
    /// harmony (…)`.
    pub known: String,
}
