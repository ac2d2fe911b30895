//! Language generation by inverting grounding (the paper's NLG section): candidate phrases come
//! from the templates of `generation.toml` filled with referring expressions; the chosen phrase
//! is the first whose own parse and grounding is exactly the intended symbol.

use super::error::GenerationError;
use super::grammar::Grammar;
use super::ground::{Command, QueryKind, Symbol, Target};
use super::parse::Vocabulary;
use super::understand_with;
use crate::world::{Atom, Fact, World};

/// Referring expressions for a region or object, in order of preference.
fn referring(grammar: &Grammar, world: &World, target: &Target) -> Vec<String> {
    let (name, phrases, templates) = match target {
        Target::Region(id) => (
            world.region_name(id).unwrap_or(id),
            grammar.region_phrases(id),
            &grammar.templates.referring.region,
        ),
        Target::Object(id) => (
            world.object_name(id).unwrap_or(id),
            grammar.object_phrases(id),
            &grammar.templates.referring.object,
        ),
    };
    let mut out: Vec<String> = Vec::new();
    for t in templates {
        let filled: Vec<String> = if t.contains("{phrase}") {
            phrases.iter().map(|p| t.replace("{phrase}", p)).collect()
        } else {
            vec![t.replace("{name}", name)]
        };
        for f in filled {
            if !out.contains(&f) {
                out.push(f);
            }
        }
    }
    out
}

/// Fill every template with every combination of slot values (first slot varies slowest).
fn fill(templates: &[String], slots: &[(&str, Vec<String>)]) -> Vec<String> {
    let mut out: Vec<String> = templates.to_vec();
    for (name, values) in slots {
        let key = format!("{{{name}}}");
        out = out
            .iter()
            .flat_map(|t| {
                if t.contains(&key) {
                    values.iter().map(|v| t.replace(&key, v)).collect()
                } else {
                    vec![t.clone()]
                }
            })
            .collect();
    }
    out
}

/// The region of a connection to mention first: the one with a known-true connection ("given")
/// before the other ("new"); if both or neither, the world's region order.
fn given_first<'a>(world: &World, a: &'a str, b: &'a str) -> (&'a str, &'a str) {
    match (world.has_known_connection(a), world.has_known_connection(b)) {
        (true, false) => (a, b),
        (false, true) => (b, a),
        _ => match (world.region_index(a), world.region_index(b)) {
            (Some(i), Some(j)) if j < i => (b, a),
            _ => (a, b),
        },
    }
}

fn region(grammar: &Grammar, world: &World, id: &str) -> Vec<String> {
    referring(grammar, world, &Target::Region(id.to_string()))
}

fn object(grammar: &Grammar, world: &World, id: &str) -> Vec<String> {
    referring(grammar, world, &Target::Object(id.to_string()))
}

/// Candidate phrases for a symbol, in order of preference (unchecked).
fn candidates(grammar: &Grammar, world: &World, symbol: &Symbol) -> Vec<String> {
    let t = &grammar.templates;
    match symbol {
        Symbol::Ask(Atom::Connected(a, b)) => {
            let (a, b) = given_first(world, a, b);
            fill(
                &t.question.connected,
                &[("a", region(grammar, world, a)), ("b", region(grammar, world, b))],
            )
        }
        Symbol::Ask(Atom::ObjectIn(o, r)) => fill(
            &t.question.object_in,
            &[
                ("object", object(grammar, world, o)),
                ("region", region(grammar, world, r)),
            ],
        ),
        Symbol::Query(QueryKind::WhereAreYou) => t.question.where_are_you.clone(),
        Symbol::Query(QueryKind::WhereIs(o)) => fill(&t.question.where_is, &[("object", object(grammar, world, o))]),
        Symbol::Query(QueryKind::ConnectedTo(r)) => {
            fill(&t.question.connected_to, &[("region", region(grammar, world, r))])
        }
        Symbol::Query(QueryKind::Regions) => t.question.regions.clone(),
        Symbol::Query(QueryKind::Help) => t.question.help.clone(),
        Symbol::Query(QueryKind::World) => t.question.world.clone(),
        Symbol::Query(QueryKind::Doing) => t.question.doing.clone(),
        Symbol::Query(QueryKind::About(x)) => fill(&t.question.about, &[("target", referring(grammar, world, x))]),
        Symbol::Query(QueryKind::RouteTo(r)) => fill(&t.question.route_to, &[("region", region(grammar, world, r))]),
        Symbol::Query(QueryKind::RouteFrom(a, b)) => fill(
            &t.question.route_from,
            &[
                ("from", region(grammar, world, a)),
                ("region", region(grammar, world, b)),
            ],
        ),
        Symbol::Query(QueryKind::ObjectsIn(r)) => {
            fill(&t.question.objects_in, &[("region", region(grammar, world, r))])
        }
        Symbol::Query(QueryKind::AreYouIn(r)) => fill(&t.question.are_you_in, &[("region", region(grammar, world, r))]),
        // Not something the robot says: it states facts one at a time, and answers social
        // talk with replies.
        Symbol::DeclareAll(_) | Symbol::Social(_) => Vec::new(),
        Symbol::Declare(Fact { atom, holds }) => match atom {
            Atom::Connected(a, b) => fill(
                if *holds {
                    &t.statement.connected
                } else {
                    &t.statement.not_connected
                },
                &[("a", region(grammar, world, a)), ("b", region(grammar, world, b))],
            ),
            Atom::ObjectIn(o, r) => fill(
                if *holds {
                    &t.statement.object_in
                } else {
                    &t.statement.not_object_in
                },
                &[
                    ("object", object(grammar, world, o)),
                    ("region", region(grammar, world, r)),
                ],
            ),
        },
        Symbol::Answer(true) => t.answer.yes.clone(),
        Symbol::Answer(false) => t.answer.no.clone(),
        Symbol::Unsure => t.answer.unsure.clone(),
        Symbol::Command(c) => {
            let list = |ts: &[Target], conj: &str| -> Vec<String> {
                // Preferred expression of each target only: lists multiply quickly.
                let parts: Vec<String> = ts
                    .iter()
                    .filter_map(|x| referring(grammar, world, x).into_iter().next())
                    .collect();
                vec![parts.join(&format!(" {conj} "))]
            };
            match c {
                Command::GoTo(x) => fill(&t.command.go_to, &[("target", referring(grammar, world, x))]),
                Command::Visit(xs) => fill(&t.command.visit, &[("targets", list(xs, &t.command.visit_conjunction))]),
                Command::Patrol(xs) => fill(
                    &t.command.patrol,
                    &[("targets", list(xs, &t.command.patrol_conjunction))],
                ),
                Command::Avoid(r) => fill(&t.command.avoid, &[("region", region(grammar, world, r))]),
                Command::AvoidAlways(r) => fill(&t.command.avoid_always, &[("region", region(grammar, world, r))]),
                Command::Allow(r) => fill(&t.command.allow, &[("region", region(grammar, world, r))]),
                Command::Stay(r) => fill(&t.command.stay, &[("region", region(grammar, world, r))]),
                Command::Whenever { trigger, target } => fill(
                    &t.command.whenever,
                    &[
                        ("trigger", region(grammar, world, trigger)),
                        ("target", region(grammar, world, target)),
                    ],
                ),
                Command::Forget(None) => t.command.forget.clone(),
                Command::Forget(Some(r)) => fill(&t.command.forget_about, &[("region", region(grammar, world, r))]),
            }
        }
    }
}

/// Say a symbol: the first candidate phrase whose parse and grounding is exactly `symbol`.
pub fn generate(grammar: &Grammar, world: &World, symbol: &Symbol) -> Result<String, GenerationError> {
    let vocab = Vocabulary::new(grammar, world);
    let cands = candidates(grammar, world, symbol);
    for c in &cands {
        if understand_with(grammar, &vocab, world, c).as_ref() == Ok(symbol) {
            return Ok(c.clone());
        }
    }
    Err(GenerationError {
        what: format!("{symbol:?}"),
        reason: match cands.first() {
            Some(c) => format!("no candidate grounds back to it (first: {c:?})"),
            None => "no template covers it".to_string(),
        },
    })
}

/// The robot's question about a hypothesised atom, e.g. "is the kibo capsule connected to the
/// columbus capsule?": regions in given-before-new order, checked by parsing it back. Falls
/// back to the unchecked first candidate if no candidate grounds back (only possible for an
/// atom naming something the world lacks); [`try_generate_question`] reports that instead.
pub fn generate_question(grammar: &Grammar, world: &World, atom: &Atom) -> String {
    try_generate_question(grammar, world, atom).unwrap_or_else(|_| {
        candidates(grammar, world, &Symbol::Ask(atom.clone()))
            .into_iter()
            .next()
            .unwrap_or_else(|| format!("is it true that {atom}?"))
    })
}

/// [`generate_question`], with an error instead of the fallback.
pub fn try_generate_question(grammar: &Grammar, world: &World, atom: &Atom) -> Result<String, GenerationError> {
    generate(grammar, world, &Symbol::Ask(atom.clone()))
}

/// A declarative the robot may say, e.g. "the kibo capsule is connected to the harmony
/// capsule" (regions in the fact's order), checked by parsing it back.
pub fn generate_statement(grammar: &Grammar, world: &World, fact: &Fact) -> Result<String, GenerationError> {
    generate(grammar, world, &Symbol::Declare(fact.clone()))
}

/// The robot's reply to "where are you?": "i am in the kibo capsule", or that it does not know.
pub fn describe_location(grammar: &Grammar, world: &World) -> String {
    let r = &grammar.templates.reply;
    match world.robot_region() {
        Some(id) => {
            let e = region(grammar, world, id).into_iter().next().unwrap_or_default();
            r.location.replace("{region}", &e)
        }
        None => r.unknown_location.clone(),
    }
}

/// A sentence the robot says that is not a question or a statement of a fact (its words are
/// the `[reply]` templates of `grammar/generation.toml`). Region and object fields are ids.
#[derive(Clone, Debug, PartialEq)]
pub enum Sentence<'a> {
    /// A fact was recorded: "ok: …" with the fact said back.
    Acknowledged(&'a Fact),
    /// The next command will avoid a region.
    WillAvoid(&'a str),
    /// Every command will avoid a region, until allowed again.
    WillAlwaysAvoid(&'a str),
    /// A standing order to avoid a region is cancelled (`false`: there was none).
    Allowed(&'a str, bool),
    /// A standing conditional order is noted: whenever the robot is in `trigger` it goes on
    /// to `target`.
    WillRespond {
        /// The region the condition names.
        trigger: &'a str,
        /// Where the robot then goes.
        target: &'a str,
    },
    /// Conditional orders were forgotten (how many; 0: there were none).
    Forgotten(usize),
    /// A conditional order sends the robot to a region the person said to avoid.
    ConditionAvoided {
        /// The region the condition names.
        trigger: &'a str,
        /// The avoided region it sends the robot to.
        target: &'a str,
    },
    /// An order to avoid a region that a conditional order sends the robot to.
    AvoidConditional {
        /// The region to avoid.
        region: &'a str,
        /// The condition's region.
        trigger: &'a str,
    },
    /// A command would end in a conditional order's region, which sends the robot on.
    EndsInCondition {
        /// Where the command would end.
        region: &'a str,
        /// Where the order sends the robot from there.
        then: &'a str,
    },
    /// `:world`'s line of the conditional orders in force (each said back as an order that
    /// parses to it).
    Conditions(&'a [(String, String)]),
    /// `:world`'s line of a fact the robot saw in flight (said as the person would state it).
    SeenInFlight(&'a Fact),
    /// The answer to social talk.
    Social(super::ground::Social),
    /// No connection between modules is known.
    NoConnectionsKnown,
    /// A pending question is dropped for a new command.
    DroppingQuestion,
    /// "yes"/"no" with no question pending.
    NoQuestion,
    /// The person does not know the answer: the robot looks for a way without it.
    Unsure,
    /// The planned route, region by region.
    Plan(&'a [String]),
    /// The goal holds; the robot is in the region.
    Done(&'a str),
    /// Told to stop, the robot has come to rest in the region.
    Stopped(&'a str),
    /// Told to stop while not moving; the robot is in the region.
    NotMoving(&'a str),
    /// A patrol completed its lap number `lap`; the robot is in `region` and goes on.
    Lap {
        /// Laps completed so far (from 1).
        lap: usize,
        /// Where the robot is.
        region: &'a str,
    },
    /// A patrol on the world model, where moves take no time: it has flown one lap and goes
    /// on until told to stop.
    Patrolling(&'a str),
    /// A patrol was stopped ("stop", or any other input while it flies) after `laps` laps.
    PatrolStopped {
        /// Laps completed.
        laps: usize,
        /// Where the robot came to rest.
        region: &'a str,
    },
    /// A patrol ended by itself after `laps` laps (the most one patrol flies).
    PatrolEnded {
        /// Laps completed.
        laps: usize,
        /// Where the robot is.
        region: &'a str,
    },
    /// Told to stop while another session commanded the robot: its flight has come to rest.
    StoppedOther {
        /// That session's number.
        session: u64,
        /// Where the robot is.
        region: &'a str,
    },
    /// `:watch` (`true`) or `:unwatch` (`false`) took effect.
    Watching(bool),
    /// Where an object is known to be (`None`: not known).
    ObjectAt {
        /// The object.
        object: &'a str,
        /// Its region.
        region: Option<&'a str>,
    },
    /// The regions known to be connected to a region (none known: empty).
    Connections {
        /// The region asked about.
        region: &'a str,
        /// The regions connected to it.
        others: &'a [String],
    },
    /// The regions of the world.
    Regions(&'a [String]),
    /// The answer to "how do i get to A?": the way over known connections, regions in order
    /// from where the robot is (`None`: no way known).
    Route {
        /// Where the robot is.
        from: &'a str,
        /// The region asked about.
        target: &'a str,
        /// The regions of the way, `from` first and `target` last.
        route: Option<&'a [String]>,
    },
    /// The objects known to be in a region (none known: empty).
    ObjectsIn {
        /// The region asked about.
        region: &'a str,
        /// The objects (ids).
        objects: &'a [String],
    },
    /// The answer to "are you in A?": whether the robot is in `asked`, and where it is.
    AmIn {
        /// The region asked about.
        asked: &'a str,
        /// Where the robot is (`None`: not known).
        location: Option<&'a str>,
    },
    /// Another session is commanding the robot.
    Busy {
        /// That session's number.
        session: u64,
    },
    /// A move failed because no hatch joins the regions: now known not connected.
    NoPassage {
        /// Where the robot was.
        from: &'a str,
        /// Where it was going.
        to: &'a str,
    },
    /// The object is known to be nowhere (robot in the region).
    ObjectNowhere {
        /// The object.
        object: &'a str,
    },
    /// No connection could lead from `from` to `target`.
    Unreachable {
        /// The target region.
        target: &'a str,
        /// Where the robot is.
        from: &'a str,
    },
    /// The target is a region to avoid.
    TargetAvoided {
        /// The target region.
        target: &'a str,
    },
    /// Every route from `from` to `target` passes through an avoided region.
    AvoidedOnEveryRoute {
        /// The target region.
        target: &'a str,
        /// Where the robot is.
        from: &'a str,
        /// The regions to avoid.
        avoided: &'a [String],
    },
    /// Every way from `from` needs facts the person said they do not know.
    NeedsUndecided {
        /// Where the robot is.
        from: &'a str,
        /// The facts (as they would have to hold).
        facts: &'a [Fact],
    },
    /// The enumeration found no set of at most `max` facts.
    TooManyFacts {
        /// Where the robot is.
        from: &'a str,
        /// The largest set tried.
        max: usize,
    },
    /// The enumeration ran out of syntheses.
    TooManyPossibilities {
        /// Where the robot is.
        from: &'a str,
    },
    /// The solver ran out of nodes (`nodes`) or time.
    OutOfBudget {
        /// Where the robot is.
        from: &'a str,
        /// Nodes (true) or time (false).
        nodes: bool,
    },
    /// "what are you doing?" while a question is pending: the question.
    Waiting(&'a Atom),
    /// "what are you doing?" with nothing to do: where the robot waits.
    Idle(&'a str),
    /// "what do you know about A?": the known facts that name it (none: nothing known).
    About {
        /// The region or object asked about.
        target: &'a Target,
        /// The facts.
        facts: &'a [Fact],
    },
    /// A stated fact contradicts what a flight showed: the observation is kept.
    KeptObservation(&'a Fact),
    /// A line understood only without some of its words: the robot asks whether it meant the
    /// line without them.
    DidYouMean {
        /// The words left out, as typed.
        unused: &'a [String],
        /// The line without them.
        reading: &'a str,
    },
    /// A line understood without asides (see [`super::Guess::aside`]): the robot acts on it
    /// and says what it left out.
    LeftOut {
        /// The asides, as typed.
        unused: &'a [String],
    },
    /// A line understood only without some of its words as questions (see
    /// [`super::Guess::question`]): the robot says which questions it took the line as, then
    /// answers them.
    TookQuestion {
        /// The questions, each said as the robot would ask it ("where is the laptop?").
        questions: &'a [String],
    },
    /// A line understood only without some of its words as an order to go somewhere (see
    /// [`super::Guess::order`]): the robot says which order it took the line as, then goes.
    TookOrder {
        /// The order, said as the robot would say it ("go to the kibo capsule").
        order: &'a str,
    },
    /// [`Sentence::TookOrder`] for an order on a condition, which holds until the person says
    /// to forget the conditions ("stop" does not take it back).
    TookCondition {
        /// The order, said as the robot would say it ("if you are in the harmony capsule then
        /// go to the kibo capsule").
        order: &'a str,
    },
    /// [`Sentence::TookOrder`] for an order that keeps a region out or lets it in again,
    /// which "stop" does not take back.
    TookRestriction {
        /// The order, said as the robot would say it ("always avoid the cupola").
        order: &'a str,
        /// What the person would say to take it back ("you may go to the cupola again"); none
        /// where it changed nothing (a region let in that was not kept out).
        undo: Option<&'a str>,
    },
    /// The person said no to [`Sentence::DidYouMean`].
    SayAgain,
    /// An answer said first, with words after it that were not understood (see
    /// [`super::answer_first`]).
    TookAnswer {
        /// The answer: yes, no, or (none) "i don't know".
        answer: Option<bool>,
        /// The parts not understood, as typed.
        unused: &'a [String],
    },
}

/// Each of `words` in double quotes.
fn quoted(words: &[String]) -> Vec<String> {
    words.iter().map(|w| format!("\"{w}\"")).collect()
}

/// `a, b and c` with the templates' separators.
fn list(names: &[String], r: &super::grammar::Replies) -> String {
    match names {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{}{}{last}", init.join(&r.list_separator), r.list_last),
    }
}

/// Says `sentence` with the `[reply]` templates of `grammar/generation.toml`.
pub fn say(grammar: &Grammar, world: &World, sentence: &Sentence) -> String {
    let r = &grammar.templates.reply;
    let reg = |id: &str| {
        region(grammar, world, id)
            .into_iter()
            .next()
            .unwrap_or_else(|| id.to_string())
    };
    let obj = |id: &str| {
        object(grammar, world, id)
            .into_iter()
            .next()
            .unwrap_or_else(|| id.to_string())
    };
    // The facts said as statements (those that can be said).
    let statements = |facts: &[Fact]| -> Vec<String> {
        facts
            .iter()
            .filter_map(|f| generate_statement(grammar, world, f).ok())
            .collect()
    };
    let refer = |t: &Target| match t {
        Target::Region(id) => reg(id),
        Target::Object(id) => obj(id),
    };
    match sentence {
        Sentence::Acknowledged(f) => r.acknowledged.replace(
            "{statement}",
            &generate_statement(grammar, world, f).unwrap_or_default(),
        ),
        Sentence::WillAvoid(id) => r.will_avoid.replace("{region}", &reg(id)),
        Sentence::WillAlwaysAvoid(id) => r.will_always_avoid.replace("{region}", &reg(id)),
        Sentence::Allowed(id, true) => r.allowed.replace("{region}", &reg(id)),
        Sentence::Allowed(id, false) => r.not_avoided.replace("{region}", &reg(id)),
        Sentence::WillRespond { trigger, target } => r
            .will_respond
            .replace("{region}", &reg(trigger))
            .replace("{target}", &reg(target)),
        Sentence::Forgotten(0) => r.nothing_to_forget.clone(),
        Sentence::Forgotten(n) => r.forgotten.replace("{count}", &n.to_string()),
        Sentence::ConditionAvoided { trigger, target } => r
            .condition_avoided
            .replace("{region}", &reg(trigger))
            .replace("{target}", &reg(target)),
        Sentence::AvoidConditional { region, trigger } => r
            .avoid_conditional
            .replace("{region}", &reg(region))
            .replace("{target}", &reg(trigger)),
        Sentence::EndsInCondition { region, then } => r
            .ends_in_condition
            .replace("{region}", &reg(region))
            .replace("{target}", &reg(then)),
        Sentence::Conditions(orders) => {
            let said: Vec<String> = orders
                .iter()
                .filter_map(|(trigger, target)| {
                    let c = Command::Whenever {
                        trigger: trigger.clone(),
                        target: target.clone(),
                    };
                    generate(grammar, world, &Symbol::Command(c)).ok()
                })
                .collect();
            r.conditions.replace("{statement}", &said.join("; "))
        }
        Sentence::Social(super::ground::Social::Hello) => r.hello.clone(),
        Sentence::Social(super::ground::Social::Thanks) => r.thanks.clone(),
        Sentence::Social(super::ground::Social::Praise) => r.praise.clone(),
        Sentence::Social(super::ground::Social::Bye) => r.bye.clone(),
        Sentence::NoConnectionsKnown => r.no_connections_known.clone(),
        Sentence::DroppingQuestion => r.dropping_question.clone(),
        Sentence::NoQuestion => r.no_question.clone(),
        Sentence::Unsure => r.unsure.clone(),
        Sentence::Plan(route) => {
            let names: Vec<String> = route.iter().map(|id| reg(id)).collect();
            r.plan.replace("{route}", &names.join(&r.route_separator))
        }
        Sentence::Done(id) => r.done.replace("{region}", &reg(id)),
        Sentence::Stopped(id) => r.stopped.replace("{region}", &reg(id)),
        Sentence::NotMoving(id) => r.not_moving.replace("{region}", &reg(id)),
        Sentence::Lap { lap, region } => r
            .lap
            .replace("{count}", &lap.to_string())
            .replace("{region}", &reg(region)),
        Sentence::Patrolling(id) => r.patrolling.replace("{region}", &reg(id)),
        Sentence::PatrolStopped { laps, region } => r
            .patrol_stopped
            .replace("{count}", &laps.to_string())
            .replace("{region}", &reg(region)),
        Sentence::PatrolEnded { laps, region } => r
            .patrol_ended
            .replace("{count}", &laps.to_string())
            .replace("{region}", &reg(region)),
        Sentence::StoppedOther { session, region } => r
            .stopped_other
            .replace("{count}", &session.to_string())
            .replace("{region}", &reg(region)),
        Sentence::Watching(true) => r.watching.clone(),
        Sentence::Watching(false) => r.not_watching.clone(),
        Sentence::ObjectAt { object: o, region } => match region {
            Some(id) => r.object_at.replace("{object}", &obj(o)).replace("{region}", &reg(id)),
            None => r.object_unknown.replace("{object}", &obj(o)),
        },
        Sentence::Connections { region, others: [] } => r.no_known_connections.replace("{region}", &reg(region)),
        Sentence::Connections { region, others } => {
            let names: Vec<String> = others.iter().map(|id| reg(id)).collect();
            r.connections
                .replace("{region}", &reg(region))
                .replace("{regions}", &list(&names, r))
        }
        Sentence::Route { target, from, .. } if target == from => r.already_there.replace("{target}", &reg(target)),
        Sentence::Route {
            target,
            from,
            route: None,
        } => r
            .no_route
            .replace("{target}", &reg(target))
            .replace("{region}", &reg(from)),
        Sentence::Route {
            target,
            from,
            route: Some(route),
        } => {
            let names: Vec<String> = route.iter().map(|id| reg(id)).collect();
            r.route
                .replace("{target}", &reg(target))
                .replace("{region}", &reg(from))
                .replace("{route}", &names.join(&r.route_separator))
        }
        Sentence::ObjectsIn { region, objects: [] } => r.nothing_in.replace("{region}", &reg(region)),
        Sentence::ObjectsIn { region, objects } => {
            let names: Vec<String> = objects.iter().map(|id| obj(id)).collect();
            r.objects_in
                .replace("{region}", &reg(region))
                .replace("{objects}", &list(&names, r))
        }
        Sentence::AmIn { location: None, .. } => r.unknown_location.clone(),
        Sentence::AmIn {
            asked,
            location: Some(at),
        } => if asked == at { &r.in_region } else { &r.not_in_region }.replace("{region}", &reg(at)),
        Sentence::Busy { session } => r.busy.replace("{count}", &session.to_string()),
        Sentence::NoPassage { from, to } => r.no_passage.replace("{a}", &reg(from)).replace("{b}", &reg(to)),
        Sentence::Regions(ids) => {
            let names: Vec<String> = ids.iter().map(|id| reg(id)).collect();
            r.regions
                .replace("{count}", &ids.len().to_string())
                .replace("{regions}", &list(&names, r))
        }
        Sentence::ObjectNowhere { object: o } => r.object_nowhere.replace("{object}", &obj(o)),
        Sentence::Unreachable { target, from } => r
            .unreachable
            .replace("{target}", &reg(target))
            .replace("{region}", &reg(from)),
        Sentence::TargetAvoided { target } => r.target_avoided.replace("{target}", &reg(target)),
        Sentence::AvoidedOnEveryRoute { target, from, avoided } => {
            let names: Vec<String> = avoided.iter().map(|id| reg(id)).collect();
            r.avoided_on_every_route
                .replace("{target}", &reg(target))
                .replace("{region}", &reg(from))
                .replace("{avoided}", &names.join(&r.avoided_separator))
        }
        Sentence::NeedsUndecided { from, facts } => {
            let said = statements(facts);
            r.needs_undecided
                .replace("{region}", &reg(from))
                .replace("{statement}", &said.join(" and whether "))
        }
        Sentence::TooManyFacts { from, max } => r
            .too_many_facts
            .replace("{region}", &reg(from))
            .replace("{count}", &max.to_string()),
        Sentence::TooManyPossibilities { from } => r.too_many_possibilities.replace("{region}", &reg(from)),
        Sentence::OutOfBudget { from, nodes } => {
            if *nodes { &r.out_of_nodes } else { &r.out_of_time }.replace("{region}", &reg(from))
        }
        Sentence::Waiting(atom) => r
            .waiting
            .replace("{statement}", &generate_question(grammar, world, atom)),
        Sentence::Idle(id) => r.idle.replace("{region}", &reg(id)),
        Sentence::About { target, facts: [] } => r.nothing_about.replace("{target}", &refer(target)),
        Sentence::About { target, facts } => {
            let said = statements(facts);
            r.about
                .replace("{target}", &refer(target))
                .replace("{statement}", &list(&said, r))
        }
        Sentence::DidYouMean { unused, reading } => {
            let template = if unused.is_empty() {
                &r.did_you_mean_plain
            } else {
                &r.did_you_mean
            };
            template
                .replace("{unused}", &list(&quoted(unused), r))
                .replace("{statement}", reading)
        }
        Sentence::TookAnswer { answer, unused } => {
            let a = &grammar.templates.answer;
            let words = match answer {
                Some(true) => &a.yes,
                Some(false) => &a.no,
                None => &a.unsure,
            };
            r.took_answer
                .replace("{answer}", words.first().map(String::as_str).unwrap_or_default())
                .replace("{unused}", &list(&quoted(unused), r))
        }
        Sentence::LeftOut { unused } => r.left_out.replace("{unused}", &list(&quoted(unused), r)),
        Sentence::TookQuestion { questions } => r.took_question.replace("{question}", &list(&quoted(questions), r)),
        Sentence::TookOrder { order } => r.took_order.replace("{order}", &format!("\"{order}\"")),
        Sentence::TookCondition { order } => r.took_condition.replace("{order}", &format!("\"{order}\"")),
        Sentence::TookRestriction {
            order,
            undo: Some(undo),
        } => r
            .took_restriction
            .replace("{order}", &format!("\"{order}\""))
            .replace("{undo}", &format!("\"{undo}\"")),
        Sentence::TookRestriction { order, undo: None } => r.took_plain.replace("{order}", &format!("\"{order}\"")),
        Sentence::SayAgain => r.say_again.clone(),
        Sentence::KeptObservation(f) => r.kept_observation.replace(
            "{statement}",
            &generate_statement(grammar, world, f).unwrap_or_default(),
        ),
        Sentence::SeenInFlight(f) => r.seen_in_flight.replace(
            "{statement}",
            &generate_statement(grammar, world, f).unwrap_or_default(),
        ),
    }
}
