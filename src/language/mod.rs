//! Module `language` (see ARCHITECTURE.md).
//!
//! Structured English in and out. [`parse`](fn@parse) turns an utterance into a constituency
//! [`ParseTree`] with the phrase rules and lexicon of `grammar/` ([`Grammar`]); grounding maps
//! the tree to exactly one [`Symbol`] of the [`World`]; [`understand`]
//! does both. Generation ([`generate`](fn@generate), [`generate_question`]) inverts grounding: it fills the
//! templates of `grammar/generation.toml` and keeps the first phrase that understands back to the
//! intended symbol.

mod error;
mod generate;
mod grammar;
mod ground;
mod parse;
mod tokens;

pub use error::{Expected, GenerationError, GrammarError, LanguageError, RegionNameError};
pub use generate::{
    Sentence, describe_location, generate, generate_question, generate_statement, say, try_generate_question,
};
pub use grammar::Grammar;
pub use ground::{Command, QueryKind, Social, Symbol, Target};
pub use parse::{ParseTree, Word, parse, parse_all};
pub use tokens::{MAX_WORDS, Span, Token, tokenize};

pub(crate) use grammar::is_stop_builtin;

use crate::world::World;

/// Parse and ground an utterance: the first parse (in rule order) that grounds; if none does,
/// the first parse's grounding error.
pub fn understand(grammar: &Grammar, world: &World, input: &str) -> Result<Symbol, LanguageError> {
    let vocab = parse::Vocabulary::new(grammar, world);
    understand_with(grammar, &vocab, world, input)
}

/// Understands a line that may hold several sentences ("go to kibo. go to columbus.", "go to
/// kibo; then go to columbus"), and orders about several regions ("avoid A and B": one avoid
/// each): split after `.`, `;`, `!` or `?` followed by a space (a leading "then" or "and
/// then" of a part dropped), each part as one sentence, if every part is understood;
/// otherwise the line as one sentence (names with inner periods, "u.s. lab", stay whole), and
/// its error if it is not understood either (its columns are the line's).
pub fn understand_all(grammar: &Grammar, world: &World, input: &str) -> Result<Vec<Symbol>, LanguageError> {
    let vocab = parse::Vocabulary::new(grammar, world);
    // Sentences the person marked are kept apart where each is understood on its own; a
    // line whose parts are not (a name with inner periods, "u.s. lab") is one sentence.
    let parts = sentences(input);
    if parts.len() > 1 {
        let mut all = Vec::new();
        for p in &parts {
            match understand_all_with(grammar, &vocab, world, p) {
                Ok(syms) => all.extend(syms),
                Err(_) => return understand_all_with(grammar, &vocab, world, input),
            }
        }
        return Ok(all);
    }
    understand_all_with(grammar, &vocab, world, input)
}

/// A reading of a line that is not understood as typed: the line without a few words that
/// block it ("you go to destiny and after that to unity": without "you", "after" and "that"),
/// for the robot to propose and the person to confirm. See [`guess`].
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    /// What the line means without the words left out.
    pub symbols: Vec<Symbol>,
    /// The words left out, as typed, in order.
    pub unused: Vec<String>,
    /// The line without them.
    pub reading: String,
}

/// Most words a guess leaves out, and most readings it tries.
const GUESS_DROPS: usize = 3;
const GUESS_TRIES: usize = 600;
/// Lines longer than this get no guess.
const GUESS_MAX_WORDS: usize = 16;

/// Word classes whose one-word phrases a guess never leaves out: leaving out "no", "avoid" or
/// "always" would change what the line says, and names are what it is about.
const KEPT_CLASSES: &[&str] = &[
    "no",
    "yes",
    "unsure",
    "avoid",
    "avoiding",
    "always",
    "unavoid",
    "permit",
    "stop",
    "forget",
    "cond",
    "allowedadj",
];
/// Classes none of whose words a guess leaves out ("not", "n't", "never", "no hatch").
const KEPT_WORDS: &[&str] = &["neg", "never", "nohatch"];

/// For a line [`understand_all`] refuses: the reading with the fewest words left out (at most
/// three, never a name, a negation or an order's polarity: see `KEPT_CLASSES`) that is
/// understood, if any. Readings are tried fewest words first, then leftmost; at most
/// `GUESS_TRIES` of them, so a guess costs at most a few tens of milliseconds. None for a line
/// that is understood, or that names what the world lacks ("go to zvezda", "go to tranquilty":
/// that error names the world's regions, or the one meant).
pub fn guess(grammar: &Grammar, world: &World, input: &str) -> Option<Guess> {
    let vocab = parse::Vocabulary::new(grammar, world);
    match understand_all_with(grammar, &vocab, world, input) {
        Ok(_) | Err(LanguageError::NotInWorld { .. }) => return None,
        Err(_) => {}
    }
    let tokens = tokenize(input).ok()?;
    if tokens.len() < 2 || tokens.len() > GUESS_MAX_WORDS {
        return None;
    }
    let kept = |t: &Token| {
        vocab.is_name_word(&t.text)
            || KEPT_CLASSES.iter().any(|c| vocab.in_class(c, &t.text))
            || KEPT_WORDS.iter().any(|c| vocab.in_any_phrase(c, &t.text))
    };
    // A word as typed (tokens are lowercased).
    let typed = |i: usize| {
        input
            .get(tokens[i].span.start..tokens[i].span.end)
            .unwrap_or(&tokens[i].text)
    };
    let droppable: Vec<usize> = (0..tokens.len()).filter(|&i| !kept(&tokens[i])).collect();
    let mut tries = 0;
    for k in 1..=GUESS_DROPS.min(droppable.len()) {
        for drop in combinations(droppable.len(), k) {
            let left_out: Vec<usize> = drop.iter().map(|&d| droppable[d]).collect();
            if left_out.len() == tokens.len() {
                continue;
            }
            tries += 1;
            if tries > GUESS_TRIES {
                return None;
            }
            let reading: Vec<&str> = (0..tokens.len()).filter(|i| !left_out.contains(i)).map(typed).collect();
            let reading = reading.join(" ");
            if let Ok(symbols) = understand_all_with(grammar, &vocab, world, &reading) {
                let unused = left_out.iter().map(|&i| typed(i).to_string()).collect();
                return Some(Guess {
                    symbols,
                    unused,
                    reading,
                });
            }
        }
    }
    None
}

/// The `k`-element subsets of `0..n`, in lexicographic order.
fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut cur: Vec<usize> = (0..k).collect();
    if k == 0 || k > n {
        return out;
    }
    loop {
        out.push(cur.clone());
        // The rightmost index that can still move right.
        let Some(i) = (0..k).rev().find(|&i| cur[i] < n - k + i) else {
            return out;
        };
        cur[i] += 1;
        for j in i + 1..k {
            cur[j] = cur[j - 1] + 1;
        }
    }
}

/// One sentence's symbols: one, or one per region of an order about several ("avoid A and
/// B").
fn understand_all_with(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
) -> Result<Vec<Symbol>, LanguageError> {
    let trees = parse::parse_with(grammar, vocab, input)?;
    first_grounded(&trees, |t| ground::ground_all(world, vocab, input, t)).unwrap_or(Err(LanguageError::Empty {
        expected: Expected::default(),
    }))
}

/// The sentences of a line (see [`understand_all`]).
fn sentences(input: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut cur = String::new();
    let mut chars = input.chars().peekable();
    while let Some(c) = chars.next() {
        cur.push(c);
        if matches!(c, '.' | ';' | '!' | '?') && chars.peek().is_some_and(|n| n.is_whitespace()) {
            parts.push(std::mem::take(&mut cur));
        }
    }
    parts.push(cur);
    parts
        .into_iter()
        .map(|p| {
            let p = p.trim();
            let lower = p.to_lowercase();
            let rest = ["and then ", "then ", "and "]
                .iter()
                .find_map(|w| if lower.starts_with(w) { p.get(w.len()..) } else { None })
                .unwrap_or(p);
            rest.trim().to_string()
        })
        .filter(|p| !p.trim_matches(|c: char| c.is_ascii_punctuation()).is_empty())
        .collect()
}

pub(crate) fn understand_with(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
) -> Result<Symbol, LanguageError> {
    let trees = parse::parse_with(grammar, vocab, input)?;
    first_grounded(&trees, |t| ground::ground(world, vocab, input, t)).unwrap_or(Err(LanguageError::Empty {
        expected: Expected::default(),
    }))
}

/// The first parse that grounds (parses are in rule order), or the first parse's grounding
/// error; `None` without parses.
fn first_grounded<T>(
    trees: &[ParseTree],
    ground: impl Fn(&ParseTree) -> Result<T, LanguageError>,
) -> Option<Result<T, LanguageError>> {
    let mut first_err = None;
    for t in trees {
        match ground(t) {
            Ok(x) => return Some(Ok(x)),
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    first_err.map(Err)
}

/// The id of the region of `world` that `name` refers to, as a command would understand it: a
/// noun phrase of the grammar's `NP` rule ("jem", "node 2", "the lab", "the kibo capsule") over
/// the lexicon and the world's own names, or the world file's region id itself. The error says
/// why, and lists every name of every region of the world.
pub fn region_id(grammar: &Grammar, world: &World, name: &str) -> Result<String, Box<RegionNameError>> {
    let name = name.trim();
    if world.region(name).is_some() {
        return Ok(name.to_string());
    }
    let vocab = parse::Vocabulary::new(grammar, world);
    let reason = match grammar.rule_index("NP") {
        None => LanguageError::WrongKind {
            phrase: name.to_string(),
            column: 1,
            expected: "a region (the grammar has no NP rule)".to_string(),
        },
        Some(np) => match parse::parse_rule_with(grammar, &vocab, name, np) {
            Err(e) => e,
            Ok(trees) => match first_grounded(&trees, |t| ground::ground_region(world, &vocab, name, t)) {
                Some(Ok(id)) => return Ok(id),
                Some(Err(e)) => e,
                None => LanguageError::Empty {
                    expected: Expected(vec!["a region".to_string()]),
                },
            },
        },
    };
    let known = world
        .regions()
        .iter()
        .map(|r| {
            let mut names = vec![r.id.clone()];
            for p in vocab.region_phrases(&r.id) {
                if !names.contains(&p) {
                    names.push(p);
                }
            }
            format!("{} ({})", r.id, names.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ");
    Err(Box::new(RegionNameError {
        name: name.to_string(),
        reason,
        known,
    }))
}
