//! Grounding: from a parse tree to exactly one semantic symbol of the world.
//!
//! Reads node labels (S, VP, NP, PP, ADJP, INTJ, SQ, SBARQ) and word classes (see
//! `grammar/grammar.txt`); checks every region and object against the world.

use super::error::LanguageError;
use super::parse::{ParseTree, Vocabulary, Word};
use crate::world::{Atom, Category, Fact, World};

/// Where a command sends the robot.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Target {
    /// A region id.
    Region(String),
    /// An object id (the robot goes to the object's region).
    Object(String),
}

/// An action for the robot.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Command {
    /// "go to A" (one target).
    GoTo(Target),
    /// "visit A and then B": reach each target, in order ("go to A and then B" too).
    Visit(Vec<Target>),
    /// "patrol A and B": reach each target infinitely often.
    Patrol(Vec<Target>),
    /// "avoid A": do not enter the region (id) in the next command.
    Avoid(String),
    /// "always avoid A", "never go to A": do not enter the region in any command until told
    /// otherwise (a standing order).
    AvoidAlways(String),
    /// "you may go to A again": cancels a standing order to avoid the region.
    Allow(String),
    /// "stay in A": reach the region (id) and remain there.
    Stay(String),
    /// "if you are in A then go to B", "whenever you get to A, go to B": a standing order,
    /// in every command until forgotten: each time the robot is in `trigger` it goes on to
    /// `target` (region ids, different).
    Whenever {
        /// The region the condition names.
        trigger: String,
        /// Where the robot then goes.
        target: String,
    },
    /// "forget the conditions" (`None`: every conditional order), "forget the condition
    /// about A" (those that name the region).
    Forget(Option<String>),
}

/// A social remark: answered in a word, never an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Social {
    /// "hello", "hi".
    Hello,
    /// "thanks", "thank you".
    Thanks,
    /// "good job", "well done".
    Praise,
    /// "bye", "goodbye".
    Bye,
}

/// A question the human asks the robot.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum QueryKind {
    /// "where are you?"
    WhereAreYou,
    /// "are you in kibo?": the region (id).
    AreYouIn(String),
    /// "how do i get to the lab?": the region (id) the way leads to.
    RouteTo(String),
    /// "how do i get from columbus to the cupola?": the regions (ids) the way leads from and
    /// to (two different ones).
    RouteFrom(String, String),
    /// "what is in kibo?": the region (id).
    ObjectsIn(String),
    /// "where is the laptop?": the object (id).
    WhereIs(String),
    /// "what is connected to harmony?": the region (id).
    ConnectedTo(String),
    /// "what modules do you know?"
    Regions,
    /// "help", "what can you do?"
    Help,
    /// "what do you know?", "show me the world": everything the robot knows (as `:world`).
    World,
    /// "what are you doing?", "status?": the question it waits on, or that it waits for a
    /// command.
    Doing,
    /// "what do you know about kibo?", "tell me about the laptop": the known facts that name
    /// the region or object.
    About(Target),
}

/// The one semantic symbol an utterance grounds to.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Symbol {
    /// Declarative knowledge: "the kibo capsule is connected to the harmony capsule".
    Declare(Fact),
    /// Several facts in one statement: "kibo and harmony are connected", "columbus is
    /// connected to harmony and kibo" (in the order said; never just one).
    DeclareAll(Vec<Fact>),
    /// An action: "go to the columbus capsule".
    Command(Command),
    /// A reply to the robot's question: "yes", "no it isn't".
    Answer(bool),
    /// A reply that leaves the robot's question open: "i don't know", "not sure".
    Unsure,
    /// A question to the robot: "where are you?".
    Query(QueryKind),
    /// A yes/no question about an atom: "is the kibo capsule connected to the columbus
    /// capsule?" (what the robot asks; it parses so that generated questions can be checked).
    Ask(Atom),
    /// "hello", "thanks", "good job".
    Social(Social),
}

impl Symbol {
    /// The paper's symbol category, where it has one (answers and queries have none).
    pub fn category(&self) -> Option<Category> {
        match self {
            Symbol::Declare(f) => Some(f.atom.category()),
            Symbol::DeclareAll(fs) => fs.first().map(|f| f.atom.category()),
            Symbol::Ask(a) => Some(a.category()),
            Symbol::Command(_) => Some(Category::Action),
            Symbol::Answer(_) | Symbol::Unsure | Symbol::Query(_) | Symbol::Social(_) => None,
        }
    }
}

struct Grounder<'a> {
    world: &'a World,
    vocab: &'a Vocabulary<'a>,
    input: &'a str,
    /// Whether a sentence may stand for several symbols ("avoid A and B": one avoid each).
    many: bool,
}

fn children_labels(t: &ParseTree) -> Vec<&str> {
    t.children().iter().map(ParseTree::label).collect()
}

/// The word classes that make an ADVP one-shot: a phrase ("this trip only") or the trip said
/// in parts ("for the next flight only").
const ONE_SHOT: &[&str] = &["oneshot", "tripnoun"];

fn find_word<'t>(t: &'t ParseTree, classes: &[&str]) -> Option<&'t Word> {
    t.children()
        .iter()
        .filter_map(ParseTree::word)
        .find(|w| classes.contains(&w.class.as_str()))
}

fn find_child<'t>(t: &'t ParseTree, label: &str) -> Option<&'t ParseTree> {
    t.children().iter().find(|c| c.label() == label)
}

/// Whether a word of the class is among the constituents, or one level below in a VP (the
/// negation of "no, it isn't" sits in the tag's VP).
fn has_class(t: &ParseTree, class: &str) -> bool {
    find_word(t, &[class]).is_some()
        || t.children()
            .iter()
            .filter(|c| c.label() == "VP")
            .any(|c| find_word(c, &[class]).is_some())
}

const VERBS: &[&str] = &[
    "goto",
    "enter",
    "carry",
    "visit",
    "patrol",
    "avoid",
    "avoiding",
    "purpose",
    "stay",
    "unavoid",
    "forget",
    "allowedadj",
    "offlimits",
];

/// Node labels of statements one after the other: `NP VP` pairs, two or more, each but the
/// first maybe after a `CC` ("and").
fn is_statements(labels: &[&str]) -> bool {
    let parts: Vec<&str> = labels.iter().copied().filter(|l| *l != "CC").collect();
    parts.len() >= 4
        && parts.chunks(2).all(|p| p == ["NP", "VP"])
        && labels.first() == Some(&"NP")
        && labels.windows(2).all(|w| w != ["CC", "CC"])
}

impl Grounder<'_> {
    fn text(&self, t: &ParseTree) -> String {
        let s = t.span();
        self.input.get(s.start..s.end).unwrap_or_default().to_string()
    }

    /// The symbols of a sentence said to be one-shot: an error where one is a standing order
    /// (a standing avoid, or a permission that lifts one).
    fn one_shot(&self, s: &ParseTree, symbols: Vec<Symbol>) -> Result<Vec<Symbol>, LanguageError> {
        if symbols
            .iter()
            .any(|s| matches!(s, Symbol::Command(Command::AvoidAlways(_) | Command::Allow(_))))
        {
            return Err(self.ungroundable(s, "a one-shot order (not a standing one)"));
        }
        Ok(symbols)
    }

    /// Whether a command's closing words (class `end`) say it is one-shot ("for this trip",
    /// "next time"; [`super::said_once`]).
    fn closes_once(&self, vp: &ParseTree) -> bool {
        vp.children()
            .iter()
            .filter_map(ParseTree::word)
            .any(|w| w.class == "end" && super::said_once(self.vocab, &w.text.split(' ').collect::<Vec<_>>()))
    }

    fn ungroundable(&self, t: &ParseTree, expected: &str) -> LanguageError {
        LanguageError::WrongKind {
            phrase: self.text(t),
            column: t.span().column,
            expected: expected.to_string(),
        }
    }

    fn sentence(&self, s: &ParseTree) -> Result<Vec<Symbol>, LanguageError> {
        let kids = s.children();
        match children_labels(s).as_slice() {
            // "astrobee, …", "fyi …", "Step 3: …": the sentence after the words.
            [.., "S"]
                if kids.len() > 1
                    && kids[..kids.len() - 1].iter().all(|k| {
                        k.word()
                            .is_some_and(|w| matches!(w.class.as_str(), "preface" | "label" | "number"))
                    }) =>
            {
                self.sentence(&kids[kids.len() - 1])
            }
            // "for this trip only, avoid harmony on the way to kibo": the one-shot order that
            // an avoid is anyway (a standing one it cannot be).
            ["ADVP", "S"] | ["ADVP", _, "S"] if find_word(&kids[0], ONE_SHOT).is_some() => {
                let symbols = self.sentence(&kids[kids.len() - 1])?;
                self.one_shot(s, symbols)
            }
            // "avoid kibo for the next flight only": the same, said after the order.
            ["VP", "ADVP"] | ["VP", "ADVP", _] if find_word(&kids[1], ONE_SHOT).is_some() => {
                let symbols = self.command(&kids[0])?.into_iter().map(Symbol::Command).collect();
                self.one_shot(s, symbols)
            }
            // ("always avoid kibo for this trip": a closing word that is one-shot says that the
            // avoid is no standing one; "you may go to kibo again this time" lets it in.)
            ["VP"] => {
                let symbols: Vec<Symbol> = self.command(&kids[0])?.into_iter().map(Symbol::Command).collect();
                match super::avoids_for_good(&symbols) && self.closes_once(&kids[0]) {
                    true => Err(self.ungroundable(s, "a one-shot order (not a standing one)")),
                    false => Ok(symbols),
                }
            }
            ["CMDS"] => self.joined(&kids[0]),
            // "no, but harmony is connected to columbus": the answer and the fact.
            ["INTJ", "CC", "NP", "VP"] => Ok(vec![self.answer(&kids[0], None, s)?, self.declare(&kids[2], &kids[3])?]),
            ["SBAR"] => self.conditional(&kids[0]).map(|c| vec![Symbol::Command(c)]),
            ["SOC"] => {
                let kind = if find_word(&kids[0], &["hello"]).is_some() {
                    Social::Hello
                } else if find_word(&kids[0], &["bye"]).is_some() {
                    Social::Bye
                } else if find_word(&kids[0], &["thanks"]).is_some() {
                    Social::Thanks
                } else {
                    Social::Praise
                };
                Ok(vec![Symbol::Social(kind)])
            }
            // "i left my laptop in the lab": where the object is.
            [_, "NP", "VP"] if kids[0].word().is_some_and(|w| w.class == "iput") => {
                Ok(vec![self.declare(&kids[1], &kids[2])?])
            }
            // Statements one after the other ("A is connected to B, B is connected to C and B
            // is connected to D"; "the laptop isn't in columbus anymore, it's in harmony": a
            // pronoun is the first subject again).
            labels if is_statements(labels) => {
                let parts: Vec<&ParseTree> = kids.iter().filter(|k| k.label() != "CC").collect();
                let pairs: Vec<(&ParseTree, &ParseTree)> = parts
                    .chunks(2)
                    .map(|p| (self.antecedent(p[0], parts[0]), p[1]))
                    .collect();
                Ok(vec![self.facts(&pairs)?])
            }
            // "there is a hatch between A and B", "the hatch between A and B is closed".
            ["EX", "NP", ..] => {
                let holds = find_word(s, &["hatch", "hatchopen"]).is_some();
                match self.targets(&kids[1])?.as_slice() {
                    [Target::Region(a), Target::Region(b)] if a != b => Ok(vec![Symbol::Declare(Fact {
                        atom: Atom::Connected(a.clone(), b.clone()),
                        holds,
                    })]),
                    _ => Err(self.ungroundable(&kids[1], "two regions (\"between A and B\")")),
                }
            }
            _ => self.sentence_one(s).map(|x| vec![x]),
        }
    }

    /// Two orders in one sentence ("avoid A and go to B", "go to B but avoid A", "go to B
    /// avoiding A"): each order's commands, the orders that shape a command (avoid, standing
    /// orders, conditions) before the commands that move the robot, so that a one-shot avoid
    /// applies to the command it was joined to.
    fn joined(&self, cmds: &ParseTree) -> Result<Vec<Symbol>, LanguageError> {
        let mut all = Vec::new();
        for vp in cmds.children().iter().filter(|c| c.label() == "VP") {
            all.extend(self.command(vp)?);
        }
        let moves = |c: &Command| {
            matches!(
                c,
                Command::GoTo(_) | Command::Visit(_) | Command::Patrol(_) | Command::Stay(_)
            )
        };
        let (motion, orders): (Vec<Command>, Vec<Command>) = all.into_iter().partition(moves);
        // "visit A then B then come back home": goals one after the other are one visit.
        let goals = |c: &Command| match c {
            Command::GoTo(t) => Some(vec![t.clone()]),
            Command::Visit(ts) => Some(ts.clone()),
            _ => None,
        };
        let mut merged: Vec<Command> = Vec::new();
        for c in motion {
            match (merged.last().and_then(goals), goals(&c)) {
                (Some(mut before), Some(after)) => {
                    // "RTB - head back to the dock": the same goal twice is one.
                    for t in after {
                        if before.last() != Some(&t) {
                            before.push(t);
                        }
                    }
                    merged.pop();
                    merged.push(match <[Target; 1]>::try_from(before) {
                        Ok([one]) => Command::GoTo(one),
                        Err(before) => Command::Visit(before),
                    });
                }
                _ => merged.push(c),
            }
        }
        Ok(orders.into_iter().chain(merged).map(Symbol::Command).collect())
    }

    /// A conditional order. The robot senses only its own region, so a condition is "you
    /// are in A" or "you get to A": with "go to B" it is a standing order
    /// ([`Command::Whenever`]); "when you get to A, stay there" is staying in A (and "if you
    /// are in A, stay there" too, where the robot is in A). Anything else is refused, naming
    /// the condition and offering the order without it where that is a sentence on its own.
    fn conditional(&self, sbar: &ParseTree) -> Result<Command, LanguageError> {
        let kids = sbar.children();
        let clause = kids.iter().find(|c| c.label() == "S");
        let order = kids.iter().find(|c| c.label() == "VP");
        // "you are in A", "you get to A", "you reach A", "in A", "loc = A" (not "the laptop
        // is in A").
        let place = clause
            .filter(|c| {
                find_word(c, &["you", "youare"]).is_some()
                    || children_labels(c) == ["PP"]
                    || c.children()
                        .first()
                        .and_then(ParseTree::word)
                        .is_some_and(|w| w.class == "locword")
            })
            .and_then(|c| {
                find_child(c, "PP")
                    .and_then(|pp| find_child(pp, "NP"))
                    .or_else(|| find_child(c, "NP"))
            });
        let arriving = clause.is_some_and(|c| find_word(c, &["goto", "enter"]).is_some());
        // What the order after a condition on a place says that cannot be followed ("if you are
        // in destiny, haul yer bones to harmony"): that, rather than that the order is missing.
        let mut order_error = None;
        if let (Some(np), Some(vp)) = (place, order) {
            let trigger = match self.single(np)? {
                Target::Region(r) => r,
                Target::Object(_) => return Err(self.ungroundable(np, "a region, not an object")),
            };
            let stay_there = find_word(vp, &["there"]).is_some() && find_word(vp, &["stay"]).is_some();
            let here = self.world.robot_region() == Some(trigger.as_str());
            match self.command(vp) {
                _ if stay_there && (arriving || here) => return Ok(Command::Stay(trigger)),
                Ok(cs) => match cs.as_slice() {
                    [Command::GoTo(Target::Region(target))] if *target != trigger => {
                        return Ok(Command::Whenever {
                            trigger,
                            target: target.clone(),
                        });
                    }
                    [Command::GoTo(Target::Region(_))] => {
                        return Err(self.ungroundable(vp, "a region other than the one the condition names"));
                    }
                    [Command::Stay(r)] if *r == trigger && (arriving || here) => return Ok(Command::Stay(trigger)),
                    _ => {}
                },
                Err(e @ LanguageError::NotInWorld { .. }) => return Err(e),
                Err(e) => order_error = Some(e),
            }
        }
        let condition = kids
            .iter()
            .take_while(|c| c.label() != "VP")
            .filter(|c| c.word().is_none_or(|w| w.class == "cond"))
            .map(|c| self.text(c))
            .collect::<Vec<_>>()
            .join(" ");
        let alone = match order {
            Some(vp) if self.command(vp).is_ok() => Some(self.text(vp)),
            Some(vp) if find_word(vp, &["there"]).is_some() => place.map(|np| format!("stay in {}", self.text(np))),
            _ => None,
        };
        match (alone, order_error) {
            (None, Some(e)) => Err(e),
            (alone, _) => Err(LanguageError::Conditional {
                condition,
                column: sbar.span().column,
                suggestion: alone,
            }),
        }
    }

    fn sentence_one(&self, s: &ParseTree) -> Result<Symbol, LanguageError> {
        let kids = s.children();
        match children_labels(s).as_slice() {
            ["NP", "VP"] => self.declare(&kids[0], &kids[1]),
            ["INTJ"] => self.answer(&kids[0], None, s),
            // "unable to confirm, over", "no thanks".
            ["INTJ", _] if kids[1].word().is_some_and(|w| w.class == "end") => self.answer(&kids[0], None, s),
            // "negative, no connection": two answer words that agree.
            ["INTJ", "INTJ"] => match (self.answer(&kids[0], None, s)?, self.answer(&kids[1], None, s)?) {
                (a, b) if a == b => Ok(a),
                _ => Err(LanguageError::Contradiction { phrase: self.text(s) }),
            },
            ["INTJ", "S"] => self.answer(&kids[0], Some(&kids[1]), s),
            // "yes, kibo is connected to harmony": the statement says it all; an answer word
            // that contradicts its own statement ("no, kibo is connected …") still states it.
            ["INTJ", "NP", "VP"] if !has_class(&kids[0], "unsure") => self.declare(&kids[1], &kids[2]),
            // "si, yes, harmony and columbus are connected": two answer words that agree.
            ["INTJ", "INTJ", "NP", "VP"] if !has_class(&kids[0], "unsure") => {
                match (self.answer(&kids[0], None, s)?, self.answer(&kids[1], None, s)?) {
                    (a, b) if a == b => self.declare(&kids[2], &kids[3]),
                    _ => Err(LanguageError::Contradiction { phrase: self.text(s) }),
                }
            }
            ["SQ"] => {
                let sq = &kids[0];
                // "… or not?": words after the question change nothing.
                let parts: Vec<&ParseTree> = sq
                    .children()
                    .iter()
                    .filter(|c| c.word().is_none_or(|w| w.class != "end"))
                    .collect();
                let (np, rest) = match parts.as_slice() {
                    // "is there a hatch between A and B?"
                    [_, np] if find_word(sq, &["hatchq"]).is_some() => {
                        return match self.targets(np)?.as_slice() {
                            [Target::Region(a), Target::Region(b)] if a != b => {
                                Ok(Symbol::Ask(Atom::Connected(a.clone(), b.clone())))
                            }
                            _ => Err(self.ungroundable(np, "two regions (\"between A and B\")")),
                        };
                    }
                    [_, np, rest] => (np, rest),
                    _ => return Err(self.ungroundable(sq, "a yes/no question")),
                };
                let (atom, _) = self.relation(np, rest)?;
                Ok(Symbol::Ask(atom))
            }
            ["SBARQ"] => self.query(&kids[0]).map(Symbol::Query),
            _ => Err(self.ungroundable(s, "a command, a statement, a question, or yes/no")),
        }
    }

    /// A question to the robot: where it is, where an object is, what a region is connected
    /// to, which regions it knows, or what it can do.
    fn query(&self, q: &ParseTree) -> Result<QueryKind, LanguageError> {
        if find_word(q, &["help"]).is_some() {
            return Ok(QueryKind::Help);
        }
        let region = |np: &ParseTree| match self.single(np)? {
            Target::Region(r) => Ok(r),
            Target::Object(_) => Err(self.ungroundable(np, "a region")),
        };
        // "how do i get from columbus to the cupola?", "how do i get to the cupola from
        // columbus?": the way between two regions.
        // ("hows a fulla get from the cupola back to kibo": "from" before the first region.)
        let from_before_np = || {
            let kids = q.children();
            let from = kids.iter().position(|c| c.word().is_some_and(|w| w.class == "from"));
            let np = kids.iter().position(|c| c.label() == "NP");
            from.zip(np).is_some_and(|(f, n)| f < n)
        };
        let from_first =
            find_word(q, &["howfrom"]).is_some() || (find_word(q, &["howask"]).is_some() && from_before_np());
        let asks_how = find_word(q, &["how", "howask"]).is_some();
        if from_first || (asks_how && find_word(q, &["from"]).is_some()) {
            let nps: Vec<&ParseTree> = q.children().iter().filter(|c| c.label() == "NP").collect();
            let [a, b] = nps.as_slice() else {
                return Err(self.ungroundable(q, "two regions (from one to the other)"));
            };
            let (from, to) = if from_first {
                (region(a)?, region(b)?)
            } else {
                (region(b)?, region(a)?)
            };
            if from == to {
                return Err(self.ungroundable(q, "two different regions"));
            }
            return Ok(QueryKind::RouteFrom(from, to));
        }
        if find_word(q, &["how", "howask", "canreach"]).is_some() {
            let np = find_child(q, "NP").ok_or_else(|| self.ungroundable(q, "a region"))?;
            return region(np).map(QueryKind::RouteTo);
        }
        // "laptop location?", "have you seen the laptop?"
        if find_word(q, &["locword", "seen"]).is_some()
            && let Some(np) = find_child(q, "NP")
        {
            return match self.single(np)? {
                Target::Object(o) => Ok(QueryKind::WhereIs(o)),
                Target::Region(_) => Err(self.ungroundable(np, "an object")),
            };
        }
        if find_word(q, &["everything"]).is_some() {
            return Ok(QueryKind::World);
        }
        if find_word(q, &["yourloc"]).is_some() {
            return Ok(QueryKind::WhereAreYou);
        }
        if find_word(q, &["howmany"]).is_some() {
            return Ok(QueryKind::Regions);
        }
        // (Not "status of your knowledge base": what it knows.)
        if find_word(q, &["doing", "status"]).is_some() && find_word(q, &["world"]).is_none() {
            return Ok(QueryKind::Doing);
        }
        // "what do you know about A?", "tell me about A".
        if (find_word(q, &["what"]).is_some() && find_word(q, &["know"]).is_some()
            || find_word(q, &["about"]).is_some())
            && let Some(np) = find_child(q, "NP")
        {
            return self.single(np).map(QueryKind::About);
        }
        if find_word(q, &["what"]).is_some()
            && find_word(q, &["you"]).is_none()
            && let Some(np) = find_child(q, "PP").and_then(|pp| find_child(pp, "NP"))
        {
            return region(np).map(QueryKind::ObjectsIn);
        }
        if let Some(adjp) = find_child(q, "ADJP") {
            // "what is connected to harmony?"; "what is harmony connected to?"
            let np = find_child(adjp, "PP")
                .and_then(|pp| find_child(pp, "NP"))
                .or_else(|| find_child(q, "NP"))
                .ok_or_else(|| self.ungroundable(adjp, "\"connected to\" a region"))?;
            return match self.single(np)? {
                Target::Region(r) => Ok(QueryKind::ConnectedTo(r)),
                Target::Object(_) => Err(self.ungroundable(np, "a region")),
            };
        }
        // "what do you know?", "tell me what you know about the station".
        if find_word(q, &["world"]).is_some()
            || find_word(q, &["what"]).is_some()
                && find_word(q, &["know", "knowv"]).is_some()
                && find_word(q, &["kinds"]).is_none()
        {
            return Ok(QueryKind::World);
        }
        if find_word(q, &["you"]).is_some() {
            // "are you in kibo?"; "where are you?"
            let Some(pp) = find_child(q, "PP") else {
                return Ok(QueryKind::WhereAreYou);
            };
            let np = find_child(pp, "NP").ok_or_else(|| self.ungroundable(pp, "a region"))?;
            return match self.single(np)? {
                Target::Region(r) => Ok(QueryKind::AreYouIn(r)),
                Target::Object(_) => Err(self.ungroundable(np, "a region")),
            };
        }
        if let Some(np) = find_child(q, "NP") {
            return match self.single(np)? {
                Target::Object(o) => Ok(QueryKind::WhereIs(o)),
                Target::Region(_) => Err(self.ungroundable(np, "an object")),
            };
        }
        if find_word(q, &["know", "list"]).is_some() {
            return Ok(QueryKind::Regions);
        }
        Ok(QueryKind::WhereAreYou)
    }

    fn answer(&self, intj: &ParseTree, tag: Option<&ParseTree>, s: &ParseTree) -> Result<Symbol, LanguageError> {
        if has_class(intj, "unsure") {
            return match tag {
                None => Ok(Symbol::Unsure),
                Some(t) => Err(self.ungroundable(t, "nothing after \"i don't know\"")),
            };
        }
        let yes = has_class(intj, "yes");
        if let Some(tag) = tag
            && (has_class(tag, "neg") || has_class(tag, "nohatch") || has_class(tag, "disjoint")) == yes
        {
            return Err(LanguageError::Contradiction { phrase: self.text(s) });
        }
        Ok(Symbol::Answer(yes))
    }

    /// `np`, or the earlier subject where `np` is only a pronoun ("…, it's in harmony").
    fn antecedent<'t>(&self, np: &'t ParseTree, subject: &'t ParseTree) -> &'t ParseTree {
        match np.children() {
            [w] if w.word().is_some_and(|w| w.class == "pron") => subject,
            _ => np,
        }
    }

    /// The facts of several (subject, predicate) pairs, as one symbol.
    fn facts(&self, pairs: &[(&ParseTree, &ParseTree)]) -> Result<Symbol, LanguageError> {
        let mut facts = Vec::new();
        for (subject, pred) in pairs {
            for (atom, holds) in self.relations(subject, pred)? {
                // "kibo connects to harmony and harmony columbus": a fact said twice in one
                // statement is not what it says.
                if facts.iter().any(|f: &Fact| f.atom == atom) {
                    return Err(self.ungroundable(pred, "different facts"));
                }
                facts.push(Fact { atom, holds });
            }
        }
        Ok(Symbol::DeclareAll(facts))
    }

    /// A statement: one fact, or several for coordinated noun phrases.
    fn declare(&self, subject: &ParseTree, pred: &ParseTree) -> Result<Symbol, LanguageError> {
        Ok(match self.facts(&[(subject, pred)])? {
            Symbol::DeclareAll(mut facts) if facts.len() == 1 => Symbol::Declare(facts.remove(0)),
            all => all,
        })
    }

    /// The facts of `subject` and its predicate (`VP` of a declarative, or `ADJP`/`PP` of a
    /// question), whose subject or object may be coordinated ("A and B are
    /// connected": one fact; "A is connected to B and C": one per region; "the laptop and the
    /// dock are in A": one per object).
    fn relations(&self, subject: &ParseTree, pred: &ParseTree) -> Result<Vec<(Atom, bool)>, LanguageError> {
        let holds = !has_class(pred, "neg");
        let rel = if pred.label() == "VP" {
            pred.children()
                .iter()
                .find(|c| matches!(c.label(), "ADJP" | "PP"))
                .ok_or_else(|| self.ungroundable(pred, "\"connected to\" or \"in\""))?
        } else {
            pred
        };
        // "not connected", "share no hatch".
        let holds = holds && find_word(rel, &["disjoint"]).is_none();
        let subjects = self.targets(subject)?;
        let region = |np: &ParseTree, t: Target| self.region_of(np, t);
        match (rel.label(), find_child(rel, "PP")) {
            // "A and B are connected".
            ("ADJP", None) => match subjects.as_slice() {
                [Target::Region(a), Target::Region(b)] => Ok(vec![(Atom::Connected(a.clone(), b.clone()), holds)]),
                _ => Err(self.ungroundable(subject, "two regions")),
            },
            // "A is connected to B (and C)", "A and B are connected to C".
            ("ADJP", Some(pp)) => {
                let np = find_child(pp, "NP").ok_or_else(|| self.ungroundable(pp, "a region"))?;
                let others = self.targets(np)?;
                if subjects.len() > 1 && others.len() > 1 {
                    return Err(self.ungroundable(np, "one region (or one subject)"));
                }
                // "every module connected to harmony" (no verb) names modules: a question
                // (the SBARQ parse), not a fact about each.
                if find_word(subject, &["every"]).is_some() && !has_class(pred, "cop") {
                    return Err(self.ungroundable(subject, "a region"));
                }
                let mut out = Vec::new();
                for s in &subjects {
                    for o in &others {
                        let (a, b) = (region(subject, s.clone())?, region(np, o.clone())?);
                        // "every module is connected to harmony": each other module.
                        if a == b {
                            if subjects.len() > 1 || others.len() > 1 {
                                continue;
                            }
                            return Err(self.ungroundable(np, "another region"));
                        }
                        out.push((Atom::Connected(a, b), holds));
                    }
                }
                Ok(out)
            }
            // "the laptop (and the dock) is in A".
            _ => {
                let np = find_child(rel, "NP").ok_or_else(|| self.ungroundable(rel, "a region"))?;
                let r = region(np, self.single(np)?)?;
                subjects
                    .into_iter()
                    .map(|t| match t {
                        Target::Object(o) => Ok((Atom::ObjectIn(o, r.clone()), holds)),
                        Target::Region(_) => Err(self.ungroundable(subject, "an object")),
                    })
                    .collect()
            }
        }
    }

    /// The one fact of a yes/no question (`subject` and the `ADJP`/`PP` predicate).
    fn relation(&self, subject: &ParseTree, pred: &ParseTree) -> Result<(Atom, bool), LanguageError> {
        match <[_; 1]>::try_from(self.relations(subject, pred)?) {
            Ok([r]) => Ok(r),
            Err(_) => Err(self.ungroundable(subject, "one region or object")),
        }
    }

    fn region_of(&self, np: &ParseTree, t: Target) -> Result<String, LanguageError> {
        match t {
            Target::Region(r) => Ok(r),
            Target::Object(_) => Err(self.ungroundable(np, "a region")),
        }
    }

    /// "go to A via B and C", "go through B to A": the stops on the way, then A (a visit), if
    /// the order names a way.
    fn via_route(&self, vp: &ParseTree) -> Option<Result<Vec<Command>, LanguageError>> {
        let is_via = |c: &&ParseTree| c.label() == "PP" && find_word(c, &["via", "viapre", "postvia"]).is_some();
        let via = vp.children().iter().find(is_via)?;
        let route = || {
            let np = match vp.children().iter().find(|c| c.label() == "PP" && !is_via(c)) {
                Some(pp) => find_child(pp, "NP"),
                None => find_child(vp, "NP"),
            }
            .ok_or_else(|| self.ungroundable(vp, "a noun phrase"))?;
            let targets = self.targets(np)?;
            let stops = find_child(via, "NP").ok_or_else(|| self.ungroundable(via, "a noun phrase"))?;
            let mut route = self.targets(stops)?;
            route.extend(targets);
            Ok(vec![Command::Visit(route)])
        };
        Some(route())
    }

    /// The command of a verb phrase; several where one order names several regions ("avoid A
    /// and B") and the sentence may stand for several symbols.
    fn command(&self, vp: &ParseTree) -> Result<Vec<Command>, LanguageError> {
        // "go home", "rtb": the world's home ("A and then back home" is a sequence's goal).
        if vp
            .children()
            .iter()
            .any(|k| k.word().is_some_and(|w| w.class == "home"))
        {
            return Ok(vec![Command::GoTo(self.home(vp)?)]);
        }
        let Some(verb) = find_word(vp, VERBS) else {
            // "destiny via node 1": a goal and its way, the verb left out (a terse callout).
            return self
                .via_route(vp)
                .unwrap_or_else(|| Err(self.ungroundable(vp, "a command verb")));
        };
        // "forget the conditions", "forget the condition about A".
        // "cancel the standing order about A": A may be entered again.
        if verb.class == "forget" && find_word(vp, &["order"]).is_some() {
            let np = find_child(vp, "NP").ok_or_else(|| {
                self.ungroundable(vp, "the region it is about (\"cancel the standing order about A\")")
            })?;
            let allowed: Vec<Command> = self
                .targets(np)?
                .into_iter()
                .map(|t| self.region_of(np, t).map(Command::Allow))
                .collect::<Result<_, _>>()?;
            if allowed.len() > 1 && !self.many {
                return Err(self.ungroundable(np, "one region"));
            }
            return Ok(allowed);
        }
        if verb.class == "forget" {
            let Some(np) = find_child(vp, "NP") else {
                return Ok(vec![Command::Forget(None)]);
            };
            return self
                .targets(np)?
                .into_iter()
                .map(|t| match t {
                    Target::Region(r) => Ok(Command::Forget(Some(r))),
                    Target::Object(_) => Err(self.ungroundable(np, "a region")),
                })
                .collect::<Result<Vec<_>, _>>()
                .and_then(|cs| {
                    if cs.len() > 1 && !self.many {
                        Err(self.ungroundable(np, "one region"))
                    } else {
                        Ok(cs)
                    }
                });
        }
        // "fetch the laptop": the robot carries nothing; it can go there.
        if verb.class == "carry" {
            let np = find_child(vp, "NP").ok_or_else(|| self.ungroundable(vp, "a noun phrase"))?;
            let thing = self.targets(np);
            // "retrieve the laptop from columbus": it can go to columbus.
            let from = find_child(vp, "PP")
                .filter(|pp| find_word(pp, &["from"]).is_some())
                .and_then(|pp| find_child(pp, "NP"));
            let from = match (from.map(|f| (f, self.targets(f))), thing) {
                (Some((f, Ok(_))), _) => Some(f),
                // "bring me the wrench", "fetch the bosun's bag from stowage": a thing the
                // world lacks is carried no more than one it knows; what the robot can do is
                // the answer (from where, if the world knows it).
                (_, Err(LanguageError::NotInWorld { .. })) => {
                    return Err(self.ungroundable(vp, "an order to go somewhere: i cannot carry things (say \"help\")"));
                }
                (_, Err(e)) | (Some((_, Err(e))), Ok(_)) => return Err(e),
                (None, Ok(_)) => None,
            };
            let there = self.text(from.unwrap_or(np));
            return Err(self.ungroundable(
                vp,
                &format!("an order to go somewhere: i cannot carry things (did you mean \"go to {there}\"?)"),
            ));
        }
        // "stay here": the region the robot is in.
        if find_word(vp, &["here"]).is_some() {
            let here = self
                .world
                .robot_region()
                .ok_or_else(|| self.ungroundable(vp, "a region (i do not know where i am)"))?;
            return Ok(vec![Command::Stay(here.to_string())]);
        }
        if let Some(route) = self.via_route(vp) {
            return route;
        }
        let np = match vp.children().iter().find(|c| c.label() == "PP") {
            Some(pp) => find_child(pp, "NP"),
            None => find_child(vp, "NP"),
        }
        .ok_or_else(|| self.ungroundable(vp, "a noun phrase"))?;
        let targets = self.targets(np)?;
        let one_region = |what: &str| -> Result<String, LanguageError> {
            match targets.as_slice() {
                [Target::Region(r)] => Ok(r.clone()),
                [Target::Object(_)] => Err(self.ungroundable(np, "a region, not an object")),
                _ => Err(self.ungroundable(np, what)),
            }
        };
        // An order about regions, one command per region where several are allowed.
        let each = |make: fn(String) -> Command| -> Result<Vec<Command>, LanguageError> {
            if !self.many || targets.len() < 2 {
                return one_region("one region").map(|r| vec![make(r)]);
            }
            targets
                .iter()
                .map(|t| match t {
                    Target::Region(r) => Ok(make(r.clone())),
                    Target::Object(_) => Err(self.ungroundable(np, "regions")),
                })
                .collect()
        };
        // "go to A and stay (there)"; "infinitely often visit A and B".
        let motion = matches!(verb.class.as_str(), "goto" | "enter" | "purpose");
        if find_word(vp, &["there"]).is_some() || motion && find_word(vp, &["stay"]).is_some() {
            return Ok(vec![Command::Stay(one_region("one region")?)]);
        }
        if find_word(vp, &["repeatedly"]).is_some() {
            return Ok(vec![Command::Patrol(targets)]);
        }
        // Standing orders: "always avoid A", "never go to A"; "you may go to A again".
        if find_word(vp, &["permit", "canagain", "atwill"]).is_some()
            || matches!(verb.class.as_str(), "unavoid" | "allowedadj")
        {
            return each(Command::Allow);
        }
        // "the cupola is off limits" is a standing order too.
        if find_word(vp, &["always"]).is_some() && verb.class == "avoid"
            || find_word(vp, &["never"]).is_some()
            || verb.class == "offlimits"
        {
            return each(Command::AvoidAlways);
        }
        Ok(vec![match verb.class.as_str() {
            _ if motion && targets.len() == 1 => Command::GoTo(targets[0].clone()),
            _ if motion => Command::Visit(targets),
            "visit" => Command::Visit(targets),
            "patrol" => Command::Patrol(targets),
            "avoid" | "avoiding" => return each(Command::Avoid),
            _ => Command::Stay(one_region("one region")?),
        }])
    }

    /// A coordinated noun phrase: each base noun phrase in order.
    fn targets(&self, np: &ParseTree) -> Result<Vec<Target>, LanguageError> {
        let mut out = Vec::new();
        // Where two names stand side by side, nothing between them: the index in `out` of the
        // first, and the list's node.
        let mut side_by_side: Vec<(usize, &ParseTree)> = Vec::new();
        let mut cur = np;
        loop {
            let kids = cur.children();
            match children_labels(cur).as_slice() {
                // "A and B", "A, B", "A and then (go) to B", "A and then visit B".
                ["NP", .., "NP"] if kids.len() > 1 && kids[1..kids.len() - 1].iter().all(|k| k.word().is_some()) => {
                    if kids.len() == 2 {
                        side_by_side.push((out.len(), cur));
                    }
                    out.push(self.base(&kids[0])?);
                    cur = &kids[kids.len() - 1];
                }
                ["NP"] => cur = &kids[0],
                // "every module": each region of the world, in its order.
                _ if find_word(cur, &["every"]).is_some() => {
                    out.extend(self.world.regions().iter().map(|r| Target::Region(r.id.clone())));
                    break;
                }
                _ => {
                    out.push(self.base(cur)?);
                    break;
                }
            }
        }
        // "the laptop computer", "the quest airlock": two names of one thing side by side are
        // one name, not a list (that reading is another parse).
        if let Some((_, list)) = side_by_side.iter().find(|(i, _)| out.get(i + 1) == Some(&out[*i])) {
            return Err(self.ungroundable(list, "different names in a list"));
        }
        Ok(out)
    }

    fn single(&self, np: &ParseTree) -> Result<Target, LanguageError> {
        let ts = self.targets(np)?;
        match <[Target; 1]>::try_from(ts) {
            Ok([t]) => Ok(t),
            Err(_) => Err(self.ungroundable(np, "one region or object")),
        }
    }

    /// The name of a region or object of the world nearest to the words of `np` after its
    /// determiner, if they look like a typo of it ("the cupolla": "cupola").
    fn nearest_name(&self, np: &ParseTree) -> Option<String> {
        let words = |skip: &[&str]| {
            np.children()
                .iter()
                .filter_map(ParseTree::word)
                .filter(|w| !skip.contains(&w.class.as_str()))
                .map(|w| w.text.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        };
        // "the cupolla capsule": without the head noun; "node 22": with it.
        self.vocab
            .nearest_name_in_world(&words(&["det", "head"]))
            .or_else(|| self.vocab.nearest_name_in_world(&words(&["det"])))
    }

    /// The world's home (its `home`: an object or a region), for `tree` ("go home").
    fn home(&self, tree: &ParseTree) -> Result<Target, LanguageError> {
        let home = self.world.home().ok_or_else(|| {
            self.ungroundable(
                tree,
                "a world with a home (this one names none: a world file's `home` says where it is)",
            )
        })?;
        Ok(match self.world.object(home) {
            Some(_) => Target::Object(home.to_string()),
            None => Target::Region(home.to_string()),
        })
    }

    /// A base noun phrase: determiner, region or object name, head noun.
    fn base(&self, np: &ParseTree) -> Result<Target, LanguageError> {
        let not_known = || LanguageError::NotInWorld {
            phrase: self.text(np),
            column: np.span().column,
            suggestion: self.nearest_name(np),
            known: self.vocab.listing(),
        };
        if let Some(w) = find_word(np, &["region"]) {
            let id = w.sense.as_deref().unwrap_or_default();
            return match self.world.region(id) {
                Some(_) => Ok(Target::Region(id.to_string())),
                None => Err(not_known()),
            };
        }
        if let Some(w) = find_word(np, &["object"]) {
            let id = w.sense.as_deref().unwrap_or_default();
            return match self.world.object(id) {
                Some(_) => Ok(Target::Object(id.to_string())),
                None => Err(not_known()),
            };
        }
        if find_word(np, &["home"]).is_some() {
            return self.home(np);
        }
        // "come back here": where the robot is when it is told.
        if find_word(np, &["herenp", "comeback"]).is_some() {
            return match self.world.robot_region() {
                Some(here) => Ok(Target::Region(here.to_string())),
                None => Err(self.ungroundable(np, "a region (i do not know where i am)")),
            };
        }
        Err(not_known())
    }
}

/// Ground a noun-phrase parse tree of `input` to the id of one region of `world`.
pub(crate) fn ground_region(
    world: &World,
    vocab: &Vocabulary,
    input: &str,
    np: &ParseTree,
) -> Result<String, LanguageError> {
    let g = Grounder {
        world,
        vocab,
        input,
        many: false,
    };
    match g.single(np)? {
        Target::Region(id) => Ok(id),
        Target::Object(_) => Err(g.ungroundable(np, "a region, not an object")),
    }
}

/// Ground a parse tree of `input` (spans of the tree index into it) to one symbol.
pub(crate) fn ground(
    world: &World,
    vocab: &Vocabulary,
    input: &str,
    tree: &ParseTree,
) -> Result<Symbol, LanguageError> {
    let mut all = ground_with(world, vocab, input, tree, false)?;
    match all.len() {
        1 => Ok(all.remove(0)),
        _ => Err(LanguageError::WrongKind {
            phrase: input.trim().to_string(),
            column: tree.span().column,
            expected: "one order".to_string(),
        }),
    }
}

/// Ground a parse tree of `input` to its symbols: one, or one per region of an order about
/// several ("avoid A and B": two avoids).
pub(crate) fn ground_all(
    world: &World,
    vocab: &Vocabulary,
    input: &str,
    tree: &ParseTree,
) -> Result<Vec<Symbol>, LanguageError> {
    ground_with(world, vocab, input, tree, true)
}

fn ground_with(
    world: &World,
    vocab: &Vocabulary,
    input: &str,
    tree: &ParseTree,
    many: bool,
) -> Result<Vec<Symbol>, LanguageError> {
    let g = Grounder {
        world,
        vocab,
        input,
        many,
    };
    match tree.label() {
        "S" => g.sentence(tree),
        _ => Err(g.ungroundable(tree, "a sentence")),
    }
}
