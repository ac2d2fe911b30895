//! The dialogue state machine: one utterance in, replies out. It holds the world model, the
//! pending question and the last specification and controller; it understands utterances
//! with `language`, repairs with `repair`, and executes with `executor`.
//!
//! **Invariant:** no IO here. Replies go to a callback; the `protocol` module prints them.

mod operator;

pub use operator::{Conversation, Turn, converse};

use crate::executor::{self, AbstractPlant, ExecError, Plant, PlantFactory};
use crate::gr1::{self, Strategy};
use crate::language::{self, Command, Grammar, GuessKind, QueryKind, Reading, Sentence, Symbol, Target};
use crate::repair::{self, Diagnosis, Reason, Task};
use crate::spec::robot::Response;
use crate::spec::{self, Spec};
use crate::world::{Atom, Fact, Knowledge, Source, Update, World};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The kind of a reply, as the JSON protocol names it (`PROTOCOL.md` lists them all).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A declarative fact was understood and recorded (or an avoid command noted).
    Ack,
    /// The robot asks a yes/no question.
    Question,
    /// The robot answers a query ("where are you?", "is A connected to B?").
    Answer,
    /// The robot will not carry out a command: no repair of its world model makes it
    /// possible (target unreachable or avoided, object nowhere, too many facts, budget).
    Refusal,
    /// The robot has a controller and starts executing it.
    Plan,
    /// A state change during execution.
    Event,
    /// The command's goal holds.
    Done,
    /// A planned command could not be carried out: a move failed or no plant could be made.
    /// The robot is where the failure left it; the session goes on.
    Failure,
    /// Bad input or an internal fault; the session goes on.
    Error,
    /// Anything else (help, listings, specs).
    Info,
    /// Nothing to say: ends a turn that has no other reply (a `#` comment line).
    End,
}

impl Kind {
    /// Whether a reply of this kind is always followed by another reply of the same turn.
    pub fn continues(self) -> bool {
        matches!(self, Kind::Plan | Kind::Event)
    }
}

/// One line the robot says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reply {
    /// What kind of line.
    pub kind: Kind,
    /// The text (for `event`, the true propositions, e.g. `in_harmony go_kibo`).
    pub text: String,
    /// For `event`: the true inputs.
    pub inputs: Vec<String>,
    /// For `event`: the true outputs.
    pub outputs: Vec<String>,
    /// Whether this is the last reply to the utterance (the end of the turn). Every call of
    /// [`Dialogue::handle`] and [`Dialogue::handle_bytes`] emits exactly one such reply, last.
    pub end_of_turn: bool,
}

impl Reply {
    /// A reply without event data; it ends the turn unless its kind [continues](Kind::continues).
    pub fn new(kind: Kind, text: impl Into<String>) -> Reply {
        Reply {
            kind,
            text: text.into(),
            inputs: vec![],
            outputs: vec![],
            end_of_turn: !kind.continues(),
        }
    }

    /// The same reply, marked as followed by more replies of the same turn.
    fn then_more(mut self) -> Reply {
        self.end_of_turn = false;
        self
    }
}

/// A change of the robot's knowledge that outlives the turn it was learned in: what a journal
/// records and what the sessions of one robot share.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Learned {
    /// A fact the person stated or established by answering a question ([`Source::Person`]).
    Fact(Fact),
    /// A fact the robot saw in flight ([`Source::Observed`]): a move the plant found no hatch
    /// for. It outranks what the person said.
    Observed(Fact),
    /// `:reset`: the world is as the world file describes it again.
    Reset,
}

impl std::fmt::Display for Learned {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Learned::Fact(fact) => write!(f, "{fact}"),
            Learned::Observed(fact) => write!(f, "{fact} (seen in flight)"),
            Learned::Reset => write!(f, "reset"),
        }
    }
}

impl Learned {
    /// The fact learned and where it came from; `None` for `Reset`.
    pub fn fact(&self) -> Option<(&Fact, Source)> {
        match self {
            Learned::Fact(f) => Some((f, Source::Person)),
            Learned::Observed(f) => Some((f, Source::Observed)),
            Learned::Reset => None,
        }
    }

    /// Applies this change to `world`; `initial` is the world as loaded (what `Reset` returns
    /// to). For a fact, how the world changed: [`Update::Kept`] (the world is unchanged) where
    /// the person contradicts what the robot saw in flight; `None` for `Reset`. An error names
    /// the fact the world cannot hold (an unknown region or object, a region connected to
    /// itself).
    pub fn apply(&self, initial: &World, world: &mut World) -> Result<Option<Update>, String> {
        match self.fact() {
            Some((f, source)) => world.add_fact_from(f, source).map(Some).map_err(|e| e.to_string()),
            None => {
                *world = initial.clone();
                Ok(None)
            }
        }
    }
}

/// The robot's state beyond one conversation: where its knowledge is kept (a journal) and
/// shared (other sessions of the same robot), and who commands its motion. A dialogue without
/// one keeps everything to itself. Implementations live in `protocol`; the dialogue only calls
/// them.
pub trait Shared: Send {
    /// `learned` is about to be acknowledged: record it (e.g. append it to a journal, durably)
    /// and share it. An error means it was not recorded; the dialogue then reports the error
    /// and leaves its world as it was.
    fn learn(&mut self, learned: &Learned) -> Result<(), String>;
    /// Called at the start of every turn: the shared world (robot region included) if it
    /// changed since this dialogue last saw it.
    fn refresh(&mut self) -> Option<World>;
    /// This dialogue is about to move the robot. `Err(session)`: that session is commanding
    /// it; the command is refused, saying so.
    fn begin_motion(&mut self) -> Result<(), u64>;
    /// The motion begun with [`Shared::begin_motion`] ended with the robot in `location`.
    fn end_motion(&mut self, location: &str);
    /// "stop" said here while another session commands the robot's motion: stops that
    /// session's flight and waits until the robot is at rest. `Some((session, region))`: that
    /// session's flight was stopped and the robot is in `region`; `None`: no other session
    /// is moving the robot. The default: none is.
    fn stop_other(&mut self) -> Option<(u64, String)> {
        None
    }
    /// `:watch` (`true`) or `:unwatch` (`false`): whether this session is sent the flights of
    /// whichever other session commands the robot. `Err`: why not (the default: there are no
    /// other sessions).
    fn watch(&mut self, on: bool) -> Result<(), String> {
        let _ = on;
        Err(NOTHING_TO_WATCH.into())
    }
    /// Runs `work`, a long computation (the repair and synthesis of a command) that the turns
    /// of other sessions need not wait for: a daemon runs it on a thread of lower scheduling
    /// priority. The default runs it here.
    fn solving(&mut self, work: &mut (dyn FnMut() + Send)) {
        work();
    }
}

/// Why `:watch` cannot work in a dialogue that has no other sessions.
const NOTHING_TO_WATCH: &str = "there is nothing to watch: this is the robot's only session";

/// Appends `x` unless `v` already holds it.
/// The specification `:spec` shows: the one solved, or, for a command that was not done, the
/// command in the world as it was, built only when asked for (at 128 regions building one is
/// 10–18 ms, and freeing it costs the next turn as much again).
enum LastSpec {
    Built(Box<Spec>),
    Of(Box<(World, String, Task)>),
}

impl LastSpec {
    fn of(world: &World, location: &str, task: &Task) -> LastSpec {
        LastSpec::Of(Box::new((world.clone(), location.to_string(), task.clone())))
    }

    fn spec(&self) -> std::borrow::Cow<'_, Spec> {
        match self {
            LastSpec::Built(s) => std::borrow::Cow::Borrowed(s),
            LastSpec::Of(b) => std::borrow::Cow::Owned(repair::spec_for(&b.0, &b.1, &b.2)),
        }
    }
}

fn add_new<T: PartialEq>(v: &mut Vec<T>, x: T) {
    if !v.contains(&x) {
        v.push(x);
    }
}

struct Pending {
    task: Task,
    asking: Fact,
}

/// Longest utterance accepted, in bytes.
pub const MAX_LINE_BYTES: usize = 4096;

/// A conversation with the robot.
pub struct Dialogue {
    grammar: Grammar,
    initial: World,
    world: World,
    location: String,
    avoid: Vec<String>,
    /// Regions every command avoids until allowed again ("always avoid A").
    standing: Vec<String>,
    /// Conditional orders every command follows until forgotten ("whenever you are in A, go
    /// to B").
    responses: Vec<Response>,
    /// Facts the person could not tell ("i don't know"), until told or `:reset`.
    undecided: Vec<Atom>,
    pending: Option<Pending>,
    last_spec: Option<LastSpec>,
    last_strategy: Option<Strategy>,
    factory: Option<Box<dyn PlantFactory>>,
    plant: Option<Box<dyn Plant + Send>>,
    config: repair::Config,
    memory: repair::Memory,
    quit: bool,
    shared: Option<Box<dyn Shared>>,
    /// Set while the robot flies to bring it to rest ("stop"; see [`Dialogue::stop_flag`]).
    stop: Arc<AtomicBool>,
    /// Whether the last command's flight was stopped (for [`Dialogue::confirm_stop`]).
    stopped: bool,
    /// Set while a patrol flies on a plant (see [`Dialogue::patrol_flag`]).
    patrol_flight: Arc<AtomicBool>,
    /// A patrol on the world model goes on, until "stop" or the next command.
    patrolling: bool,
    /// The rest of a line whose command waits for an answer ("go to A, then patrol B and C"):
    /// run when that command is done or refused, dropped with it (a new command, "stop",
    /// `:reset`).
    queued: Vec<Symbol>,
    /// What a line not understood as typed would mean without some of its words, while the
    /// robot asks whether that was meant ([`language::guess`]): "yes" does it, anything else
    /// drops it.
    confirming: Option<Vec<Symbol>>,
}

/// Whether `line` tells the robot to stop ("stop", "halt!", "cancel", "stop now", …): one of
/// the stop phrases of the shipped grammar's lexicon (class `stop` of `grammar/lexicon.toml`,
/// see [`Grammar::is_stop`]), read once; no parse. The protocol calls it on raw lines while a
/// command runs.
pub fn is_stop(line: &str) -> bool {
    language::is_stop_builtin(line)
}

const HELP: &str = "say a fact (\"the kibo capsule is connected to the harmony capsule\"), a command (\"go to the columbus capsule\", \"visit A and then B\", \"patrol A and B\", \"avoid A\", \"stay in A\", \"if you are in A then go to B\", \"forget the conditions\"), answer yes, no or \"i don't know\", or ask \"where are you?\", \"where is the laptop?\", \"what is connected to harmony?\", \"what modules do you know?\". Commands: :help :world :spec :export structuredslugs :strategy dot :reset :watch :unwatch :quit";

impl Dialogue {
    /// A dialogue in `world`, robot in `start` (any name of a region, see
    /// [`language::region_id`]; default: the world's robot region or its first region),
    /// executing on the abstract world model.
    pub fn new(grammar: Grammar, world: World, start: Option<&str>) -> Result<Dialogue, String> {
        let location = match start {
            Some(s) => language::region_id(&grammar, &world, s).map_err(|e| format!("start region: {e}"))?,
            None => world
                .robot_region()
                .map(str::to_string)
                .or_else(|| world.regions().first().map(|r| r.id.clone()))
                .ok_or("the world has no regions")?,
        };
        let mut world = world;
        world
            .set_robot_region(&location)
            .map_err(|e| format!("start region: {e}"))?;
        Ok(Dialogue {
            grammar,
            initial: world.clone(),
            world,
            location,
            avoid: vec![],
            standing: vec![],
            responses: vec![],
            undecided: vec![],
            pending: None,
            last_spec: None,
            last_strategy: None,
            factory: None,
            plant: None,
            config: repair::Config::default(),
            memory: repair::Memory::default(),
            quit: false,
            shared: None,
            stop: Arc::default(),
            stopped: false,
            patrol_flight: Arc::default(),
            patrolling: false,
            queued: Vec::new(),
            confirming: None,
        })
    }

    /// Execute commands on plants made by `factory` (e.g. a simulator) instead of the world
    /// model.
    pub fn with_plants(mut self, factory: Box<dyn PlantFactory>) -> Dialogue {
        self.factory = Some(factory);
        self
    }

    /// Keep and share what the robot learns through `shared`, and take the world from it at
    /// the start of every turn.
    pub fn with_shared(mut self, shared: Box<dyn Shared>) -> Dialogue {
        self.shared = Some(shared);
        self
    }

    /// Use these repair settings.
    pub fn with_repair(mut self, config: repair::Config) -> Dialogue {
        self.config = config;
        self
    }

    /// The current world model.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Where the robot is.
    pub fn location(&self) -> &str {
        &self.location
    }

    /// The fact the robot's pending question asks about, if a question is pending.
    pub fn pending_question(&self) -> Option<&Fact> {
        self.pending.as_ref().map(|p| &p.asking)
    }

    /// Whether `:quit` was said.
    pub fn wants_quit(&self) -> bool {
        self.quit
    }

    /// Handles one raw input line (any bytes), sending replies to `emit`; the last of them,
    /// and only that one, has `end_of_turn` set.
    pub fn handle_bytes(&mut self, line: &[u8], emit: &mut dyn FnMut(Reply)) {
        self.refresh();
        Self::one_turn(emit, |emit| self.bytes(line, emit));
    }

    /// Handles one utterance or `:` command, sending replies to `emit`; the last of them, and
    /// only that one, has `end_of_turn` set. A line starting with `#` is a comment: its only
    /// reply is an empty `end`.
    pub fn handle(&mut self, line: &str, emit: &mut dyn FnMut(Reply)) {
        self.refresh();
        Self::one_turn(emit, |emit| self.utterance(line, emit));
    }

    /// The flag that stops the robot while it flies: set it (from another thread, while
    /// [`Dialogue::handle`] runs a command) and the plant brings the robot to rest within one
    /// control tick; the command's turn then ends with where the robot is. Whoever sets it
    /// clears it before the next command.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// Set while a patrol flies on a plant: a patrol goes on until stopped, so whoever reads
    /// input while [`Dialogue::handle`] runs should set the [`Dialogue::stop_flag`] when any
    /// line arrives (a new command, a question), and hand the line over when the patrol's turn
    /// has ended.
    pub fn patrol_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.patrol_flight)
    }

    /// The turn of a "stop" that arrived while a command ran: where the robot came to rest if
    /// it stopped a flight, else that nothing was moving.
    pub fn confirm_stop(&mut self, emit: &mut dyn FnMut(Reply)) {
        self.refresh();
        Self::one_turn(emit, |emit| self.answer_stop(emit));
    }

    /// "stop": where the robot came to rest if this session's flight was stopped or a patrol
    /// on the world model (which goes on between turns) ends; else
    /// [`Dialogue::stop_here_or_other`].
    fn answer_stop(&mut self, emit: &mut dyn FnMut(Reply)) {
        self.queued.clear();
        self.confirming = None;
        if std::mem::take(&mut self.stopped) | std::mem::take(&mut self.patrolling) {
            emit(Reply::new(Kind::Info, self.say(&Sentence::Stopped(&self.location))));
        } else {
            self.stop_here_or_other(emit);
        }
    }

    /// "stop" when this session's own command is not flying: stops another session's flight
    /// (any session may stop the robot) and says where the robot came to rest, or says that
    /// nothing is moving.
    fn stop_here_or_other(&mut self, emit: &mut dyn FnMut(Reply)) {
        if let Some((session, at)) = self.shared.as_mut().and_then(|s| s.stop_other()) {
            if !at.is_empty() {
                self.location = at;
                let _ = self.world.set_robot_region(&self.location);
            }
            let s = Sentence::StoppedOther {
                session,
                region: &self.location,
            };
            return emit(Reply::new(Kind::Info, self.say(&s)));
        }
        emit(Reply::new(Kind::Info, self.say(&Sentence::NotMoving(&self.location))));
    }

    /// Takes the shared world, if another session (or a replayed journal) changed it.
    fn refresh(&mut self) {
        if let Some(world) = self.shared.as_mut().and_then(|s| s.refresh()) {
            if let Some(r) = world.robot_region() {
                self.location = r.to_string();
            }
            self.world = world;
        }
    }

    /// Records `learned` (through the shared state, if any) and applies it to the world; on an
    /// error the world is unchanged. `Ok(false)`: the person's fact contradicts what the robot
    /// saw in flight, which it keeps ([`Update::Kept`]); nothing was recorded.
    fn learn(&mut self, learned: Learned) -> Result<bool, String> {
        let mut world = self.world.clone();
        if learned.apply(&self.initial, &mut world)? == Some(Update::Kept) {
            return Ok(false);
        }
        if let Some(s) = self.shared.as_mut() {
            s.learn(&learned)?;
        }
        self.world = world;
        Ok(true)
    }

    /// Where the robot is now: the world model's region and the shared state's.
    fn set_location(&mut self, location: String, moving: bool) {
        self.location = location;
        let _ = self.world.set_robot_region(&self.location);
        if moving && let Some(s) = self.shared.as_mut() {
            s.end_motion(&self.location);
        }
    }

    /// Runs `turn`, passing its replies on, and makes sure that exactly the last reply ends the
    /// turn: a turn without a reply that ends it gets an `end` reply.
    fn one_turn(emit: &mut dyn FnMut(Reply), turn: impl FnOnce(&mut dyn FnMut(Reply))) {
        let mut ended = false;
        turn(&mut |mut r: Reply| {
            debug_assert!(!ended, "a reply after the end of the turn: {r:?}");
            ended = r.end_of_turn;
            // No reply carries a control character but newlines, whatever it quotes of the
            // input (a tab inside an unknown name, fuzzing's `session` target found).
            if r.text.chars().any(|c| c.is_control() && c != '\n') {
                r.text = r
                    .text
                    .split('\n')
                    .map(crate::spec::printable)
                    .collect::<Vec<_>>()
                    .join("\n");
            }
            emit(r)
        });
        if !ended {
            emit(Reply::new(Kind::End, ""));
        }
    }

    fn bytes(&mut self, line: &[u8], emit: &mut dyn FnMut(Reply)) {
        if line.len() > MAX_LINE_BYTES {
            emit(Reply::new(
                Kind::Error,
                format!("line too long ({} bytes; at most {MAX_LINE_BYTES})", line.len()),
            ));
            return;
        }
        match std::str::from_utf8(line) {
            Ok(s) => self.utterance(s, emit),
            Err(e) => emit(Reply::new(
                Kind::Error,
                format!("input is not valid UTF-8 (byte {})", e.valid_up_to() + 1),
            )),
        }
    }

    fn utterance(&mut self, line: &str, emit: &mut dyn FnMut(Reply)) {
        self.stopped = false;
        let line = line.trim();
        if line.is_empty() {
            emit(Reply::new(Kind::Error, "empty line: say something, or :help"));
            return;
        }
        if line.starts_with('#') {
            return;
        }
        if line.len() > MAX_LINE_BYTES {
            emit(Reply::new(
                Kind::Error,
                format!("line too long ({} bytes; at most {MAX_LINE_BYTES})", line.len()),
            ));
            return;
        }
        if let Some(cmd) = line.strip_prefix(':') {
            self.colon(cmd.trim(), emit);
            return;
        }
        // "stop" between commands: a patrol on the world model ends; else this session moves
        // nothing, and another session may.
        if self.grammar.is_stop(line) {
            return self.answer_stop(emit);
        }
        let confirming = self.confirming.take();
        // A reply to the robot's own question may start with its answer (not to a "did you
        // mean", which a bare yes or no answers).
        let answering = self.pending.is_some() && confirming.is_none();
        match language::read(&self.grammar, &self.world, line, answering) {
            Reading::Understood(syms) => match (confirming, syms.as_slice()) {
                (Some(meant), [Symbol::Answer(true)]) => self.symbols(meant, emit),
                (Some(_), [Symbol::Answer(false) | Symbol::Unsure]) => {
                    emit(Reply::new(Kind::Info, self.say(&Sentence::SayAgain)));
                }
                // The facts first, then the answer, which pursues the command once.
                (None, _) if let Some(answer) = self.answer_before_facts(line, &syms) => {
                    let facts = syms.into_iter().flat_map(|s| match s {
                        Symbol::Declare(f) => vec![f],
                        Symbol::DeclareAll(fs) => fs,
                        _ => Vec::new(),
                    });
                    if self.acknowledge(facts.collect(), &mut |r: Reply| emit(r.then_more())) {
                        self.symbol(answer, emit);
                    }
                }
                _ => self.symbols(syms, emit),
            },
            // An answer first, with more after it: the answer, and what is understood of the
            // rest; the person hears what was not used.
            Reading::Answered(a) => {
                if !a.unused.is_empty() {
                    let answer = match a.symbols.first() {
                        Some(Symbol::Answer(yes)) => Some(*yes),
                        _ => None,
                    };
                    let took = self.say(&Sentence::TookAnswer {
                        answer,
                        unused: &a.unused,
                    });
                    emit(Reply::new(Kind::Info, took).then_more());
                }
                self.symbols(a.symbols, emit)
            }
            // Understood without asides: act on it, and say what was left out.
            Reading::Guessed(g) if g.kind() == GuessKind::Aside => {
                let left = self.say(&Sentence::LeftOut { unused: &g.unused });
                emit(Reply::new(Kind::Info, left).then_more());
                self.symbols(g.symbols, emit)
            }
            // Questions understood without a few of its words: a question changes nothing, so
            // the robot answers, saying first what it took the line as.
            Reading::Guessed(g) if g.kind() == GuessKind::Question => {
                let questions: Vec<String> = g
                    .symbols
                    .iter()
                    .map(|s| language::generate(&self.grammar, &self.world, s).unwrap_or_else(|_| g.reading.clone()))
                    .collect();
                let took = self.say(&Sentence::TookQuestion { questions: &questions });
                emit(Reply::new(Kind::Info, took).then_more());
                self.symbols(g.symbols, emit)
            }
            // An order to go somewhere understood without a few of its words, with nothing in
            // the line that could turn it around: the robot goes, saying first which order it
            // took the line as, and that "stop" takes it back.
            Reading::Guessed(g) if g.kind() == GuessKind::Order => {
                let order = g
                    .symbols
                    .first()
                    .and_then(|s| language::generate(&self.grammar, &self.world, s).ok())
                    .unwrap_or_else(|| g.reading.clone());
                // How to take it back: "stop", but for a condition and what keeps a region out
                // or lets it in.
                let took = match g.symbols.first() {
                    Some(Symbol::Command(Command::Whenever { .. })) => {
                        self.say(&Sentence::TookCondition { order: &order })
                    }
                    Some(Symbol::Command(c @ (Command::Avoid(_) | Command::AvoidAlways(_) | Command::Allow(_)))) => {
                        let undo = self
                            .undoing(c)
                            .and_then(|u| language::generate(&self.grammar, &self.world, &Symbol::Command(u)).ok());
                        self.say(&Sentence::TookRestriction {
                            order: &order,
                            undo: undo.as_deref(),
                        })
                    }
                    _ => self.say(&Sentence::TookOrder { order: &order }),
                };
                emit(Reply::new(Kind::Info, took).then_more());
                self.symbols(g.symbols, emit)
            }
            // Understood without a few of its words: ask whether that was meant.
            Reading::Guessed(g) => {
                let q = self.say(&Sentence::DidYouMean {
                    unused: &g.unused,
                    reading: &g.reading,
                });
                self.confirming = Some(g.symbols);
                emit(Reply::new(Kind::Question, q));
            }
            Reading::Refused(e) => emit(Reply::new(Kind::Error, e.to_string())),
        }
    }

    /// The order that takes back `restriction`, an avoid or a permission, if it were done now:
    /// an avoid is lifted; a permission keeps the region out again as it was (for good, or
    /// for the next command), and none where it was not kept out.
    fn undoing(&self, restriction: &Command) -> Option<Command> {
        match restriction {
            Command::Avoid(r) | Command::AvoidAlways(r) => Some(Command::Allow(r.clone())),
            Command::Allow(r) if self.standing.contains(r) => Some(Command::AvoidAlways(r.clone())),
            Command::Allow(r) if self.avoid.contains(r) => Some(Command::Avoid(r.clone())),
            _ => None,
        }
    }

    /// "nope kibo only hooks up to node 2" while the robot asks about kibo and destiny: the
    /// statements are about other facts than the one asked, so the answer the line starts
    /// with ([`language::leading_answer`]) answers the question. Where a statement is about
    /// the fact asked ("yes, kibo is connected to harmony"), it answers it itself.
    fn answer_before_facts(&self, line: &str, syms: &[Symbol]) -> Option<Symbol> {
        let asked = &self.pending.as_ref()?.asking.atom;
        let other = |f: &Fact| f.atom != *asked;
        let all_other = syms.iter().all(|s| match s {
            Symbol::Declare(f) => other(f),
            Symbol::DeclareAll(fs) => fs.iter().all(other),
            _ => false,
        });
        if syms.is_empty() || !all_other {
            return None;
        }
        language::leading_answer(&self.grammar, &self.world, line)
    }

    /// Several sentences: one turn, each sentence's replies in order. Where a command waits for
    /// an answer, the commands after it wait too ([`Dialogue::queued`]): each would drop its
    /// question. Facts and questions after it are answered at once.
    fn symbols(&mut self, syms: Vec<Symbol>, emit: &mut dyn FnMut(Reply)) {
        let mut rest = syms.into_iter().peekable();
        while let Some(sym) = rest.next() {
            if rest.peek().is_none() {
                return self.symbol(sym, emit);
            }
            self.symbol(sym, &mut |r: Reply| emit(r.then_more()));
            if self.pending.is_some() && matches!(rest.peek(), Some(Symbol::Command(_))) {
                self.queued = rest.collect();
                return;
            }
        }
    }

    /// Runs what waited for the command just done or refused ([`Dialogue::queued`]).
    fn run_queued(&mut self, emit: &mut dyn FnMut(Reply)) {
        let queued = std::mem::take(&mut self.queued);
        // A stopped flight takes the rest of its line with it; a patrol on the world model
        // goes on until stopped, and the next command would end it.
        if !queued.is_empty() && !self.stopped && !self.patrolling {
            self.symbols(queued, emit);
        }
    }

    fn colon(&mut self, cmd: &str, emit: &mut dyn FnMut(Reply)) {
        let words: Vec<&str> = cmd.split_whitespace().collect();
        match words.as_slice() {
            ["help"] => emit(Reply::new(Kind::Info, HELP)),
            ["quit"] | ["exit"] => {
                self.quit = true;
                emit(Reply::new(Kind::Info, "bye"));
            }
            ["world"] => emit(Reply::new(Kind::Info, self.describe_world())),
            [w @ ("watch" | "unwatch")] => {
                let on = *w == "watch";
                let r = match self.shared.as_mut() {
                    Some(s) => s.watch(on),
                    None => Err(NOTHING_TO_WATCH.to_string()),
                };
                match r {
                    Ok(()) => emit(Reply::new(Kind::Info, self.say(&Sentence::Watching(on)))),
                    Err(e) => emit(Reply::new(Kind::Error, e)),
                }
            }
            ["spec"] => match &self.last_spec {
                Some(s) => emit(Reply::new(Kind::Info, spec::slugsin::write(&s.spec()))),
                None => emit(Reply::new(Kind::Error, "no specification yet: give a command first")),
            },
            ["export", "structuredslugs"] => match &self.last_spec {
                Some(s) => emit(Reply::new(Kind::Info, spec::structured::write(&s.spec()))),
                None => emit(Reply::new(Kind::Error, "no specification yet: give a command first")),
            },
            ["strategy", "dot"] => match &self.last_strategy {
                Some(s) => emit(Reply::new(Kind::Info, s.to_dot())),
                None => emit(Reply::new(
                    Kind::Error,
                    "no controller yet: give a command that can be done first",
                )),
            },
            ["reset"] => {
                if let Err(e) = self.learn(Learned::Reset) {
                    return emit(Reply::new(Kind::Error, format!("cannot reset: {e}")));
                }
                self.location = self.world.robot_region().unwrap_or_default().to_string();
                self.avoid.clear();
                self.undecided.clear();
                self.standing.clear();
                self.responses.clear();
                self.patrolling = false;
                self.pending = None;
                self.queued.clear();
                self.confirming = None;
                self.last_spec = None;
                self.last_strategy = None;
                self.plant = None;
                self.memory.clear();
                emit(Reply::new(Kind::Info, "reset: the world is as it was at the start"));
            }
            _ => emit(Reply::new(
                Kind::Error,
                format!("unknown command :{} (try :help)", crate::spec::excerpt(cmd)),
            )),
        }
    }

    /// `:world`: the header, the regions, one line per known fact (what the robot saw in
    /// flight last, each as [`Sentence::SeenInFlight`]), the standing orders.
    fn describe_world(&self) -> String {
        let mut lines = vec![format!(
            "world {}: robot in the {}",
            self.world.name(),
            self.region_name(&self.location)
        )];
        lines.push(format!(
            "regions: {}",
            self.world
                .regions()
                .iter()
                .map(|r| r.id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        // The world file's and the person's facts, then what the robot saw in flight, each
        // on a line of its own (the `seen_in_flight` template); a fact that cannot be said is
        // left out.
        let mut seen = Vec::new();
        for f in self.world.known_facts() {
            if let Ok(s) = language::generate_statement(&self.grammar, &self.world, &f) {
                match self.world.source(&f.atom) {
                    Some(Source::Observed) => seen.push(self.say(&Sentence::SeenInFlight(&f))),
                    _ => lines.push(s),
                }
            }
        }
        lines.extend(seen);
        // Where flights that end in a region come to rest, where the world file says.
        for r in self.world.regions() {
            if let Some(goal) = goal_line(r) {
                lines.push(format!("goal in the {}: {goal}", r.name));
            }
        }
        if !self.standing.is_empty() {
            lines.push(format!("always avoiding: {}", self.standing.join(", ")));
        }
        if !self.responses.is_empty() {
            let orders: Vec<(String, String)> = self
                .responses
                .iter()
                .map(|r| (r.trigger.clone(), r.target.clone()))
                .collect();
            lines.push(self.say(&Sentence::Conditions(&orders)));
        }
        lines.join("\n")
    }

    /// The way known from `from` to `target`, said.
    fn say_route(&self, from: &str, target: &str) -> String {
        let route = self.known_way(from, target);
        self.say(&Sentence::Route {
            from,
            target,
            route: route.as_deref(),
        })
    }

    /// The shortest way from `start` (where the robot is, or a region asked about) to `target`
    /// over connections known to exist (regions in order, both ends included), if there is one.
    fn known_way(&self, start: &str, target: &str) -> Option<Vec<String>> {
        let links: Vec<(String, String)> = self
            .world
            .known_facts()
            .into_iter()
            .filter(|f| f.holds)
            .filter_map(|f| match f.atom {
                Atom::Connected(a, b) => Some((a, b)),
                Atom::ObjectIn(..) => None,
            })
            .collect();
        let mut came_from: std::collections::HashMap<String, String> = std::collections::HashMap::new();
        let mut queue = std::collections::VecDeque::from([start.to_string()]);
        came_from.insert(start.to_string(), String::new());
        while let Some(r) = queue.pop_front() {
            if r == target {
                let mut way = vec![r];
                while let Some(prev) = came_from.get(way.last()?).filter(|p| !p.is_empty()) {
                    way.push(prev.clone());
                }
                way.reverse();
                return Some(way);
            }
            // Neighbours in the world's region order, so the answer is deterministic.
            for next in self.world.regions().iter().map(|x| &x.id) {
                let linked = links.iter().any(|(a, b)| a == &r && b == next || b == &r && a == next);
                if linked && !came_from.contains_key(next) {
                    came_from.insert(next.clone(), r.clone());
                    queue.push_back(next.clone());
                }
            }
        }
        None
    }

    fn region_name(&self, id: &str) -> String {
        self.world.region_name(id).unwrap_or(id).to_string()
    }

    /// Records the facts one by one, acknowledging each (a fact that cannot be recorded is an
    /// error and ends the turn; one that contradicts what the robot saw in flight is not
    /// recorded, and the robot says it keeps what it saw), then pursues a pending command
    /// again.
    fn declare(&mut self, facts: Vec<Fact>, emit: &mut dyn FnMut(Reply)) {
        if !self.acknowledge(facts, emit) {
            return;
        }
        if let Some(mut p) = self.pending.take() {
            p.task.undecided = self.undecided.clone();
            self.pursue(p.task, emit);
        }
    }

    /// Learns each fact and says so (or that a flight showed otherwise); false after an error.
    fn acknowledge(&mut self, facts: Vec<Fact>, emit: &mut dyn FnMut(Reply)) -> bool {
        let n = facts.len();
        for (k, fact) in facts.into_iter().enumerate() {
            let ack = match self.learn(Learned::Fact(fact.clone())) {
                Err(e) => {
                    emit(Reply::new(Kind::Error, e));
                    return false;
                }
                Ok(true) => Reply::new(Kind::Ack, self.say(&Sentence::Acknowledged(&fact))),
                Ok(false) => self.kept_observation(&fact),
            };
            // With more facts, or a question pending (the command is pursued again in this
            // turn), the turn goes on.
            emit(if k + 1 < n || self.pending.is_some() {
                ack.then_more()
            } else {
                ack
            });
            self.undecided.retain(|a| *a != fact.atom);
        }
        true
    }

    /// The `info` reply for a fact the person gave (stated, or a yes/no answer) that was not
    /// recorded because it contradicts what the robot saw in flight: it keeps what it saw.
    fn kept_observation(&self, given: &Fact) -> Reply {
        let seen = Fact {
            holds: !given.holds,
            ..given.clone()
        };
        Reply::new(Kind::Info, self.say(&Sentence::KeptObservation(&seen)))
    }

    fn symbol(&mut self, sym: Symbol, emit: &mut dyn FnMut(Reply)) {
        match sym {
            Symbol::Declare(fact) => self.declare(vec![fact], emit),
            Symbol::DeclareAll(facts) => self.declare(facts, emit),
            Symbol::Unsure => match self.pending.take() {
                None => emit(Reply::new(Kind::Error, self.say(&Sentence::NoQuestion))),
                Some(mut p) => {
                    emit(Reply::new(Kind::Ack, self.say(&Sentence::Unsure)).then_more());
                    add_new(&mut self.undecided, p.asking.atom.clone());
                    p.task.undecided = self.undecided.clone();
                    self.pursue(p.task, emit);
                }
            },
            Symbol::Answer(yes) => match self.pending.take() {
                None => emit(Reply::new(Kind::Error, self.say(&Sentence::NoQuestion))),
                Some(p) => {
                    let fact = Fact {
                        atom: p.asking.atom.clone(),
                        holds: yes == p.asking.holds,
                    };
                    match self.learn(Learned::Fact(fact.clone())) {
                        Err(e) => {
                            // The question is still open.
                            self.pending = Some(p);
                            return emit(Reply::new(Kind::Error, e));
                        }
                        Ok(true) => {}
                        // The answer contradicts what the robot saw in flight (another
                        // session's flight, since the question was asked): it keeps what it
                        // saw, says so, and goes on with the command as for a stated fact.
                        Ok(false) => emit(self.kept_observation(&fact).then_more()),
                    }
                    self.pursue(p.task, emit);
                }
            },
            Symbol::Query(q) => {
                let facts = || self.world.known_facts().into_iter().filter(|f| f.holds).map(|f| f.atom);
                let text = match &q {
                    QueryKind::WhereIs(o) => {
                        let at = facts().find_map(|a| match a {
                            Atom::ObjectIn(x, r) if x == *o => Some(r),
                            _ => None,
                        });
                        self.say(&Sentence::ObjectAt {
                            object: o,
                            region: at.as_deref(),
                        })
                    }
                    QueryKind::ConnectedTo(r) => {
                        let others: Vec<String> = facts()
                            .filter_map(|a| match a {
                                Atom::Connected(x, y) if x == *r => Some(y),
                                Atom::Connected(x, y) if y == *r => Some(x),
                                _ => None,
                            })
                            .collect();
                        self.say(&Sentence::Connections {
                            region: r,
                            others: &others,
                        })
                    }
                    QueryKind::Regions => {
                        let ids: Vec<String> = self.world.regions().iter().map(|r| r.id.clone()).collect();
                        self.say(&Sentence::Regions(&ids))
                    }
                    QueryKind::WhereAreYou => language::describe_location(&self.grammar, &self.world),
                    QueryKind::RouteTo(r) => self.say_route(&self.location, r),
                    QueryKind::RouteFrom(from, r) => self.say_route(from, r),
                    QueryKind::ObjectsIn(r) => {
                        let objects: Vec<String> = facts()
                            .filter_map(|a| match a {
                                Atom::ObjectIn(o, x) if x == *r => Some(o),
                                _ => None,
                            })
                            .collect();
                        self.say(&Sentence::ObjectsIn {
                            region: r,
                            objects: &objects,
                        })
                    }
                    QueryKind::AreYouIn(r) => self.say(&Sentence::AmIn {
                        asked: r,
                        location: self.world.robot_region(),
                    }),
                    QueryKind::Help => HELP.to_string(),
                    QueryKind::World => self.describe_world(),
                    QueryKind::Doing => match &self.pending {
                        Some(p) => self.say(&Sentence::Waiting(&p.asking.atom)),
                        None if self.patrolling => self.say(&Sentence::Patrolling(&self.location)),
                        None => self.say(&Sentence::Idle(&self.location)),
                    },
                    QueryKind::About(x) => {
                        let id = match x {
                            Target::Region(id) | Target::Object(id) => id.as_str(),
                        };
                        let about: Vec<Fact> = self
                            .world
                            .known_facts()
                            .into_iter()
                            .filter(|f| match &f.atom {
                                Atom::Connected(a, b) | Atom::ObjectIn(a, b) => a == id || b == id,
                            })
                            .collect();
                        self.say(&Sentence::About {
                            target: x,
                            facts: &about,
                        })
                    }
                };
                emit(Reply::new(Kind::Answer, text));
            }
            Symbol::Ask(atom) => {
                let text = match self.world.knowledge(&atom) {
                    Ok(Knowledge::True) => "yes".to_string(),
                    Ok(Knowledge::False) => "no".to_string(),
                    _ => "i do not know".to_string(),
                };
                emit(Reply::new(Kind::Answer, text));
            }
            Symbol::Command(Command::Avoid(r)) => {
                add_new(&mut self.avoid, r.clone());
                emit(Reply::new(Kind::Ack, self.say(&Sentence::WillAvoid(&r))));
            }
            Symbol::Command(Command::AvoidAlways(r)) => {
                // A conditional order that sends the robot there contradicts it.
                if let Some(c) = self.responses.iter().find(|c| c.target == r) {
                    let s = Sentence::AvoidConditional {
                        region: &r,
                        trigger: &c.trigger,
                    };
                    return emit(Reply::new(Kind::Refusal, self.say(&s)));
                }
                add_new(&mut self.standing, r.clone());
                emit(Reply::new(Kind::Ack, self.say(&Sentence::WillAlwaysAvoid(&r))));
            }
            Symbol::Command(Command::Whenever { trigger, target }) => {
                // It contradicts a standing order to avoid its target.
                if self.standing.contains(&target) {
                    let s = Sentence::ConditionAvoided {
                        trigger: &trigger,
                        target: &target,
                    };
                    return emit(Reply::new(Kind::Refusal, self.say(&s)));
                }
                let s = Sentence::WillRespond {
                    trigger: &trigger,
                    target: &target,
                };
                let ack = Reply::new(Kind::Ack, self.say(&s));
                add_new(&mut self.responses, Response { trigger, target });
                emit(ack);
            }
            Symbol::Command(Command::Forget(about)) => {
                let before = self.responses.len();
                match &about {
                    None => self.responses.clear(),
                    Some(r) => self.responses.retain(|c| c.trigger != *r && c.target != *r),
                }
                let n = before - self.responses.len();
                emit(Reply::new(Kind::Ack, self.say(&Sentence::Forgotten(n))));
            }
            Symbol::Social(s) => emit(Reply::new(Kind::Info, self.say(&Sentence::Social(s)))),
            Symbol::Command(Command::Allow(r)) => {
                let was = self.standing.contains(&r) || self.avoid.contains(&r);
                self.standing.retain(|x| *x != r);
                self.avoid.retain(|x| *x != r);
                emit(Reply::new(Kind::Ack, self.say(&Sentence::Allowed(&r, was))));
            }
            Symbol::Command(command) => {
                // A new command ends a patrol.
                self.patrolling = false;
                if let Some(p) = self.pending.take() {
                    // The rest of the line it was said in goes with it.
                    self.queued.clear();
                    emit(Reply::new(Kind::Info, self.say(&Sentence::DroppingQuestion)).then_more());
                    // The dropped command never ran: what the person said to avoid for it
                    // holds for the one that replaces it.
                    for r in p.task.avoid {
                        add_new(&mut self.avoid, r);
                    }
                }
                // The one-shot avoids of this command, and the standing ones.
                let mut avoid = std::mem::take(&mut self.avoid);
                for r in &self.standing {
                    add_new(&mut avoid, r.clone());
                }
                let task = Task {
                    command,
                    avoid,
                    undecided: self.undecided.clone(),
                    respond: self.responses.clone(),
                };
                if self
                    .world
                    .known_facts()
                    .iter()
                    .all(|f| !matches!(f.atom, Atom::Connected(..)))
                {
                    emit(Reply::new(Kind::Info, self.say(&Sentence::NoConnectionsKnown)).then_more());
                }
                self.pursue(task, emit);
            }
        }
    }

    /// Diagnoses `task`: executes its controller, asks about the next hypothesis, or says why
    /// not.
    fn pursue(&mut self, mut task: Task, emit: &mut dyn FnMut(Reply)) {
        // The conditional orders in force now (one may have been given while a question was
        // pending).
        task.respond.clone_from(&self.responses);
        let mut diagnosis = None;
        let (world, location, config, memory) = (&self.world, &self.location, &self.config, &mut self.memory);
        let mut work = || diagnosis = Some(repair::diagnose(world, location, &task, config, memory));
        match self.shared.as_mut() {
            Some(s) => s.solving(&mut work),
            None => work(),
        }
        let Some(diagnosis) = diagnosis else {
            return emit(Reply::new(Kind::Error, "the repair of this command did not run"));
        };
        match diagnosis {
            Diagnosis::Realizable(solution) => {
                let repair::Solution { spec, solved } = *solution;
                let patrol = matches!(task.command, Command::Patrol(_));
                // What waited for this command follows in the same turn.
                let queued = !self.queued.is_empty();
                let flown = self.execute(spec, &solved, patrol, &mut |r: Reply| {
                    emit(if queued { r.then_more() } else { r })
                });
                let Some((from, to)) = flown else {
                    return self.run_queued(emit);
                };
                // The flight showed that no hatch joins the two regions: that outranks what
                // the person said. Record it as seen, say so, and go on with the command from
                // where the robot is (a new plan, or questions). Each round learns one more
                // false connection, so this ends.
                let fact = Fact {
                    atom: Atom::connected(from.clone(), to.clone()),
                    holds: false,
                };
                if let Err(e) = self.learn(Learned::Observed(fact)) {
                    return emit(Reply::new(Kind::Error, e));
                }
                emit(Reply::new(Kind::Info, self.say(&Sentence::NoPassage { from: &from, to: &to })).then_more());
                self.pursue(task, emit);
            }
            Diagnosis::Hopeless(why) => {
                // `:spec` shows the command's spec in the world as it is.
                self.last_spec = Some(LastSpec::of(&self.world, &self.location, &task));
                let refusal = Reply::new(Kind::Refusal, self.explain(&why));
                if self.queued.is_empty() {
                    return emit(refusal);
                }
                emit(refusal.then_more());
                self.run_queued(emit);
            }
            Diagnosis::Ask(facts) => {
                self.last_spec = Some(LastSpec::of(&self.world, &self.location, &task));
                let Some(first) = facts.into_iter().next() else {
                    return emit(Reply::new(Kind::Error, "repair found an empty set of facts"));
                };
                let q = language::generate_question(&self.grammar, &self.world, &first.atom);
                self.pending = Some(Pending { task, asking: first });
                emit(Reply::new(Kind::Question, q));
            }
        }
    }

    fn say(&self, sentence: &Sentence) -> String {
        language::say(&self.grammar, &self.world, sentence)
    }

    /// The sentence for a reason repair gave.
    fn explain(&self, why: &Reason) -> String {
        let from = self.location.as_str();
        self.say(&match why {
            Reason::ObjectNowhere { object } => Sentence::ObjectNowhere { object },
            Reason::Unreachable { target } => Sentence::Unreachable { target, from },
            Reason::TargetAvoided { target } => Sentence::TargetAvoided { target },
            Reason::AvoidedOnEveryRoute { target, avoided } => Sentence::AvoidedOnEveryRoute { target, from, avoided },
            Reason::NeedsUndecided { facts } => Sentence::NeedsUndecided { from, facts },
            Reason::TooManyFacts { max } => Sentence::TooManyFacts { from, max: *max },
            Reason::TooManyPossibilities { .. } => Sentence::TooManyPossibilities { from },
            Reason::Budget(e) => Sentence::OutOfBudget {
                from,
                nodes: *e == gr1::Exceeded::Nodes,
            },
            Reason::EndsInTrigger { region, then } => Sentence::EndsInCondition { region, then },
            Reason::ConditionAvoided { trigger, target } => Sentence::ConditionAvoided { trigger, target },
        })
    }

    /// Extracts the controller of the realizable `spec`, announces the route it takes on the
    /// world model, and runs it on the plant, emitting its events. A `patrol` flies lap after
    /// lap on a plant until stopped ([`executor::patrol`]); on the world model alone, where
    /// moves take no time, it flies one lap and stays on patrol.
    /// Returns the move the plant found impossible (no hatch joins the two regions), if that
    /// is why the run stopped, for [`Dialogue::pursue`] to learn from.
    fn execute(
        &mut self,
        spec: Spec,
        solved: &gr1::Solved,
        patrol: bool,
        emit: &mut dyn FnMut(Reply),
    ) -> Option<(String, String)> {
        let strategy = match solved.strategy() {
            Ok(st) => st,
            Err(e) => {
                emit(Reply::new(
                    Kind::Error,
                    format!("strategy extraction ran out of budget ({e:?})"),
                ));
                return None;
            }
        };
        let goals = spec.sys_liveness.clone();
        self.last_spec = Some(LastSpec::Built(Box::new(spec)));
        // The plan: the run on the world model.
        let mut planned = Vec::new();
        let mut abstract_plant = AbstractPlant::new(&self.location, self.world.kripke());
        if let Err(e) = executor::run(&strategy, &mut abstract_plant, &goals, &mut |ev| {
            planned.push(ev.clone())
        }) {
            emit(Reply::new(
                Kind::Error,
                format!("the controller does not reach the goal: {e}"),
            ));
            return None;
        }
        let mut route: Vec<&str> = Vec::new();
        for r in planned
            .iter()
            .filter_map(|ev| ev.inputs.first())
            .map(|i| i.trim_start_matches("in_"))
        {
            if route.last() != Some(&r) {
                route.push(r);
            }
        }
        let route: Vec<String> = route.into_iter().map(str::to_string).collect();
        // One session commands the robot's motion at a time.
        if let Some(Err(session)) = self.shared.as_mut().map(|s| s.begin_motion()) {
            self.last_strategy = Some(strategy);
            emit(Reply::new(Kind::Refusal, self.say(&Sentence::Busy { session })));
            return None;
        }
        emit(Reply::new(Kind::Plan, self.say(&Sentence::Plan(&route))));
        let event = |ev: &executor::Event| Reply {
            kind: Kind::Event,
            text: ev.to_string(),
            inputs: ev.inputs.clone(),
            outputs: ev.outputs.clone(),
            end_of_turn: false,
        };
        // Without a simulator the world model is the plant: the planned run is the run.
        let Some(factory) = &mut self.factory else {
            planned.iter().for_each(|ev| emit(event(ev)));
            self.last_strategy = Some(strategy);
            // A patrol that moves goes on; one that holds where the robot is ends.
            if patrol && route.len() > 1 {
                self.set_location(abstract_plant.location(), true);
                let lap = Sentence::Lap {
                    lap: 1,
                    region: &self.location,
                };
                emit(Reply::new(Kind::Info, self.say(&lap)).then_more());
                emit(Reply::new(Kind::Info, self.say(&Sentence::Patrolling(&self.location))));
                self.patrolling = true;
            } else {
                self.arrived(abstract_plant.location(), emit);
            }
            return None;
        };
        let mut plant: Box<dyn Plant + Send> = match self.plant.take() {
            Some(p) => p,
            None => match factory.make(&self.location, &self.world) {
                Ok(p) => p,
                Err(e) => {
                    self.last_strategy = Some(strategy);
                    let here = self.location.clone();
                    self.set_location(here, true);
                    emit(Reply::new(Kind::Failure, e.to_string()));
                    return None;
                }
            },
        };
        plant.watch_stop(Arc::clone(&self.stop));
        // A command's run is a patrol whose first lap ends it.
        let mut laps = 0;
        self.patrol_flight.store(patrol, Ordering::Relaxed);
        let result = {
            let (grammar, world) = (&self.grammar, &self.world);
            // Events and laps go out through the one `emit`, in the order they happen.
            let out = std::cell::RefCell::new(&mut *emit);
            let mut on_lap = |lap: usize, region: &str| {
                laps = lap;
                if patrol {
                    let lap = language::say(grammar, world, &Sentence::Lap { lap, region });
                    (out.borrow_mut())(Reply::new(Kind::Info, lap).then_more());
                }
                patrol
            };
            let mut on_event = |ev: &executor::Event| (out.borrow_mut())(event(ev));
            executor::patrol(&strategy, plant.as_mut(), &goals, &mut on_event, &mut on_lap)
        };
        self.patrol_flight.store(false, Ordering::Relaxed);
        if let Err(e) = factory.after_run(plant.as_ref()) {
            emit(Reply::new(Kind::Failure, e.to_string()).then_more());
        }
        self.last_strategy = Some(strategy);
        match result {
            Ok(flown) if flown >= executor::MAX_LAPS => {
                self.set_location(plant.location(), true);
                let ended = Sentence::PatrolEnded {
                    laps: flown,
                    region: &self.location,
                };
                emit(Reply::new(Kind::Done, self.say(&ended)));
                self.plant = Some(plant);
                None
            }
            Ok(_) => {
                self.arrived(plant.location(), emit);
                self.plant = Some(plant);
                None
            }
            Err(executor::RunError::Exec(ExecError::Stopped)) => {
                self.stopped = true;
                self.set_location(plant.location(), true);
                let s = if patrol {
                    Sentence::PatrolStopped {
                        laps,
                        region: &self.location,
                    }
                } else {
                    Sentence::Stopped(&self.location)
                };
                emit(Reply::new(Kind::Info, self.say(&s)));
                self.plant = Some(plant);
                None
            }
            Err(e) => {
                self.set_location(plant.location(), true);
                // A failed plant (e.g. a dead simulator bridge) is dropped; the next command
                // starts a fresh one.
                let failure = Reply::new(Kind::Failure, format!("stopped: {e}"));
                if let executor::RunError::Exec(ExecError::NoPassage { from, to }) = e {
                    self.plant = Some(plant);
                    emit(failure.then_more());
                    Some((from, to))
                } else {
                    emit(failure);
                    None
                }
            }
        }
    }

    /// The run ended with the goal holding and the robot in `location`.
    fn arrived(&mut self, location: String, emit: &mut dyn FnMut(Reply)) {
        self.set_location(location, true);
        emit(Reply::new(Kind::Done, self.say(&Sentence::Done(&self.location))));
    }
}

/// A region's goal as `:world` says it: where a flight that ends there comes to rest and how it
/// faces, where the world file gives them (`at (x, y, z) m`, `facing [x, y, z, w]` body to
/// ISS, with the turn from the ISS axes); `None` where it gives neither.
fn goal_line(r: &crate::world::Region) -> Option<String> {
    let num = |x: f64| {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".to_string() } else { s.to_string() }
    };
    let mut parts = Vec::new();
    if let Some([x, y, z]) = r.goal_iss {
        parts.push(format!("at ({}, {}, {}) m", num(x), num(y), num(z)));
    }
    if let Some([x, y, z, w]) = r.goal_attitude {
        // The turn from the ISS axes (none for the identity).
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        let turn = q.axis_angle().map_or(String::new(), |(axis, angle)| {
            format!(
                " (turned {}° about [{}, {}, {}])",
                num(angle.to_degrees()),
                num(axis.x),
                num(axis.y),
                num(axis.z)
            )
        });
        parts.push(format!("facing [{}, {}, {}, {}]{turn}", num(x), num(y), num(z), num(w)));
    }
    (!parts.is_empty()).then(|| parts.join(", "))
}
