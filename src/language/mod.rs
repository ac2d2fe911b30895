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
mod skeleton;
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
    let input = &stated(&vocab, input);
    understand_shown(grammar, &vocab, world, input).map_err(|e| cannot_do(&vocab, input, e))
}

/// "So I was told that Kibo is connected to Harmony? Please remember that.": a line with a
/// sentence that asks the robot to keep what it says (class `record`) states its facts, and its
/// question marks are a rising voice, not questions: the line with them read as full stops
/// (the columns stay). Every entry point ([`understand_all`], [`read`], [`guess`],
/// [`answer_first`]) reads the line so, and with a name said with an "s" for "'s" before
/// where it is ([`unclipped`]).
fn stated<'a>(vocab: &parse::Vocabulary, input: &'a str) -> std::borrow::Cow<'a, str> {
    let input = unclipped(vocab, input);
    let parts = raw_sentences(&input);
    match input.contains('?') && parts.len() > 1 && parts.iter().any(|p| said_as(vocab, "record", p)) {
        true => input.replace('?', ".").into(),
        false => input,
    }
}

/// Words after a name with an "s" for "'s" that say where it is or what it joins.
const WHERE_AFTER: &[&str] = &[
    "in",
    "at",
    "on",
    "inside",
    "over",
    "connected",
    "hooked",
    "linked",
    "joined",
    "attached",
];

/// "laptops in Columbus boyo", "kibos connected to harmony": a word the lexicon lacks that is a
/// one-word name and an "s", before a word of [`WHERE_AFTER`], is the name ("'s" is "is", which
/// these readings do without); the "s" is blanked out, so that the line keeps its columns.
fn unclipped<'a>(vocab: &parse::Vocabulary, input: &'a str) -> std::borrow::Cow<'a, str> {
    let Ok(tokens) = tokenize(input) else {
        return input.into();
    };
    let clipped: Vec<&Token> = tokens
        .windows(2)
        .filter(|w| {
            let (t, next) = (&w[0], &w[1]);
            WHERE_AFTER.contains(&next.text.as_str())
                && !vocab.is_known(&t.text)
                && t.text.strip_suffix('s').is_some_and(|stem| {
                    vocab.name_at(&[stem]).is_some_and(|(n, _)| n == 1) && input[..t.span.end].ends_with(['s', 'S'])
                })
        })
        .map(|w| &w[0])
        .collect();
    if clipped.is_empty() {
        return input.into();
    }
    let mut out = input.to_string();
    for t in clipped {
        out.replace_range(t.span.end - 1..t.span.end, " ");
    }
    out.into()
}

/// What a line says, read as the dialogue reads it: understood ([`understand_all`]); else,
/// while the robot waits for a yes or no (`answering`), by the answer it starts with
/// ([`answer_first`]); else proposed without some of its words ([`guess`]); else refused. The
/// line is parsed whole once.
#[derive(Debug, Clone, PartialEq)]
pub enum Reading {
    /// Understood as typed.
    Understood(Vec<Symbol>),
    /// A reply that starts with its answer.
    Answered(Answered),
    /// Understood only as the guess, for the person to confirm.
    Guessed(Guess),
    /// Not understood: why, with a suggestion.
    Refused(LanguageError),
}

/// See [`Reading`].
pub fn read(grammar: &Grammar, world: &World, input: &str, answering: bool) -> Reading {
    let vocab = parse::Vocabulary::new(grammar, world);
    let input = &stated(&vocab, input);
    let e = match understand_shown(grammar, &vocab, world, input) {
        Ok(syms) => return Reading::Understood(syms),
        Err(e) => cannot_do(&vocab, input, e),
    };
    if answering && let Some(a) = answer_refused(grammar, &vocab, world, input) {
        return Reading::Answered(a);
    }
    match guess_refused(grammar, &vocab, world, input, &e) {
        Some(g) => Reading::Guessed(g),
        None => Reading::Refused(e),
    }
}

/// A timeline's stamp before a line ("T+00:05 Step 1:", "14:30 GMT -", "Step 2 (T+01:10):",
/// "Config update 10:02Z:"): labels (class `label`), step numbers and times, with at least one
/// time (`hh:mm`, or `T+` or `T-` and a number), and a line after them. The stamp as typed
/// (without its last marks) and the line with the stamp blanked out, so that the rest keeps
/// the line's columns. The stamp says when the line was written for, not a condition: the
/// dialogue acts on the rest and says that it left the stamp out.
fn stamped(vocab: &parse::Vocabulary, input: &str) -> Option<(String, String)> {
    let tokens = tokenize(input).ok()?;
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let between = |i: usize| {
        input
            .get(tokens[i].span.end..tokens[i + 1].span.start)
            .unwrap_or_default()
    };
    let digits = tokens::is_time_number;
    let (mut i, mut timed) = (0, false);
    while i + 1 < tokens.len() {
        let w = words[i];
        let clock = digits(w) && digits(words[i + 1]) && between(i).trim() == ":";
        let mission = w == "t" && digits(words[i + 1]) && matches!(between(i).trim(), "+" | "-");
        if clock || mission {
            timed = true;
            i += 2;
        } else if digits(w) || ["gmt", "utc", "z", "met", "hrs"].contains(&w) {
            i += 1;
        } else {
            let n = vocab.longest_phrase("label", &words[i..]);
            if n == 0 || i + n >= tokens.len() {
                break;
            }
            i += n;
        }
    }
    if !timed || i == 0 || i >= tokens.len() {
        return None;
    }
    let start = tokens[i].span.start;
    let stamp =
        input[..start].trim_end_matches(|c: char| c.is_whitespace() || matches!(c, ':' | '-' | '/' | ',' | '.' | '|'));
    let stamp = stamp.trim_start();
    let blank: String = input[..start].chars().map(|_| ' ').collect();
    Some((stamp.to_string(), format!("{blank}{}", &input[start..])))
}

/// Whether token `i` ends its part: the line ends after it, or a comma, a period, "!", "?"
/// or ";" follows it.
fn ends_part(input: &str, tokens: &[Token], i: usize) -> bool {
    marked_after_by(input, tokens, i, |c| [',', '.', '!', '?', ';'].contains(&c))
}

/// A line not understood that asks for what the robot cannot do at all (a phrase of class
/// `unable`: "take a picture", "open the hatch") says so, where the error is about its
/// words (a name the world lacks keeps its own error: "grab an image in the pmm").
fn cannot_do(vocab: &parse::Vocabulary, input: &str, e: LanguageError) -> LanguageError {
    if matches!(e, LanguageError::NotInWorld { .. }) {
        return e;
    }
    let Ok(tokens) = tokenize(input) else { return e };
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    // "open the Lukendeckel", "please shut it": a verb of what the robot cannot do, where an
    // order's verb stands (first, or after "please", "and", "you", …).
    // ("chuck us the laptop would ya, bring it back to the dock": or first after a comma.)
    let ordered = |i: usize| i == 0 || ORDER_BEFORE.contains(&words[i - 1]) || marked_after(input, &tokens, i - 1);
    // "grab me a picture", "capture imagery of the cupola": a thing the robot cannot make,
    // after a verb that would make it.
    let maker = |i: usize| {
        (i.saturating_sub(3)..i).find(|&j| vocab.in_class("unabletake", words[j]) && !by_person(&words, j, 2))
    };
    // ("Unity is not connected with the Cupola. Fix that in your map.": keeping a fact is no
    // repair.)
    let mut recorded = phrase_mask(vocab, &words, &["record"]);
    // ("…, you can go in Harmony again, open for business!": a region said open, in words of
    // several, is no hatch opened; "open the hatch" is.)
    let mut i = 0;
    while i < words.len() {
        match vocab.longest_phrase("allowedadj", &words[i..]) {
            n @ 2.. => {
                recorded[i..i + n].iter_mut().for_each(|r| *r = true);
                i += n;
            }
            _ => i += 1,
        }
    }
    for i in (0..words.len()).filter(|&i| !recorded[i]) {
        // Where the phrase starts, and where it ends.
        let (from, n) = match vocab.longest_phrase("unable", &words[i..]) {
            0 => match (ordered(i), vocab.longest_phrase("unableverb", &words[i..])) {
                // "snap me a picture": the verb with what it would make. (A verb with nothing
                // after it in its part opens nothing: "Kibo to open, then Harmony for the
                // mid-palate" is a tasting's order.)
                (true, n) if n > 0 && !ends_part(input, &tokens, i + n - 1) => (i + n..words.len().min(i + n + 3))
                    .find_map(|j| match vocab.longest_phrase("unablething", &words[j..]) {
                        0 => None,
                        t => Some((i, j + t - i)),
                    })
                    .unwrap_or((i, n)),
                _ => match (maker(i), vocab.longest_phrase("unablething", &words[i..])) {
                    (Some(j), n) if n > 0 => (j, i + n - j),
                    _ => (i, 0),
                },
            },
            n => (i, n),
        };
        // "Columbus. Now. Move it!": a phrase that urges, said alone, carries nothing.
        let urged = match vocab.longest_phrase("urge", &words[i..]) {
            0 => false,
            u => marked_after(input, &tokens, i + u - 1),
        };
        // "can you bring me the laptop to kibo?": an order to carry a thing ("bring me to the
        // cupola" goes there).
        let (from, n) = match (n, vocab.longest_phrase("carry", &words[i..])) {
            // (A sentence the grammar reads says so itself: "fetch the laptop" … "did you mean
            // go to the laptop?")
            (0, c)
                if c > 0
                    && !urged
                    && ordered(i)
                    && !matches!(e, LanguageError::WrongKind { .. })
                    && !words.get(i + c).is_some_and(|w| vocab.in_class("to", w)) =>
            {
                let near = i + c..words.len().min(i + c + 3);
                // ("MOVE IT TO THE CUPOLA, NOW!!!": "move it" with no thing named is hurry.)
                let named_object = (0..words.len()).any(|j| vocab.longest_phrase("object", &words[j..]) > 0);
                let thing = near
                    .clone()
                    .find(|&j| vocab.longest_phrase("object", &words[j..]) > 0)
                    // "bring it", "take that to kibo"; not "take that same little tour", nor
                    // "take it back to your dock" (go there).
                    .or_else(|| {
                        near.clone().find(|&j| {
                            (words[j] == "it" && words[i] != "take" && (words[i] != "move" || named_object))
                                || (["that", "this"].contains(&words[j])
                                    && words.get(j + 1).is_none_or(|w| CARRIED_TO.contains(w)))
                        })
                    });
                match thing {
                    Some(j) => (i, j + vocab.longest_phrase("object", &words[j..]).max(1) - i),
                    None => (from, 0),
                }
            }
            _ => (from, n),
        };
        // "so i can film it": what the person does, not an order.
        if n > 0 && !by_person(&words, from, 2) {
            let (i, span) = (from, tokens[from].span.start..tokens[from + n - 1].span.end);
            return LanguageError::CannotDo {
                phrase: input.get(span).unwrap_or_default().to_string(),
                column: tokens[i].span.column,
            };
        }
    }
    e
}

/// Words after "that" or "this" that make it the thing carried ("bring that over to me").
const CARRIED_TO: &[&str] = &["to", "here", "there", "over", "back", "from", "for", "me", "us"];

/// Words after which a verb stands where an order's verb does ("please open", "and close").
const ORDER_BEFORE: &[&str] = &[
    "please", "pls", "plz", "kindly", "and", "then", "to", "you", "u", "yuh", "also", "now", "just", "astrobee",
    "robot", "bitte",
];

/// [`understand_line`] for a line whose error is shown or judged (the entry points, not a
/// guess's readings): a line after a timeline's stamp ([`stamped`]) that is not understood has
/// the error of the line without the stamp, where there is one: the stamp is not what is
/// wrong.
fn understand_shown(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
) -> Result<Vec<Symbol>, LanguageError> {
    understand_line(grammar, vocab, world, input).map_err(|e| {
        match stamped(vocab, input).map(|(_, rest)| understand_line(grammar, vocab, world, &rest)) {
            Some(Err(rest)) => rest,
            _ => e,
        }
    })
}

/// [`understand_all`] with a vocabulary already built.
fn understand_line(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
) -> Result<Vec<Symbol>, LanguageError> {
    let symbols = understand_sentences(grammar, vocab, world, input)?;
    Ok(way_comes_first(vocab, input, first_comes_first(vocab, input, symbols)))
}

/// "go to Kibo and go via Harmony", "Take yourself to Kibo, and do go via Harmony": a visit of
/// two regions, the second said right after a word of "via" (and "the"), goes that way to the
/// first; not where the first is said after a word of "via" too.
fn way_comes_first(vocab: &parse::Vocabulary, input: &str, symbols: Vec<Symbol>) -> Vec<Symbol> {
    let two_visited = |s: &Symbol| matches!(s, Symbol::Command(Command::Visit(goals)) if matches!(goals.as_slice(), [Target::Region(_), Target::Region(_)]));
    if !symbols.iter().any(two_visited) {
        return symbols;
    }
    let words = words_of(input);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    let named = names_said(vocab, &words);
    // (Not a word of "via" said after a name: "Harmony through, Destiny go please".)
    let mut after_name = vec![false; words.len() + 1];
    for &(i, n, _) in &named {
        after_name[i + n] = true;
    }
    let via = phrase_mask(vocab, &words, &["via"]);
    let via_at = |k: usize| via[k] && !after_name[(0..=k).rev().take_while(|&j| via[j]).last().unwrap_or(k)];
    // Whether the name of `region` is said right after a word of "via".
    let by_way = |region: &str| {
        named.iter().any(|&(i, _, id)| {
            id == region && (i >= 1 && via_at(i - 1) || i >= 2 && via_at(i - 2) && words[i - 1] == "the")
        })
    };
    symbols
        .into_iter()
        .map(|s| match s {
            Symbol::Command(Command::Visit(goals))
                if matches!(goals.as_slice(), [Target::Region(a), Target::Region(b)] if by_way(b) && !by_way(a)) =>
            {
                Symbol::Command(Command::Visit(goals.into_iter().rev().collect()))
            }
            s => s,
        })
        .collect()
}

/// The regions a line says come first ("… but go to unity first": a name right before
/// "first").
fn said_first<'v>(vocab: &'v parse::Vocabulary, input: &str) -> Vec<&'v str> {
    // (Read for every line understood and every reading guessed: most say no "first".)
    if !input.to_lowercase().contains("first") {
        return Vec::new();
    }
    let words = words_of(input);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    (0..words.len())
        .filter_map(|i| {
            let (n, id) = vocab.name_at(&words[i..])?;
            (words.get(i + n) == Some(&"first")).then_some(id)
        })
        .collect()
}

/// "go to the cupola but go to unity first", "go to the cupola, unity first": a visit goes
/// first to the one region the line says comes first; the others keep their order.
fn first_comes_first(vocab: &parse::Vocabulary, input: &str, symbols: Vec<Symbol>) -> Vec<Symbol> {
    let [first] = said_first(vocab, input)[..] else {
        return symbols;
    };
    symbols
        .into_iter()
        .map(|s| match s {
            Symbol::Command(Command::Visit(mut goals)) => {
                if let Some(k) = goals.iter().position(|g| matches!(g, Target::Region(r) if r == first)) {
                    let g = goals.remove(k);
                    goals.insert(0, g);
                }
                Symbol::Command(Command::Visit(goals))
            }
            s => s,
        })
        .collect()
}

/// [`understand_line`] before a region said to come first is put first.
fn understand_sentences(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
) -> Result<Vec<Symbol>, LanguageError> {
    // Sentences the person marked are kept apart where each is understood on its own; a
    // line whose parts are not (a name with inner periods, "u.s. lab") is one sentence.
    let mut parts = sentence_parts(input);
    // "Go to Columbus. Now.", "Destiny is open. Log it.": a sentence that only urges or asks
    // for a read-back (class `urge`) adds nothing to the others.
    let urges = |p: &str| said_as(vocab, "urge", p);
    if parts.len() > 1 && parts.iter().any(|(p, _)| !urges(p)) {
        parts.retain(|(p, _)| !urges(p));
        if let [(only, _)] = parts.as_slice() {
            return understand_all_with(grammar, vocab, world, only);
        }
    }
    if parts.len() > 1 {
        let mut all: Vec<Symbol> = Vec::new();
        // Whether each symbol's sentence starts with "then" (an order for after the last one).
        let mut after: Vec<bool> = Vec::new();
        let mut k = 0;
        while k < parts.len() {
            let (p, then) = &parts[k];
            k += 1;
            let mut read = understand_all_with(grammar, vocab, world, p);
            // "r u in destiny? if so go cupola": the question and the order after it are one
            // conditional order ("if you are in destiny then go cupola").
            if let (Ok([Symbol::Query(QueryKind::AreYouIn(x))]), Some((next, _))) = (read.as_deref(), parts.get(k))
                && let Some((rest, taken)) = after_if_so(vocab, next, parts.get(k + 1).map(|(p, _)| p.as_str()))
                && let Ok(syms) = understand_all_with(grammar, vocab, world, &format!("if you are in {x} then {rest}"))
            {
                read = Ok(syms);
                k += taken;
            }
            match read {
                // "help?? what cmds u take": the same twice in a row is said once.
                // "Columbus and Harmony are connected. Confirmed.": a yes after a statement
                // confirms it; it answers nothing.
                Ok(syms)
                    if syms == [Symbol::Answer(true)]
                        && all
                            .last()
                            .is_some_and(|s| matches!(s, Symbol::Declare(_) | Symbol::DeclareAll(_))) => {}
                // "For the next trip please don't enter Tranquility. Only this time ok?": a yes
                // asked after an order asks the person back; it answers nothing.
                Ok(syms)
                    if syms == [Symbol::Answer(true)]
                        && p.trim_end().ends_with('?')
                        && all.last().is_some_and(|s| matches!(s, Symbol::Command(_))) => {}
                Ok(syms) => {
                    for s in syms {
                        // "X is out of scope permanently. Don't enter it.": an avoid of a
                        // region kept out for good is said once, for good.
                        let standing = |r: &str| {
                            all.iter()
                                .any(|a| matches!(a, Symbol::Command(Command::AvoidAlways(x)) if x == r))
                        };
                        match &s {
                            Symbol::Command(Command::Avoid(r)) if standing(r) => continue,
                            Symbol::Command(Command::AvoidAlways(r))
                                if all.last() == Some(&Symbol::Command(Command::Avoid(r.clone()))) =>
                            {
                                all.pop();
                                after.pop();
                            }
                            _ => {}
                        }
                        if all.last() != Some(&s) {
                            all.push(s);
                            after.push(*then);
                        }
                    }
                }
                // The line as one sentence; if that fails too, a name the world lacks in a
                // part is the line's error ("fly to the airlock!! i wanna see the
                // spacesuits"), else the whole line's.
                Err(e) => {
                    return understand_all_with(grammar, vocab, world, input).map_err(|whole| match e {
                        LanguageError::NotInWorld { .. } => e,
                        _ => whole,
                    });
                }
            }
        }
        // "no... actually wait, yes, it is": answers that differ say neither.
        let mut answers = all.iter().filter(|s| matches!(s, Symbol::Answer(_) | Symbol::Unsure));
        if let Some(first) = answers.next()
            && answers.any(|a| a != first)
        {
            return Err(LanguageError::Contradiction {
                phrase: input.trim().to_string(),
            });
        }
        avoids_before_their_command(&mut all, &after);
        return Ok(all);
    }
    understand_all_with(grammar, vocab, world, input)
}

/// The words of `sentence` after a leading phrase of class `ifso` ("if so", "if yes"), if it
/// starts with one, or of the sentence after it (`then`) where it is one alone ("if so. go
/// to harmony"); with how many sentences that takes.
fn after_if_so(vocab: &parse::Vocabulary, sentence: &str, then: Option<&str>) -> Option<(String, usize)> {
    let words = words_of(sentence);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    let n = vocab.longest_phrase("ifso", &words);
    match (n, then) {
        (0, _) => None,
        (n, _) if n < words.len() => Some((words[n..].join(" "), 1)),
        (_, Some(then)) => Some((then.to_string(), 2)),
        _ => None,
    }
}

/// "Proceed to destiny. Do not enter harmony.": a one-shot avoid said in a later sentence of
/// the line than its command is for that command (as "go to destiny avoiding harmony" is), not
/// for the next one: each moves before the motion commands right before it. Not where its
/// sentence starts with "then" (`after`): "go to kibo; then avoid harmony" is for the next.
fn avoids_before_their_command(symbols: &mut [Symbol], after: &[bool]) {
    let moves = |s: &Symbol| {
        matches!(
            s,
            Symbol::Command(Command::GoTo(_) | Command::Visit(_) | Command::Patrol(_) | Command::Stay(_))
        )
    };
    for i in 0..symbols.len() {
        if matches!(symbols[i], Symbol::Command(Command::Avoid(_))) && !after.get(i).copied().unwrap_or(false) {
            let mut j = i;
            while j > 0 && moves(&symbols[j - 1]) {
                symbols.swap(j - 1, j);
                j -= 1;
            }
        }
    }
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
    /// Whether every word left out is in an aside: a whole part of the line (between commas,
    /// or from "because", "so", … on) that names nothing, orders and asks nothing, says no
    /// "not" and no when ("after", "until", a number; class `timing`), and asks for nothing the
    /// robot cannot do ("proceed to the laptop, best speed"; "stay in kibo, the crew is
    /// sleeping"). The dialogue acts on such a reading and says what it left out; it proposes
    /// any other.
    pub aside: bool,
    /// Whether the reading only asks the robot ("where is the laptop", "what is connected to
    /// harmony"), and the words left out neither stop, correct nor set a condition (word
    /// classes `stop`, `correction`, `cond`) nor order something about a place (a word of going,
    /// visiting, avoiding or staying with a name: "where are you? head on to kibo blah"): a
    /// question changes nothing, so the dialogue answers it at once and says
    /// which question it took the line as, instead of proposing it.
    pub question: bool,
    /// Whether the reading is one order to go somewhere (to a region, a visit of regions, a
    /// patrol, a stay, or from one region to another on a condition), said with nothing that
    /// could turn it around: the line names the regions the order goes to and no other place
    /// or object, in the order it goes (or the goal first, with a word of "via"; the place of
    /// a condition first), and has no word that negates (but a question tagged on at the end,
    /// "…, won't ya", and in a stay a verb of moving negated, "dont stir", "stir not"), stops
    /// (but a patrol's or a stay's "until i say stop"), corrects, sets a condition (but the
    /// words of an order's condition before its place: "if you're holed up in kibo, …") or a
    /// time (but "then", "first", "after that", and in a stay "for a while", "until further
    /// notice"), avoids, allows ("ye can gan back in …"), lifts, keeps something for good or
    /// only once, carries ("move it"), asks, or a typo of a name. Or one order that keeps a
    /// region out (for once or for good) or lets it in again, where the line names that region
    /// only and says nothing against it (see `takes_restriction`). The dialogue acts on it at
    /// once, saying which order it took the line as and how to take it back ("stop"; for an
    /// order on a condition "forget the conditions"; for an avoid "you may go to … again"),
    /// instead of proposing it.
    pub order: bool,
}

/// How the dialogue takes a [`Guess`] (see [`Guess::kind`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuessKind {
    /// Acted on, the asides it left out named ([`Guess::aside`]).
    Aside,
    /// A question, answered at once with the question it was taken as ([`Guess::question`]).
    Question,
    /// An order to go somewhere, acted on at once with the order it was taken as
    /// ([`Guess::order`]).
    Order,
    /// Proposed, done only on "yes".
    Proposal,
}

impl GuessKind {
    /// The kind as the utterance corpus writes it: "aside", "took" (a question answered at
    /// once), "went" (an order acted on at once) or "guess".
    pub fn name(self) -> &'static str {
        match self {
            GuessKind::Aside => "aside",
            GuessKind::Question => "took",
            GuessKind::Order => "went",
            GuessKind::Proposal => "guess",
        }
    }
}

impl Guess {
    /// How the dialogue takes the guess: an aside guess is acted on whatever it says, a
    /// question one answered, an order one acted on, any other proposed.
    pub fn kind(&self) -> GuessKind {
        match (self.aside, self.question, self.order) {
            (true, _, _) => GuessKind::Aside,
            (false, true, _) => GuessKind::Question,
            (false, false, true) => GuessKind::Order,
            (false, false, false) => GuessKind::Proposal,
        }
    }
}

/// Classes of the words that a [`Guess::question`] never leaves out: a line that also stops,
/// corrects or sets a condition is proposed, so that a yes or no decides what it meant.
const QUESTION_LEFT_OUT_NOT: &[&str] = &["stop", "correction", "cond"];
/// Classes of the words of an order that a [`Guess::question`] never leaves out with a name of
/// a place ("where are you? get over to kibo quick"); without one they are of the question
/// ("how do i get from unity to kibo, what's the route?").
const QUESTION_LEFT_OUT_ORDER: &[&str] = &[
    "goto", "enter", "visit", "patrol", "avoid", "stay", "home", "never", "always", "skgo", "carry",
];

/// Most words a guess leaves out, and most readings it tries.
const GUESS_DROPS: usize = 3;
const GUESS_TRIES: usize = 120;
/// Names of each region a [`RegionNameError`] lists.
const KNOWN_NAMES_SHOWN: usize = 4;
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
/// More classes whose one-word phrases a guess never leaves out ("not", "n't", "never",
/// "sundered").
const KEPT_WORDS: &[&str] = &["neg", "never", "nohatch", "skneg", "disjoint"];

/// Classes of a command's verb: a guess never leaves one out.
const VERB_CLASSES: &[&str] = &["goto", "enter", "visit", "patrol", "stay", "comeback", "carry"];

/// Words that turn what comes before them around: an answer they follow is not plain.
const NEGATIONS: &[&str] = &[
    "no", "not", "n't", "never", "none", "nothing", "nowhere", "neither", "nor",
];

/// The question word a word the lexicon lacks is a typo of: one letter short of one, with
/// its first letter ("hw", "wat"), or, if longer, one the lexicon reads as one ("wher").
fn question_word_typo(vocab: &parse::Vocabulary, w: &str) -> Option<String> {
    match w.chars().count() {
        0 | 1 => None,
        2 | 3 => QUESTION_WORDS
            .iter()
            .find(|q| q.len() == w.len() + 1 && q.chars().next() == w.chars().next() && strsim::levenshtein(q, w) == 1)
            .map(|q| q.to_string()),
        _ => vocab
            .nearest_class_word(w)
            .filter(|n| QUESTION_WORDS.contains(&n.as_str()) && strsim::levenshtein(n, w) == 1),
    }
}

/// Classes of the phrases that make an order standing or lift one: a guess never leaves one
/// out, and no aside has one.
const STANDING: &[&str] = &[
    "always",
    "never",
    "skstanding",
    "restriction",
    "sklift",
    "unavoid",
    "permit",
];

/// Classes of the phrases that say what kind of order a line gives (standing, one-shot,
/// repeated, lifted) or when: a closing of several phrases never has one
/// (`parse::Parser::match_class`), nor a sentence of closing words left out as an aside.
const ORDER_KINDS: &[&str] = &[
    "always",
    "never",
    "skstanding",
    "oneshot",
    "repeatedly",
    "sklift",
    "restriction",
    "timing",
];

/// Who else a sentence may tell of ("they walked the same loop for years").
const TELLERS: &[&str] = &["they", "he", "she", "they've", "they'd", "he'd", "she'd"];

/// Words that address the robot: a sentence with one tells it something.
const ADDRESSED: &[&str] = &["you", "your", "u", "ur", "ya", "ye", "yourself", "robot", "astrobee"];

/// Who a verb after these is for: the person ("so i can film it", "we'll open the hatch").
const PERSONS: &[&str] = &["i", "we", "i'll", "we'll", "i'm", "we're", "i'd", "we'd", "lemme"];

/// Question words: a guess that leaves one out must still be a question.
const QUESTION_WORDS: &[&str] = &["how", "where", "what", "which", "why", "who", "whats", "wheres"];

/// Verbs that, right after a question word, make a sentence a question whatever its mark
/// ("Where is it.").
const ASKING_VERBS: &[&str] = &[
    "is", "are", "was", "were", "'s", "do", "does", "did", "can", "could", "would", "will", "should",
];

/// Classes of the words that give an order its sense ("always", "avoid", "not"): a word the
/// lexicon lacks right before one may turn it around ("unset always avoid columbus").
const ORDER_WORDS: &[&str] = &[
    "always", "never", "neg", "avoid", "avoiding", "unavoid", "permit", "forget",
];

/// For a line [`understand_all`] refuses: the first of these readings that is understood, if
/// any:
/// 1. a name replaced by the one after a correction ("move to node 1, sorry, node 3");
/// 2. the line with the fewest words left out (at most three, lines of at most
///    `GUESS_MAX_WORDS` words; fewest first, then leftmost, at most `GUESS_TRIES` readings).
///    Never a name where it stands, a negation, an order's polarity (`KEPT_CLASSES`), a
///    command's verb, a capitalised unknown word after a name ("the JEM ELM-PS"), or an
///    unknown word right before an order word ("unset always avoid columbus");
/// 3. "go to" before a line that starts with a name ("node2 then lab then node1");
/// 4. the line without whole parts between commas, or from "because", "so", … on (at most
///    `GUESS_MAX_CLAUSES` parts; none with a polarity word, and a name left in).
///
/// A reading that leaves out a question word ("how", "where", …), or a part that starts with
/// one, must still be a question.
///
/// A word the lexicon lacks but that is one or two letters from one of the grammar's words
/// ("conected") is read as that word throughout. None for a line that is understood, or that
/// names what the world lacks ("go to zvezda", "go to tranquilty": that error names the
/// world's regions, or the one meant), or that asks for what the robot cannot do ("open the
/// hatch to node 1": that error says what it can do).
///
/// A line after a timeline's stamp ("T+00:05 Step 1: …", "14:30 GMT - …") is read without
/// the stamp; understood so, the reading is an aside (the stamp is left out).
pub fn guess(grammar: &Grammar, world: &World, input: &str) -> Option<Guess> {
    let vocab = parse::Vocabulary::new(grammar, world);
    let input = &stated(&vocab, input);
    let e = cannot_do(&vocab, input, understand_shown(grammar, &vocab, world, input).err()?);
    guess_refused(grammar, &vocab, world, input, &e)
}

/// [`guess`] for a line already refused with `error`: no guess visits another region first
/// where the line says which comes first ("visit kibo and harmony, harmony first").
fn guess_refused(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
    error: &LanguageError,
) -> Option<Guess> {
    let first = said_first(vocab, input);
    // A line that asks past words that are no place, or in a sentence that starts with a
    // question word and ends with "?", is proposed as no order: "The laptop. Elusive as
    // ever. Where might it be hiding?", "And the laptop... where has that dear thing been
    // laid down to age?" say nothing of going there.
    // ("The laptop. Where is it. Don't play dumb with me.": a question word and a verb that
    // asks start a question without its mark.)
    let wh_asked = raw_sentences(input).iter().any(|s| {
        let words = words_of(s);
        words.first().is_some_and(|w| QUESTION_WORDS.contains(&w.as_str()))
            && (s.trim_end().ends_with('?')
                || (words[0] != "why" && words.get(1).is_some_and(|w| ASKING_VERBS.contains(&w.as_str()))))
    });
    let placeless =
        wh_asked || (input.contains('?') && matches!(error, LanguageError::NotInWorld { suggestion: None, .. }));
    guess_any(grammar, vocab, world, input, error, &first)
        .filter(|g| !visits_another_first(&first, &g.symbols))
        .filter(|g| !placeless || !g.symbols.iter().all(|s| matches!(s, Symbol::Command(_))))
        // (A line that ends asking is proposed as no answer: "oye y donde tu estas?" is not
        // "yes".)
        .filter(|g| {
            !input.trim_end().ends_with('?')
                || !g
                    .symbols
                    .iter()
                    .all(|s| matches!(s, Symbol::Answer(_) | Symbol::Unsure))
        })
        // (An answer is said first in its part: "STOAP!! haud it right there!!" is no
        // "right".)
        .filter(|g| {
            !g.symbols.iter().all(|s| matches!(s, Symbol::Answer(_))) || answer_starts_part(vocab, input, &g.reading)
        })
        // ("always avoid kibo for the next trip only" is no standing order.)
        .filter(|g| !avoids_for_good(&g.symbols) || !said_once(vocab, &words_of(input)))
        .map(|g| {
            // (A way said last goes first, said as the robot would say it.)
            let symbols = way_comes_first(vocab, input, g.symbols.clone());
            let g = match symbols != g.symbols {
                true => Guess {
                    reading: symbols
                        .iter()
                        .map(|s| generate(grammar, world, s).unwrap_or_default())
                        .collect::<Vec<_>>()
                        .join(". "),
                    symbols,
                    ..g
                },
                false => g,
            };
            Guess {
                question: only_asks(vocab, input, &g),
                order: takes_order(vocab, input, &g),
                ..g
            }
        })
}

/// Whether the first word of `reading` starts a part of `input` (the line's start, or after a
/// comma or a sentence's mark), but for words the lexicon lacks and "is" before it ("Ben oui,
/// obviously", "Da, is connected.").
fn answer_starts_part(vocab: &parse::Vocabulary, input: &str, reading: &str) -> bool {
    let (Ok(tokens), Ok(read)) = (tokenize(input), tokenize(reading)) else {
        return false;
    };
    let Some(first) = read.first() else { return false };
    let Some(k) = tokens.iter().position(|t| t.text == first.text) else {
        return false;
    };
    let start = (0..k)
        .rev()
        .find(|&j| ends_part(input, &tokens, j))
        .map_or(0, |j| j + 1);
    tokens[start..k]
        .iter()
        .all(|t| !vocab.is_known(&t.text) || t.text == "is")
}

/// Whether a guess of `input` only asks the robot, leaving out (of its words left out, or of
/// the line's words its reading lacks: a skeleton's reading is made anew) no word that stops,
/// corrects or sets a condition, and no order with a name (see [`Guess::question`]).
fn only_asks(vocab: &parse::Vocabulary, input: &str, guess: &Guess) -> bool {
    if guess.symbols.is_empty() || !guess.symbols.iter().all(|s| matches!(s, Symbol::Query(_))) {
        return false;
    }
    let (Ok(said), Ok(read)) = (tokenize(input), tokenize(&guess.reading)) else {
        return false;
    };
    let mut kept: Vec<&str> = read.iter().map(|t| t.text.as_str()).collect();
    let words: Vec<&str> = said
        .iter()
        .map(|t| t.text.as_str())
        .filter(|w| match kept.iter().position(|k| k == w) {
            Some(i) => {
                kept.remove(i);
                false
            }
            None => true,
        })
        .collect();
    let any = |classes: &[&str]| phrase_mask(vocab, &words, classes).contains(&true);
    let orders_a_place = any(QUESTION_LEFT_OUT_ORDER) && any(&["region", "object"]);
    !(any(QUESTION_LEFT_OUT_NOT) || orders_a_place)
}

/// Classes of words a line never has for its guess to be taken as an order at once
/// ([`Guess::order`]): each could turn the order around or make it another kind of order.
const ORDER_TAKEN_NOT: &[&str] = &[
    "neg",
    "never",
    "skneg",
    "no",
    "nohatch",
    "disjoint",
    "always",
    "skstanding",
    "stop",
    "correction",
    "cond",
    "ifso",
    "avoid",
    "avoiding",
    "unavoid",
    "permit",
    "allowedadj",
    "forget",
    "oneshot",
    "offlimits",
    "restriction",
    "unable",
    "unableverb",
    "unsure",
    "wh",
    "what",
    "how",
    "cueask",
];

/// Verbs of moving that a stay taken at once may say are not to be done ("stay put there in
/// Destiny now and dont stir", "HOLD YOUR POSITION IN HARMONY! YOU DO NOT MOVE!").
const NOT_MOVING: &[&str] = &[
    "move", "stir", "budge", "leave", "go", "wander", "drift", "fly", "float", "moving", "fidget",
];

/// Words after a verb of carrying that make it carry ("move it to kibo"; "MOVE MOVE MOVE" goes).
const CARRIED: &[&str] = &["it", "that", "this", "them", "those", "these"];

/// Words of time a line never has for its guess to be taken as an order at once (of class
/// `timing`, but not those of a sequence: "first", "then", "next", "last"): "go to kibo
/// after harmony", "go to kibo or harmony", "go to kibo and columbus at the same time".
const ORDER_TIME_NOT: &[&str] = &[
    "after",
    "afterwards",
    "before",
    "unless",
    "except",
    "only",
    "instead",
    "later",
    "tomorrow",
    "tonight",
    "soon",
    "once",
    "twice",
    "times",
    "again",
    "hour",
    "hours",
    "minute",
    "minutes",
    "min",
    "mins",
    "seconds",
    "secs",
    "o'clock",
    "am",
    "pm",
    "noon",
    "midnight",
    "when",
    "whenever",
    "wait",
    "yet",
    "or",
    "rather",
    "otherwise",
    "meanwhile",
    "afternoon",
    "evening",
    "schedule",
    "scheduled",
    "hold",
    "leave",
    "same",
    "simultaneously",
    "while",
    "during",
];
/// Words of a patrol, in an order taken at once only where it patrols ("keep going to kibo").
const PATROL_WORDS: &[&str] = &["until", "till", "til", "keep", "repeatedly", "forever", "continuously"];

/// Whether a guess of `input` is taken as an order at once (see [`Guess::order`]).
fn takes_order(vocab: &parse::Vocabulary, input: &str, guess: &Guess) -> bool {
    takes_motion(vocab, input, guess) || takes_restriction(vocab, input, guess)
}

/// Classes of words a line never has for its guess of an avoid or a permission to be taken at
/// once ([`takes_restriction`]): each could make it another order, or none.
const RESTRICTION_TAKEN_NOT: &[&str] = &[
    "stop",
    "correction",
    "cond",
    "ifso",
    "forget",
    "unable",
    "unableverb",
    "unsure",
    "wh",
    "what",
    "how",
    "cueask",
    "skneg",
    "carry",
];

/// Words of [`ORDER_TIME_NOT`] an avoid or a permission says of itself, not how long it
/// lasts ("only this once", "you may go in again", "unless i say", "after that it's fine").
const RESTRICTION_TIME_SAID: &[&str] = &[
    "after",
    "afterwards",
    "unless",
    "except",
    "only",
    "later",
    "once",
    "twice",
    "times",
    "again",
    "wait",
    "yet",
    "otherwise",
    "hold",
    "leave",
    "same",
    "simultaneously",
];

/// Whether `word` says a time an avoid or a permission lasts or waits for, so that its guess
/// is not taken at once ([`takes_restriction`]): a word of [`ORDER_TIME_NOT`] but those of
/// [`RESTRICTION_TIME_SAID`], and "duration" ("for the duration of the EVA, avoid unity").
fn restriction_timed(word: &str) -> bool {
    word == "duration" || (ORDER_TIME_NOT.contains(&word) && !RESTRICTION_TIME_SAID.contains(&word))
}

/// Whether a guess of `input` that keeps one region out or lets it in again is taken at once
/// (see [`Guess::order`]): the line names that region and no other place or object, says no
/// question, nothing of [`RESTRICTION_TAKEN_NOT`], no time ([`restriction_timed`]), and no
/// digit outside a name or typo of a name ([`timed_or_misnamed`]); a one-shot avoid says it is for once and nothing standing, a standing one says it
/// is standing ("always", "never", "for good") and nothing of once, and neither a word that
/// allows; a permission says no word that negates, avoids, or keeps for good or once.
fn takes_restriction(vocab: &parse::Vocabulary, input: &str, guess: &Guess) -> bool {
    let (region, kind) = match guess.symbols.as_slice() {
        [Symbol::Command(c @ (Command::Avoid(r) | Command::AvoidAlways(r) | Command::Allow(r)))] => (r, c),
        _ => return false,
    };
    let Ok(tokens) = tokenize(input) else { return false };
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    if !only_tags_asked(input) {
        return false;
    }
    let named = names_said(vocab, &words);
    if named
        .iter()
        .any(|&(i, _, id)| id != region || vocab.longest_phrase("object", &words[i..]) > 0)
    {
        return false;
    }
    let any = |classes: &[&str]| phrase_mask(vocab, &words, classes).contains(&true);
    let negates = words.iter().any(|w| negates(w) || *w == "dinnae");
    let standing = any(&["always", "skstanding", "never"]);
    let once = said_once(vocab, &words);
    let allows = any(&["permit", "allowedadj", "unavoid", "restriction"]);
    let fits = match kind {
        Command::Avoid(_) => once && !standing && !allows,
        Command::AvoidAlways(_) => standing && !once && !allows,
        _ => !negates && !standing && !once && !any(&["avoid", "avoiding", "offlimits"]),
    };
    fits && !any(RESTRICTION_TAKEN_NOT)
        && !words.iter().any(|w| restriction_timed(w))
        && !timed_or_misnamed(vocab, &words, &named)
}

/// Whether a word that negates ("not", "n't", "never", "dont", "nae" …).
fn negates(word: &str) -> bool {
    NEGATIONS.contains(&word) || word.ends_with("n't") || ["dont", "nae", "nah", "nuh"].contains(&word)
}

/// Whether a word of `words` outside the names `named` (see [`names_said`]) has a digit ("go
/// node 3 pls, crew needs you there at 1400" says a time) or is a typo of a name: an order
/// read so is proposed, not taken at once.
fn timed_or_misnamed(vocab: &parse::Vocabulary, words: &[&str], named: &[(usize, usize, &str)]) -> bool {
    let mut in_name = vec![false; words.len()];
    for &(i, n, _) in named {
        in_name[i..i + n].iter_mut().for_each(|b| *b = true);
    }
    (0..words.len())
        .any(|i| (!in_name[i] && words[i].chars().any(|c| c.is_ascii_digit())) || misnamed(vocab, words[i]).is_some())
}

/// Whether every sentence of `input` that ends asking ends with a short tag of one to three
/// words after a comma (or is one) and asks nothing itself ("…, you hear?", "alright butt?",
/// "Capisce?"), not a question ("could you maybe not go through destiny?", "is that clear?",
/// "Isn't that considerate, class?").
fn only_tags_asked(input: &str) -> bool {
    let asks = |words: &[String]| {
        words
            .first()
            .is_some_and(|w| QUESTION_WORDS.contains(&w.as_str()) || ASKING_VERBS.contains(&w.as_str()))
    };
    let mut start = 0;
    for (i, c) in input.char_indices() {
        if matches!(c, ';' | '.' | '!' | '?') {
            let sentence = &input[start..i];
            let tag = words_of(sentence.rsplit(',').next().unwrap_or_default());
            if c == '?' && (tag.len() > 3 || asks(&tag) || asks(&words_of(sentence))) {
                return false;
            }
            start = i + c.len_utf8();
        }
    }
    true
}

/// [`takes_order`] for an order that moves the robot.
fn takes_motion(vocab: &parse::Vocabulary, input: &str, guess: &Guess) -> bool {
    let regions = |targets: &[Target]| -> Option<Vec<String>> {
        targets
            .iter()
            .map(|t| match t {
                Target::Region(r) => Some(r.clone()),
                _ => None,
            })
            .collect()
    };
    // One order to go somewhere, to regions only, none twice (but a patrol's).
    let stay = matches!(guess.symbols.as_slice(), [Symbol::Command(Command::Stay(_))]);
    let conditional = matches!(guess.symbols.as_slice(), [Symbol::Command(Command::Whenever { .. })]);
    let (goals, patrol) = match guess.symbols.as_slice() {
        [Symbol::Command(Command::GoTo(Target::Region(r)))] | [Symbol::Command(Command::Stay(r))] => {
            (vec![r.clone()], false)
        }
        [Symbol::Command(Command::Whenever { trigger, target })] => (vec![trigger.clone(), target.clone()], false),
        [Symbol::Command(Command::Visit(ts))] => match regions(ts) {
            Some(rs) => (rs, false),
            None => return false,
        },
        [Symbol::Command(Command::Patrol(ts))] => match regions(ts) {
            Some(rs) => (rs, true),
            None => return false,
        },
        _ => return false,
    };
    let distinct = |rs: &[String]| rs.iter().enumerate().all(|(i, r)| !rs[..i].contains(r));
    let Ok(tokens) = tokenize(input) else { return false };
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    // A question mark only on a request to go ("Could you fly over to the Cupola? …").
    let goes = phrase_mask(vocab, &words, VERB_CLASSES).contains(&true)
        || phrase_mask(vocab, &words, &["skgo"]).contains(&true);
    if !distinct(&goals) || (input.contains('?') && !goes) || said_once(vocab, &words) {
        return false;
    }
    // The places the line names, in the order typed, each once, and where the first starts.
    let said = names_said(vocab, &words);
    if said
        .iter()
        .any(|&(i, _, _)| vocab.longest_phrase("object", &words[i..]) > 0)
    {
        return false;
    }
    let mut named: Vec<String> = Vec::new();
    for &(_, _, id) in &said {
        if !named.iter().any(|r| r == id) {
            named.push(id.to_string());
        }
    }
    let first_name = said.first().map_or(words.len(), |&(i, _, _)| i);
    // In an order on a condition, the words of the condition before the place it is on ("if
    // you're holed up in kibo, get yourself over to destiny"); one after it is another.
    let cond_mask = phrase_mask(vocab, &words, &["cond", "ifso"]);
    let conditioning = |i: usize| conditional && i < first_name && cond_mask[i];
    if conditional && !(0..words.len()).any(conditioning) {
        return false;
    }
    // "go to columbus via harmony": the last goal said first, then the way.
    let via_first = goals.len() == 2
        && named.len() == 2
        && named[0] == goals[1]
        && named[1] == goals[0]
        && phrase_mask(vocab, &words, &["via", "cuevia", "keptway"]).contains(&true);
    if named != goals && !via_first {
        return false;
    }
    let mask = phrase_mask(vocab, &words, ORDER_TAKEN_NOT);
    // ("til i say stop" is a patrol's or a stay's: "until", "keep" and the stop said are its
    // own.)
    let mut closing = vec![false; words.len()];
    for u in (0..words.len()).filter(|&u| (patrol || stay) && ["until", "till", "til"].contains(&words[u])) {
        if let Some(s) = (u + 1..words.len().min(u + 7)).find(|&s| vocab.in_class("stop", words[s])) {
            closing[u..=s].iter_mut().for_each(|c| *c = true);
        }
    }
    let patrol_until = |i: usize| closing[i];
    // ("after that" and "afterwards" say what comes next; "hold" is a stay's.)
    let sequenced = |i: usize| match words[i] {
        "after" => words.get(i + 1).is_some_and(|w| ["that", "this"].contains(w)),
        "afterwards" => true,
        "hold" => stay,
        _ => false,
    };
    // (A stay lasts until the person says otherwise: "for a while", "until further notice" say
    // nothing more.)
    let lasting = |i: usize| stay && (words[i] == "while" || PATROL_WORDS.contains(&words[i]));
    let timed = |i: usize| {
        !sequenced(i)
            && !conditioning(i)
            && !lasting(i)
            && (ORDER_TIME_NOT.contains(&words[i]) || (!patrol && PATROL_WORDS.contains(&words[i])))
    };
    let negation = negates;
    // A negation that says nothing against the order: a question tagged on at the end ("…,
    // won't ya"), or, in a stay, a verb of moving negated ("dont stir").
    let idle_negation = |i: usize| {
        let next = words.get(i + 1).copied().unwrap_or_default();
        let tag = words[i] == "n't"
            && (ADDRESSED.contains(&next) || next == "yuh")
            && (i + 2 == words.len() || ends_part(input, &tokens, i + 1));
        // ("stir not thence": the verb before.)
        let before = if i > 0 { words[i - 1] } else { "" };
        tag || (stay && (NOT_MOVING.contains(&next) || (words[i] == "not" && NOT_MOVING.contains(&before))))
    };
    let carries = |i: usize| vocab.in_class("carry", words[i]) && words.get(i + 1).is_some_and(|w| CARRIED.contains(w));
    // "Whey, ye can gan back in Tranquility noo": "you can", "tha may" (not "can you") say a
    // place may be entered again, not that the robot go there.
    let permits = |i: usize| {
        ["can", "may", "might", "could"].contains(&words[i])
            && i > 0
            && (ADDRESSED.contains(&words[i - 1])
                || ["tha", "thou", "yuh", "yeh", "yer", "yous", "youse", "y'all"].contains(&words[i - 1]))
    };
    !timed_or_misnamed(vocab, &words, &said)
        && (0..words.len()).all(|i| {
            let negated = negation(words[i]);
            // ("YOU DO NOT MOVE!": the "do" of a negation that says nothing against the order, and
            // in a stay the verb it negates.)
            let idle_said = (["do", "does", "did"].contains(&words[i])
                && words.get(i + 1).is_some_and(|w| negation(w))
                && idle_negation(i + 1))
                || (stay && i > 0 && NOT_MOVING.contains(&words[i]) && negation(words[i - 1]) && idle_negation(i - 1));
            (!mask[i]
                || patrol_until(i)
                || (negated && idle_negation(i))
                || idle_said
                || sequenced(i)
                || conditioning(i))
                && (!negated || idle_negation(i))
                && !permits(i)
                && !timed(i)
                && !carries(i)
        })
}

/// Whether `symbols` keep a region out for good (a standing avoid).
fn avoids_for_good(symbols: &[Symbol]) -> bool {
    symbols
        .iter()
        .any(|s| matches!(s, Symbol::Command(Command::AvoidAlways(_))))
}

/// Whether `words` say an order is one-shot: a phrase of class `oneshot` ("just this once"), or
/// said in parts ("for the next flight only": classes `tripnext` and `tripnoun`).
fn said_once<W: AsRef<str>>(vocab: &parse::Vocabulary, words: &[W]) -> bool {
    let words: Vec<&str> = words.iter().map(AsRef::as_ref).collect();
    let words = words.as_slice();
    phrase_mask(vocab, words, &["oneshot"]).contains(&true)
        || (0..words.len()).any(|i| {
            let n = vocab.longest_phrase("tripnext", &words[i..]);
            n > 0 && vocab.longest_phrase("tripnoun", &words[i + n..]) > 0
        })
}

/// Whether a visit among `symbols` goes first to a region other than one of `first`.
fn visits_another_first(first: &[&str], symbols: &[Symbol]) -> bool {
    symbols.iter().any(|s| match s {
        Symbol::Command(Command::Visit(goals)) => first
            .iter()
            .any(|f| goals.first().is_some_and(|g| !matches!(g, Target::Region(r) if r == f))),
        _ => false,
    })
}

/// Whether the words a refusal says are no region or object this world knows ("…, my
/// people, resteth in the Destiny lab", "Which chambers of this great house are joined unto
/// Destiny?") stand where no place is said, so that a reading without them may be proposed:
/// the line names a place the world knows, and they do not stand where a place would (after a
/// word of going, staying, keeping out, a preposition or "and": "go to zvezda", "visit kibo
/// and zvezda", "keep out of leonardo"), nor start with a capital inside a sentence (a name:
/// "… proceed to the Zvezda service module").
fn no_place(vocab: &parse::Vocabulary, input: &str, phrase: &str, column: usize) -> bool {
    let Ok(tokens) = tokenize(input) else { return false };
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let Some(at) = tokens.iter().position(|t| t.span.column == column) else {
        return false;
    };
    let names = (0..words.len()).any(|i| vocab.name_len(&words[i..]) > 0);
    let typed = input.get(tokens[at].span.start..tokens[at].span.end).unwrap_or("");
    let capital = typed.chars().next().is_some_and(char::is_uppercase);
    let starts_sentence = at == 0
        || input[..tokens[at].span.start]
            .trim_end()
            .ends_with(['.', '!', '?', ':', ';']);
    let slot = at.checked_sub(1).is_some_and(|b| {
        PLACE_SLOTS.iter().any(|c| vocab.in_class(c, words[b]))
            || ["of", "at", "into", "onto", "near", "toward", "towards", "unto"].contains(&words[b])
    });
    names && !phrase.is_empty() && !slot && (!capital || starts_sentence)
}

/// Classes of the words after which a word stands where a place would ([`no_place`]).
const PLACE_SLOTS: &[&str] = &[
    "to", "in", "via", "from", "cc", "det", "goto", "visit", "enter", "avoid", "stay", "patrol", "carry", "unavoid",
    "permit",
];

/// [`guess_refused`] before the order of a visit is checked; `first`: the regions the line
/// says come first ([`said_first`]).
fn guess_any(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
    error: &LanguageError,
    first: &[&str],
) -> Option<Guess> {
    // "T+00:05 Step 1: ASTROBEE TRANSLATE TO HARMONY": the line after a timeline's stamp,
    // acted on where it is understood (the stamp says when it was written for).
    if let Some((stamp, rest)) = stamped(vocab, input) {
        let mut g = read_or_guess(grammar, vocab, world, &rest, true)?;
        g.unused.insert(0, stamp);
        return Some(g);
    }
    // "go to destny via harmny": the name the error says is one or two letters off the
    // world's, else every word that is ("go to destinee but dont go in the unitee one"), is
    // read as that name, and the line so read is proposed ("did you mean \"go to destiny via
    // harmony\"?").
    let renamed = match error {
        LanguageError::NotInWorld {
            phrase,
            column,
            suggestion: Some(name),
            ..
        } if typo_of(vocab, phrase, name) => renamed(input, phrase, *column, name),
        _ => None,
    };
    let corrected = renamed.or_else(|| {
        (!matches!(error, LanguageError::CannotDo { .. }))
            .then(|| names_corrected(vocab, input))
            .flatten()
    });
    if let Some(line) = corrected {
        return proposed(grammar, vocab, world, &line);
    }
    // "fly to the cupola and take a picture": what it cannot do is said, not a reading
    // without it.
    if matches!(error, LanguageError::CannotDo { .. }) {
        return None;
    }
    if let LanguageError::NotInWorld { phrase, column, .. } = error
        && !no_place(vocab, input, phrase, *column)
    {
        return None;
    }
    // "Could you go to Tranquility? I hope that makes sense.": the line without its
    // sentences that say nothing to act on.
    if let Some(g) = without_aside_sentences(grammar, vocab, world, input) {
        return Some(g);
    }
    // "Harmony is free now, you can go in there again": where no reading of the line is
    // found, "there" (or "it") is the one thing the line named before. Only proposed, said
    // with the name in it.
    // "WHAT ARE YOU GOOD FOR, HUH? WHAT CAN YOU DO? ANSWER ME!": the sentences understood on
    // their own, without the others, where no reading without a few words is an aside or says
    // as much ("where are you, what are you doing": both questions, not the last alone).
    let words = guess_words(grammar, vocab, world, input, first);
    let unread = || without_unread_sentences(grammar, vocab, world, input);
    let words = match words {
        Some(g) if g.aside => Some(g),
        Some(g) => match unread() {
            Some(u) if u.question && u.symbols.len() > g.symbols.len() => Some(u),
            _ => Some(g),
        },
        None => unread(),
    };
    words
        .or_else(|| {
            let line = referred_back(vocab, input)?;
            proposed(grammar, vocab, world, &line)
        })
        .or_else(|| cued(grammar, vocab, world, input))
        .or_else(|| stays_put(grammar, vocab, world, input))
}

/// The places `words` name, in order: where each starts, its length in words and its id.
/// None where one is no region of `world` (an object).
fn regions_named<'v>(
    vocab: &'v parse::Vocabulary,
    world: &World,
    words: &[&str],
) -> Option<Vec<(usize, usize, &'v str)>> {
    let named = names_said(vocab, words);
    named
        .iter()
        .all(|(_, _, id)| world.region(id).is_some())
        .then_some(named)
}

/// The names `words` say, in order, a name's words read once: where each starts, its length
/// in words and its id.
fn names_said<'v>(vocab: &'v parse::Vocabulary, words: &[&str]) -> Vec<(usize, usize, &'v str)> {
    let mut named = Vec::new();
    let mut i = 0;
    while i < words.len() {
        match vocab.name_at(&words[i..]) {
            Some((n, id)) => {
                named.push((i, n, id));
                i += n;
            }
            None => i += 1,
        }
    }
    named
}

/// Words after a verb of moving negated that say it goes nowhere ("don't go anywhere").
const NOWHERE: &[&str] = &["anywhere", "nowhere", "anyplace", "anywhere else", "nowheah", "anyweh"];

/// Where no other reading of a line is found: a line that names one region and, after it,
/// says not to move ("Sit tight right there in the US Lab and don't go nowhere", "please be
/// in harmony module and don't go anywhere", "jus stay inna Harmony, nuh move"): a verb of
/// moving ([`NOT_MOVING`]) negated, with nothing after it in its part but "anywhere" or
/// "nowhere" (not "don't go into kibo"), is a stay there, proposed. Not in a line that asks,
/// names an object, or has a word of [`CUE_NOT`] other than the negation.
fn stays_put(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Guess> {
    if input.contains('?') {
        return None;
    }
    let tokens = tokenize(input).ok()?;
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let named: Vec<(usize, &str)> = regions_named(vocab, world, &words)?
        .into_iter()
        .map(|(i, _, id)| (i, id))
        .collect();
    let [(at, region)] = named.as_slice() else { return None };
    // Said where it is ("in Harmony", "inna Harmony", "in the US Lab"; not "kibo, dont go").
    let before = |k: usize| at.checked_sub(k).map(|j| words[j]);
    let placed = |w: Option<&str>| w.is_some_and(|w| vocab.in_class("in", w) || ["inna", "at"].contains(&w));
    if !(placed(before(1)) || (before(1) == Some("the") && placed(before(2)))) {
        return None;
    }
    let negation = |w: &str| ["not", "n't", "dont", "nuh", "never", "no"].contains(&w);
    // The negated verb of moving, after the region, and the end of its part after it (or
    // "anywhere").
    let put = (at + 1..words.len().saturating_sub(1)).find(|&n| {
        let v = n + 1;
        negation(words[n])
            && NOT_MOVING.contains(&words[v])
            && (v + 1 == words.len()
                || ends_part(input, &tokens, v)
                || (NOWHERE.contains(&words[v + 1]) && (v + 2 == words.len() || ends_part(input, &tokens, v + 1))))
    })?;
    let against = phrase_mask(vocab, &words, CUE_NOT);
    let asks = phrase_mask(vocab, &words, CUE_ASKS);
    let about_it = |i: usize| i == put || words[i] == "do" || NOWHERE.contains(&words[i]);
    if (0..words.len()).any(|i| (against[i] && !about_it(i)) || asks[i]) {
        return None;
    }
    let line = format!("stay in {region}");
    let symbols = understand_line(grammar, vocab, world, &line).ok()?;
    Some(Guess {
        symbols,
        unused: Vec::new(),
        reading: line,
        aside: false,
        question: false,
        order: false,
    })
}

/// Whether `words` go between the first two regions `named` ("between Destiny and Unity") and
/// on until the person says so ("till i say stop", "until I tell you"): a patrol, whatever
/// its verb ("walk between destiny and unity until i say so").
fn between_until(words: &[&str], named: &[(usize, &str)]) -> bool {
    let Some(&(first, _)) = named.first() else { return false };
    let is_between = |w: &str| ["between", "betwixt", "twixt", "btwn", "tween"].contains(&w);
    let between = (first >= 1 && is_between(words[first - 1]))
        || (first >= 2 && is_between(words[first - 2]) && words[first - 1] == "the");
    let last = named.last().map_or(first, |(i, _)| *i);
    between
        && (last + 1..words.len()).any(|u| {
            // ("till i blow the whistle", "until further notice".)
            ["until", "till", "til"].contains(&words[u])
                && (words.get(u + 1).is_some_and(|w| ["i", "we", "further"].contains(w))
                    || words[u + 1..words.len().min(u + 4)]
                        .iter()
                        .any(|w| ["say", "tell", "holler", "call", "says", "tells"].contains(w)))
        })
}

/// Classes of words that a reply read by its answer's cues ([`answer_cued`]) never has: a
/// condition, an order, what the robot cannot do.
const ANSWER_CUE_NOT: &[&str] = &[
    "cond",
    "goto",
    "enter",
    "visit",
    "patrol",
    "avoid",
    "stay",
    "carry",
    "unable",
    "unableverb",
    "cuebut",
];

/// A reply to the robot's yes/no question that no other reading takes, where its words cue one
/// answer only: a word of yes (class `cueyes`: "it's a yes from me"), a word of no (`cueno`:
/// "I'm being told that's not the case."; "no" only where a mark or the end follows it, not
/// "no confirmation"), or a phrase of not knowing (class `unsure`: "sorry I actually have no
/// idea"; its words are no yes or no), and not two of them. A reply that names a region or an
/// object, asks (a question mark or word), has a word of [`ANSWER_CUE_NOT`] ("if", "but", an
/// order) gets none; beside a word of knowing or a phrase of not knowing, "not", "n't" and
/// "never" say no answer, and knowing denied is not knowing ("I don't have that
/// information"). The person hears what was taken and what was not used.
fn answer_cued(vocab: &parse::Vocabulary, input: &str) -> Option<Answered> {
    let tokens = tokenize(input).ok()?;
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let named = (0..words.len()).any(|i| vocab.name_len(&words[i..]) > 0);
    let against = phrase_mask(vocab, &words, ANSWER_CUE_NOT)
        .into_iter()
        .zip(phrase_mask(vocab, &words, CUE_ASKS))
        .any(|(a, b)| a || b);
    if named || input.contains('?') || against {
        return None;
    }
    let unsure = phrase_mask(vocab, &words, &["unsure"]);
    // "I wouldn't know dat": with a word of knowing (class `cueknow`) outside a phrase of not
    // knowing, or beside one ("Jeez, I dunno, I'm not shuah kid."), a "not" may be about the
    // knowing, not the fact: only a word that is no on its own ("no", "negative") is.
    let knowing = phrase_mask(vocab, &words, &["cueknow"]);
    let doubt = (0..words.len()).any(|i| knowing[i] && !unsure[i]) || unsure.contains(&true);
    let plain = |w: &str| !doubt || !["not", "n't", "never"].contains(&w);
    // Knowing denied is not knowing: a denial before a word of knowing a fact (not one of
    // opinion, class `cueopinion`: "I don't think so" is no), or ending the reply after one
    // ("I'm sorry, I don't have that information at this time.", "Only the Good Lord knows
    // that, for I surely do not"; not "I know they are not connected").
    let opinion = phrase_mask(vocab, &words, &["cueopinion"]);
    let of_fact: Vec<usize> = (0..words.len()).filter(|&i| knowing[i] && !opinion[i]).collect();
    // (Tokens are lowercased. "I never knew dat" is surprise, not a denial.)
    let denial = |i: usize| ["not", "n't"].contains(&words[i]);
    // (Ending it: "i", a word or two with a helping verb, the denial: "for I surely do not".)
    let i_do_not = |i: usize| {
        let said = words[..i].iter().rposition(|w| *w == "i");
        said.is_some_and(|s| {
            let between = &words[s + 1..i];
            (1..=2).contains(&between.len())
                && between
                    .iter()
                    .any(|w| ["do", "does", "did", "can", "could"].contains(w))
        })
    };
    let knowing_denied = (0..words.len()).any(|i| {
        denial(i)
            && (of_fact.iter().any(|&j| j > i)
                || (i + 1 == words.len() && i_do_not(i) && of_fact.iter().any(|&j| j < i)))
    });
    let unsure_said = unsure.contains(&true) || knowing_denied;
    let cued = |class: &str| {
        let mask = phrase_mask(vocab, &words, &[class]);
        (0..words.len())
            .any(|i| mask[i] && !unsure[i] && plain(words[i]) && (words[i] != "no" || marked_after(input, &tokens, i)))
    };
    let symbol = match (cued("cueyes"), cued("cueno"), unsure_said) {
        (true, false, false) => Symbol::Answer(true),
        (false, true, false) => Symbol::Answer(false),
        (false, false, true) => Symbol::Unsure,
        _ => return None,
    };
    Some(Answered {
        symbols: vec![symbol],
        unused: vec![input.trim().to_string()],
    })
}

/// Classes of words a line read by its cues ([`cued`]) never has: a polarity, a condition, a
/// fact's or an answer's word, what the robot cannot do, a stop, a correction. Such a line
/// says more than its cues, and a reading of them alone would say something else.
const CUE_NOT: &[&str] = &[
    "avoid",
    "avoiding",
    "neg",
    "never",
    "always",
    "cond",
    "unable",
    "unableverb",
    "connected",
    "hatch",
    "nohatch",
    "disjoint",
    "no",
    "unsure",
    "oneshot",
    "skneg",
    "sklift",
    "permit",
    "unavoid",
    "offlimits",
    "restriction",
    "forget",
    "correction",
    "again",
];

/// Question classes: a line with one of them is never read by its cues as a move, nor as an
/// answer.
const CUE_ASKS: &[&str] = &["wh", "what", "how", "cueask"];

/// Where no other reading of a line is found: the kind of order or question its cue words say
/// (classes `cueroute`, `cuepatrol`, `cueseq`, `cuego`; read by this reading only, so they
/// make no word known), over the regions it names in the order typed, said plainly and always
/// proposed ("Lay in a patrol pattern: Destiny, Harmony, Kibo." … did you mean "patrol destiny
/// and harmony and kibo"?):
/// - a way asked ("how", "route", "course", … with a question mark, "how", or a region after
///   "from"): from the region after "from" to the next other one (one after "to" first), or to
///   the one region named;
/// - two regions or more with a word of patrolling ("laps", "loop", "round and round"): a
///   patrol of them;
/// - two regions or more with a word of sequence between the first and the last ("first …,
///   then …"): a visit in that order;
/// - two regions, one after "through", "via", … (class `cuevia`) and one after "to", in a
///   line that asks nothing: going to the one by way of the other;
/// - one region after "to", "into", "over to", … in a line that asks nothing: going there.
///
/// Sentences that only urge ("In that order.", "No detours.") are read as not said.
///
/// A line that names an object, or has a word of [`CUE_NOT`] or of carrying (class `carry`,
/// where the word is not one of going too: "move"), gets none.
fn cued(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Guess> {
    // ("Harmony first, then Destiny, then home to Kibo. In that order. No detours.": the
    // sentences that only urge say nothing to read.)
    let said: Vec<String> = raw_sentences(input)
        .into_iter()
        .filter(|s| !said_as(vocab, "urge", s))
        .collect();
    let said = said.join(" ");
    let input = if said.trim().is_empty() { input } else { &said };
    let tokens = tokenize(input).ok()?;
    // Each word as typed, or the grammar's word it is a typo of ("wats conected to harmony"
    // asks what is connected).
    let read: Vec<String> = tokens
        .iter()
        .map(|t| match vocab.is_known(&t.text) {
            true => t.text.clone(),
            false => vocab
                .restored(&t.text)
                .or_else(|| vocab.nearest_class_word(&t.text))
                .unwrap_or_else(|| t.text.clone()),
        })
        .collect();
    let words: Vec<&str> = read.iter().map(String::as_str).collect();
    // ("again and again" patrols; "again" alone lifts an avoid.)
    // ("how would one move from columbus to node 3": "move" carries, and goes.)
    let patrolling = phrase_mask(vocab, &words, &["cuepatrol"]);
    let going = phrase_mask(vocab, &words, &["goto"]);
    let carrying = phrase_mask(vocab, &words, &["carry"]);
    // ("How does a body get from Kibo to Tranquility? Ah've no idea missen.": not knowing
    // is no "no".)
    let unsure = phrase_mask(vocab, &words, &["unsure"]);
    let against = phrase_mask(vocab, &words, CUE_NOT);
    // ("First Harmony, after Tranquility": "after" after "first" is "then", no condition.)
    let after_then = phrase_mask(vocab, &words, &["cueafter"]);
    let first_at = phrase_mask(vocab, &words, &["cuefirst"]).iter().position(|&f| f);
    let listed = |i: usize| after_then[i] && first_at.is_some_and(|f| f < i);
    if (0..words.len())
        .any(|i| (against[i] && !patrolling[i] && !unsure[i] && !listed(i)) || (carrying[i] && !going[i]))
    {
        return None;
    }
    // Whether a phrase of `class` ends just before word `i` (a "the" between them aside).
    let after = |class: &str, i: usize| {
        let i = if i > 0 && words[i - 1] == "the" { i - 1 } else { i };
        (0..i).any(|j| vocab.longest_phrase(class, &words[j..i]) == i - j)
    };
    // ("… then 'ome to t'JEM": a word the lexicon lacks where a goal stands may be a name
    // this reading cannot read; it reads none.)
    if (0..words.len()).any(|i| after("cuego", i) && !vocab.is_known(words[i]) && vocab.name_len(&words[i..]) == 0) {
        return None;
    }
    // The regions named, in order: each with the index of its first word.
    let named: Vec<(usize, &str)> = regions_named(vocab, world, &words)?
        .into_iter()
        .map(|(i, _, id)| (i, id))
        .collect();
    // Each region once (a patrol's), and the regions in the order named, none twice in a row
    // (a visit's: "Kibo, Harmony, Columbus and then back to Kibo").
    let mut regions: Vec<&str> = Vec::new();
    let mut visits: Vec<&str> = Vec::new();
    for (_, id) in &named {
        if !regions.contains(id) {
            regions.push(id);
        }
        if visits.last() != Some(id) {
            visits.push(id);
        }
    }
    let cue = |class: &str| phrase_mask(vocab, &words, &[class]);
    let has = |class: &str| cue(class).contains(&true);
    let asks = input.contains('?') || phrase_mask(vocab, &words, CUE_ASKS).contains(&true);
    let from = named.iter().find(|(i, _)| after("cuefrom", *i)).map(|(_, id)| *id);
    // A region passed on the way ("through unity"), and the first region the line goes to
    // that is not one.
    let via = named.iter().find(|(i, _)| after("cuevia", *i)).map(|(_, id)| *id);
    let goal = named
        .iter()
        .filter(|(_, id)| Some(*id) != via && Some(*id) != from)
        .find(|(i, _)| after("cuego", *i))
        .map(|(_, id)| *id);
    let line = if has("cueroute") && (asks || from.is_some()) {
        let others: Vec<&(usize, &str)> = named
            .iter()
            .filter(|(_, id)| Some(*id) != from && Some(*id) != via)
            .collect();
        let to = others
            .iter()
            .find(|(i, _)| after("cuego", *i))
            .or(others.first())
            .map(|(_, id)| *id);
        match (from, to, regions.len()) {
            (Some(a), Some(b), _) => format!("how do i get from {a} to {b}"),
            (None, Some(b), 1) => format!("how do i get to {b}"),
            _ => return None,
        }
    } else if let (Some(v), Some(g), 2, false) = (via, goal, regions.len(), asks) {
        format!("go to {g} via {v}")
    } else if regions.len() >= 2 && (patrolling.contains(&true) || between_until(&words, &named)) {
        format!("patrol {}", regions.join(" and "))
    } else if regions.len() >= 2 && {
        let seq = cue("cueseq");
        let (first, last) = (named[0].0, named[named.len() - 1].0);
        // ("First Harmony, after Tranquility, after Cupola": after "first", "after" is "then";
        // not in "go to kibo after harmony".)
        (first..last).any(|i| seq[i] || (listed(i) && first_at.is_some_and(|f| f < first)))
    } {
        format!("visit {}", visits.join(" then "))
    } else if let ([id], Some(_), false) = (regions.as_slice(), goal, asks) {
        format!("go to {id}")
    } else {
        return None;
    };
    let symbols = understand_line(grammar, vocab, world, &line).ok()?;
    Some(Guess {
        symbols,
        unused: Vec::new(),
        reading: line,
        aside: false,
        question: false,
        order: false,
    })
}

/// Classes of words that a sentence left out as an aside never has: what makes an order, its
/// polarity, its time, a condition, a correction, or what the robot cannot do.
const ASIDE_SENTENCE_NOT: &[&str] = &[
    "timing",
    "correction",
    "unable",
    "unableverb",
    "carry",
    "cond",
    "oneshot",
    "sklift",
    "skstanding",
    "offlimits",
    "restriction",
    "hatch",
    "nohatch",
    "connected",
    "repeatedly",
    "urge",
    "ifso",
];

/// Whether a sentence of a line says nothing to act on ("I hope that makes sense.", "Sorry
/// to be a pain.", "If that's okay."): it is a phrase of politeness or of an aside as a
/// whole, or it names nothing, has no question word, no question mark, no number, no word
/// of an order, a polarity or a standing order, and no word the lexicon lacks that is a
/// typo of a name.
fn aside_sentence(vocab: &parse::Vocabulary, sentence: &str) -> bool {
    let words = words_of(sentence);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    if words.is_empty() {
        return true;
    }
    // ("Go to kibo. Wait.", "…. Never mind.": a stop, not an aside.)
    if vocab.is_phrase("stop", &words) {
        return false;
    }
    // ("If that's okay.", "Thanks.", "Fix that in your map."; not "Until further notice.", which makes the order
    // before it standing, nor "If so.", which makes the one after it conditional.)
    if ["end", "please", "preface", "thanks", "praise", "record"]
        .iter()
        .any(|c| vocab.is_phrase(c, &words))
        && !phrase_mask(vocab, &words, &[STANDING, ORDER_KINDS, &["ifso"]].concat()).contains(&true)
    {
        return true;
    }
    // "We had a guard who walked the same loop for thirty years.": what the person, or
    // someone else, did (a sentence that starts with "i", "we", "they", … and says nothing to
    // the robot) may have a verb.
    let mut start = 0;
    while let n @ 1.. = vocab.longest_phrase("preface", &words[start..]) {
        start += n;
    }
    let told = words
        .get(start)
        .is_some_and(|w| PERSONS.contains(w) || TELLERS.contains(w))
        && !words[start..].iter().any(|w| ADDRESSED.contains(w));
    let verbs: &[&str] = if told { &[] } else { VERB_CLASSES };
    // ("How would a body get from Kibo to the Cupola? I never can keep it straight.", "I
    // can't find it for the life of me", "I always get so lost": so may its "not", "never",
    // "always" and "keep", which are the person's.)
    let classes: Vec<&str> = [
        verbs,
        KEPT_CLASSES,
        KEPT_WORDS,
        STANDING,
        ORDER_WORDS,
        ASIDE_SENTENCE_NOT,
    ]
    .concat()
    .into_iter()
    .filter(|c| !(told && ["neg", "never", "always", "repeatedly"].contains(c)))
    .collect();
    let weighty = phrase_mask(vocab, &words, &classes);
    !sentence.contains('?')
        && (0..words.len()).all(|i| {
            !weighty[i]
                && vocab.name_len(&words[i..]) == 0
                && !asks_word(vocab, words[i])
                && (told || !(NEGATIONS.contains(&words[i]) || words[i].ends_with("n't")))
                && !words[i].chars().any(|c| c.is_ascii_digit())
                && misnamed(vocab, words[i]).is_none()
        })
}

/// A line of several sentences, some of which say nothing to act on ([`aside_sentence`]):
/// the others, understood (an aside: the robot acts and says what it left out) or guessed.
fn without_aside_sentences(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Guess> {
    let sentences = raw_sentences(input);
    if sentences.len() < 2 {
        return None;
    }
    // (A sentence understood on its own is no aside: "Good morning, Astrobee! How are you
    // doing today?" greets.)
    let aside: Vec<bool> = sentences
        .iter()
        .map(|s| aside_sentence(vocab, s) && understand_all_with(grammar, vocab, world, s).is_err())
        .collect();
    let first = aside.iter().position(|a| !a)?;
    if !aside.contains(&true) {
        return None;
    }
    let rest = (0..sentences.len())
        .filter(|&i| !aside[i])
        .map(|i| sentences[i].trim())
        .collect::<Vec<_>>()
        .join(" ");
    // The sentences left out, as typed, before and after the first one kept.
    let said = |i: usize| sentences[i].trim().trim_end_matches(['.', ';', '!']).to_string();
    let before: Vec<String> = (0..first).map(said).filter(|s| !s.is_empty()).collect();
    let after: Vec<String> = (first..sentences.len())
        .filter(|&i| aside[i])
        .map(said)
        .filter(|s| !s.is_empty())
        .collect();
    let mut g = match understand_line(grammar, vocab, world, &rest) {
        Ok(symbols) => Guess {
            symbols,
            unused: Vec::new(),
            reading: rest.trim_end_matches(['.', ';', '!', '?']).to_string(),
            aside: true,
            question: false,
            order: false,
        },
        Err(e) => guess_refused(grammar, vocab, world, &rest, &cannot_do(vocab, &rest, e))?,
    };
    g.unused.splice(0..0, before);
    g.unused.extend(after);
    Some(g)
}

/// Classes of words a sentence that [`without_unread_sentences`] leaves out never has: it
/// would say more than a sentence left out may (a stop, a correction, a condition, a
/// polarity, a standing order).
const UNREAD_SENTENCE_NOT: &[&str] = &[
    "stop",
    "correction",
    "cond",
    "neg",
    "never",
    "always",
    "skneg",
    "skstanding",
];

/// A line of several sentences, some understood on their own and the others not understood
/// at all: the ones understood, proposed (or, for questions, answered at once where
/// [`only_asks`] allows) with the others left out. Not where a sentence left out names a
/// place or an object, says no, or has a word of [`UNREAD_SENTENCE_NOT`]: what it says would
/// change the reading.
fn without_unread_sentences(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Guess> {
    let raw = raw_sentences(input);
    // ("What can you do, what do you know?": a question after a comma is a sentence too.)
    let sentences: Vec<String> = raw.iter().flat_map(|s| asked_parts(s)).collect();
    if sentences.len() < 2 {
        return None;
    }
    let read: Vec<Option<Vec<Symbol>>> = sentences
        .iter()
        .map(|s| understand_line(grammar, vocab, world, s.trim_end_matches([',', ' '])).ok())
        .collect();
    if (read.iter().all(Option::is_some) && sentences.len() == raw.len()) || read.iter().all(Option::is_none) {
        return None;
    }
    let weightless = |s: &str| {
        let words = words_of(s);
        let words: Vec<&str> = words.iter().map(String::as_str).collect();
        !phrase_mask(vocab, &words, UNREAD_SENTENCE_NOT).contains(&true)
            && (0..words.len()).all(|i| {
                vocab.name_len(&words[i..]) == 0
                    && !NEGATIONS.contains(&words[i])
                    && !words[i].ends_with("n't")
                    && misnamed(vocab, words[i]).is_none()
            })
    };
    let said = |s: &String| s.trim().trim_end_matches(['.', ';', '!', '?']).to_string();
    let mut kept = Vec::new();
    let mut unused = Vec::new();
    for (s, r) in sentences.iter().zip(&read) {
        match r {
            // (A part that ended at a comma ends as a sentence.)
            Some(_) => kept.push(match s.trim().strip_suffix(',') {
                Some(part) => format!("{part}."),
                None => s.trim().to_string(),
            }),
            None if weightless(s) => unused.push(said(s).trim_end_matches(',').to_string()),
            None => return None,
        }
    }
    let reading = kept.join(" ");
    let symbols = understand_line(grammar, vocab, world, &reading).ok()?;
    let g = Guess {
        symbols,
        unused,
        reading: reading.trim_end_matches(['.', ';', '!', '?']).to_string(),
        aside: false,
        question: false,
        order: false,
    };
    Some(Guess {
        question: only_asks(vocab, input, &g),
        order: takes_order(vocab, input, &g),
        ..g
    })
}

/// `sentence` split before each comma that a question word follows ("What can you do, what do
/// you know?": "What can you do," and "what do you know?").
fn asked_parts(sentence: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut start = 0;
    for (i, _) in sentence.match_indices(',') {
        let next = sentence[i + 1..].trim_start();
        let word: String = next.chars().take_while(|c| c.is_alphanumeric() || *c == '\'').collect();
        if QUESTION_WORDS.contains(&word.to_lowercase().as_str()) {
            parts.push(sentence[start..=i].to_string());
            start = i + 1;
        }
    }
    parts.push(sentence[start..].to_string());
    parts
}

/// A line made from the one typed (names corrected, a back-reference said by name) as
/// [`read_or_guess`] reads it, always proposed: the person did not type it.
fn proposed(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, line: &str) -> Option<Guess> {
    let mut g = read_or_guess(grammar, vocab, world, line, false)?;
    g.aside = false;
    Some(g)
}

/// The world's name a word the lexicon lacks is a typo of: a letter off, or two with the
/// name's first three letters in a name of five letters or more ("tranquilty", "kibow",
/// "destinee", "unitee"; not "testing", nor "basha" for "base"), in a word of five letters or
/// more, and not the name with a plural's "s" ("windows" is not a typo of "window").
fn misnamed(vocab: &parse::Vocabulary, word: &str) -> Option<String> {
    if vocab.is_known(word) || word.chars().count() < 5 {
        return None;
    }
    let head = |s: &str| s.chars().take(3).collect::<String>();
    vocab.nearest_name_in_world(word).filter(|n| {
        let close = strsim::levenshtein(word, n) == 1 || (head(word) == head(n) && n.chars().count() >= 5);
        close && word.strip_prefix(n.as_str()).is_none_or(|s| !["s", "es"].contains(&s))
    })
}

/// The line with each word that is a typo of a name ([`misnamed`]) said as that name, where
/// there is one.
fn names_corrected(vocab: &parse::Vocabulary, input: &str) -> Option<String> {
    let tokens = tokenize(input).ok()?;
    let mut out = String::new();
    let mut at = 0;
    for t in &tokens {
        if let Some(name) = misnamed(vocab, &t.text) {
            out.push_str(&input[at..t.span.start]);
            out.push_str(&name);
            at = t.span.end;
        }
    }
    (at > 0).then(|| format!("{out}{}", &input[at..]))
}

/// Whether `phrase`, without its determiners and head nouns, is a letter or two off `name`
/// ("the cupolla capsule" of "cupola"; "node zorp" is no typo of "node2").
fn typo_of(vocab: &parse::Vocabulary, phrase: &str, name: &str) -> bool {
    let said: Vec<String> = words_of(phrase)
        .into_iter()
        .filter(|w| !vocab.in_class("det", w) && !vocab.in_class("head", w))
        .collect();
    let (spaced, joined) = (said.join(" "), said.concat());
    let name = name.to_lowercase();
    strsim::levenshtein(&spaced, &name) <= 2 || strsim::levenshtein(&joined, &name.replace(' ', "")) <= 2
}

/// The line with `phrase` (at character `column`) said as the world's `name`, where the phrase
/// is a typo of it: letters, no number ("node 22" is not a typo of "node 2").
fn renamed(input: &str, phrase: &str, column: usize, name: &str) -> Option<String> {
    if phrase.chars().any(|c| c.is_ascii_digit()) {
        return None;
    }
    let start = input.char_indices().nth(column.checked_sub(1)?)?.0;
    let rest = input[start..].strip_prefix(phrase)?;
    Some(format!("{}{name}{rest}", &input[..start]))
}

/// A line made from the one typed (the rest after a stamp, a back-reference said by name) as a
/// guess: understood whole (an aside where `aside`), else what it cannot do is said (none),
/// else its own guess.
fn read_or_guess(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    line: &str,
    aside: bool,
) -> Option<Guess> {
    match understand_line(grammar, vocab, world, line) {
        Ok(symbols) => Some(Guess {
            symbols,
            unused: Vec::new(),
            reading: line.trim().to_string(),
            aside,
            question: false,
            order: false,
        }),
        Err(e) => match cannot_do(vocab, line, e) {
            LanguageError::CannotDo { .. } => None,
            e => guess_refused(grammar, vocab, world, line, &e),
        },
    }
}

/// [`guess_refused`] past the stamp and what the robot cannot do: readings without some of
/// the line's words, else its skeleton.
fn guess_words(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
    said_first: &[&str],
) -> Option<Guess> {
    let tokens = tokenize(input).ok()?;
    if tokens.len() < 2 {
        return None;
    }
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    // The words of names in the line ("experiment" of "japanese experiment module", not alone).
    let named = phrase_mask(vocab, &words, &["region", "object"]);
    // A word as typed (tokens are lowercased), or the lexicon's word it is a typo of.
    let typed = |i: usize| {
        input
            .get(tokens[i].span.start..tokens[i].span.end)
            .unwrap_or(&tokens[i].text)
    };
    let read: Vec<String> = (0..tokens.len())
        .map(|i| match vocab.is_known(&tokens[i].text) {
            true => typed(i).to_string(),
            // ("hw do i get to the us lab": "how"; "wheah ah ya": "where".)
            false => vocab
                .restored(&tokens[i].text)
                .or_else(|| vocab.nearest_class_word(&tokens[i].text))
                .or_else(|| question_word_typo(vocab, &tokens[i].text))
                .unwrap_or_else(|| typed(i).to_string()),
        })
        .collect();
    let corrected = (0..tokens.len()).any(|i| read[i] != typed(i));
    // A reading with a word the lexicon and the world lack is never understood (such a word
    // only ever makes "the bridge" a name the world lacks): those readings are not parsed.
    let known: Vec<bool> = (0..tokens.len())
        .map(|i| vocab.is_known(&tokens[i].text) || read[i] != typed(i))
        .collect();
    // Each word (as read) in one of `classes` on its own: a polarity word ("always",
    // "avoid", "not"; "you" of "you must never" is not one), a command's verb (without it,
    // "return to your dock in the jem" would read as a fact), an order word.
    let lower: Vec<String> = read.iter().map(|w| w.to_lowercase()).collect();
    let of = |classes: &[&[&str]]| -> Vec<bool> {
        lower
            .iter()
            .map(|w| classes.iter().copied().flatten().any(|c| vocab.in_class(c, w)))
            .collect()
    };
    // A word of a way before a name (class `keptway`): "go to harmony but go thru unity
    // first" without "thru" would make unity a goal ("thru the windows" may go; "over", "by"
    // of class `via` may be asides: "over.").
    let names_next = |i: usize| {
        let j = i + 1 + usize::from(words.get(i + 1).is_some_and(|w| vocab.in_class("det", w)));
        named.get(j).copied().unwrap_or(false)
    };
    // A condition of several words ("in the case where you are in unity, go to destiny")
    // stays as "if" does.
    let conditions = phrase_mask(vocab, &words, &["cond"]);
    let polar: Vec<bool> = of(&[KEPT_CLASSES, KEPT_WORDS])
        .into_iter()
        .enumerate()
        .map(|(i, p)| p || conditions[i] || (vocab.in_class("keptway", &lower[i]) && names_next(i)))
        .collect();
    // A verb of several words ("conclude at") is a verb too.
    let verb: Vec<bool> = of(&[VERB_CLASSES])
        .into_iter()
        .zip(phrase_mask(vocab, &words, VERB_CLASSES))
        .map(|(a, b)| a || b)
        .collect();
    let order = of(&[ORDER_WORDS]);
    let unknown_before_kept = |i: usize| !vocab.is_known(&tokens[i].text) && order.get(i + 1).copied().unwrap_or(false);
    // "the JEM ELM-PS": a capitalised word the lexicon lacks right after a name may be part of
    // a name the world lacks.
    let mut in_name = vec![false; tokens.len()];
    for i in 1..tokens.len() {
        let capital = typed(i).chars().next().is_some_and(char::is_uppercase);
        in_name[i] = capital && !vocab.is_known(&tokens[i].text) && (named[i - 1] || in_name[i - 1]);
    }
    // "non passare per destiny": a word the lexicon lacks right before a name may say what
    // the line does with it; it stays (a reading without it is not this line).
    // ("…, and I helped check the drawings myself, Kibo is connected to Harmony": not in
    // another part.)
    let clauses = clauses(input, &tokens, vocab);
    let apart = |i: usize| clauses.iter().any(|c| c.start == i + 1);
    let before_name: Vec<bool> = (0..tokens.len())
        .map(|i| {
            i + 1 < tokens.len()
                && named[i + 1]
                && !named[i]
                && !vocab.is_word(words[i])
                && read[i] == typed(i)
                && !apart(i)
        })
        .collect();
    // A question word: a reading without one must still be a question ("how i come to the
    // cupola?" is not "come to the cupola"; "whats ur status" may be "status").
    // A word the lexicon lacks one letter from a question word ("hw", "wher") is one too.
    // So is a word that asks ("tell", "report", class `skask`): "could you tell us the route to
    // the cupola" is not "could you route to the cupola".
    let asks: Vec<bool> = lower.iter().map(|w| asks_word(vocab, w)).collect();
    let asking: Vec<bool> = phrase_mask(vocab, &words, &["skask"])
        .into_iter()
        .zip(&asks)
        .map(|(a, b)| a || *b)
        .collect();
    // What makes an order standing or lifts one ("standing restriction: do not enter
    // harmony" is not "do not enter harmony").
    let standing = phrase_mask(vocab, &words, STANDING);
    // A correction ("scratch that", "or rather"): a reading without it says what the person
    // took back.
    let corrects = phrase_mask(vocab, &words, &["correction"]);
    // What no reading leaves out, alone or in a whole part (a word alone keeps a verb too).
    let fixed: Vec<bool> = (0..tokens.len())
        .map(|i| {
            named[i] || polar[i] || standing[i] || corrects[i] || unknown_before_kept(i) || in_name[i] || before_name[i]
        })
        .collect();
    let droppable: Vec<usize> = (0..tokens.len()).filter(|&i| !fixed[i] && !verb[i]).collect();
    // Words no aside has: a name, a polarity or order word, a verb, a question word, a word
    // of time, a number, a word of what the robot cannot do or of a standing order.
    let unable = phrase_mask(vocab, &words, &["unable"]);
    // (A part that asks the robot to keep what the line says is an aside: "Harmony is not
    // connected to the Cupola, take note"; its verb gives no order.)
    let recorded = phrase_mask(vocab, &words, &["record"]);
    let weighty: Vec<bool> = (0..tokens.len())
        .map(|i| {
            !recorded[i]
                && (named[i]
                    || polar[i]
                    || verb[i]
                    || order[i]
                    || asks[i]
                    || unable[i]
                    || standing[i]
                    || vocab.in_class("timing", &lower[i])
                    || tokens[i].text.chars().any(|c| c.is_ascii_digit()))
        })
        .collect();
    // A whole part that is an aside.
    let aside_part = |c: &std::ops::Range<usize>| c.clone().all(|i| !weighty[i]);
    // Words of a way ("via", "by way of"): a part with a name and one is a route, not an
    // explanation ("proceed to columbus, routing by way of node 2"); and of connection.
    let routed = phrase_mask(vocab, &words, &["via"]);
    let joins: Vec<bool> = lower.iter().map(|w| vocab.in_class("connected", w)).collect();
    // How many names (not words of names) a range of tokens has.
    let name_count = |r: std::ops::Range<usize>| {
        r.clone()
            .filter(|&i| named[i] && (i == r.start || !named[i - 1]))
            .count()
    };
    // A word the lexicon lacks, no typo of a name nor of a word of weight, that starts or
    // ends a part: a particle or a call of the person's speech ("Chale where are you now",
    // "If you are in Columbus then go to Destiny paa", "Massa what are the things you can
    // do?"), unless it is a denial in another tongue (class `cuedeny`: "nahin", "nicht") or
    // sounds like one ("nevermore", "nowise").
    let particle = |c: &std::ops::Range<usize>, i: usize| {
        (i == c.start || i + 1 == c.end)
            && !vocab.is_known(&tokens[i].text)
            && !weighty[i]
            && misnamed(vocab, &tokens[i].text).is_none()
            && !in_name[i]
            && !vocab.in_class("cuedeny", &lower[i])
            && !["never", "not", "no", "n't"]
                .iter()
                .any(|d| lower[i].starts_with(d) || lower[i].ends_with(d))
            && tokens[i].text.chars().all(char::is_alphabetic)
    };
    // Whether the words left out (token indices) are whole parts, each an aside, or particles.
    let asides = |left: &[usize]| {
        !left.is_empty()
            && clauses.iter().all(|c| {
                let out = c.clone().filter(|i| left.contains(i)).count();
                out == 0
                    || (out == c.len() && aside_part(c))
                    || c.clone().filter(|i| left.contains(i)).all(|i| particle(c, i))
            })
    };
    // `unasked`: the reading leaves out a question word; `left`: the tokens left out.
    // A reading names only what the line names, where it names it ("proceed the node through
    // 2" is not "node 2"): each of its names is words that stand together in the line.
    let names_kept = |reading: &str| {
        let Ok(rt) = tokenize(reading) else { return false };
        let rw: Vec<&str> = rt.iter().map(|t| t.text.as_str()).collect();
        let mut i = 0;
        while i < rw.len() {
            let n = vocab.name_len(&rw[i..]);
            if n > 0 && !words.windows(n).any(|w| w == &rw[i..i + n]) {
                return false;
            }
            i += n.max(1);
        }
        true
    };
    // "for the next command only", "just this once": no reading is a standing order.
    let once = said_once(vocab, &words);
    // A guess lifts an avoid only where the line says so ("again", "lifted", "restriction"):
    // "please you can go to the columbus module?" asks to go there.
    let lifts = phrase_mask(
        vocab,
        &words,
        &["again", "sklift", "unavoid", "restriction", "offlimits"],
    )
    .contains(&true);
    // "so kibo connects to harmony, right?": the reading of a question asks.
    let question = asked(vocab, input);
    // "is the cupola forbidden?": a line that asks with its first word, a copula, sets no avoid
    // and lifts none ("is it possible you go to destiny …?" still goes).
    let copula_asks = input.trim_end().ends_with('?') && words.first().is_some_and(|w| vocab.in_class("cop", w));
    // "can you go to kibo again?": a line that starts by asking the robot to do it lifts no
    // avoid.
    let asks_to = words.len() > 1 && vocab.in_class("canagain", words[0]) && vocab.in_class("you", words[1]);
    let may_lift = lifts && !asks_to && !copula_asks;
    let found = |mut reading: String, unused: Vec<String>, unasked: bool, left: &[usize]| {
        Some(&reading)
            .filter(|r| names_kept(r))
            .and_then(|r| understand_line(grammar, vocab, world, r).ok())
            .map(|symbols| {
                let facts = symbols
                    .iter()
                    .any(|s| matches!(s, Symbol::Declare(_) | Symbol::DeclareAll(_)));
                if !(question && facts) {
                    return symbols;
                }
                reading.push('?');
                as_questions(symbols)
            })
            .filter(|symbols| !unasked || symbols.iter().all(|s| matches!(s, Symbol::Query(_) | Symbol::Ask(_))))
            .filter(|symbols| may_lift || !symbols.iter().any(|s| matches!(s, Symbol::Command(Command::Allow(_)))))
            .filter(|symbols| {
                !copula_asks
                    || !symbols
                        .iter()
                        .any(|s| matches!(s, Symbol::Command(Command::Avoid(_) | Command::AvoidAlways(_))))
            })
            // ("go to the cupola but pasá por Unity first": the region said to come first comes
            // first in any visit read; each reading is tried, not only the first one found.)
            .filter(|symbols| !visits_another_first(said_first, symbols))
            // No reading goes where it avoids ("visit cupola then node 2 avoiding harmony").
            .filter(|symbols| !goes_where_it_avoids(symbols))
            .filter(|symbols| !once || !avoids_for_good(symbols))
            .map(|symbols| {
                let aside = asides(left) && symbols.iter().all(|s| !matches!(s, Symbol::Answer(_) | Symbol::Unsure));
                // An aside is said as the part it is ("best speed", not "best", "speed").
                // (A particle is said as the word it is: "paa".)
                let unused = match aside {
                    true => clauses
                        .iter()
                        .flat_map(|c| {
                            let out: Vec<usize> = c.clone().filter(|i| left.contains(i)).collect();
                            match out.len() == c.len() && aside_part(c) {
                                true => vec![join_words(&c.clone().map(typed).collect::<Vec<_>>())],
                                false => out.into_iter().map(|i| typed(i).to_string()).collect(),
                            }
                        })
                        .collect(),
                    false => unused,
                };
                Guess {
                    aside,
                    symbols,
                    unused,
                    reading,
                    question: false,
                    order: false,
                }
            })
    };
    // "move to node 1, sorry, node 3", "go to destiny. no wait, i meant harmony": the name
    // before the correction replaced by the one after it.
    if let Some((name, marker, after)) = correction(vocab, &tokens, &named)
        && (0..marker.start)
            .chain(after.clone())
            .all(|i| name.contains(&i) || known[i])
    {
        let reading: Vec<&str> = (0..name.start)
            .map(|i| read[i].as_str())
            .chain(after.map(typed))
            .chain((name.end..marker.start).map(|i| read[i].as_str()))
            .collect();
        let unused = vec![
            join_words(&name.clone().map(typed).collect::<Vec<_>>()),
            join_words(&marker.map(typed).collect::<Vec<_>>()),
        ];
        if let Some(g) = found(join_words(&reading), unused, false, &[]) {
            return Some(g);
        }
    }
    // Whole parts between commas (or other marks, or before "because", "so", …) left out,
    // asides only (`asides_only`: tried before single words go) or any that may go.
    let by_parts = |asides_only: bool| -> Option<Guess> {
        if !(2..=GUESS_MAX_CLAUSES).contains(&clauses.len()) {
            return None;
        }
        // A whole part may take a verb or a name with it ("…, you can go back in there
        // whenever", "…, that's where i left the laptop"; the proposal says what it left out), not
        // both (another order: "…, but please head over to the lab"), nor a name in fewer than
        // four words (an item of a list: "visit: lab, node1, node3"), nor a word that turns an
        // order around; and a name must stay.
        // A part with two names, or with a name and a word of connection, is a fact ("…, and
        // the cupola hangs off node 3"), not an explanation.
        // (What a standing order says, its "always" and "never" aside.)
        let lifting: Vec<&str> = STANDING
            .iter()
            .copied()
            .filter(|c| !["always", "never"].contains(c))
            .collect();
        let lifting = phrase_mask(vocab, &words, &lifting);
        let may_leave = |c: &std::ops::Range<usize>| {
            let names = name_count(c.clone());
            let name = names > 0;
            // "…, then Unity, and finish up in the Cupola": a part that goes on with "and" or
            // "then" and names a place is more of the same order.
            if name && lower.get(c.start).is_some_and(|w| vocab.in_class("cc", w)) {
                return false;
            }
            // ("I left that laptop over in Destiny, bless my heart, I'd forget my head if it
            // wasn't attached": what the person says of themselves, naming nothing and not
            // addressing the robot, may go with its "if" and "not"; not "I changed my mind",
            // which takes back.)
            let told = lower.get(c.start).is_some_and(|w| PERSONS.contains(&w.as_str()))
                && !c.clone().any(|i| ADDRESSED.contains(&lower[i].as_str()));
            if told && !name {
                return c.clone().all(|i| !(lifting[i] || corrects[i]));
            }
            c.clone()
                .all(|i| !(polar[i] || standing[i] || corrects[i] || unknown_before_kept(i) || before_name[i]))
                && names < 2
                && !(name && (c.len() < 4 || c.clone().any(|i| verb[i] || routed[i] || joins[i])))
        };
        let mut subsets: Vec<Vec<usize>> = (1..(1usize << clauses.len()) - 1)
            .map(|bits| (0..clauses.len()).filter(|c| bits & (1 << c) != 0).collect::<Vec<_>>())
            .filter(|out| out.iter().all(|&c| may_leave(&clauses[c])))
            .filter(|out| !asides_only || out.iter().all(|&c| aside_part(&clauses[c])))
            .collect();
        subsets.sort_by_key(|out| out.iter().map(|&c| clauses[c].len()).sum::<usize>());
        for out in subsets {
            let left = |i: &usize| out.iter().any(|&c| clauses[c].contains(i));
            // A name stays, unless what goes is only asides ("what modules do you know, the
            // crew is busy").
            let all_asides = out.iter().all(|&c| aside_part(&clauses[c]));
            if (0..tokens.len()).any(|i| !left(&i) && !known[i])
                || !(all_asides || (0..tokens.len()).any(|i| !left(&i) && named[i]))
            {
                continue;
            }
            let reading: Vec<&str> = (0..tokens.len())
                .filter(|i| !left(i))
                .map(|i| read[i].as_str())
                .collect();
            let unused = out
                .iter()
                .map(|&c| join_words(&clauses[c].clone().map(typed).collect::<Vec<_>>()))
                .collect();
            let left: Vec<usize> = (0..tokens.len()).filter(|i| left(i)).collect();
            if let Some(g) = found(
                join_words(&reading),
                unused,
                out.iter().any(|&c| asks[clauses[c].start]),
                &left,
            ) {
                return Some(g);
            }
        }
        None
    };
    if let Some(g) = by_parts(true) {
        return Some(g);
    }
    let mut tries = 0;
    let first = if corrected { 0 } else { 1 };
    let most = if tokens.len() <= GUESS_MAX_WORDS {
        GUESS_DROPS
    } else {
        0
    };
    'words: for k in first..=most.min(droppable.len()) {
        for drop in combinations(droppable.len(), k) {
            let left_out: Vec<usize> = drop.iter().map(|&d| droppable[d]).collect();
            if left_out.len() == tokens.len() || (0..tokens.len()).any(|i| !known[i] && !left_out.contains(&i)) {
                continue;
            }
            tries += 1;
            if tries > GUESS_TRIES {
                break 'words;
            }
            let reading: Vec<&str> = (0..tokens.len())
                .filter(|i| !left_out.contains(i))
                .map(|i| read[i].as_str())
                .collect();
            let unused = left_out.iter().map(|&i| typed(i).to_string()).collect();
            if let Some(g) = found(
                join_words(&reading),
                unused,
                left_out.iter().any(|&i| asking[i]),
                &left_out,
            ) {
                return Some(g);
            }
        }
    }
    // "node2 then lab then node1": goals without a verb, one after the other ("node1 -- lab"
    // is not a trip).
    let sequenced = tokens.iter().any(|t| vocab.in_class("cc", &t.text));
    // After a label ("Triage order: Destiny first, then Unity").
    let mut lead = 0;
    while lead < tokens.len() && !named[lead] {
        let lw: Vec<&str> = lower[lead..].iter().map(String::as_str).collect();
        match ["label", "preface"].iter().map(|c| vocab.longest_phrase(c, &lw)).max() {
            Some(n) if n > 0 => lead += n,
            _ => break,
        }
    }
    // ("Kibo and Harmony? Thick as thieves. Yeah.": names asked about, and answered, are no
    // trip.)
    let answers = input.contains('?') || phrase_mask(vocab, &words, &["yes", "no", "unsure"]).contains(&true);
    if named.get(lead).copied().unwrap_or(false) && sequenced && !answers && known.iter().all(|&k| k) {
        let line: Vec<&str> = read[lead..].iter().map(String::as_str).collect();
        if let Some(g) = found(format!("go to {}", join_words(&line)), Vec::new(), false, &[]) {
            return Some(g);
        }
    }
    if let Some(g) = by_parts(false) {
        return Some(g);
    }
    // Last, the line's skeleton: its names and the words that give it its sense, said again
    // in the grammar's plain form.
    // A sentence that says again what the one before said ("…, lifting the restriction. You
    // are go for COL.") is said once.
    let (mut symbols, mut readings) = (Vec::new(), Vec::new());
    for form in skeleton::skeleton(vocab, &sentences(input))? {
        if !names_kept(&form) {
            return None;
        }
        let syms = understand_line(grammar, vocab, world, &form).ok()?;
        if !syms.iter().all(|s| symbols.contains(s)) {
            symbols.extend(syms);
            readings.push(form);
        }
    }
    // The forms read as one line, as the person would say them (a one-shot avoid said after
    // its command is for that command).
    let symbols = match readings.len() {
        1 => symbols,
        _ => understand_line(grammar, vocab, world, &readings.join(". ")).ok()?,
    };
    if goes_where_it_avoids(&symbols) {
        return None;
    }
    Some(Guess {
        symbols,
        unused: Vec::new(),
        reading: readings.join(". "),
        aside: false,
        question: false,
        order: false,
    })
}

/// "sorry", "no wait, i meant" between a name and the one meant: the token ranges of the name
/// before it, of the marker, and of the name after it (without "to" or "in", with its "the").
fn correction(
    vocab: &parse::Vocabulary,
    tokens: &[Token],
    named: &[bool],
) -> Option<(std::ops::Range<usize>, std::ops::Range<usize>, std::ops::Range<usize>)> {
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let name = |i: usize| named[i];
    let m = (1..words.len()).find(|&i| vocab.longest_phrase("correction", &words[i..]) > 0)?;
    let mut marker = m..m + vocab.longest_phrase("correction", &words[m..]);
    // "no wait, i mean destiny": markers one after another are one.
    while marker.end < words.len() && vocab.longest_phrase("correction", &words[marker.end..]) > 0 {
        marker.end += vocab.longest_phrase("correction", &words[marker.end..]);
    }
    let mut a = marker.end;
    while a < words.len() && ["to", "in"].iter().any(|c| vocab.in_class(c, words[a])) {
        a += 1;
    }
    let det = usize::from(a < words.len() && vocab.in_class("det", words[a]));
    if a + det == words.len() || !(a + det..words.len()).all(name) {
        return None;
    }
    let end = (0..m).rev().find(|&i| name(i))? + 1;
    let start = (0..end).rev().take_while(|&i| name(i)).last()?;
    Some((start..end, marker, a..words.len()))
}

/// Words as a line again: a split-off "'s" or "n't" back on its word ("laptop's", "don't"),
/// so that the line tokenizes as the words did.
fn join_words(words: &[&str]) -> String {
    let mut out = String::new();
    for w in words {
        if !out.is_empty() && !w.starts_with('\'') && *w != "n't" {
            out.push(' ');
        }
        out.push_str(w);
    }
    out
}

/// Which of `words` lie in a phrase of one of `classes` (the longest at each word).
fn phrase_mask(vocab: &parse::Vocabulary, words: &[&str], classes: &[&str]) -> Vec<bool> {
    let mut mask = vec![false; words.len()];
    for i in 0..words.len() {
        for class in classes {
            let n = vocab.longest_phrase(class, &words[i..]);
            mask[i..i + n].fill(true);
        }
    }
    mask
}

/// Whether one of the `back` words before word `i` is the person, whose act what follows is,
/// not an order ("so i can film it", "i wait you there").
fn by_person(words: &[&str], i: usize, back: usize) -> bool {
    // "let me tell you": the person tells.
    words[i.saturating_sub(back)..i].iter().any(|w| PERSONS.contains(w)) || (i >= 2 && words[i - 2..i] == ["let", "me"])
}

/// Whether a word asks: a question word, or a word the lexicon lacks that is a typo of one.
fn asks_word(vocab: &parse::Vocabulary, w: &str) -> bool {
    QUESTION_WORDS.contains(&w) || (!vocab.is_known(w) && question_word_typo(vocab, w).is_some())
}

/// Whether symbols avoid a region that they also go to, visit, patrol or stay in.
fn goes_where_it_avoids(symbols: &[Symbol]) -> bool {
    let avoided: Vec<&String> = symbols
        .iter()
        .filter_map(|s| match s {
            Symbol::Command(Command::Avoid(r) | Command::AvoidAlways(r)) => Some(r),
            _ => None,
        })
        .collect();
    fn region(t: &Target) -> Option<&String> {
        match t {
            Target::Region(r) => Some(r),
            Target::Object(_) => None,
        }
    }
    symbols.iter().any(|s| match s {
        Symbol::Command(Command::GoTo(t)) => region(t).is_some_and(|r| avoided.contains(&r)),
        Symbol::Command(Command::Visit(ts) | Command::Patrol(ts)) => {
            ts.iter().filter_map(region).any(|r| avoided.contains(&r))
        }
        Symbol::Command(Command::Stay(r)) => avoided.contains(&r),
        _ => false,
    })
}

/// The line with "there" or "it" (a word of class `referback`) replaced by the one region or
/// object the line named before it ("Destiny is clear, you can go back in there" → "…, you
/// can go back in Destiny"): only where the words before name exactly one thing (however
/// often, by whatever name), the rest of its sentence names nothing, and the line has one
/// such word.
fn referred_back(vocab: &parse::Vocabulary, input: &str) -> Option<String> {
    let tokens = tokenize(input).ok()?;
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let refers = phrase_mask(vocab, &words, &["referback"]);
    let mut at = (0..words.len()).filter(|&i| refers[i] && (i == 0 || !refers[i - 1]));
    let (i, None) = (at.next()?, at.next()) else {
        return None;
    };
    let n = vocab.longest_phrase("referback", &words[i..]);
    let named: Vec<(std::ops::Range<usize>, &str)> = names_said(vocab, &words)
        .into_iter()
        .map(|(k, len, id)| (k..k + len, id))
        .collect();
    // Where the sentence with the word ends (a later sentence may name more).
    let end = (i + n..words.len())
        .find(|&j| {
            input
                .get(tokens[j - 1].span.end..tokens[j].span.start)
                .is_some_and(|between| between.contains(['.', '!', '?', ';']))
        })
        .unwrap_or(words.len());
    let before: Vec<&(std::ops::Range<usize>, &str)> = named.iter().filter(|(r, _)| r.end <= i).collect();
    let (first, _) = before.first()?;
    if named.iter().any(|(r, _)| r.start >= i + n && r.start < end) || before.iter().any(|(_, id)| *id != before[0].1) {
        return None;
    }
    let name = input.get(tokens[first.start].span.start..tokens[first.end - 1].span.end)?;
    Some(format!(
        "{}{}{}",
        &input[..tokens[i].span.start],
        name,
        &input[tokens[i + n - 1].span.end..]
    ))
}

/// Most parts between commas a guess looks at (it tries each way of leaving some out).
const GUESS_MAX_CLAUSES: usize = 6;

/// The line's parts between marks (`,` `;` `:` `.` `!` `?`, a dash between spaces), as ranges
/// of token indices.
fn clauses(input: &str, tokens: &[Token], vocab: &parse::Vocabulary) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    for i in 1..=tokens.len() {
        if i < tokens.len() && vocab.longest_phrase("subord", &words[i..]) > 0 {
            out.push(start..i);
            start = i;
            continue;
        }
        let between = match tokens.get(i) {
            Some(t) => input.get(tokens[i - 1].span.end..t.span.start).unwrap_or_default(),
            None => "",
        };
        let dash = between.contains('-') && between.contains(char::is_whitespace);
        if i == tokens.len()
            || dash
            || between.contains([
                ',', ';', ':', '.', '!', '?', '(', ')', '\u{2013}', '\u{2014}', '\u{2026}',
            ])
        {
            out.push(start..i);
            start = i;
        }
    }
    out
}

/// A reply to a yes/no question that starts with its answer and goes on with more than the
/// grammar reads ("affirm, node 2 and lab share the forward hatch", "nope kibo only hooks up
/// to node 2"). See [`answer_first`].
#[derive(Debug, Clone, PartialEq)]
pub struct Answered {
    /// The answer ([`Symbol::Answer`] or [`Symbol::Unsure`]), then what the understood parts
    /// after it say.
    pub symbols: Vec<Symbol>,
    /// The parts after the answer that were not understood, as typed.
    pub unused: Vec<String>,
}

/// Classes of an order's verb: words of one that end an answer's phrase and go on with more
/// ("just skip tranquility") start an order, not the answer; unknown words before one are not
/// a name this world lacks ("from now on sempre avoid kibo", `parse`).
pub(crate) const ORDER_VERBS: &[&str] = &["goto", "enter", "visit", "patrol", "avoid", "stay"];

/// Classes whose phrases start a command or a statement: an answer word that is one of them
/// ("ok", "right", "skip", "connected"; "pass" of "pass through unity …") is not taken as the
/// answer when more follows.
const STARTERS: &[&str] = &[
    "preface",
    "via",
    "please",
    "modal",
    "avoid",
    "goto",
    "enter",
    "visit",
    "patrol",
    "stay",
    "permit",
    "allowedadj",
    "carry",
    "unavoid",
    "forget",
    "stop",
    "connected",
];

/// Most words an answer said first may have ("that's affirmative", "i'm not entirely sure").
const ANSWER_MAX_WORDS: usize = 8;

/// For a line [`understand_all`] refuses, said while the robot waits for a yes or no: its
/// longest first words (at most `ANSWER_MAX_WORDS`) that are understood as an answer, and of
/// the rest, each sentence understood on its own (facts: "negative. JEM only mates to Node
/// 2." keeps both if the second is understood) or, if not, kept as unused. Else the one
/// answer its cue words say (classes `cueyes`, `cueno`, `unsure`: "it's a yes from me"), with
/// the whole line unused. None if the line is understood, or says no answer so. The dialogue
/// calls it only while a question is open: without one, "yes …" answers nothing.
pub fn answer_first(grammar: &Grammar, world: &World, input: &str) -> Option<Answered> {
    let vocab = parse::Vocabulary::new(grammar, world);
    let input = &stated(&vocab, input);
    understand_line(grammar, &vocab, world, input).err()?;
    answer_refused(grammar, &vocab, world, input)
}

/// [`answer_first`] for a line already refused: the answer it starts with, else a part that
/// says the person does not know ([`unsure_part`]), else the same after a timeline's stamp
/// ([`stamped`]: "T+00:03 confirm: YES, …").
fn answer_refused(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Answered> {
    if let Some(a) = answer_leading(grammar, vocab, world, input).or_else(|| unsure_part(grammar, vocab, world, input))
    {
        return Some(a);
    }
    let Some((stamp, rest)) = stamped(vocab, input) else {
        return answer_cued(vocab, input);
    };
    let mut a = match understand_line(grammar, vocab, world, &rest) {
        Ok(symbols) => Some(Answered {
            symbols,
            unused: Vec::new(),
        })
        .filter(|a| matches!(a.symbols.first(), Some(Symbol::Answer(_) | Symbol::Unsure)))?,
        Err(_) => answer_refused(grammar, vocab, world, &rest)?,
    };
    a.unused.insert(0, stamp);
    Some(a)
}

/// The length of the closing phrase of several words that `words` start with, where it starts
/// with a word of "no" ("no dramas", "no worries": it says no "no"), else 0.
fn no_closing(vocab: &parse::Vocabulary, words: &[&str]) -> usize {
    match vocab.longest_phrase("end", words) {
        n @ 2.. if vocab.in_class("no", words[0]) => n,
        _ => 0,
    }
}

/// The answer a refused line starts with, and what the rest says (see [`answer_first`]).
fn answer_leading(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Answered> {
    // "No dramas, you're right to …": a closing phrase that starts with "no" answers nothing.
    let words = words_of(input);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    if no_closing(vocab, &words) > 0 {
        return None;
    }
    let (mut symbols, end) = leading(grammar, vocab, world, input)?;
    let mut unused = Vec::new();
    let rest = input
        .get(end..)
        .unwrap_or_default()
        .trim_start_matches(|c: char| c.is_whitespace() || c.is_ascii_punctuation());
    match understand_line(grammar, vocab, world, rest) {
        Ok(more) => symbols.extend(more),
        Err(_) => {
            for part in sentences(rest) {
                match understand_line(grammar, vocab, world, &part) {
                    Ok(more) => symbols.extend(more),
                    Err(_) => unused.push(part.trim_end_matches(|c: char| c.is_ascii_punctuation()).to_string()),
                }
            }
        }
    }
    // Answers that disagree ("no. well, yes, sorry, it is") are no answer; the same answer
    // again ("i'm not sure, so i'd rather not guess") is one (a second would answer the next
    // question).
    let is_answer = |s: &Symbol| matches!(s, Symbol::Answer(_) | Symbol::Unsure);
    let answer = symbols.first().cloned()?;
    // So are a plain yes and a plain no in what is not used ("no. well, yes, sorry, it is").
    let plain = |yes: bool| says_plainly(&unused, yes);
    // Not knowing, then a plain answer ("im not sure what a capsule is but i think the answer
    // is yes"): the answer is not the first part.
    // A yes or no said by no plain word, then not knowing ("Sure I havent a clue, God knows",
    // "sure, i dunno": "sure" is a particle) is not knowing.
    let head = input.get(..end).unwrap_or_default().to_string();
    let weak = !says_plainly(std::slice::from_ref(&head), true) && !says_plainly(std::slice::from_ref(&head), false);
    let unsure_after = || {
        unused
            .iter()
            .any(|u| answer_cued(vocab, u).is_some_and(|a| a.symbols == [Symbol::Unsure]))
    };
    if matches!(answer, Symbol::Answer(_)) && weak && unsure_after() {
        return Some(Answered {
            symbols: vec![Symbol::Unsure],
            unused: vec![input.trim().to_string()],
        });
    }
    match answer {
        Symbol::Answer(yes) if plain(!yes) => return None,
        Symbol::Unsure if ends_plainly(&unused) => return None,
        _ => {}
    }
    if symbols.iter().any(|s| is_answer(s) && *s != answer) {
        return None;
    }
    let mut seen = false;
    symbols.retain(|s| !is_answer(s) || !std::mem::replace(&mut seen, true));
    Some(Answered { symbols, unused })
}

/// Plain yes words.
const PLAIN_YES: &[&str] = &["yes", "yeah", "yep", "yup", "affirmative", "affirm"];
/// Plain no words.
const PLAIN_NO: &[&str] = &["no", "nope", "nah", "negative"];

/// Whether one of `parts` has a plain yes (or no: `yes` false) among its words.
fn says_plainly(parts: &[String], yes: bool) -> bool {
    let words = if yes { PLAIN_YES } else { PLAIN_NO };
    parts
        .iter()
        .any(|u| tokenize(u).is_ok_and(|ts| ts.iter().any(|t| words.contains(&t.text.as_str()))))
}

/// Whether the parts that end with a plain answer end with one kind of it ("but yes", "… i
/// think the answer is yes"; not "i wouldn't say yes, i wouldn't say no", nor "houston has no
/// data").
fn ends_plainly(parts: &[String]) -> bool {
    let last = |u: &String| tokenize(u).ok().and_then(|ts| ts.last().map(|t| t.text.clone()));
    let ends: Vec<String> = parts.iter().filter_map(last).collect();
    let yes = ends.iter().any(|w| PLAIN_YES.contains(&w.as_str()));
    let no = ends.iter().any(|w| PLAIN_NO.contains(&w.as_str()));
    yes != no
}

/// A reply with a part that says the person does not know, and no part that answers
/// otherwise ("Gosh, you've got me there, I honestly couldn't tell you", "Stand by... Houston
/// has no data on that one, unknown"): not knowing, and the rest not used. Not knowing is
/// the answer that leaves the fact as it was, so it may stand anywhere in the line.
fn unsure_part(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<Answered> {
    let tokens = tokenize(input).ok()?;
    let mut unsure = false;
    let mut unused = Vec::new();
    for c in clauses(input, &tokens, vocab) {
        let text = input.get(tokens[c.start].span.start..tokens[c.end - 1].span.end)?;
        match understand_line(grammar, vocab, world, text) {
            Ok(syms) if syms == [Symbol::Unsure] => unsure = true,
            Ok(syms) if syms.iter().any(|s| matches!(s, Symbol::Answer(_))) => return None,
            // ("go to kibo, I guess": a new order is no reply, however unsure.)
            Ok(syms) if syms.iter().any(|s| matches!(s, Symbol::Command(_))) => return None,
            // (Nor is one only guessed: "could you maybe patrol between Harmony and Columbus?
            // until I say stop, I guess".)
            Err(e)
                if guess_refused(grammar, vocab, world, text, &e)
                    .is_some_and(|g| g.symbols.iter().any(|s| matches!(s, Symbol::Command(_)))) =>
            {
                return None;
            }
            _ => unused.push(text.to_string()),
        }
    }
    // "not sure, but yes": a plain answer in another part answers otherwise.
    if ends_plainly(&unused) {
        return None;
    }
    unsure.then_some(Answered {
        symbols: vec![Symbol::Unsure],
        unused,
    })
}

/// The answer a line starts with ("nope kibo only hooks up to node 2": no), as
/// [`answer_first`] finds it, whether or not the whole line is understood. The dialogue uses
/// it where the line is understood as a statement about another fact than the one asked: the
/// statement alone would drop the answer.
pub fn leading_answer(grammar: &Grammar, world: &World, input: &str) -> Option<Symbol> {
    let vocab = parse::Vocabulary::new(grammar, world);
    leading(grammar, &vocab, world, input).and_then(|(s, _)| s.into_iter().next())
}

/// The longest first words (at most `ANSWER_MAX_WORDS`, not all of them) understood as an
/// answer, and not a phrase that starts something else: their symbols and where they end.
fn leading(grammar: &Grammar, vocab: &parse::Vocabulary, world: &World, input: &str) -> Option<(Vec<Symbol>, usize)> {
    let tokens = tokenize(input).ok()?;
    for k in (1..tokens.len().min(ANSWER_MAX_WORDS + 1)).rev() {
        let end = tokens[k - 1].span.end;
        let Some(Ok(symbols)) = input
            .get(..end)
            .map(|head| understand_line(grammar, vocab, world, head))
        else {
            continue;
        };
        if !matches!(symbols.first(), Some(Symbol::Answer(_) | Symbol::Unsure)) {
            continue;
        }
        // "there is no direct hatch between …": a yes or no alone that a negation goes on with
        // is not the answer ("there is" is a yes only where it ends there); not knowing is
        // ("no clue, not my station").
        if matches!(symbols.as_slice(), [Symbol::Answer(_)])
            && tokens.get(k).is_some_and(|t| NEGATIONS.contains(&t.text.as_str()))
        {
            continue;
        }
        // "ok go home", "skip node 1": a word that is an answer and something else starts
        // something else.
        let words: Vec<String> = tokens[..k].iter().map(|t| t.text.clone()).collect();
        if vocab.in_one_of(&words, STARTERS) {
            continue;
        }
        // "ag man, just skip tranquility": nor is one that ends the words before the rest, if
        // it is an order's verb.
        if (1..words.len()).any(|i| vocab.in_one_of(&words[i..], ORDER_VERBS)) {
            continue;
        }
        return Some((symbols, end));
    }
    None
}

/// The `k`-element subsets of `0..n`, in lexicographic order.
fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut cur: Vec<usize> = (0..k).collect();
    if k == 0 {
        return vec![Vec::new()];
    }
    if k > n {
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
    let read = understand_parsed(grammar, vocab, world, input);
    match (&read, asked_politely(vocab, input)) {
        (Err(_), Some(rest)) => understand_parsed(grammar, vocab, world, rest).or(read),
        _ => read,
    }
}

/// A question asked politely ("please where is the laptop", "kindly which modules are
/// connected to kibo?"): the question after the word of courtesy (class `courtesy`), where a
/// question's word follows it. (An order's "please" is the grammar's: "please go to kibo".)
fn asked_politely<'a>(vocab: &parse::Vocabulary, input: &'a str) -> Option<&'a str> {
    let tokens = tokenize(input).ok()?;
    let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
    let n = vocab.longest_phrase("courtesy", &words);
    let next = words.get(n).filter(|_| n > 0)?;
    let asks = QUESTION_WORDS.contains(next) || ["cop", "knowif", "whs"].iter().any(|c| vocab.in_class(c, next));
    asks.then(|| &input[tokens[n].span.start..])
}

/// [`understand_all_with`] of the line as said.
fn understand_parsed(
    grammar: &Grammar,
    vocab: &parse::Vocabulary,
    world: &World,
    input: &str,
) -> Result<Vec<Symbol>, LanguageError> {
    let trees = parse::parse_with(grammar, vocab, input)?;
    let mut symbols = first_grounded(&trees, |t| ground::ground_all(world, vocab, input, t)).unwrap_or(Err(
        LanguageError::Empty {
            expected: Expected::default(),
        },
    ))?;
    // "hold position in the jem, i say again, hold position in the jem": said once.
    symbols.dedup();
    patrols_as_one(&mut symbols);
    Ok(match asked(vocab, input) {
        true => as_questions(symbols),
        false => symbols,
    })
}

/// "Patrol Kibo and Harmony keep going round": patrols one after another are one patrol of
/// all their regions (a patrol never ends, so one after it would never start).
fn patrols_as_one(symbols: &mut Vec<Symbol>) {
    let mut out: Vec<Symbol> = Vec::with_capacity(symbols.len());
    for s in symbols.drain(..) {
        match (out.last_mut(), s) {
            (Some(Symbol::Command(Command::Patrol(all))), Symbol::Command(Command::Patrol(more))) => {
                for t in more {
                    if !all.contains(&t) {
                        all.push(t);
                    }
                }
            }
            (_, s) => out.push(s),
        }
    }
    *symbols = out;
}

/// Whether a sentence ends with a question mark ("kibo connected to harmony?", "UNITY HARMONY
/// CONNECTED??"): said as a fact, it asks whether the fact holds. A question mark after a
/// part that names nothing asks for a read-back, not about the fact ("the laptop is in
/// destiny, copy?", "…, right?").
fn asked(vocab: &parse::Vocabulary, sentence: &str) -> bool {
    let s = sentence.trim_end_matches(|c: char| c.is_whitespace() || matches!(c, '"' | '\'' | ')' | '\u{201d}'));
    if !s.ends_with('?') {
        return false;
    }
    let last = s.rsplit([',', ';', ':', '\u{2013}', '\u{2014}']).next().unwrap_or(s);
    let words = words_of(last);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    !believed(vocab, &words) && (0..words.len()).any(|i| vocab.name_len(&words[i..]) > 0)
}

/// Whether `words` say what the person believes ("i think …", "i reckon …"; class
/// `cueopinion`): said rising ("i think columbus is connected to harmony?"), it is told, not
/// asked.
fn believed(vocab: &parse::Vocabulary, words: &[&str]) -> bool {
    matches!(words, ["i", w, ..] if vocab.in_class("cueopinion", w))
}

/// Facts said with a question mark are yes/no questions about them (one per fact).
fn as_questions(symbols: Vec<Symbol>) -> Vec<Symbol> {
    symbols
        .into_iter()
        .flat_map(|symbol| match symbol {
            Symbol::Declare(f) => vec![Symbol::Ask(f.atom)],
            Symbol::DeclareAll(fs) => fs.into_iter().map(|f| Symbol::Ask(f.atom)).collect(),
            s => vec![s],
        })
        .collect()
}

/// Whether the words of `sentence` are, whole, a phrase of `class` ("Now.", "Please remember
/// that.").
fn said_as(vocab: &parse::Vocabulary, class: &str, sentence: &str) -> bool {
    let words = words_of(sentence);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    vocab.is_phrase(class, &words)
}

/// Whether a mark, or the end of the line, follows token `i` of `input`.
fn marked_after(input: &str, tokens: &[Token], i: usize) -> bool {
    marked_after_by(input, tokens, i, |c| c.is_ascii_punctuation())
}

/// Whether a character that `mark` takes, or the end of the line, follows token `i`.
fn marked_after_by(input: &str, tokens: &[Token], i: usize, mark: impl Fn(char) -> bool) -> bool {
    tokens.get(i + 1).is_none_or(|next| {
        input
            .get(tokens[i].span.end..next.span.start)
            .is_some_and(|between| between.contains(&mark))
    })
}

/// The lowercased words of `text` ([`tokenize`]'s), none where it does not tokenize.
fn words_of(text: &str) -> Vec<String> {
    tokenize(text)
        .map(|ts| ts.into_iter().map(|t| t.text).collect())
        .unwrap_or_default()
}

/// The sentences of a line (see [`understand_all`]).
fn sentences(input: &str) -> Vec<String> {
    sentence_parts(input).into_iter().map(|(p, _)| p).collect()
}

/// [`sentences`], each with whether it started with "then" or "and then" (what it says comes
/// after what came before).
fn sentence_parts(input: &str) -> Vec<(String, bool)> {
    raw_sentences(input)
        .into_iter()
        .map(|p| {
            let p = p.trim();
            let lower = p.to_lowercase();
            let (rest, then) = ["and then ", "then ", "and "]
                .iter()
                .find_map(|w| {
                    if lower.starts_with(w) {
                        p.get(w.len()..).map(|r| (r, *w != "and "))
                    } else {
                        None
                    }
                })
                .unwrap_or((p, false));
            (rest.trim().to_string(), then)
        })
        .filter(|(p, _)| !p.trim_matches(|c: char| c.is_ascii_punctuation()).is_empty())
        .collect()
}

/// The line's sentences as typed, each with the mark that ends it ('.', ';', '!', '?' before
/// a space).
fn raw_sentences(input: &str) -> Vec<String> {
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
            // A few names each: the lexicon has dozens for some regions.
            let more = if names.len() > KNOWN_NAMES_SHOWN { ", …" } else { "" };
            names.truncate(KNOWN_NAMES_SHOWN);
            format!("{} ({}{more})", r.id, names.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ");
    Err(Box::new(RegionNameError {
        name: name.to_string(),
        reason,
        known,
    }))
}
