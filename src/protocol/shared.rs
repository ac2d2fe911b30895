//! One robot, many sessions: the world knowledge, the robot's region and the journal live in a
//! [`Robot`] behind a mutex; every session's dialogue holds a [`Session`] of it (the
//! dialogue's [`Shared`] implementation). A session takes the robot's world at the start of
//! each turn when it changed, records each fact through the robot (journal first, then the
//! shared world) before acknowledging it, and holds the robot's motion while it executes a
//! command; another session's command meanwhile is refused as busy, and another session's
//! "stop" stops it. `serve` is one session of a robot, the daemon one per connection.
//!
//! With a simulator, the robot is one plant ([`SharedPlants`]) that every session's commands
//! fly in turn. A daemon session also has a [`Link`]: the watched flights of other sessions
//! (`:watch`) and the flags that cancel its turn when its client goes away.

use super::journal::{Journal, Opened};
use crate::dialogue::{Kind, Learned, Reply, Shared};
use crate::executor::{ExecError, Halt, Plant, PlantFactory};
use crate::world::World;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

/// Watched lines a watcher may lag behind by; a watcher further behind misses lines.
pub const WATCH_BACKLOG: usize = 1024;

/// How long "stop" waits for another session's flight to come to rest before it answers.
const STOP_WAIT: Duration = Duration::from_secs(60);

struct State {
    /// The world as loaded, robot in its start region: what `:reset` returns to.
    initial: World,
    /// What the robot knows now, and where it is.
    world: World,
    /// Bumped on every change of `world`.
    generation: u64,
    journal: Option<Journal>,
    /// The session commanding the robot's motion, and its dialogue's stop flag.
    mover: Option<(u64, Option<Arc<AtomicBool>>)>,
    next_session: u64,
    /// The sessions watching flights (`:watch`), and where their watched lines go.
    watchers: Vec<(u64, tokio::sync::mpsc::Sender<Watched>)>,
}

struct Inner {
    state: Mutex<State>,
    /// Notified whenever a motion ends.
    moved: Condvar,
}

/// The robot's shared state; cheap to clone (all clones are the same robot).
#[derive(Clone)]
pub struct Robot {
    inner: Arc<Inner>,
    plants: Option<SharedPlants>,
}

impl Robot {
    /// A robot in `world` (its robot region set: the start), keeping what it learns in
    /// `journal` if given; the journal's entries are replayed into the world first. An entry
    /// the world cannot hold is an error naming the journal's line.
    pub fn new(world: World, journal: Option<Opened>) -> Result<Robot, String> {
        let initial = world.clone();
        let mut current = world;
        let journal = match journal {
            None => None,
            Some(o) => {
                for (line, learned) in &o.entries {
                    learned.apply(&initial, &mut current).map_err(|e| {
                        format!(
                            "journal {} line {line}: {learned} does not fit the world {}: {e}",
                            o.journal.path().display(),
                            initial.name()
                        )
                    })?;
                }
                Some(o.journal)
            }
        };
        Ok(Robot {
            inner: Arc::new(Inner {
                state: Mutex::new(State {
                    initial,
                    world: current,
                    generation: 0,
                    journal,
                    mover: None,
                    next_session: 1,
                    watchers: Vec::new(),
                }),
                moved: Condvar::new(),
            }),
            plants: None,
        })
    }

    /// The same robot flying in one plant made by `factory` (a simulator), shared by all its
    /// sessions: [`Robot::plants`] gives each session's dialogue its handle. Call it before
    /// making sessions.
    pub fn with_plants(mut self, factory: Box<dyn PlantFactory>) -> Robot {
        self.plants = Some(SharedPlants::new(factory));
        self
    }

    /// The robot's one plant, for a session's dialogue
    /// ([`Dialogue::with_plants`](crate::dialogue::Dialogue::with_plants)), if it has one.
    pub fn plants(&self) -> Option<SharedPlants> {
        self.plants.clone()
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A panicking session must not take the robot down with it.
        self.inner.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A new session (numbered from 1) for one conversation.
    pub fn session(&self) -> Session {
        let mut st = self.lock();
        let id = st.next_session;
        st.next_session += 1;
        Session {
            id,
            robot: self.clone(),
            seen: None,
            stop: None,
            watch: None,
        }
    }

    /// What the robot knows now.
    pub fn world(&self) -> World {
        self.lock().world.clone()
    }

    /// The session commanding the robot's motion, if one is.
    pub fn mover(&self) -> Option<u64> {
        self.lock().mover.as_ref().map(|(id, _)| *id)
    }

    /// Syncs the journal (for shutdown; every entry already was synced when appended).
    pub fn flush(&self) -> Result<(), String> {
        match self.lock().journal.as_mut() {
            Some(j) => j.flush(),
            None => Ok(()),
        }
    }

    /// Records the facts of `line` now, if it states facts and nothing else (journal, then the
    /// shared world), for a line that waits for its turn behind a running command; its turn
    /// acknowledges them later. Anything else — a fact the robot already knows either way, or
    /// one the world cannot hold — is left to that turn (from the first such fact of the
    /// line on).
    fn record(&self, grammar: &crate::language::Grammar, line: &[u8]) {
        use crate::language::Symbol;
        let Ok(text) = std::str::from_utf8(line) else {
            return;
        };
        let text = text.trim();
        if text.is_empty() || text.starts_with([':', '#']) {
            return;
        }
        let world = self.world();
        let Ok(symbols) = crate::language::understand_all(grammar, &world, text) else {
            return;
        };
        let mut facts = Vec::new();
        for s in symbols {
            match s {
                Symbol::Declare(f) => facts.push(f),
                Symbol::DeclareAll(fs) => facts.extend(fs),
                _ => return,
            }
        }
        let mut guard = self.lock();
        let st = &mut *guard;
        for f in facts {
            // Only what the robot does not know yet: a correction waits for its turn, so
            // that a line recorded late never undoes a later one (and a fact that
            // contradicts what the robot saw in flight is never recorded: that turn says so).
            if !matches!(st.world.knowledge(&f.atom), Ok(crate::world::Knowledge::Unknown)) {
                return;
            }
            let learned = Learned::Fact(f);
            let mut next = st.world.clone();
            if learned.apply(&st.initial, &mut next).is_err() || next == st.world {
                return;
            }
            if let Some(j) = st.journal.as_mut()
                && j.append(&learned).is_err()
            {
                return;
            }
            st.world = next;
            st.generation += 1;
        }
    }

    /// Sends `reply` of session `from`'s turn `turn` to every other session that watches.
    fn publish(&self, from: u64, turn: u64, reply: &Reply) {
        let mut st = self.lock();
        st.watchers.retain(|(id, tx)| {
            if *id == from {
                return true;
            }
            match tx.try_send(Watched {
                session: from,
                turn,
                reply: reply.clone(),
            }) {
                // A watcher that lags more than WATCH_BACKLOG lines behind misses this one.
                Ok(()) | Err(tokio::sync::mpsc::error::TrySendError::Full(_)) => true,
                Err(tokio::sync::mpsc::error::TrySendError::Closed(_)) => false,
            }
        });
    }
}

/// One conversation's handle on a [`Robot`].
pub struct Session {
    id: u64,
    robot: Robot,
    /// The generation of the world this session's dialogue has.
    seen: Option<u64>,
    /// The stop flag of this session's dialogue.
    stop: Option<Arc<AtomicBool>>,
    /// Where this session's watched lines go, once it has a [`Link`].
    watch: Option<tokio::sync::mpsc::Sender<Watched>>,
}

impl Session {
    /// This session's number.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// `stop` is this session's dialogue's stop flag
    /// ([`Dialogue::stop_flag`](crate::dialogue::Dialogue::stop_flag)): another session's
    /// "stop" sets it while this session moves the robot.
    pub fn with_stop(mut self, stop: Arc<AtomicBool>) -> Session {
        self.stop = Some(stop);
        self
    }

    /// The link of this session's connection ([`Link`]): `grammar` reads the facts of lines
    /// that wait behind a running command ([`Link::record`]), `cancel` interrupts its syntheses
    /// (the flag of its repair configuration, [`crate::repair::Config::cancel`]), and
    /// `hung_up` tells, once the connection's input has ended, whether the client has gone
    /// (rather than only finished sending).
    pub fn link(
        &mut self,
        grammar: crate::language::Grammar,
        cancel: Arc<AtomicBool>,
        hung_up: Box<dyn Fn() -> bool + Send>,
    ) -> Link {
        let (tx, rx) = tokio::sync::mpsc::channel(WATCH_BACKLOG);
        self.watch = Some(tx);
        Link {
            publisher: Publisher {
                robot: self.robot.clone(),
                session: self.id,
                flying: false,
            },
            watched: rx,
            cancel,
            hung_up,
            recorder: Arc::new(Recorder {
                robot: self.robot.clone(),
                grammar,
                queue: Mutex::new((std::collections::VecDeque::new(), false)),
            }),
        }
    }
}

/// After a change a session made itself: its dialogue has it, so the session (which has seen
/// generation `seen`) stays up to date if it was before.
fn changed(seen: &mut Option<u64>, st: &mut State) {
    let current = *seen == Some(st.generation);
    st.generation += 1;
    if current {
        *seen = Some(st.generation);
    }
}

impl Shared for Session {
    fn learn(&mut self, learned: &Learned) -> Result<(), String> {
        let mut guard = self.robot.lock();
        let st = &mut *guard;
        let mut world = st.world.clone();
        learned.apply(&st.initial, &mut world)?;
        if matches!(learned, Learned::Reset)
            && let Some((m, _)) = st.mover
            && m != self.id
        {
            return Err(format!("the robot is busy: session {m} is commanding it"));
        }
        // A fact the robot already knows (recorded early, [`Link::record`], or by another
        // session) is durable already: the world holds nothing that is not in the world
        // file or the journal. One that contradicts what the robot saw in flight leaves the
        // world as it was ([`crate::world::Update::Kept`]) and is not recorded either.
        if world == st.world && learned.fact().is_some() {
            return Ok(());
        }
        // Durable before it is shared and acknowledged.
        if let Some(j) = st.journal.as_mut() {
            j.append(learned)?;
        }
        st.world = world;
        changed(&mut self.seen, st);
        if matches!(learned, Learned::Reset)
            && let Some(p) = &self.robot.plants
        {
            // The robot is back at its start: the next flight starts a fresh plant there.
            p.clear(st.world.robot_region().unwrap_or_default());
        }
        Ok(())
    }

    fn refresh(&mut self) -> Option<World> {
        let st = self.robot.lock();
        if self.seen == Some(st.generation) {
            return None;
        }
        self.seen = Some(st.generation);
        Some(st.world.clone())
    }

    fn begin_motion(&mut self) -> Result<(), u64> {
        let mut st = self.robot.lock();
        match st.mover {
            Some((m, _)) if m != self.id => Err(m),
            _ => {
                st.mover = Some((self.id, self.stop.clone()));
                Ok(())
            }
        }
    }

    fn end_motion(&mut self, location: &str) {
        let mut guard = self.robot.lock();
        let st = &mut *guard;
        if st.mover.as_ref().is_some_and(|(m, _)| *m == self.id) {
            st.mover = None;
        }
        if st.world.robot_region() != Some(location) && st.world.set_robot_region(location).is_ok() {
            changed(&mut self.seen, st);
        }
        self.robot.inner.moved.notify_all();
    }

    fn stop_other(&mut self) -> Option<(u64, String)> {
        let st = self.robot.lock();
        let (m, flag) = st.mover.clone().filter(|(m, _)| *m != self.id)?;
        if let Some(f) = flag {
            f.store(true, Ordering::Relaxed);
        }
        // Until that motion has ended (the robot at rest), or at most STOP_WAIT.
        let (st, _) = self
            .robot
            .inner
            .moved
            .wait_timeout_while(st, STOP_WAIT, |st| st.mover.as_ref().is_some_and(|(x, _)| *x == m))
            .unwrap_or_else(|e| e.into_inner());
        Some((m, st.world.robot_region().unwrap_or_default().to_string()))
    }

    fn solving(&mut self, work: &mut (dyn FnMut() + Send)) {
        if self.watch.is_none() {
            // Not a daemon session (no link): there are no other sessions' turns to yield to.
            return work();
        }
        // A thread of its own, so that the turn's pooled thread keeps its priority (lowering
        // a priority needs no privilege, raising it again does). One spawn per command.
        let work = Mutex::new(work);
        let run = || (work.lock().unwrap_or_else(|e| e.into_inner()))();
        std::thread::scope(|s| {
            let spawned = std::thread::Builder::new().name("solving".into()).spawn_scoped(s, || {
                lower_priority();
                run();
            });
            if spawned.is_err() {
                // No thread to be had: solve here, at the turn's priority.
                run();
            }
        });
    }

    fn watch(&mut self, on: bool) -> Result<(), String> {
        let Some(tx) = &self.watch else {
            return Err("there is nothing to watch: this session is not on a daemon".into());
        };
        let mut st = self.robot.lock();
        st.watchers.retain(|(id, _)| *id != self.id);
        if on {
            st.watchers.push((self.id, tx.clone()));
        }
        Ok(())
    }
}

/// How much a daemon thread that repairs and synthesizes a command ([`Shared::solving`])
/// raises its nice value: a fact stated in another session wakes a thread at the daemon's
/// priority, which then runs before the solver on a busy machine instead of sharing a core
/// with it (the Linux scheduler weighs nice +10 at about a tenth of nice 0).
pub const SOLVING_NICE: i32 = 10;

/// Raises the calling thread's nice value by [`SOLVING_NICE`] (Linux: `setpriority` on the
/// thread id, which is the thread's own priority there; elsewhere nothing).
fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: `gettid`, `getpriority` and `setpriority` take and return plain integers.
    unsafe {
        let tid = libc::gettid() as libc::id_t;
        let now = libc::getpriority(libc::PRIO_PROCESS, tid);
        libc::setpriority(libc::PRIO_PROCESS, tid, (now + SOLVING_NICE).min(19));
    }
}

impl Drop for Session {
    /// A session that ends (its client gone) gives up the robot's motion and its watch.
    fn drop(&mut self) {
        let mut st = self.robot.lock();
        if st.mover.as_ref().is_some_and(|(m, _)| *m == self.id) {
            st.mover = None;
            self.robot.inner.moved.notify_all();
        }
        st.watchers.retain(|(id, _)| *id != self.id);
    }
}

/// A reply of another session's flight, for a session that watches (`:watch`).
#[derive(Clone, Debug)]
pub struct Watched {
    /// The session commanding the flight.
    pub session: u64,
    /// That session's turn.
    pub turn: u64,
    /// The reply (`plan`, `event`, and the `done`, `failure` or `info` that ends the flight).
    pub reply: Reply,
}

/// What a daemon connection's `serve` needs beyond its dialogue: the lines it watches, the
/// publishing of its own flights to the watchers, and how to cancel its turn when its client
/// goes away.
pub struct Link {
    publisher: Publisher,
    watched: tokio::sync::mpsc::Receiver<Watched>,
    cancel: Arc<AtomicBool>,
    hung_up: Box<dyn Fn() -> bool + Send>,
    /// Records the facts of lines that wait ([`Link::record`]).
    recorder: Arc<Recorder>,
}

/// Lines that wait behind a running command at most this many deep are recorded early
/// ([`Link::record`]); their turns record the others.
pub const RECORD_BACKLOG: usize = 64;

/// A session's early recording of facts: its lines in order, worked off by one blocking task
/// at a time (reading a line against a large world is not for the daemon's IO thread).
struct Recorder {
    robot: Robot,
    grammar: crate::language::Grammar,
    /// The lines to record, and whether a task is working them off.
    queue: Mutex<(std::collections::VecDeque<Vec<u8>>, bool)>,
}

impl Recorder {
    fn queue(&self) -> MutexGuard<'_, (std::collections::VecDeque<Vec<u8>>, bool)> {
        self.queue.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Records the queued lines in order until none is left.
    fn drain(&self) {
        loop {
            let line = {
                let mut q = self.queue();
                match q.0.pop_front() {
                    Some(l) => l,
                    None => {
                        q.1 = false;
                        return;
                    }
                }
            };
            self.robot.record(&self.grammar, &line);
        }
    }
}

impl Link {
    /// A line read while this session's command runs, waiting for its turn: if it states
    /// facts the robot does not know yet and nothing else, they are recorded (journal, shared
    /// world) now, on a blocking thread, so that other sessions know them at once; its turn
    /// acknowledges them, in order.
    pub fn record(&self, line: &[u8]) {
        let mut q = self.recorder.queue();
        if q.0.len() >= RECORD_BACKLOG {
            return;
        }
        q.0.push_back(line.to_vec());
        if q.1 {
            return;
        }
        q.1 = true;
        drop(q);
        let recorder = Arc::clone(&self.recorder);
        match tokio::runtime::Handle::try_current() {
            Ok(rt) => {
                rt.spawn_blocking(move || recorder.drain());
            }
            Err(_) => recorder.drain(),
        }
    }

    /// Publishes this session's flights to the watchers (one per turn: it follows the turn's
    /// replies).
    pub fn publisher(&self) -> Publisher {
        Publisher {
            flying: false,
            ..self.publisher.clone()
        }
    }

    /// The next watched line (cancel-safe); `None` never comes while the session lives.
    pub async fn watched(&mut self) -> Option<Watched> {
        self.watched.recv().await
    }

    /// The session's number.
    pub fn session(&self) -> u64 {
        self.publisher.session
    }

    /// What interrupts this session's syntheses (the client is gone).
    pub fn canceller(&self) -> Canceller {
        Canceller(Arc::clone(&self.cancel))
    }

    /// Once the input has ended: whether the client has gone away.
    pub fn hung_up(&self) -> bool {
        (self.hung_up)()
    }
}

/// Interrupts a session's syntheses ([`Link::canceller`]).
pub struct Canceller(Arc<AtomicBool>);

impl Canceller {
    /// Sets the session's cancel flag: its syntheses stop as if out of time.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Sends the replies of one turn's flights to the sessions that watch: from each `plan` to
/// the reply that ends the flight (`done`, `failure`, or the `info` that says where it
/// stopped).
#[derive(Clone)]
pub struct Publisher {
    robot: Robot,
    session: u64,
    flying: bool,
}

impl Publisher {
    /// One reply of turn `turn`, in order.
    pub fn reply(&mut self, turn: u64, reply: &Reply) {
        if reply.kind == Kind::Plan {
            self.flying = true;
        }
        if self.flying {
            self.robot.publish(self.session, turn, reply);
            self.flying = matches!(reply.kind, Kind::Plan | Kind::Event);
        }
    }
}

struct PlantSlot {
    factory: Mutex<Box<dyn PlantFactory>>,
    state: Mutex<PlantState>,
}

struct PlantState {
    plant: Option<Box<dyn Plant + Send>>,
    /// The world of the first plant (for the regions' goal points), to make the next one.
    world: Option<World>,
    /// Where the next plant starts: where the robot was last seen, or its start after
    /// `:reset`.
    restart: String,
}

/// The robot's one plant (a simulator) for all its sessions: a [`PlantFactory`] whose plants
/// are handles on the same plant, made by the wrapped factory at the first flight (and again,
/// where the robot was, after a plant failed, or at the start after `:reset`: every session's
/// handle flies the new one). The motion lock ([`Shared::begin_motion`]) lets one session fly
/// it at a time. (Lock order: the plant's state, then the factory to make one;
/// [`PlantFactory::after_run`] holds the factory while it reads the plant, which only the
/// moving session does.)
#[derive(Clone)]
pub struct SharedPlants {
    slot: Arc<PlantSlot>,
}

impl SharedPlants {
    /// Plants made by `factory`, one at a time.
    pub fn new(factory: Box<dyn PlantFactory>) -> SharedPlants {
        SharedPlants {
            slot: Arc::new(PlantSlot {
                factory: Mutex::new(factory),
                state: Mutex::new(PlantState {
                    plant: None,
                    world: None,
                    restart: String::new(),
                }),
            }),
        }
    }

    fn state(&self) -> MutexGuard<'_, PlantState> {
        self.slot.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The plant, made (at `st.restart`) if there is none.
    fn ensure<'a>(&self, st: &'a mut PlantState) -> Result<&'a mut Box<dyn Plant + Send>, ExecError> {
        if st.plant.is_none() {
            let world = st
                .world
                .clone()
                .ok_or_else(|| ExecError::Sim("no simulator has been started".into()))?;
            let mut factory = self.slot.factory.lock().unwrap_or_else(|e| e.into_inner());
            st.plant = Some(factory.make(&st.restart, &world)?);
        }
        st.plant
            .as_mut()
            .ok_or_else(|| ExecError::Sim("no simulator has been started".into()))
    }

    /// Drops the plant: the next flight starts a fresh one in region `start`.
    pub fn clear(&self, start: &str) {
        let mut st = self.state();
        st.plant = None;
        st.restart = start.to_string();
    }
}

impl PlantFactory for SharedPlants {
    fn make(&mut self, start: &str, world: &World) -> Result<Box<dyn Plant + Send>, ExecError> {
        let mut st = self.state();
        if st.plant.is_none() {
            st.world = Some(world.clone());
            st.restart = start.to_string();
        }
        let location = self.ensure(&mut st)?.location();
        Ok(Box::new(PlantHandle {
            plants: self.clone(),
            location,
        }))
    }

    fn after_run(&mut self, plant: &dyn Plant) -> Result<(), ExecError> {
        self.slot
            .factory
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .after_run(plant)
    }
}

/// A session's handle on the shared plant.
struct PlantHandle {
    plants: SharedPlants,
    /// The last location seen (if no plant can be made).
    location: String,
}

impl PlantHandle {
    /// Runs `f` on the plant (made first if there is none); a plant that fails (other than by
    /// a move with no hatch, or a stop) is dropped, so the next flight starts a fresh one
    /// where the robot was.
    fn with<T>(&mut self, f: impl FnOnce(&mut (dyn Plant + Send)) -> Result<T, ExecError>) -> Result<T, ExecError> {
        let plants = self.plants.clone();
        let mut st = plants.state();
        let plant = plants.ensure(&mut st)?;
        let r = f(plant.as_mut());
        let here = plant.location();
        self.location = here.clone();
        st.restart = here;
        if matches!(&r, Err(e) if !matches!(e, ExecError::NoPassage { .. } | ExecError::Stopped)) {
            st.plant = None;
        }
        r
    }
}

impl Plant for PlantHandle {
    fn location(&self) -> String {
        let mut st = self.plants.state();
        match self.plants.ensure(&mut st) {
            Ok(p) => p.location(),
            Err(_) => self.location.clone(),
        }
    }

    fn advance(&mut self, target: &str) -> Result<String, ExecError> {
        self.with(|p| p.advance(target))
    }

    fn advance_then(&mut self, target: &str, then: Option<&str>) -> Result<String, ExecError> {
        self.with(|p| p.advance_then(target, then))
    }

    fn settle(&mut self) -> Result<(), ExecError> {
        self.with(|p| p.settle())
    }

    fn hold(&mut self) -> Result<Halt, ExecError> {
        self.with(|p| p.hold())
    }

    fn watch_stop(&mut self, stop: Arc<AtomicBool>) {
        let _ = self.with(|p| {
            p.watch_stop(stop);
            Ok(())
        });
    }

    fn trajectory_csv(&self) -> Option<String> {
        self.plants.state().plant.as_ref().and_then(|p| p.trajectory_csv())
    }
}
