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
