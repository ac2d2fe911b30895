//! Parsing tokens into constituency trees with the grammar's phrase rules: a backtracking,
//! memoising (packrat) interpreter of `grammar.txt` that returns every parse in rule order and,
//! on failure, the furthest word reached and what the grammar expected there.

use rustc_hash::{FxHashMap, FxHashSet};
use std::borrow::Cow;
use std::fmt;
use std::rc::Rc;
use std::sync::Arc;

use super::error::{Expected, LanguageError};
use super::grammar::{Grammar, ItemKind, Repeat};
use super::tokens::{Span, Token, phrase_words, tokenize};
use crate::world::World;

/// At most this many parses are kept per rule and position (bounds work on odd input).
const MAX_PARSES: usize = 32;

/// The class of closing words ("please", "now", "itself", "over"): several in a row are one.
const END_CLASS: &str = "end";
/// Most closing phrases read as one.
const MAX_CHAINED: usize = 4;

/// One word (or multi-word phrase) of the sentence: a leaf of the parse tree.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Word {
    /// Part-of-speech label from the lexicon class, e.g. `"NNP"`.
    pub tag: String,
    /// The lexicon class, e.g. `"region"`, `"goto"`, `"det"`.
    pub class: String,
    /// The words, lowercased, joined by single spaces, e.g. `"node 2"`.
    pub text: String,
    /// For `region` and `object` leaves: the id referred to, e.g. `"harmony"`.
    pub sense: Option<String>,
    /// Where the words are in the utterance.
    pub span: Span,
}

/// A constituency parse tree: phrases labelled by the grammar (S, NP, VP, PP, …) over words.
/// Subtrees are shared: a parser combines the same constituents in many ways, and a clone
/// copies no words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParseTree {
    /// An inner node.
    Phrase {
        /// The label, e.g. `"NP"`.
        label: Arc<str>,
        /// Constituents, in sentence order (never empty).
        children: Arc<[ParseTree]>,
    },
    /// A leaf.
    Word(Arc<Word>),
}

impl ParseTree {
    /// The node label, or the word's part-of-speech tag.
    pub fn label(&self) -> &str {
        match self {
            ParseTree::Phrase { label, .. } => label,
            ParseTree::Word(w) => &w.tag,
        }
    }

    /// Constituents (empty for a word).
    pub fn children(&self) -> &[ParseTree] {
        match self {
            ParseTree::Phrase { children, .. } => children,
            ParseTree::Word(_) => &[],
        }
    }

    /// The leaf, if this is one.
    pub fn word(&self) -> Option<&Word> {
        match self {
            ParseTree::Word(w) => Some(w),
            ParseTree::Phrase { .. } => None,
        }
    }

    /// The span from the first to the last word.
    pub fn span(&self) -> Span {
        match self {
            ParseTree::Word(w) => w.span,
            ParseTree::Phrase { children, .. } => {
                let first = children.first().map(ParseTree::span);
                let last = children.last().map(ParseTree::span);
                match (first, last) {
                    (Some(f), Some(l)) => Span {
                        start: f.start,
                        end: l.end,
                        column: f.column,
                    },
                    _ => Span {
                        start: 0,
                        end: 0,
                        column: 1,
                    },
                }
            }
        }
    }

    /// Every leaf, in sentence order.
    pub fn words(&self) -> Vec<&Word> {
        match self {
            ParseTree::Word(w) => vec![w],
            ParseTree::Phrase { children, .. } => children.iter().flat_map(ParseTree::words).collect(),
        }
    }
}

impl fmt::Display for ParseTree {
    /// Penn-Treebank brackets: `(S (VP (VB go) (PP (TO to) (NP (DT the) (NNP kibo)))))`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseTree::Word(w) => write!(f, "({} {})", w.tag, w.text),
            ParseTree::Phrase { label, children } => {
                write!(f, "({label}")?;
                for c in children.iter() {
                    write!(f, " {c}")?;
                }
                write!(f, ")")
            }
        }
    }
}

/// A phrase (its words) and, for regions and objects, the id it refers to.
type Entry = (Vec<String>, Option<String>);

/// The words a class can match in one parse: lexicon phrases (borrowed from the grammar, so
/// that a vocabulary costs only the world's names), plus world names for regions and objects.
pub(crate) struct Vocabulary<'g> {
    /// class → phrases (classes other than region and object)
    classes: &'g FxHashMap<String, Vec<Vec<String>>>,
    /// Every word of `classes`, as a set and sorted.
    class_known: &'g FxHashSet<String>,
    class_sorted: &'g [(String, usize)],
    class_firsts: &'g FxHashMap<String, Vec<(String, usize)>>,
    class_single: &'g FxHashSet<String>,
    class_first: &'g FxHashMap<String, FxHashMap<String, Vec<usize>>>,
    /// (phrase words, id) of the world's regions, then of its objects.
    regions: Vec<Entry>,
    objects: Vec<Entry>,
    /// Every word of `regions` and `objects`.
    names_known: FxHashSet<String>,
    /// The world's regions and objects by their world names, as an error lists them.
    listing: Vec<String>,
    /// Every phrase that names a region or object of the world.
    in_world: Vec<String>,
    /// First word → indices of the phrases of `regions` and of `objects` that start with it.
    region_first: FxHashMap<String, Vec<usize>>,
    object_first: FxHashMap<String, Vec<usize>>,
}

impl<'g> Vocabulary<'g> {
    pub(crate) fn new(grammar: &'g Grammar, world: &World) -> Vocabulary<'g> {
        let heads: &[Vec<String>] = grammar.class_words.get("head").map(Vec::as_slice).unwrap_or_default();
        let strip_head = |name: &str| -> Vec<String> {
            let mut w = phrase_words(name);
            if w.len() > 1
                && w.last()
                    .is_some_and(|l| heads.iter().any(|h| h == std::slice::from_ref(l)))
            {
                w.pop();
            }
            w
        };
        let named = |in_world: Vec<(&str, &str)>, lexicon: &[(String, Vec<Vec<String>>)]| -> Vec<Entry> {
            let mut out: Vec<Entry> = Vec::new();
            let mut push = |p: Vec<String>, id: &str| {
                if !p.is_empty() && !out.iter().any(|(q, s)| q == &p && s.as_deref() == Some(id)) {
                    out.push((p, Some(id.to_string())));
                }
            };
            for (id, name) in &in_world {
                if let Some((_, ps)) = lexicon.iter().find(|(k, _)| k == id) {
                    for p in ps {
                        push(p.clone(), id);
                    }
                }
                push(strip_head(name), id);
            }
            for (id, ps) in lexicon {
                if !in_world.iter().any(|(w, _)| w == id) {
                    for p in ps {
                        push(p.clone(), id);
                    }
                }
            }
            out
        };
        let regions = named(
            world
                .regions()
                .iter()
                .flat_map(|r| {
                    std::iter::once((r.id.as_str(), r.name.as_str()))
                        .chain(r.aliases.iter().map(|a| (r.id.as_str(), a.as_str())))
                })
                .collect(),
            &grammar.region_words,
        );
        let objects = named(
            world
                .objects()
                .iter()
                .map(|o| (o.id.as_str(), o.name.as_str()))
                .collect(),
            &grammar.object_words,
        );
        let names_known = regions
            .iter()
            .chain(&objects)
            .flat_map(|(p, _)| p.iter().cloned())
            .collect();
        let listing = world
            .regions()
            .iter()
            .map(|r| strip_head(&r.name).join(" "))
            .chain(world.objects().iter().map(|o| format!("the {}", o.name)))
            .collect();
        let in_world = regions
            .iter()
            .filter(|(_, id)| id.as_deref().is_some_and(|id| world.region(id).is_some()))
            .chain(
                objects
                    .iter()
                    .filter(|(_, id)| id.as_deref().is_some_and(|id| world.object(id).is_some())),
            )
            .map(|(p, _)| p.join(" "))
            .collect();
        let names = |entries: &[Entry]| super::grammar::by_first_word(entries.iter().map(|(p, _)| p.as_slice()));
        let (region_first, object_first) = (names(&regions), names(&objects));
        Vocabulary {
            region_first,
            object_first,
            classes: &grammar.class_words,
            class_known: &grammar.class_known,
            class_sorted: &grammar.class_sorted,
            class_firsts: &grammar.class_firsts,
            class_single: &grammar.class_single,
            class_first: &grammar.class_first,
            regions,
            objects,
            names_known,
            listing,
            in_world,
        }
    }

    /// The phrases of a class (words, and the id a region or object phrase refers to), in
    /// lexicon order.
    fn phrases<'s>(&'s self, class: &str) -> impl Iterator<Item = (&'s [String], Option<&'s str>)> + 's {
        let (names, words): (&[Entry], &[Vec<String>]) = match class {
            "region" => (&self.regions, &[]),
            "object" => (&self.objects, &[]),
            _ => (&[], self.classes.get(class).map(Vec::as_slice).unwrap_or_default()),
        };
        names
            .iter()
            .map(|(p, s)| (p.as_slice(), s.as_deref()))
            .chain(words.iter().map(|p| (p.as_slice(), None)))
    }

    /// The phrases of a class that start with `first` (words, and the id a region or object
    /// phrase refers to), in lexicon order: [`Self::phrases`] through the first-word index.
    fn phrases_from<'s>(
        &'s self,
        class: &str,
        first: &'s str,
    ) -> Box<dyn Iterator<Item = (&'s [String], Option<&'s str>)> + 's> {
        match class {
            "region" | "object" => {
                let (names, by_first) = match class {
                    "region" => (&self.regions, &self.region_first),
                    _ => (&self.objects, &self.object_first),
                };
                let at = by_first.get(first).map(Vec::as_slice).unwrap_or_default();
                Box::new(at.iter().map(move |&i| (names[i].0.as_slice(), names[i].1.as_deref())))
            }
            _ => {
                let phrases = self.classes.get(class).map(Vec::as_slice).unwrap_or_default();
                let at = self
                    .class_first
                    .get(class)
                    .and_then(|m| m.get(first))
                    .map(Vec::as_slice)
                    .unwrap_or_default();
                Box::new(at.iter().map(move |&i| (phrases[i].as_slice(), None)))
            }
        }
    }

    /// The world's regions and objects, as a list for an error: "kibo, harmony, …, the
    /// laptop".
    pub(crate) fn listing(&self) -> String {
        self.listing.join(", ")
    }

    /// The phrase of one of `classes` whose first word is nearest to `word`, if it looks like
    /// a typo of it: one edit (a transposition counts as one) in words of up to four letters,
    /// two in longer ones; words of one letter get none. Ties go to the first word in class
    /// and lexicon order.
    pub(crate) fn nearest_in_classes(&self, word: &str, classes: &[String]) -> Option<String> {
        let n = word.chars().count();
        if !(2..=40).contains(&n) {
            return None;
        }
        let limit = if n <= 4 { 1 } else { 2 };
        // Of equally near words, one a letter longer or shorter first: doubled and dropped
        // letters ("noo", "vist") are commoner typos than a wrong letter.
        let mut best: Option<((usize, bool), &str)> = None;
        for class in classes {
            // (The first word of each phrase, each once: a word said again ties.)
            best = match self.class_firsts.get(class.as_str()) {
                Some(firsts) if !matches!(class.as_str(), "region" | "object") => {
                    nearest_of(word, n, limit, firsts.iter().map(|(w, len)| (w.as_str(), *len)), best)
                }
                _ => {
                    let firsts = self.phrases(class).filter_map(|(p, _)| p.first());
                    nearest_of(word, n, limit, firsts.map(|w| (w.as_str(), w.chars().count())), best)
                }
            };
        }
        best.map(|(_, w)| w.to_string())
    }

    /// Whether `words` (at least one) are one phrase of the class, all of them.
    pub(crate) fn is_phrase(&self, class: &str, words: &[&str]) -> bool {
        !words.is_empty() && self.longest_phrase(class, words) == words.len()
    }

    /// Whether `word` is a word of the class (a one-word phrase of it).
    pub(crate) fn in_class(&self, class: &str, word: &str) -> bool {
        self.phrases_from(class, word).any(|(p, _)| p.len() == 1)
    }

    /// Whether `phrase` (lowercased words) is a phrase of one of `classes` ("ok" is a yes, a
    /// preface and a please).
    pub(crate) fn in_one_of(&self, phrase: &[String], classes: &[&str]) -> bool {
        classes
            .iter()
            .any(|c| self.classes.get(*c).is_some_and(|ps| ps.iter().any(|p| p == phrase)))
    }

    /// The length of the longest phrase of `class` that `words` start with (0: none).
    pub(crate) fn longest_phrase(&self, class: &str, words: &[&str]) -> usize {
        let Some(first) = words.first() else { return 0 };
        self.phrases_from(class, first)
            .filter(|(p, _)| words.len() >= p.len() && p.iter().zip(words).all(|(a, b)| a == b))
            .map(|(p, _)| p.len())
            .max()
            .unwrap_or(0)
    }

    /// Whether `word` is a word of a class on its own (a one-word phrase), not only a word of a
    /// longer phrase ("per" of "per favore").
    pub(crate) fn is_word(&self, word: &str) -> bool {
        self.class_single.contains(word)
    }

    /// The length of the longest name of a region or object of the world that `words` start
    /// with (0: none).
    pub(crate) fn name_len(&self, words: &[&str]) -> usize {
        self.name_at(words).map_or(0, |(n, _)| n)
    }

    /// The longest name of a region or object of the world that `words` start with: its
    /// length and the id it refers to (a region's where both name one).
    pub(crate) fn name_at<'s>(&'s self, words: &[&str]) -> Option<(usize, &'s str)> {
        self.phrases("region")
            .chain(self.phrases("object"))
            .filter(|(p, _)| !p.is_empty() && words.len() >= p.len() && p.iter().zip(words).all(|(a, b)| a == b))
            .filter_map(|(p, id)| Some((p.len(), id?)))
            .fold(None, |best: Option<(usize, &'s str)>, (n, id)| match best {
                Some((m, _)) if m >= n => best,
                _ => Some((n, id)),
            })
    }

    pub(crate) fn is_known(&self, word: &str) -> bool {
        self.class_known.contains(word) || self.names_known.contains(word)
    }

    /// A word the lexicon lacks said without its ending or beginning, as the known word it
    /// stands for: a final "g" dropped ("keep circlin", "goin"), a first "h" dropped
    /// ("'armony", "'old it": Cockney), the article said as "t'" before it ("t'cupola"), a
    /// final "-ere" said as "-eah" ("wheah": Boston), a letter said long ("nooo", "pleeease").
    pub(crate) fn restored(&self, word: &str) -> Option<String> {
        if self.is_known(word) {
            return None;
        }
        let g = (word.len() >= 4 && word.ends_with("in")).then(|| format!("{word}g"));
        let h = (word.len() >= 2).then(|| format!("h{word}"));
        // "t'cupola", "t'us lab": the article said as "t'" (Yorkshire).
        let t = word.strip_prefix("t'").map(str::to_string);
        // "wheah", "theah", "heah": the "r" not said (Boston), "where", "there", "here".
        let r = word
            .strip_suffix("eah")
            .filter(|stem| !stem.is_empty())
            .map(|stem| format!("{stem}ere"));
        // "nooo", "yesss", "pleeease", "noo": a vowel (or "s", "h") said long, three times, or
        // twice in a word of three letters (not "keen" for "ken", nor "pmm" for "pm"), as one
        // or two.
        let chars: Vec<char> = word.chars().collect();
        let drawn = |c: char| "aeiouysh".contains(c);
        let long = chars.windows(3).any(|w| w[0] == w[1] && w[1] == w[2] && drawn(w[0]))
            || (chars.len() <= 3 && chars.windows(2).any(|w| w[0] == w[1] && "aeiou".contains(w[0])));
        let squeezed = |most: usize| {
            if !long {
                return None;
            }
            // Each letter kept while its run is shorter than `most`.
            let mut out = String::new();
            let mut run = 0;
            for (k, &c) in chars.iter().enumerate() {
                run = if k > 0 && chars[k - 1] == c { run + 1 } else { 1 };
                if run <= most {
                    out.push(c);
                }
            }
            (out != word).then_some(out)
        };
        [g, h, t, r, squeezed(2), squeezed(1)]
            .into_iter()
            .flatten()
            .find(|w| self.is_known(w))
    }

    /// The known word nearest to `word`, if it looks like a typo of it (words of three
    /// letters or fewer get none: too many short words are one edit apart).
    pub(crate) fn nearest(&self, word: &str) -> Option<String> {
        self.nearest_known(word, true)
    }

    /// [`Self::nearest`] among the grammar's words only: a guess reads "conected" as
    /// "connected", but never a word as a name ("earth" is not "berth").
    pub(crate) fn nearest_class_word(&self, word: &str) -> Option<String> {
        self.nearest_known(word, false)
    }

    /// The grammar's word (and, `with_names`, the world's name word) nearest to `word`, in
    /// sorted order for ties; none for words of three letters or fewer.
    fn nearest_known(&self, word: &str, with_names: bool) -> Option<String> {
        if word.chars().count() <= 3 {
            return None;
        }
        // (Words whose lengths differ by more than two are never near: they are left out
        // before the rest is compared.)
        let n = word.chars().count();
        let class = self
            .class_sorted
            .iter()
            .filter(|(_, len)| len.abs_diff(n) <= 2)
            .map(|(w, _)| w.as_str())
            .filter(|w| with_names || !self.names_known.contains(*w));
        if !with_names {
            return super::error::nearest(word, class).map(str::to_string);
        }
        let names = self.names_known.iter().filter(|w| w.chars().count().abs_diff(n) <= 2);
        let mut known: Vec<&str> = class.chain(names.map(String::as_str)).collect();
        known.sort_unstable();
        known.dedup();
        super::error::nearest(word, known).map(str::to_string)
    }

    /// The phrase naming a region or object of the world (the world's names, its aliases and
    /// the lexicon's synonyms) nearest to `said`, if `said` looks like a typo of it (more
    /// than three letters).
    pub(crate) fn nearest_name_in_world(&self, said: &str) -> Option<String> {
        if said.chars().count() <= 3 {
            return None;
        }
        super::error::nearest(said, self.in_world.iter().map(String::as_str)).map(str::to_string)
    }

    /// The phrases (words joined by spaces) that refer to region `id`, in lexicon order.
    pub(crate) fn region_phrases(&self, id: &str) -> Vec<String> {
        self.regions
            .iter()
            .filter(|(_, sense)| sense.as_deref() == Some(id))
            .map(|(p, _)| p.join(" "))
            .collect()
    }
}

/// [`Vocabulary::nearest_in_classes`] over one class's first words (with their lengths in
/// characters), from the best found so far: the nearer word, and of equally near ones, one a
/// letter longer or shorter.
fn nearest_of<'w>(
    word: &str,
    n: usize,
    limit: usize,
    firsts: impl Iterator<Item = (&'w str, usize)>,
    mut best: Option<((usize, bool), &'w str)>,
) -> Option<((usize, bool), &'w str)> {
    for (first, len) in firsts {
        // (No fewer edits than the lengths differ: most words are skipped unmeasured.)
        if len.abs_diff(n) > limit {
            continue;
        }
        let d = strsim::osa_distance(word, first);
        let key = (d, len == n);
        // ("unconnected" is not a typo of "connected".)
        if d > 0 && d <= limit && !word.ends_with(first) && best.is_none_or(|(bk, _)| key < bk) {
            best = Some((key, first));
        }
    }
    best
}

/// The furthest position where the grammar failed, and what it expected there.
#[derive(Debug, Clone, Default)]
struct Failure<'a> {
    pos: usize,
    /// (The grammar's own descriptions, borrowed: a failure is recorded and copied often.)
    expected: Vec<Cow<'a, str>>,
}

impl<'a> Failure<'a> {
    fn record(&mut self, pos: usize, what: Cow<'a, str>) {
        if self.expected.is_empty() || pos > self.pos {
            self.pos = pos;
            self.expected.clear();
            self.expected.push(what);
        } else if pos == self.pos && !self.expected.contains(&what) {
            self.expected.push(what);
        }
    }

    fn merge(&mut self, other: &Failure<'a>) {
        for e in &other.expected {
            self.record(other.pos, e.clone());
        }
    }
}

type Parses = Rc<Vec<(ParseTree, usize)>>;

/// What a word class matched at a position, and how a failure there is described (where it
/// matched nothing).
type Matched<'a> = (Parses, Option<Cow<'a, str>>);

/// What the parser expects where a sentence could end.
const END: &str = "the end of the sentence";

struct Parser<'a> {
    grammar: &'a Grammar,
    vocab: &'a Vocabulary<'a>,
    tokens: &'a [Token],
    memo: FxHashMap<(usize, usize), (Parses, Failure<'a>)>,
    failure: Failure<'a>,
    /// The word classes that did not match, by position (for suggestions).
    tried: FxHashMap<usize, Vec<&'a str>>,
    /// What each class matched at each position (a class is tried at one position by many
    /// rules).
    matched: FxHashMap<(usize, usize), Matched<'a>>,
}

impl<'a> Parser<'a> {
    fn describe_class(&self, class: &str) -> Cow<'a, str> {
        match self
            .grammar
            .lexicon
            .class
            .get(class)
            .and_then(|c| c.describe.as_deref())
        {
            Some(d) => Cow::Borrowed(d),
            None => Cow::Owned(format!("@{class}")),
        }
    }

    /// Says that the grammar expected `what` at `pos`, where that is the furthest failure (a
    /// class described as "" is never said: class `manner`, "go now to kibo", would add
    /// "now" to every error after a verb of going).
    fn expected_at(&mut self, pos: usize, what: Cow<'a, str>) {
        if what.is_empty() {
            return;
        }
        if self.failure.expected.is_empty() || pos >= self.failure.pos {
            self.failure.record(pos, what);
        }
    }

    fn match_class(&mut self, class: &'a str, id: usize, pos: usize) -> Parses {
        if let Some((out, describe)) = self.matched.get(&(id, pos)) {
            let (out, describe) = (out.clone(), describe.clone());
            // (Tried here before: only the failure is said again.)
            if let Some(what) = describe {
                self.expected_at(pos, what);
            }
            return out;
        }
        let out = Rc::new(self.match_class_once(class, pos));
        // A class that matched nothing: what it is, for the error, and that it was tried here,
        // for suggestions.
        let describe = out.is_empty().then(|| self.describe_class(class));
        if let Some(what) = &describe {
            self.expected_at(pos, what.clone());
            let tried = self.tried.entry(pos).or_default();
            if !tried.contains(&class) {
                tried.push(class);
            }
        }
        self.matched.insert((id, pos), (out.clone(), describe));
        out
    }

    fn match_class_once(&mut self, class: &'a str, pos: usize) -> Vec<(ParseTree, usize)> {
        let tag = self.grammar.lexicon.class.get(class).map_or("", |c| c.tag.as_str());
        let mut out: Vec<(ParseTree, usize)> = Vec::new();
        let leaf = |end: usize, sense: Option<String>, tokens: &[Token]| {
            let ws = &tokens[pos..end];
            let span = Span {
                start: ws[0].span.start,
                end: ws[ws.len() - 1].span.end,
                column: ws[0].span.column,
            };
            ParseTree::Word(Arc::new(Word {
                tag: tag.to_string(),
                class: class.to_string(),
                text: ws.iter().map(|t| t.text.as_str()).collect::<Vec<_>>().join(" "),
                sense,
                span,
            }))
        };
        if class == "unknown" {
            if let Some(t) = self.tokens.get(pos)
                && !self.vocab.is_known(&t.text)
            {
                out.push((leaf(pos + 1, None, self.tokens), pos + 1));
            }
        } else {
            let first = self.tokens.get(pos).map_or("", |t| t.text.as_str());
            let mut matches: Vec<(usize, Option<String>)> = self
                .vocab
                .phrases_from(class, first)
                .filter(|(p, _)| {
                    pos + p.len() <= self.tokens.len() && p.iter().zip(&self.tokens[pos..]).all(|(w, t)| *w == t.text)
                })
                .map(|(p, s)| (pos + p.len(), s.map(str::to_string)))
                .collect();
            // "remain in jem itself, no need to move anywhere": closing words of class `end`
            // said one after another are one closing (none of them a phrase that makes an
            // order standing, one-shot or repeated: "now until further notice" is not one).
            if class == END_CLASS {
                let plain = |from: usize, to: usize| {
                    let words: Vec<&str> = self.tokens[from..to].iter().map(|t| t.text.as_str()).collect();
                    !super::ORDER_KINDS.iter().any(|c| self.vocab.is_phrase(c, &words))
                };
                let mut frontier: Vec<usize> = matches.iter().map(|m| m.0).filter(|&e| plain(pos, e)).collect();
                for _ in 1..MAX_CHAINED {
                    let mut next = Vec::new();
                    for from in frontier {
                        let Some(first) = self.tokens.get(from).map(|t| t.text.as_str()) else {
                            continue;
                        };
                        for (p, _) in self.vocab.phrases_from(class, first) {
                            let to = from + p.len();
                            if to <= self.tokens.len()
                                && p.iter().zip(&self.tokens[from..]).all(|(w, t)| *w == t.text)
                                && plain(from, to)
                                && !matches.iter().any(|m| m.0 == to)
                            {
                                matches.push((to, None));
                                next.push(to);
                            }
                        }
                    }
                    frontier = next;
                }
            }
            // Longest phrase first; ties keep lexicon order.
            matches.sort_by_key(|(end, _)| std::cmp::Reverse(*end));
            matches.dedup();
            for (end, sense) in matches {
                out.push((leaf(end, sense, self.tokens), end));
            }
        }
        out
    }

    fn parse_rule(&mut self, rule: usize, pos: usize) -> Parses {
        if let Some((parses, failure)) = self.memo.get(&(rule, pos)) {
            let (parses, failure) = (parses.clone(), failure.clone());
            self.failure.merge(&failure);
            return parses;
        }
        let outer = std::mem::take(&mut self.failure);
        let grammar: &'a Grammar = self.grammar;
        let r = &grammar.rules[rule];
        let label = &r.label;
        let describe = r.describe.as_deref();
        let mut out = Vec::new();
        for alt in &r.alternatives {
            for (children, end) in self.parse_seq(alt, 0, pos) {
                if out.len() < MAX_PARSES && !children.is_empty() {
                    // A phrase whose only constituent is a phrase of the same label is that
                    // phrase: no (NP (NP ...)) chains.
                    let tree = match <[ParseTree; 1]>::try_from(children) {
                        Ok([only]) if only.label() == &**label && only.word().is_none() => only,
                        Ok([only]) => ParseTree::Phrase {
                            label: label.clone(),
                            children: Arc::new([only]),
                        },
                        Err(children) => ParseTree::Phrase {
                            label: label.clone(),
                            children: children.into(),
                        },
                    };
                    out.push((tree, end));
                }
            }
        }
        let mut inner = std::mem::replace(&mut self.failure, outer);
        if let Some(d) = describe
            && (inner.expected.is_empty() || inner.pos <= pos)
        {
            inner = Failure::default();
            if out.is_empty() {
                inner.record(pos, Cow::Borrowed(d));
            }
        }
        self.failure.merge(&inner);
        let parses = Rc::new(out);
        self.memo.insert((rule, pos), (parses.clone(), inner));
        parses
    }

    fn parse_one(&mut self, kind: &'a ItemKind, pos: usize) -> Parses {
        match kind {
            ItemKind::Rule(r) => self.parse_rule(*r, pos),
            ItemKind::Class(c, id) => self.match_class(c, *id, pos),
        }
    }

    /// Parses of `items[i..]` from `pos`: constituents and end position.
    fn parse_seq(&mut self, items: &'a [super::grammar::Item], i: usize, pos: usize) -> Vec<(Vec<ParseTree>, usize)> {
        let Some(item) = items.get(i) else {
            return vec![(Vec::new(), pos)];
        };
        // Each way to match this item: the trees it contributes and where it ends.
        let mut heads: Vec<(Vec<ParseTree>, usize)> = Vec::new();
        match item.repeat {
            Repeat::One => {
                for (t, e) in self.parse_one(&item.kind, pos).iter() {
                    heads.push((vec![t.clone()], *e));
                }
            }
            Repeat::Optional => {
                for (t, e) in self.parse_one(&item.kind, pos).iter() {
                    heads.push((vec![t.clone()], *e));
                }
                heads.push((Vec::new(), pos));
            }
            Repeat::OneOrMore => {
                let mut frontier: Vec<(Vec<ParseTree>, usize)> = vec![(Vec::new(), pos)];
                while let Some((ts, p)) = frontier.pop() {
                    for (t, e) in self.parse_one(&item.kind, p).iter() {
                        if *e > p && heads.len() < MAX_PARSES {
                            let mut more = ts.clone();
                            more.push(t.clone());
                            heads.push((more.clone(), *e));
                            frontier.push((more, *e));
                        }
                    }
                }
                // Longest repetition first.
                heads.sort_by_key(|(_, e)| std::cmp::Reverse(*e));
            }
        }
        let mut out = Vec::new();
        for (ts, e) in heads {
            for (rest, end) in self.parse_seq(items, i + 1, e) {
                if out.len() >= MAX_PARSES {
                    return out;
                }
                let mut all = ts.clone();
                all.extend(rest);
                out.push((all, end));
            }
        }
        out
    }
}

/// Parse an utterance into every parse tree of rule `S` that spans all of its words, in rule
/// order (at least one), or say where and why it is out of the grammar.
pub fn parse_all(grammar: &Grammar, world: &World, input: &str) -> Result<Vec<ParseTree>, LanguageError> {
    let vocab = Vocabulary::new(grammar, world);
    parse_with(grammar, &vocab, input)
}

pub(crate) fn parse_with(grammar: &Grammar, vocab: &Vocabulary, input: &str) -> Result<Vec<ParseTree>, LanguageError> {
    parse_rule_with(grammar, vocab, input, grammar.start)
}

/// Every parse of rule number `rule` that spans all the words of `input`, as [`parse_all`]
/// does for the sentence rule.
pub(crate) fn parse_rule_with(
    grammar: &Grammar,
    vocab: &Vocabulary,
    input: &str,
    rule: usize,
) -> Result<Vec<ParseTree>, LanguageError> {
    // ("could you, um, just stay in destiny?": read without the sounds that fill a pause.)
    let tokens: Vec<_> = tokenize(input)?
        .into_iter()
        .filter(|t| !vocab.in_class("filler", &t.text))
        .map(|mut t| {
            // "keep circlin", "if you're moseyin round", "'armony": where the lexicon knows
            // the word with its ending or beginning.
            if let Some(full) = vocab.restored(&t.text) {
                t.text = full;
            }
            t
        })
        .collect();
    let mut p = Parser {
        grammar,
        vocab,
        tokens: &tokens,
        memo: FxHashMap::default(),
        failure: Failure::default(),
        tried: FxHashMap::default(),
        matched: FxHashMap::default(),
    };
    let parses = p.parse_rule(rule, 0);
    let n = tokens.len();
    let mut complete = Vec::new();
    for (t, end) in parses.iter() {
        if *end == n {
            complete.push(t.clone());
        } else {
            p.failure.record(*end, Cow::Borrowed(END));
        }
    }
    if !complete.is_empty() {
        return Ok(complete);
    }
    let expected = Expected(p.failure.expected.iter().map(|e| e.to_string()).collect());
    if n == 0 {
        return Err(LanguageError::Empty { expected });
    }
    let pos = p.failure.pos;
    let tried = p.tried.remove(&pos).unwrap_or_default();
    match tokens.get(pos) {
        None => Err(LanguageError::Incomplete {
            after: input.trim().to_string(),
            expected,
        }),
        Some(t) => {
            let word = input.get(t.span.start..t.span.end).unwrap_or(&t.text).to_string();
            let closed: Vec<String> = tried
                .iter()
                .filter(|c| !matches!(**c, "region" | "object" | "unknown"))
                .map(|c| c.to_string())
                .collect();
            let near_word = match vocab.is_known(&t.text) {
                true => None,
                false => vocab.nearest_in_classes(&t.text, &closed),
            };
            // Where a name was expected after the first word, the sentence could not end and
            // no word the grammar allows there is close: words the lexicon does not know (and
            // head nouns, numbers among them: "node 22") are a name this world lacks.
            let may_end = expected.0.iter().any(|e| e == END);
            if near_word.is_none() && pos > 0 && !may_end && tried.contains(&"region") {
                let name_words: Vec<&Token> = tokens[pos..]
                    .iter()
                    .take_while(|t| !vocab.is_known(&t.text) || vocab.in_class("head", &t.text))
                    .collect();
                // Unknown words right before a name of this world are not a name ("egress
                // kibo", "egress node 2"): a verb or a word the lexicon lacks.
                let words: Vec<&str> = tokens[pos..].iter().map(|t| t.text.as_str()).collect();
                let named_next = (1..=name_words.len()).any(|k| vocab.name_len(&words[k..]) > 0);
                // Nor before an order's verb ("from now on sempre avoid kibo").
                let verb_next = super::ORDER_VERBS
                    .iter()
                    .any(|c| vocab.longest_phrase(c, &words[name_words.len()..]) > 0);
                if name_words.iter().any(|t| !vocab.is_known(&t.text)) && !named_next && !verb_next {
                    let last = name_words[name_words.len() - 1];
                    let phrase = input.get(t.span.start..last.span.end).unwrap_or(&word).to_string();
                    let said: Vec<&str> = name_words.iter().map(|t| t.text.as_str()).collect();
                    let suggestion = (1..=said.len())
                        .rev()
                        .find_map(|k| vocab.nearest_name_in_world(&said[..k].join(" ")));
                    return Err(LanguageError::NotInWorld {
                        phrase,
                        column: t.span.column,
                        suggestion,
                        known: vocab.listing(),
                    });
                }
            }
            // "leonardo is connected to unity": unknown first words followed by what the
            // grammar says of a region (rule PRED) are a name this world lacks.
            if pos == 0 && near_word.is_none() {
                let k = tokens.iter().take_while(|t| !vocab.is_known(&t.text)).count();
                let k = k + tokens[k..]
                    .iter()
                    .take_while(|t| vocab.in_class("head", &t.text))
                    .count();
                let rest = tokens.get(k).and_then(|r| input.get(r.span.start..));
                let predicate = grammar.rule_index("PRED");
                if let (Some(rest), Some(rule), true) = (rest, predicate, k > 0)
                    && parse_rule_with(grammar, vocab, rest, rule).is_ok()
                {
                    let last = &tokens[k - 1];
                    let phrase = input.get(t.span.start..last.span.end).unwrap_or(&word).to_string();
                    let said: Vec<&str> = tokens[..k].iter().map(|t| t.text.as_str()).collect();
                    return Err(LanguageError::NotInWorld {
                        phrase,
                        column: t.span.column,
                        suggestion: vocab.nearest_name_in_world(&said.join(" ")),
                        known: vocab.listing(),
                    });
                }
            }
            if vocab.is_known(&t.text) {
                Err(LanguageError::UnexpectedWord {
                    word,
                    column: t.span.column,
                    expected,
                })
            } else {
                Err(LanguageError::UnknownWord {
                    suggestion: near_word.or_else(|| vocab.nearest(&t.text)),
                    word,
                    column: t.span.column,
                    expected,
                })
            }
        }
    }
}

/// The first parse of [`parse_all`].
pub fn parse(grammar: &Grammar, world: &World, input: &str) -> Result<ParseTree, LanguageError> {
    parse_all(grammar, world, input).map(|mut v| v.swap_remove(0))
}
