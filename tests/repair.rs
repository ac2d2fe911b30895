//! Repair on its own (not through dialogues): candidate order with and without the prior,
//! reasons, budgets, and, as properties over random worlds, that the guided engine agrees with
//! synthesis (realizable exactly when the solver says so) and that every set it asks about is
//! realizable and minimal (no fact can be dropped), both checked by the solver directly.

use proptest::prelude::*;
use specrepair::gr1;
use specrepair::language::{Command, Target};
use specrepair::repair::{self, Config, Diagnosis, Engine, Memory, Prior, Reason, Task};
use specrepair::world::{Atom, Fact, World};

fn world(name: &str) -> World {
    World::load(format!("{}/specs/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))).expect("world loads")
}

fn with(mut w: World, facts: &[(&str, &str, bool)]) -> World {
    for &(a, b, holds) in facts {
        w.add_fact(&Fact {
            atom: Atom::connected(a, b),
            holds,
        })
        .expect("fact");
    }
    w
}

fn go(r: &str) -> Task {
    Task::new(Command::GoTo(Target::Region(r.into())))
}

fn diagnose(w: &World, start: &str, task: &Task, cfg: &Config) -> Diagnosis {
    repair::diagnose(w, start, task, cfg, &mut Memory::default())
}

/// The facts asked about, as "a-b" strings, or the reason.
fn outcome(d: &Diagnosis) -> Result<Vec<String>, String> {
    match d {
        Diagnosis::Ask(fs) => Ok(fs
            .iter()
            .map(|f| match &f.atom {
                Atom::Connected(a, b) => format!("{a}-{b}"),
                Atom::ObjectIn(o, r) => format!("{o}@{r}"),
            })
            .collect()),
        Diagnosis::Realizable(_) => Err("realizable".into()),
        Diagnosis::Hopeless(r) => Err(format!("{r:?}")),
    }
}

#[test]
fn candidate_order_and_reasons() {
    let paper = || world("kibo-harmony-columbus");
    let iss = || world("iss");
    let no_prior = Config {
        physical_prior: false,
        ..Config::default()
    };
    let laptop = Task::new(Command::GoTo(Target::Object("laptop".into())));
    let avoid = |r: &str, t: &str| Task {
        avoid: vec![r.into()],
        ..go(t)
    };
    let sealed = |command: Command| Task {
        avoid: vec!["kibo".into()],
        ..Task::new(command)
    };
    let unsure = |task: Task, atoms: &[(&str, &str)]| Task {
        undecided: atoms.iter().map(|(a, b)| Atom::connected(*a, *b)).collect(),
        ..task
    };
    type Case<'a> = (&'a str, World, &'a str, Task, Config, Result<Vec<&'a str>, &'a str>);
    let cases: Vec<Case> = vec![
        // The paper's order: the first unknown pair in world order that helps.
        (
            "E2 first",
            with(paper(), &[("kibo", "harmony", true)]),
            "kibo",
            go("columbus"),
            Config::default(),
            Ok(vec!["kibo-columbus"]),
        ),
        (
            "E2 after no",
            with(paper(), &[("kibo", "harmony", true), ("kibo", "columbus", false)]),
            "kibo",
            go("columbus"),
            Config::default(),
            Ok(vec!["harmony-columbus"]),
        ),
        (
            "E3",
            with(paper(), &[("harmony", "columbus", true)]),
            "kibo",
            go("columbus"),
            Config::default(),
            Ok(vec!["kibo-harmony"]),
        ),
        // Nothing known: one fact, the direct pair, in both orders.
        (
            "paper, nothing known",
            paper(),
            "kibo",
            go("columbus"),
            Config::default(),
            Ok(vec!["kibo-columbus"]),
        ),
        // With the prior: the nearest modules, the least likely of them asked first. Harmony
        // and Destiny lie on one station axis (end to end), so with the geometric prior that
        // is the likelier hatch; by distance alone it is the farther one.
        (
            "iss prior",
            iss(),
            "kibo",
            go("destiny"),
            Config::default(),
            Ok(vec!["kibo-harmony", "harmony-destiny"]),
        ),
        (
            "iss distance prior",
            iss(),
            "kibo",
            go("destiny"),
            Config {
                prior: Prior::Distance,
                ..Config::default()
            },
            Ok(vec!["harmony-destiny", "kibo-harmony"]),
        ),
        // Without it: the fewest facts (kibo-destiny is one fact).
        (
            "iss no prior",
            iss(),
            "kibo",
            go("destiny"),
            no_prior.clone(),
            Ok(vec!["kibo-destiny"]),
        ),
        // After a "no": the next cheapest way. Kibo-Columbus runs straight through Harmony, so
        // the geometric prior goes round by Destiny; by distance alone Columbus is nearer.
        (
            "iss after no",
            with(iss(), &[("kibo", "harmony", false)]),
            "kibo",
            go("harmony"),
            Config::default(),
            Ok(vec!["kibo-destiny", "harmony-destiny"]),
        ),
        (
            "iss after no, distance prior",
            with(iss(), &[("kibo", "harmony", false)]),
            "kibo",
            go("harmony"),
            Config {
                prior: Prior::Distance,
                ..Config::default()
            },
            Ok(vec!["kibo-columbus", "harmony-columbus"]),
        ),
        // An object's location is a fact like any other.
        (
            "object",
            with(iss(), &[("kibo", "harmony", true)]),
            "kibo",
            laptop.clone(),
            Config::default(),
            Ok(vec!["laptop@kibo"]),
        ),
        // Reasons.
        (
            "unreachable",
            with(paper(), &[("kibo", "columbus", false), ("harmony", "columbus", false)]),
            "kibo",
            go("columbus"),
            Config::default(),
            Err("Unreachable { target: \"columbus\" }"),
        ),
        (
            "target avoided",
            paper(),
            "kibo",
            avoid("columbus", "columbus"),
            Config::default(),
            Err("TargetAvoided { target: \"columbus\" }"),
        ),
        (
            "avoided on every route",
            with(
                paper(),
                &[
                    ("kibo", "harmony", true),
                    ("harmony", "columbus", true),
                    ("kibo", "columbus", false),
                ],
            ),
            "kibo",
            avoid("harmony", "columbus"),
            Config::default(),
            Err("AvoidedOnEveryRoute { target: \"columbus\", avoided: [\"harmony\"] }"),
        ),
        // An avoided start can be stayed in or left, never entered again.
        (
            "avoided start, found there",
            with(iss(), &[("kibo", "harmony", true)]),
            "kibo",
            sealed(Command::Visit(vec![
                Target::Object("laptop".into()),
                Target::Region("harmony".into()),
            ])),
            Config::default(),
            Ok(vec!["laptop@kibo"]),
        ),
        (
            "avoided start, found there, come back",
            with(iss(), &[("kibo", "harmony", true)]),
            "kibo",
            sealed(Command::Visit(vec![
                Target::Region("harmony".into()),
                Target::Object("laptop".into()),
            ])),
            Config::default(),
            Ok(vec!["laptop@harmony"]),
        ),
        // A command that names a region to avoid is a contradiction, refused before any
        // synthesis (staying in the avoided start would satisfy both).
        (
            "stay in the avoided start",
            iss(),
            "kibo",
            sealed(Command::Stay("kibo".into())),
            Config::default(),
            Err("TargetAvoided { target: \"kibo\" }"),
        ),
        (
            "patrol through the avoided start",
            with(iss(), &[("kibo", "harmony", true)]),
            "kibo",
            sealed(Command::Patrol(vec![
                Target::Region("kibo".into()),
                Target::Region("harmony".into()),
            ])),
            Config::default(),
            Err("TargetAvoided { target: \"kibo\" }"),
        ),
        // Facts the person could not tell are not assumed: the next-best way, or which of
        // them every way needs.
        (
            "undecided: next best",
            paper(),
            "kibo",
            unsure(go("columbus"), &[("kibo", "columbus")]),
            Config::default(),
            Ok(vec!["kibo-harmony", "harmony-columbus"]),
        ),
        (
            "undecided: needed",
            with(paper(), &[("kibo", "harmony", false)]),
            "kibo",
            unsure(go("columbus"), &[("kibo", "columbus")]),
            Config::default(),
            Err("NeedsUndecided { facts: [Fact { atom: Connected(\"kibo\", \"columbus\"), holds: true }] }"),
        ),
        (
            "avoided start, patrol beyond it",
            with(iss(), &[("kibo", "harmony", true), ("kibo", "columbus", true)]),
            "kibo",
            sealed(Command::Patrol(vec![
                Target::Region("harmony".into()),
                Target::Region("columbus".into()),
            ])),
            Config::default(),
            Ok(vec!["harmony-columbus"]),
        ),
        // Budgets: the enumeration's synthesis budget, the solver's node budget.
        (
            "search budget",
            iss(),
            "kibo",
            go("destiny"),
            Config {
                engine: Engine::Search,
                max_syntheses: 1,
                ..Config::default()
            },
            Err("TooManyPossibilities { syntheses: 1 }"),
        ),
        (
            "search max facts",
            with(paper(), &[("kibo", "columbus", false)]),
            "kibo",
            go("columbus"),
            Config {
                engine: Engine::Search,
                max_facts: 1,
                ..Config::default()
            },
            Err("TooManyFacts { max: 1 }"),
        ),
        (
            "node budget",
            with(paper(), &[("kibo", "harmony", true)]),
            "kibo",
            go("columbus"),
            Config {
                node_limit: Some(64),
                ..Config::default()
            },
            Err("Budget(Nodes)"),
        ),
    ];
    for (name, w, start, task, cfg, want) in cases {
        let got = outcome(&diagnose(&w, start, &task, &cfg));
        let want = want
            .map(|v| v.iter().map(|s| s.to_string()).collect::<Vec<_>>())
            .map_err(str::to_string);
        assert_eq!(got, want, "{name}");
    }
    // An object known to be nowhere.
    let mut w = with(iss(), &[("kibo", "harmony", true)]);
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    for r in ids {
        w.add_fact(&Atom::object_in("laptop", r).fails()).unwrap();
    }
    assert_eq!(
        outcome(&diagnose(&w, "kibo", &laptop, &Config::default())),
        Err("ObjectNowhere { object: \"laptop\" }".to_string())
    );
}

/// The geometric prior's price of each kind of pair, against the squared distance, in a world
/// built for it: `b` halfway between `a` and `e` on the x axis, `c` in the z = 0 plane, `d`
/// skewed to every axis plane.
#[test]
fn geometric_prior_prices() {
    let w = World::from_toml(
        r#"
name = "prices"
robot = "a"
[[region]]
id = "a"
name = "module a"
position_iss = [0.0, 0.0, 0.0]
[[region]]
id = "b"
name = "module b"
position_iss = [6.0, 0.0, 0.0]
[[region]]
id = "c"
name = "module c"
position_iss = [6.0, 4.0, 0.0]
[[region]]
id = "d"
name = "module d"
position_iss = [6.0, 4.0, 6.0]
[[region]]
id = "e"
name = "module e"
position_iss = [12.0, 0.0, 0.0]
"#,
    )
    .expect("world");
    let geometric = Config::default();
    let distance = Config {
        prior: Prior::Distance,
        ..Config::default()
    };
    // (pair, geometric, distance)
    let cases = [
        // End to end along x: half the squared distance.
        (("a", "b"), 18.0, 36.0),
        // In the z = 0 plane (a radial port): the squared distance.
        (("a", "c"), 52.0, 52.0),
        // Skewed to every axis plane: three times.
        (("a", "d"), 264.0, 88.0),
        // Along x, through b: half, times 1 + 3 for the one module in the way.
        (("a", "e"), 288.0, 144.0),
        (("b", "e"), 18.0, 36.0),
    ];
    for ((x, y), g, d) in cases {
        let atom = Atom::connected(x, y);
        assert_eq!(repair::prior_cost(&w, &atom, &geometric), g, "{x}-{y} geometric");
        assert_eq!(repair::prior_cost(&w, &atom, &distance), d, "{x}-{y} distance");
    }
    assert_eq!(repair::prior_cost(&w, &Atom::object_in("laptop", "a"), &geometric), 0.0);
    // The order of questions follows: the route a-b-e (36) over a-e (288), its two facts equal,
    // so in queue order; e reached from a by the prior's cheapest way, whichever prior.
    for cfg in [&geometric, &distance] {
        assert_eq!(
            outcome(&diagnose(&w, "a", &go("e"), cfg)),
            Ok(vec!["a-b".into(), "b-e".into()])
        );
    }
    // d: straight there by distance (88, as much as 36 + 16 + 36 along the axes: fewer facts
    // win); geometrically
    // along the axes (18 + 8 + 18 against 264), the least likely first (b-c, along y, last).
    assert_eq!(outcome(&diagnose(&w, "a", &go("d"), &distance)), Ok(vec!["a-d".into()]));
    assert_eq!(
        outcome(&diagnose(&w, "a", &go("d"), &geometric)),
        Ok(vec!["a-b".into(), "c-d".into(), "b-c".into()])
    );
}

/// Wherever the enumeration finds a repair (every start-goal pair of the seven-module world,
/// no facts known), the guided engine finds one at most as costly under the prior (it may
/// be larger: it is not limited to three facts).
#[test]
fn guided_is_never_costlier_than_enumeration_on_iss_pairs() {
    let w = world("iss");
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    let search = Config {
        engine: Engine::Search,
        ..Config::default()
    };
    let cost = |fs: &[Fact]| -> f64 { fs.iter().map(|f| repair::prior_cost(&w, &f.atom, &search)).sum() };
    let mut same = 0;
    for s in &ids {
        for t in &ids {
            let task = go(t);
            let g = diagnose(&w, s, &task, &Config::default());
            let e = diagnose(&w, s, &task, &search);
            match (&g, &e) {
                (Diagnosis::Realizable(_), Diagnosis::Realizable(_)) => assert_eq!(s, t),
                (Diagnosis::Ask(gf), Diagnosis::Ask(ef)) => {
                    assert!(cost(gf) <= cost(ef) + 1e-9, "{s} -> {t}: {gf:?} vs {ef:?}");
                    let sorted = |d: &Diagnosis| {
                        outcome(d).map(|mut v| {
                            v.sort();
                            v
                        })
                    };
                    same += usize::from(sorted(&g) == sorted(&e));
                }
                (Diagnosis::Ask(_), Diagnosis::Hopeless(Reason::TooManyFacts { .. })) => {}
                _ => panic!("{s} -> {t}: {g:?} vs {e:?}"),
            }
        }
    }
    assert!(same >= 30, "only {same} pairs agree");
}

/// A route of seven unknown hatches on the full station: found, verified and minimal.
#[test]
fn long_route_on_the_full_station() {
    let w = world("iss-full");
    let task = go("prichal");
    let d = diagnose(&w, "kibo", &task, &Config::default());
    let Diagnosis::Ask(facts) = d else {
        panic!("expected questions, got {d:?}")
    };
    // More than the enumeration's three; the prior's cheapest route (not the true one).
    assert!(facts.len() > 3, "{facts:?}");
    check_minimal(&w, "kibo", &task, &facts);
}

fn realizable(w: &World, start: &str, task: &Task) -> bool {
    gr1::realizable(&repair::spec_for(w, start, task), &repair::solver_options()).expect("within budget")
}

fn assume(w: &World, facts: &[Fact]) -> World {
    let mut w = w.clone();
    for f in facts {
        w.add_fact(f).unwrap();
    }
    w
}

/// The facts make the task realizable, and none of them can be dropped.
fn check_minimal(w: &World, start: &str, task: &Task, facts: &[Fact]) {
    assert!(
        realizable(&assume(w, facts), start, task),
        "not realizable with {facts:?}"
    );
    for k in 0..facts.len() {
        let fewer: Vec<Fact> = facts
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != k)
            .map(|(_, f)| f.clone())
            .collect();
        assert!(
            !realizable(&assume(w, &fewer), start, task),
            "not minimal: {:?} can go",
            facts[k]
        );
    }
}

/// A random small world: `n` regions (with positions or not), each pair known connected, known
/// not connected or unknown; a laptop with unknown location.
fn random_world() -> impl Strategy<Value = World> {
    (3usize..6, any::<bool>()).prop_flat_map(|(n, positions)| {
        let pairs = n * (n - 1) / 2;
        (
            Just(n),
            Just(positions),
            proptest::collection::vec(0u8..3, pairs),
            proptest::collection::vec((-8.0f64..8.0, -8.0f64..8.0), n),
        )
            .prop_map(|(n, positions, know, pos)| {
                let mut t = String::from("name = \"random\"\nrobot = \"r0\"\n");
                for (i, p) in pos.iter().enumerate().take(n) {
                    t.push_str(&format!("[[region]]\nid = \"r{i}\"\nname = \"module {i}\"\n"));
                    if positions {
                        t.push_str(&format!("position_iss = [{}, {}, 0.0]\n", p.0 + 20.0 * i as f64, p.1));
                    }
                }
                t.push_str("[[object]]\nid = \"laptop\"\nname = \"laptop\"\n");
                let mut w = World::from_toml(&t).expect("world");
                let mut k = 0;
                for i in 0..n {
                    for j in i + 1..n {
                        if know[k] < 2 {
                            w.add_fact(&Fact {
                                atom: Atom::connected(format!("r{i}"), format!("r{j}")),
                                holds: know[k] == 1,
                            })
                            .unwrap();
                        }
                        k += 1;
                    }
                }
                w
            })
    })
}

fn random_task(n: usize) -> impl Strategy<Value = (usize, Task)> {
    let region = move || (0..n).prop_map(|i| Target::Region(format!("r{i}")));
    let target = move || prop_oneof![4 => region(), 1 => Just(Target::Object("laptop".into()))];
    let command = prop_oneof![
        target().prop_map(Command::GoTo),
        proptest::collection::vec(target(), 2..4).prop_map(Command::Visit),
        proptest::collection::vec(region(), 2..4).prop_map(Command::Patrol),
        (0..n).prop_map(|i| Command::Stay(format!("r{i}"))),
    ];
    (0..n, command, proptest::option::of(0..n)).prop_map(|(start, command, avoid)| {
        (
            start,
            Task {
                avoid: avoid.map(|a| vec![format!("r{a}")]).unwrap_or_default(),
                ..Task::new(command)
            },
        )
    })
}

/// `PROPTEST_CASES` if set (for long local runs), else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(96), ..ProptestConfig::default() })]

    /// Realizable exactly when the solver says so (a command naming a region to avoid is
    /// refused as a contradiction); every set asked about is realizable, minimal, and free of
    /// facts the person could not tell; a hopeless task is unrealizable even with every
    /// unknown fact it may use, and one that needs an undecided fact is realizable with it.
    #[test]
    fn guided_repair_agrees_with_synthesis((w, (start, task), unsure) in random_world().prop_flat_map(|w| {
        let n = w.regions().len();
        (Just(w), random_task(n), proptest::option::of(0usize..16))
    })) {
        let start = format!("r{start}");
        let mut task = task;
        let conns: Vec<Atom> = w.unknown_connections();
        if let Some(i) = unsure.filter(|_| !conns.is_empty()) {
            task.undecided = vec![conns[i % conns.len()].clone()];
        }
        let d = diagnose(&w, &start, &task, &Config::default());
        let named_avoided = match &task.command {
            Command::Stay(r) | Command::GoTo(Target::Region(r)) => task.avoid.contains(r),
            Command::Visit(ts) | Command::Patrol(ts) => ts.iter().any(|t| matches!(t, Target::Region(r) if task.avoid.contains(r))),
            _ => false,
        };
        if named_avoided {
            prop_assert!(matches!(d, Diagnosis::Hopeless(Reason::TargetAvoided { .. })), "{:?}", d);
            return Ok(());
        }
        let real = realizable(&w, &start, &task);
        prop_assert_eq!(matches!(d, Diagnosis::Realizable(_)), real, "{:?}", d);
        // Every unknown fact the repair may assume, and the laptop's possible places.
        let usable: Vec<Fact> = w
            .unknown_atoms()
            .into_iter()
            .filter(|a| matches!(a, Atom::Connected(..)) && !task.undecided.contains(a))
            .map(Atom::holds)
            .collect();
        let places: Vec<Atom> = w.unknown_atoms().into_iter().filter(|a| matches!(a, Atom::ObjectIn(..))).collect();
        let works_with = |facts: &[Fact]| {
            let optimistic = assume(&w, facts);
            places.is_empty() && realizable(&optimistic, &start, &task)
                || places.iter().any(|p| realizable(&assume(&optimistic, &[p.clone().holds()]), &start, &task))
        };
        match d {
            Diagnosis::Ask(facts) => {
                prop_assert!(facts.iter().all(|f| !task.undecided.contains(&f.atom)), "asks an undecided fact");
                check_minimal(&w, &start, &task, &facts)
            }
            Diagnosis::Hopeless(Reason::Budget(e)) => prop_assert!(false, "budget {:?}", e),
            Diagnosis::Hopeless(Reason::NeedsUndecided { facts }) => {
                prop_assert!(!works_with(&usable), "needs an undecided fact but works without");
                let all: Vec<Fact> = usable.iter().cloned().chain(facts).collect();
                prop_assert!(works_with(&all), "not realizable even with the undecided fact");
            }
            Diagnosis::Hopeless(_) => {
                let mut all = usable.clone();
                all.extend(task.undecided.iter().cloned().map(Atom::holds));
                prop_assert!(!works_with(&all), "hopeless but realizable with every unknown fact");
            }
            Diagnosis::Realizable(_) => {}
        }
    }
}

/// Questions a truthful person is asked, by repair alone (no dialogue), for every start-goal
/// pair of `w`: the first fact of each `Ask`, answered from `truth`, until realizable.
fn truthful_questions(w: &World, truth: &std::collections::BTreeSet<(String, String)>, cfg: &Config) -> usize {
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    let mut asked = 0;
    for s in &ids {
        for t in ids.iter().filter(|t| *t != s) {
            let mut known = w.clone();
            let mut memory = Memory::default();
            loop {
                match repair::diagnose(&known, s, &go(t), cfg, &mut memory) {
                    Diagnosis::Realizable(_) => break,
                    Diagnosis::Ask(facts) => {
                        let atom = facts[0].atom.clone();
                        let holds = specrepair::world::topology::holds(truth, &atom);
                        known.add_fact(&Fact { atom, holds }).expect("a new fact");
                        asked += 1;
                        assert!(asked < 100_000, "{s} -> {t}: no end");
                    }
                    Diagnosis::Hopeless(r) => panic!("{s} -> {t}: {r:?}"),
                }
            }
        }
    }
    asked
}

/// The question order on generated stations (`world::topology::grown`, not the ISS): the
/// geometric prior asks a truthful person fewer questions than the distance prior, and both
/// far fewer than no prior (the paper's queue order), over every start-goal pair of each.
/// Measured (geometric / distance / none): seed 0 236 / 344 / 1,168; seed 1 240 / 240 / 994;
/// seed 2 252 / 282 / 1,215.
#[test]
fn geometric_prior_asks_less_on_generated_stations() {
    let distance = Config {
        prior: Prior::Distance,
        ..Config::default()
    };
    let none = Config {
        physical_prior: false,
        ..Config::default()
    };
    for seed in 0..3 {
        let (w, truth) = specrepair::world::topology::grown(seed, 9);
        assert_eq!(w.regions().len(), 9);
        let g = truthful_questions(&w, &truth, &Config::default());
        let d = truthful_questions(&w, &truth, &distance);
        let n = truthful_questions(&w, &truth, &none);
        assert!(g <= d && d < n, "seed {seed}: geometric {g}, distance {d}, none {n}");
    }
}

/// Standing conditional orders: a command that would end in a trigger (a region, or every
/// region its object is known to be in) and a start in a trigger whose target is avoided are
/// refused before any synthesis; otherwise the order shapes the route (the paper's world:
/// from columbus to kibo past harmony, which sends the robot back to columbus, needs
/// kibo–columbus).
#[test]
fn conditional_orders() {
    use specrepair::spec::robot::Response;
    let paper = with(
        world("kibo-harmony-columbus"),
        &[("kibo", "harmony", true), ("harmony", "columbus", true)],
    );
    let when = |task: Task, a: &str, b: &str| Task {
        respond: vec![Response {
            trigger: a.into(),
            target: b.into(),
        }],
        ..task
    };
    let cfg = Config::default();
    type Case<'a> = (&'a str, &'a str, Task, Result<Vec<&'a str>, &'a str>);
    let cases: Vec<Case> = vec![
        (
            "around the trigger",
            "columbus",
            when(go("kibo"), "harmony", "columbus"),
            Ok(vec!["kibo-columbus"]),
        ),
        (
            "ends in the trigger",
            "columbus",
            when(go("harmony"), "harmony", "kibo"),
            Err("EndsInTrigger { region: \"harmony\", then: \"kibo\" }"),
        ),
        (
            "stays in the trigger",
            "kibo",
            when(Task::new(Command::Stay("kibo".into())), "kibo", "columbus"),
            Err("EndsInTrigger { region: \"kibo\", then: \"columbus\" }"),
        ),
        (
            "starts in the trigger, target avoided",
            "kibo",
            Task {
                avoid: vec!["columbus".into()],
                ..when(go("harmony"), "kibo", "columbus")
            },
            Err("ConditionAvoided { trigger: \"kibo\", target: \"columbus\" }"),
        ),
        (
            "starts in the trigger",
            "kibo",
            when(go("harmony"), "kibo", "columbus"),
            Err("realizable"),
        ),
    ];
    for (name, start, task, expected) in cases {
        let got = outcome(&diagnose(&paper, start, &task, &cfg));
        let expected = expected.map(|v| v.into_iter().map(String::from).collect::<Vec<_>>());
        assert_eq!(got, expected.map_err(String::from), "{name}");
    }
    // An object known only in a trigger region.
    let mut w = world("iss");
    w.add_fact(&Atom::object_in("laptop", "cupola").holds()).unwrap();
    let task = when(
        Task::new(Command::GoTo(Target::Object("laptop".into()))),
        "cupola",
        "unity",
    );
    assert_eq!(
        outcome(&diagnose(&w, "kibo", &task, &cfg)),
        Err("EndsInTrigger { region: \"cupola\", then: \"unity\" }".to_string())
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), ..ProptestConfig::default() })]

    /// With a standing conditional order (the route relaxation is only a guide then):
    /// realizable exactly when the solver says so, every set asked about is realizable and
    /// minimal (1,500 cases passed with `PROPTEST_CASES`), and a refusal for contradicting the order is unrealizable even with every unknown
    /// connection.
    #[test]
    fn conditional_repair_is_sound((w, (start, task), (a, b)) in random_world().prop_flat_map(|w| {
        let n = w.regions().len();
        (Just(w), random_task(n), (0..n, 0..n).prop_filter("distinct", |(a, b)| a != b))
    })) {
        use specrepair::spec::robot::Response;
        let start = format!("r{start}");
        let task = Task {
            respond: vec![Response { trigger: format!("r{a}"), target: format!("r{b}") }],
            ..task
        };
        let d = diagnose(&w, &start, &task, &Config::default());
        if matches!(d, Diagnosis::Hopeless(Reason::TargetAvoided { .. })) {
            return Ok(());
        }
        prop_assert_eq!(matches!(d, Diagnosis::Realizable(_)), realizable(&w, &start, &task), "{:?}", d);
        let every: Vec<Fact> = w
            .unknown_atoms()
            .into_iter()
            .filter(|a| matches!(a, Atom::Connected(..)))
            .map(Atom::holds)
            .collect();
        match d {
            Diagnosis::Ask(facts) => check_minimal(&w, &start, &task, &facts),
            Diagnosis::Hopeless(Reason::EndsInTrigger { .. } | Reason::ConditionAvoided { .. }) => {
                let mut all = assume(&w, &every);
                for o in all.unknown_atoms() {
                    all.add_fact(&o.holds()).unwrap();
                }
                prop_assert!(!realizable(&all, &start, &task), "refused but realizable");
            }
            _ => {}
        }
    }
}

/// A 24 × 24 grid of modules (576) whose links across the middle column are unknown: 165,000
/// candidate facts, and a route to module 575 that needs one of them.
fn big_grid() -> World {
    let n = 24;
    let across_the_middle = |i: usize, j: usize| j == i + 1 && i % n == n / 2 - 1;
    World::from_toml(&specrepair::world::topology::grid_toml(n, n, |i, j| {
        !across_the_middle(i, j)
    }))
    .expect("grid")
}

/// A cancel flag set before a diagnosis starts is seen by the steps before the first
/// synthesis, which used to ignore it: pricing every candidate fact (`repair::candidates`),
/// the route searches (`route::Graph`) and the diagnosis as a whole, which ends as out of
/// time without building a spec. On the 576-module grid the steps before the first
/// synthesis took seconds; a cancelled diagnosis now takes milliseconds of CPU (bounded here
/// by 1 s of the thread's CPU time, which load on the machine does not change much).
#[test]
fn a_cancelled_diagnosis_stops_before_synthesis() {
    use repair::{Graph, Shape};
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let w = big_grid();
    let cancel = Arc::new(AtomicBool::new(true));
    let cfg = Config {
        cancel: Some(Arc::clone(&cancel)),
        ..Config::default()
    };
    let task = go("m575");
    assert_eq!(
        repair::candidates(&w, "m0", &task, &cfg).err(),
        Some(gr1::Exceeded::Time),
        "pricing the candidates sees the flag"
    );

    let mut g = Graph::new(3, &[1.0]).with_cancel(Some(Arc::clone(&cancel)));
    g.edge(0, 1, None);
    g.edge(1, 2, Some(0));
    let to_2 = Shape::Ordered(vec![vec![(2, None)]]);
    assert_eq!(
        g.route(0, &to_2, &|_| true),
        Err(gr1::Exceeded::Time),
        "a route search sees it"
    );
    assert_eq!(g.minimal_route(0, &to_2, &|_| true), Err(gr1::Exceeded::Time));

    let cpu = gr1::work_clock();
    let d = diagnose(&w, "m0", &task, &cfg);
    let spent = gr1::work_clock().saturating_sub(cpu);
    assert!(
        matches!(d, Diagnosis::Hopeless(Reason::Budget(gr1::Exceeded::Time))),
        "{d:?}"
    );
    assert!(
        spent < std::time::Duration::from_secs(1),
        "a cancelled diagnosis took {spent:?} of CPU"
    );

    // Without the flag the same graph has its route, and the candidates are there.
    cancel.store(false, Ordering::Relaxed);
    assert_eq!(g.route(0, &to_2, &|_| true), Ok(Some(vec![0])));
    assert_eq!(g.minimal_route(0, &to_2, &|_| true), Ok(Some(vec![0])));
    let n = 24 * 24;
    let known = 2 * 24 * 23 - 24;
    assert_eq!(
        repair::candidates(&w, "m0", &task, &cfg).map(|c| c.len()),
        Ok(n * (n - 1) / 2 - known)
    );
}
