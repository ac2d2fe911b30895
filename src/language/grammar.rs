//! The grammar: phrase rules (`grammar.txt`, read with nom), the lexicon (`lexicon.toml`) and
//! the generation templates (`generation.toml`). Words and phrase structure live in those files;
//! the code only knows the labels and word classes that grounding reads.

use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use nom::{
    IResult, Parser,
    branch::alt,
    bytes::complete::{tag, take_till, take_while1},
    character::complete::{char, one_of, space0, space1},
    combinator::{opt, rest},
    multi::many1,
    sequence::{delimited, preceded},
};
use serde::Deserialize;

use super::error::GrammarError;
use super::tokens::phrase_words;

/// How often an item of a rule may occur.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Repeat {
    One,
    Optional,
    OneOrMore,
}

/// What an item matches.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum ItemKind {
    /// Index into `Grammar::rules`.
    Rule(usize),
    /// A word class of the lexicon, and its number (the same for every item of the class: the
    /// parser's memo of class matches is keyed by it).
    Class(String, usize),
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Item {
    pub kind: ItemKind,
    pub repeat: Repeat,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Rule {
    pub name: String,
    /// (Shared with the parse trees labelled by it.)
    pub label: std::sync::Arc<str>,
    pub alternatives: Vec<Vec<Item>>,
    pub describe: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ClassEntry {
    pub tag: String,
    #[serde(default)]
    pub describe: Option<String>,
    #[serde(default)]
    pub words: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NameEntry {
    pub words: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Lexicon {
    pub class: BTreeMap<String, ClassEntry>,
    #[serde(default)]
    pub region: BTreeMap<String, NameEntry>,
    #[serde(default)]
    pub object: BTreeMap<String, NameEntry>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Referring {
    pub region: Vec<String>,
    pub object: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Questions {
    pub connected: Vec<String>,
    pub object_in: Vec<String>,
    pub where_are_you: Vec<String>,
    pub are_you_in: Vec<String>,
    pub route_to: Vec<String>,
    pub route_from: Vec<String>,
    pub objects_in: Vec<String>,
    pub where_is: Vec<String>,
    pub connected_to: Vec<String>,
    pub regions: Vec<String>,
    pub help: Vec<String>,
    pub world: Vec<String>,
    pub doing: Vec<String>,
    pub about: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Statements {
    pub connected: Vec<String>,
    pub not_connected: Vec<String>,
    pub object_in: Vec<String>,
    pub not_object_in: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Commands {
    pub go_to: Vec<String>,
    pub visit: Vec<String>,
    pub patrol: Vec<String>,
    pub avoid: Vec<String>,
    pub stay: Vec<String>,
    pub avoid_always: Vec<String>,
    pub allow: Vec<String>,
    pub whenever: Vec<String>,
    pub forget: Vec<String>,
    pub forget_about: Vec<String>,
    pub visit_conjunction: String,
    pub patrol_conjunction: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Answers {
    pub yes: Vec<String>,
    pub no: Vec<String>,
    pub unsure: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Replies {
    pub location: String,
    pub unknown_location: String,
    pub in_region: String,
    pub route: String,
    pub no_route: String,
    pub already_there: String,
    pub objects_in: String,
    pub nothing_in: String,
    pub not_in_region: String,
    pub acknowledged: String,
    pub will_avoid: String,
    pub will_always_avoid: String,
    pub allowed: String,
    pub not_avoided: String,
    pub no_connections_known: String,
    pub dropping_question: String,
    pub no_question: String,
    pub unsure: String,
    pub plan: String,
    pub route_separator: String,
    pub done: String,
    pub stopped: String,
    pub not_moving: String,
    pub lap: String,
    pub patrolling: String,
    pub patrol_stopped: String,
    pub patrol_ended: String,
    pub stopped_other: String,
    pub watching: String,
    pub not_watching: String,
    pub object_at: String,
    pub object_unknown: String,
    pub connections: String,
    pub no_known_connections: String,
    pub regions: String,
    pub list_separator: String,
    pub list_last: String,
    pub no_passage: String,
    pub busy: String,
    pub object_nowhere: String,
    pub unreachable: String,
    pub target_avoided: String,
    pub avoided_on_every_route: String,
    pub avoided_separator: String,
    pub needs_undecided: String,
    pub too_many_facts: String,
    pub too_many_possibilities: String,
    pub out_of_nodes: String,
    pub out_of_time: String,
    pub will_respond: String,
    pub forgotten: String,
    pub nothing_to_forget: String,
    pub condition_avoided: String,
    pub avoid_conditional: String,
    pub ends_in_condition: String,
    pub conditions: String,
    pub seen_in_flight: String,
    pub hello: String,
    pub thanks: String,
    pub praise: String,
    pub bye: String,
    pub waiting: String,
    pub idle: String,
    pub about: String,
    pub nothing_about: String,
    pub kept_observation: String,
    pub did_you_mean: String,
    pub did_you_mean_plain: String,
    pub say_again: String,
    pub took_answer: String,
    /// See [`Sentence::LeftOut`](super::Sentence::LeftOut).
    pub left_out: String,
    /// See [`Sentence::TookQuestion`](super::Sentence::TookQuestion).
    pub took_question: String,
    /// See [`Sentence::TookOrder`](super::Sentence::TookOrder).
    pub took_order: String,
    /// See [`Sentence::TookCondition`](super::Sentence::TookCondition).
    pub took_condition: String,
    /// See [`Sentence::TookRestriction`](super::Sentence::TookRestriction).
    pub took_restriction: String,
    /// [`Sentence::TookRestriction`](super::Sentence::TookRestriction) with nothing to take
    /// back.
    pub took_plain: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Templates {
    pub referring: Referring,
    pub question: Questions,
    pub statement: Statements,
    pub command: Commands,
    pub answer: Answers,
    pub reply: Replies,
}

/// The structured-English grammar: phrase rules, lexicon and generation templates.
///
/// Load a directory with [`Grammar::load`] or use the shipped `grammar/` with
/// [`Grammar::builtin`]. A grammar is independent of any world; parsing takes the world so that
/// region and object names of the world are words too.
#[derive(Debug, Clone)]
pub struct Grammar {
    pub(crate) rules: Vec<Rule>,
    pub(crate) start: usize,
    pub(crate) lexicon: Lexicon,
    /// Lexicon phrases split into words, per class (regions/objects: per id, in file order).
    pub(crate) class_words: FxHashMap<String, Vec<Vec<String>>>,
    /// Every word of [`Grammar::class_words`]: what parsing knows before a world's names.
    pub(crate) class_known: FxHashSet<String>,
    /// `class_known` in sorted order (for typo suggestions whose ties go to the first), each
    /// word with its length in characters.
    pub(crate) class_sorted: Vec<(String, usize)>,
    /// Per class, the first words of its phrases, each once (where it first starts one), with
    /// its length in characters: what a typo of a word the class expects is compared with.
    pub(crate) class_firsts: FxHashMap<String, Vec<(String, usize)>>,
    /// The one-word phrases of [`Grammar::class_words`]: words a class has on their own, not
    /// only inside a longer phrase ("per" of "per favore").
    pub(crate) class_single: FxHashSet<String>,
    /// Per class, its phrases by their first word (indices into [`Grammar::class_words`], in
    /// lexicon order): what a parse compares at a word.
    pub(crate) class_first: FxHashMap<String, FxHashMap<String, Vec<usize>>>,
    pub(crate) region_words: Vec<(String, Vec<Vec<String>>)>,
    pub(crate) object_words: Vec<(String, Vec<Vec<String>>)>,
    pub(crate) templates: Templates,
    /// The stop phrases (class `stop`) and the words said around them (class `stopfill`),
    /// split as [`Grammar::is_stop`] compares them.
    pub(crate) stop_phrases: StopPhrases,
}

/// What [`Grammar::is_stop`] compares a line with.
#[derive(Debug, Clone, Default)]
pub(crate) struct StopPhrases {
    /// Class `stop`: "stop", "cancel that", "all stop".
    stop: Vec<Vec<String>>,
    /// Class `stopfill`: a call sign or closing word around them ("astrobee", "over").
    fill: Vec<Vec<String>>,
    /// Words of an order (the first word of each phrase of the command verbs' classes) and of
    /// the lexicon's names: a sentence with one is not said around a stop.
    ordering: HashSet<String>,
    /// Every word of the lexicon (its classes and names).
    known: HashSet<String>,
    /// Class `cuestop`: a word that stops wherever it stands in a line of no other order
    /// ([`stops_loud`]).
    loud: HashSet<String>,
    /// Class `cuenostop`: a word that makes a line with one no stop ("until i say stop", "if").
    unloud: HashSet<String>,
    /// Class `neg`: a denial ("don't stop").
    denial: HashSet<String>,
    /// Words that are no other order beside a stop's word ([`stops_loud`]): those of the
    /// classes `stop` and `stopfill` ("hold it", "and") and of `det` (a name's "the").
    calm: HashSet<String>,
}

/// Classes grounding reads; a lexicon must declare them.
const REQUIRED_CLASSES: &[&str] = &[
    "region", "object", "unknown", "head", "cc", "goto", "visit", "patrol", "avoid", "stay", "neg", "in", "yes", "no",
];

/// File names inside a grammar directory.
pub const GRAMMAR_FILE: &str = "grammar.txt";
/// See [`GRAMMAR_FILE`].
pub const LEXICON_FILE: &str = "lexicon.toml";
/// See [`GRAMMAR_FILE`].
pub const GENERATION_FILE: &str = "generation.toml";

enum Line<'a> {
    Rule {
        name: &'a str,
        label: Option<&'a str>,
        items: Vec<(bool, &'a str, Option<char>)>,
    },
    Describe {
        name: &'a str,
        text: &'a str,
    },
}

fn ident(i: &str) -> IResult<&str, &str> {
    take_while1(|c: char| c.is_ascii_alphanumeric() || c == '_').parse(i)
}

fn item(i: &str) -> IResult<&str, (bool, &str, Option<char>)> {
    (opt(char('@')), ident, opt(one_of("?+")))
        .map(|(at, name, rep)| (at.is_some(), name, rep))
        .parse(i)
}

fn describe_line(i: &str) -> IResult<&str, Line<'_>> {
    (
        tag("describe"),
        space1,
        ident,
        space1,
        delimited(char('"'), take_till(|c| c == '"'), char('"')),
    )
        .map(|(_, _, name, _, text)| Line::Describe { name, text })
        .parse(i)
}

fn rule_line(i: &str) -> IResult<&str, Line<'_>> {
    (
        ident,
        opt(preceded(char(':'), ident)),
        space0,
        tag("->"),
        many1(preceded(space1, item)),
    )
        .map(|(name, label, _, _, items)| Line::Rule { name, label, items })
        .parse(i)
}

fn line(i: &str) -> IResult<&str, Line<'_>> {
    let (rest, parsed) = alt((describe_line, rule_line)).parse(i)?;
    let (rest, _) = (space0, rest_if_blank).parse(rest)?;
    Ok((rest, parsed))
}

fn rest_if_blank(i: &str) -> IResult<&str, &str> {
    let (r, s) = rest.parse(i)?;
    if s.trim().is_empty() {
        Ok((r, s))
    } else {
        Err(nom::Err::Error(nom::error::Error::new(i, nom::error::ErrorKind::Eof)))
    }
}

fn strip_comment(l: &str) -> &str {
    let mut in_quote = false;
    for (i, c) in l.char_indices() {
        match c {
            '"' => in_quote = !in_quote,
            '#' if !in_quote => return &l[..i],
            _ => {}
        }
    }
    l
}

fn parse_rules(text: &str, path: &Path, lexicon: &Lexicon) -> Result<(Vec<Rule>, usize), GrammarError> {
    let err = |line: Option<usize>, reason: String| GrammarError {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut parsed = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let l = strip_comment(raw).trim();
        if l.is_empty() {
            continue;
        }
        match line(l) {
            Ok((_, p)) => parsed.push((n + 1, p)),
            Err(_) => {
                return Err(err(
                    Some(n + 1),
                    format!("cannot read {l:?}: expected `NAME -> item ...` or `describe NAME \"text\"`"),
                ));
            }
        }
    }
    let mut rules: Vec<Rule> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    for (n, p) in &parsed {
        if let Line::Rule { name, label, .. } = p {
            let label: std::sync::Arc<str> = label.unwrap_or(name).into();
            match index.get(*name) {
                Some(&i) if rules[i].label != label => {
                    return Err(err(
                        Some(*n),
                        format!("rule {name} has two labels: {} and {label}", rules[i].label),
                    ));
                }
                Some(_) => {}
                None => {
                    index.insert(name.to_string(), rules.len());
                    rules.push(Rule {
                        name: name.to_string(),
                        label,
                        alternatives: Vec::new(),
                        describe: None,
                    });
                }
            }
        }
    }
    let mut class_ids: HashMap<&str, usize> = HashMap::new();
    for (n, p) in parsed {
        match p {
            Line::Describe { name, text } => match index.get(name) {
                Some(&i) => rules[i].describe = Some(text.to_string()),
                None => return Err(err(Some(n), format!("describe: no rule {name}"))),
            },
            Line::Rule { name, items, .. } => {
                let mut alt = Vec::new();
                for (is_class, item_name, rep) in items {
                    let kind = if is_class {
                        if !lexicon.class.contains_key(item_name) {
                            return Err(err(Some(n), format!("@{item_name} is not a class of {LEXICON_FILE}")));
                        }
                        let next = class_ids.len();
                        ItemKind::Class(item_name.to_string(), *class_ids.entry(item_name).or_insert(next))
                    } else {
                        match index.get(item_name) {
                            Some(&i) => ItemKind::Rule(i),
                            None => return Err(err(Some(n), format!("no rule {item_name}"))),
                        }
                    };
                    let repeat = match rep {
                        Some('?') => Repeat::Optional,
                        Some('+') => Repeat::OneOrMore,
                        _ => Repeat::One,
                    };
                    alt.push(Item { kind, repeat });
                }
                rules[index[name]].alternatives.push(alt);
            }
        }
    }
    let start = *index
        .get("S")
        .ok_or_else(|| err(None, "no rule S (the sentence)".to_string()))?;
    Ok((rules, start))
}

impl Grammar {
    /// Load `grammar.txt`, `lexicon.toml` and `generation.toml` from a directory. Errors carry
    /// the file and, where known, the line.
    pub fn load(dir: impl AsRef<Path>) -> Result<Grammar, GrammarError> {
        let dir = dir.as_ref();
        let read = |name: &str| -> Result<(PathBuf, String), GrammarError> {
            let path = dir.join(name);
            std::fs::read_to_string(&path)
                .map(|t| (path.clone(), t))
                .map_err(|e| GrammarError {
                    path,
                    line: None,
                    reason: e.to_string(),
                })
        };
        let g = read(GRAMMAR_FILE)?;
        let l = read(LEXICON_FILE)?;
        let t = read(GENERATION_FILE)?;
        Grammar::from_texts((&g.0, &g.1), (&l.0, &l.1), (&t.0, &t.1))
    }

    /// The shipped grammar (`grammar/`, compiled in). Reads the files on every call (about a
    /// millisecond): build it once and share it.
    pub fn builtin() -> Grammar {
        Grammar::from_texts(
            (
                Path::new("grammar/grammar.txt"),
                include_str!("../../grammar/grammar.txt"),
            ),
            (
                Path::new("grammar/lexicon.toml"),
                include_str!("../../grammar/lexicon.toml"),
            ),
            (
                Path::new("grammar/generation.toml"),
                include_str!("../../grammar/generation.toml"),
            ),
        )
        .expect("the shipped grammar is valid (tested)")
    }

    fn from_texts(
        grammar: (&Path, &str),
        lexicon: (&Path, &str),
        generation: (&Path, &str),
    ) -> Result<Grammar, GrammarError> {
        let toml_err = |path: &Path, text: &str, e: toml::de::Error| GrammarError {
            path: path.to_path_buf(),
            line: e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1),
            reason: e.message().to_string(),
        };
        let lex: Lexicon = toml::from_str(lexicon.1).map_err(|e| toml_err(lexicon.0, lexicon.1, e))?;
        for c in REQUIRED_CLASSES {
            if !lex.class.contains_key(*c) {
                return Err(GrammarError {
                    path: lexicon.0.to_path_buf(),
                    line: None,
                    reason: format!("class {c} is missing (grounding reads it)"),
                });
            }
        }
        let templates: Templates = toml::from_str(generation.1).map_err(|e| toml_err(generation.0, generation.1, e))?;
        let (rules, start) = parse_rules(grammar.1, grammar.0, &lex)?;
        let split = |ws: &[String]| -> Vec<Vec<String>> {
            ws.iter().map(|w| phrase_words(w)).filter(|w| !w.is_empty()).collect()
        };
        let class_words: FxHashMap<String, Vec<Vec<String>>> =
            lex.class.iter().map(|(k, v)| (k.clone(), split(&v.words))).collect();
        // (The cue classes are read by the cue reading only: their words are not the grammar's.)
        let cue = |class: &str| class.starts_with("cue");
        let class_known = class_words
            .iter()
            .filter(|(class, _)| !matches!(class.as_str(), "region" | "object") && !cue(class))
            .flat_map(|(_, phrases)| phrases.iter().flatten().cloned())
            .collect();
        let class_known: FxHashSet<String> = class_known;
        let mut class_sorted: Vec<(String, usize)> =
            class_known.iter().map(|w| (w.clone(), w.chars().count())).collect();
        class_sorted.sort_unstable();
        let class_firsts = class_words
            .iter()
            .map(|(class, phrases)| {
                let mut seen: FxHashSet<&str> = FxHashSet::default();
                let firsts = phrases
                    .iter()
                    .filter_map(|p| p.first())
                    .filter(|first| seen.insert(first.as_str()))
                    .map(|first| (first.clone(), first.chars().count()))
                    .collect();
                (class.clone(), firsts)
            })
            .collect();
        let class_single = class_words
            .iter()
            .filter(|(class, _)| !cue(class))
            .flat_map(|(_, phrases)| phrases)
            .filter_map(|p| match p.as_slice() {
                [w] => Some(w.clone()),
                _ => None,
            })
            .collect();
        let class_first = class_words
            .iter()
            .map(|(class, phrases)| (class.clone(), by_first_word(phrases.iter().map(Vec::as_slice))))
            .collect();
        let region_words = lex.region.iter().map(|(k, v)| (k.clone(), split(&v.words))).collect();
        let object_words = lex.object.iter().map(|(k, v)| (k.clone(), split(&v.words))).collect();
        let stop_phrases = stop_phrases(&lex);
        Ok(Grammar {
            stop_phrases,
            rules,
            start,
            lexicon: lex,
            class_words,
            class_known,
            class_sorted,
            class_firsts,
            class_single,
            class_first,
            region_words,
            object_words,
            templates,
        })
    }

    /// The number of the phrase rule called `name`.
    pub(crate) fn rule_index(&self, name: &str) -> Option<usize> {
        self.rules.iter().position(|r| r.name == name)
    }

    /// Lexicon phrases for a region id (as written in `lexicon.toml`; empty if none).
    pub fn region_phrases(&self, id: &str) -> &[String] {
        self.lexicon.region.get(id).map(|e| e.words.as_slice()).unwrap_or(&[])
    }

    /// Lexicon phrases for an object id (as written in `lexicon.toml`; empty if none).
    pub fn object_phrases(&self, id: &str) -> &[String] {
        self.lexicon.object.get(id).map(|e| e.words.as_slice()).unwrap_or(&[])
    }

    /// Whether `line` is, whole, the lexicon's stop phrases (class `stop`: "stop", "halt!",
    /// "stop now", …), case and punctuation aside: one, or several ("cancel that, stop moving",
    /// "stop stop stop"), with words of class `stopfill` around them ("Astrobee, all stop,
    /// over"). No parse: cheap enough for every line read while the robot flies.
    pub fn is_stop(&self, line: &str) -> bool {
        stops(&self.stop_phrases, line)
    }
}

/// Whether the line's words are stop phrases (at least one) and filling words, one after
/// another, and nothing else.
///
/// A line of several sentences (split at `.`, `!`, `?` and `;`) is a stop too where one of
/// them is, and none of the others names a place or has an order's verb ("stop. STOP. u r in
/// my face"; not "stop. go home."). A sentence that starts with a stop and goes on with a few
/// words of no order is one too ([`stops_first`]: "Whoa! Stop theer, stop!", "stop dude").
fn stops(phrases: &StopPhrases, line: &str) -> bool {
    stops_said(phrases, line) || stops_loud(phrases, line)
}

/// [`stops`] by the stop phrases: the line whole, or one of its sentences with the others
/// naming no place and giving no order.
fn stops_said(phrases: &StopPhrases, line: &str) -> bool {
    if stops_whole(phrases, line) {
        return true;
    }
    let sentences: Vec<&str> = line
        .split(['.', '!', '?', ';'])
        .filter(|s| s.chars().any(char::is_alphanumeric))
        .collect();
    if sentences.len() < 2 {
        return sentences.first().is_some_and(|s| stops_first(phrases, s));
    }
    let mut stopped = false;
    for s in sentences {
        if stops_whole(phrases, s) || stops_first(phrases, s) {
            stopped = true;
        } else if stop_words(s).iter().any(|w| phrases.ordering.contains(w)) {
            return false;
        }
    }
    stopped
}

/// Whether a line says a stop's word (class `cuestop`: "stop", "halt", "freeze") and gives no
/// other order: it names no place and has no order's verb, asks nothing (no `?`), has no word
/// that makes it something else (class `cuenostop`: "until i say stop", "if …"), and no
/// denial is said just before it ("don't stop"). Said loudly around other words, it is a
/// stop: "STOP!! Halt right where you are, in the name of all that is holy", "Ei stop! stop
/// there now!!", "Attention, this is an immediate stop. Stop all movement NOW, thank you.".
fn stops_loud(phrases: &StopPhrases, line: &str) -> bool {
    if line.contains('?') {
        return false;
    }
    let words = stop_words(line);
    // (A denial just before the word: "don't stop", "do not ever stop".)
    let denied = |i: usize| words[i.saturating_sub(3)..i].iter().any(|w| phrases.denial.contains(w));
    // (In a telegram, all capitals, a "STOP" after other words ends what they say: "AFFIRMATIVE
    // STOP", "REQ YOUR PRESENT POSN STOP".)
    let telegram = !line.chars().any(char::is_lowercase);
    let ends = |i: usize| telegram && i > 0 && words[i] == "stop" && !phrases.loud.contains(&words[i - 1]);
    (0..words.len()).any(|i| phrases.loud.contains(&words[i]) && !denied(i) && !ends(i))
        && !words.iter().any(|w| {
            // (The stop's own words, "stopping", are no other order either.)
            let own = phrases.calm.contains(w) || phrases.loud.iter().any(|l| w.starts_with(l.as_str()));
            (phrases.ordering.contains(w) && !own) || phrases.unloud.contains(w)
        })
}

/// Most words after a stop that a sentence may have and still be one ([`stops_first`]).
const STOP_TRAILING: usize = 3;

/// Whether a sentence starts with a stop (its phrases and filling words) and goes on with a
/// few words that the lexicon lacks, or a stop's word again ("Stop theer, stop", "Stop
/// immediately, pleese", "stop b'y"); not with a word it knows ("hold position", "wait here",
/// "cancel all conditions" are orders).
fn stops_first(phrases: &StopPhrases, sentence: &str) -> bool {
    let words = stop_words(sentence);
    let stop = |w: &String| phrases.stop.iter().any(|p| p == std::slice::from_ref(w));
    let other = |w: &String| !stop(w) && phrases.known.contains(w);
    (1..words.len()).rev().any(|k| {
        let rest = &words[k..];
        rest.len() <= STOP_TRAILING && stops_whole(phrases, &words[..k].join(" ")) && !rest.iter().any(other)
    })
}

/// [`stops`] for one sentence, or a line read whole.
fn stops_whole(phrases: &StopPhrases, line: &str) -> bool {
    // A timeline's stamp before it ("Step 4, T+00:45: STOP patrol."): its numbers and times
    // fill.
    let stamp = |w: &String| super::tokens::is_time_number(w) || ["t", "gmt", "utc"].contains(&w.as_str());
    let words: Vec<String> = stop_words(line).into_iter().filter(|w| !stamp(w)).collect();
    // reach[i]: whether the first i words are phrases; said[i]: and one of them a stop.
    let n = words.len();
    let mut reach = vec![None; n + 1];
    reach[0] = Some(false);
    for i in 0..n {
        let Some(said) = reach[i] else { continue };
        let fits = |p: &Vec<String>| words.get(i..i + p.len()).is_some_and(|w| w == p.as_slice());
        for (p, is_stop) in phrases
            .stop
            .iter()
            .map(|p| (p, true))
            .chain(phrases.fill.iter().map(|p| (p, false)))
        {
            if !p.is_empty() && fits(p) {
                let to = &mut reach[i + p.len()];
                *to = Some(to.unwrap_or(false) || said || is_stop);
            }
        }
    }
    reach[n] == Some(true)
}

/// The words of a line as [`Grammar::is_stop`] compares them: lowercased, split at every
/// character that is not a letter or digit.
fn stop_words(line: &str) -> Vec<String> {
    line.split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

/// [`Grammar::is_stop`] of the shipped grammar (`grammar/lexicon.toml`, compiled in), without
/// building the rest of it: the lexicon's stop phrases are read once, on first use.
pub fn is_stop_builtin(line: &str) -> bool {
    static PHRASES: std::sync::OnceLock<StopPhrases> = std::sync::OnceLock::new();
    let phrases = PHRASES.get_or_init(|| {
        toml::from_str::<Lexicon>(include_str!("../../grammar/lexicon.toml"))
            .map(|l| stop_phrases(&l))
            .unwrap_or_default()
    });
    stops(phrases, line)
}

/// The lexicon's stop phrases (class `stop`) and filling words (class `stopfill`), each split
/// as [`stop_words`] splits a line.
fn stop_phrases(lexicon: &Lexicon) -> StopPhrases {
    let class = |name: &str| -> Vec<Vec<String>> {
        lexicon
            .class
            .get(name)
            .map(|c| {
                c.words
                    .iter()
                    .map(|w| stop_words(w))
                    .filter(|w| !w.is_empty())
                    .collect()
            })
            .unwrap_or_default()
    };
    // (The first word after who is told: "i don't want you in" makes "don't" an order's
    // word, not "i": "Could you kindly stop, dear? Oh I hope I didnt break anything." stops.)
    let persons: HashSet<String> = class("you").into_iter().flatten().collect();
    let firsts = ["goto", "visit", "enter", "patrol", "avoid", "stay", "home", "carry"]
        .iter()
        .flat_map(|c| class(c))
        .filter_map(|p| p.into_iter().find(|w| !persons.contains(w)));
    let names = lexicon
        .region
        .values()
        .chain(lexicon.object.values())
        .flat_map(|e| e.words.iter().flat_map(|w| stop_words(w)));
    let known = lexicon
        .class
        .values()
        .flat_map(|c| c.words.iter())
        .chain(
            lexicon
                .region
                .values()
                .chain(lexicon.object.values())
                .flat_map(|e| e.words.iter()),
        )
        .flat_map(|w| stop_words(w))
        .collect();
    StopPhrases {
        known,
        loud: class("cuestop").into_iter().flatten().collect(),
        unloud: class("cuenostop").into_iter().flatten().collect(),
        denial: class("neg").into_iter().flatten().collect(),
        calm: ["stop", "stopfill", "det"]
            .iter()
            .flat_map(|c| class(c))
            .flatten()
            .collect(),
        stop: class("stop"),
        fill: class("stopfill"),
        // (Of names, the words of three letters or more: "u" of "u s lab" is also "you".)
        ordering: firsts.chain(names.filter(|w| w.chars().count() >= 3)).collect(),
    }
}

/// First word → indices of the phrases that start with it, in order (how the parser finds the
/// phrases of a class, or a world's names, that may start at a word).
pub(crate) fn by_first_word<'p>(phrases: impl IntoIterator<Item = &'p [String]>) -> FxHashMap<String, Vec<usize>> {
    let mut by_first: FxHashMap<String, Vec<usize>> = FxHashMap::default();
    for (i, p) in phrases.into_iter().enumerate() {
        if let Some(first) = p.first() {
            by_first.entry(first.clone()).or_default().push(i);
        }
    }
    by_first
}
