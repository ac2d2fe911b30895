//! Snapshots of generated artefacts a reviewer reads: the robot specs of the paper's
//! experiments (slugsin and structured export) and the strategy formats.

use specrepair::gr1::{self, Outcome};
use specrepair::language::{Command, Target};
use specrepair::repair::{self, Task};
use specrepair::spec::{slugsin, structured};
use specrepair::world::{Atom, World};

fn snap(name: &str, text: &str) {
    insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(name, text);
    });
}

fn paper_world(facts: &[(&str, &str)]) -> World {
    let mut w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/worlds/kibo-harmony-columbus.toml"
    ))
    .unwrap();
    for (a, b) in facts {
        w.add_fact(&Atom::connected(*a, *b).holds()).unwrap();
    }
    w
}

fn go(r: &str) -> Task {
    Task::new(Command::GoTo(Target::Region(r.into())))
}

/// One case: (snapshot name, known connections, start, goal).
type Case<'a> = (&'a str, &'a [(&'a str, &'a str)], &'a str, &'a str);

/// Data-driven: generated specs of the paper's experiments.
#[test]
fn paper_specs() {
    let cases: &[Case] = &[
        (
            "spec_e1",
            &[("kibo", "harmony"), ("harmony", "columbus")],
            "columbus",
            "kibo",
        ),
        ("spec_e2_unrealizable", &[("kibo", "harmony")], "kibo", "columbus"),
        (
            "spec_e2_first_hypothesis",
            &[("kibo", "harmony"), ("kibo", "columbus")],
            "kibo",
            "columbus",
        ),
        (
            "spec_e3_repaired",
            &[("harmony", "columbus"), ("harmony", "kibo")],
            "kibo",
            "columbus",
        ),
    ];
    for (name, facts, start, goal) in cases {
        let s = repair::spec_for(&paper_world(facts), start, &go(goal));
        // Valid slugsin that reads back to the same spec, and a structured export that
        // compiles back to an equivalent one (same verdict).
        let text = slugsin::write(&s);
        assert_eq!(slugsin::parse(&text).unwrap(), s);
        let exported = structured::write(&s);
        let back = structured::compile(&exported).unwrap().spec;
        let opts = repair::solver_options();
        assert_eq!(
            gr1::realizable(&back, &opts),
            gr1::realizable(&s, &opts),
            "{name}: export keeps the verdict"
        );
        snap(name, &format!("{text}\n# --- as structuredslugs ---\n{exported}"));
    }
}

#[test]
fn strategy_formats() {
    let s = repair::spec_for(
        &paper_world(&[("kibo", "harmony"), ("harmony", "columbus")]),
        "columbus",
        &go("kibo"),
    );
    let Outcome::Realizable(solved) = gr1::synthesize(&s, &repair::solver_options()) else {
        panic!("E1 is realizable")
    };
    let st = solved.strategy().unwrap();
    snap("strategy_e1_text", &st.to_slugs_text());
    snap("strategy_e1_json", &st.to_slugs_json());
    snap("strategy_e1_dot", &st.to_dot());
    let ex = gr1::explicit::Explicit::new(&s).unwrap();
    ex.check(&st, gr1::Semantics::Robotics).unwrap();
}

#[test]
fn counterstrategy_format() {
    let s = repair::spec_for(&paper_world(&[("kibo", "harmony")]), "kibo", &go("columbus"));
    let opts = gr1::Options {
        cooperative: false,
        ..repair::solver_options()
    };
    let Outcome::Unrealizable(solved) = gr1::synthesize(&s, &opts) else {
        panic!("E2 before repair is unrealizable")
    };
    snap("counterstrategy_e2", &solved.counterstrategy().unwrap().to_slugs_text());
}

/// One conditional case: (snapshot name, known connections, start, command, the standing
/// conditional orders (trigger, target), realizable).
type Conditional<'a> = (
    &'a str,
    &'a [(&'a str, &'a str)],
    &'a str,
    Command,
    &'a [(&'a str, &'a str)],
    bool,
);

/// Data-driven: specs with standing conditional orders ("whenever you are in A, go to B":
/// one `owe_k` memory output each) in the paper's world, their verdicts, and a check of each
/// realizable one's strategy by the explicit checker. The verdicts are the reference slugs'
/// (a188d83, `--sysInitRoboticsSemantics` on the snapshots' slugsin, session 10).
#[test]
fn conditional_specs() {
    use specrepair::spec::robot::Response;
    let r = |x: &str| Target::Region(x.into());
    let cases: Vec<Conditional> = vec![
        // From columbus to kibo, but harmony (on the only way) sends the robot back to
        // columbus: it never gets through.
        (
            "spec_conditional_unrealizable",
            &[("kibo", "harmony"), ("harmony", "columbus")],
            "columbus",
            Command::GoTo(r("kibo")),
            &[("harmony", "columbus")],
            false,
        ),
        // With kibo–columbus the robot flies around harmony.
        (
            "spec_conditional_repaired",
            &[("kibo", "harmony"), ("harmony", "columbus"), ("kibo", "columbus")],
            "columbus",
            Command::GoTo(r("kibo")),
            &[("harmony", "columbus")],
            true,
        ),
        // A patrol through the trigger: each lap goes on to columbus (¬owe_0 is a goal).
        (
            "spec_conditional_patrol",
            &[("kibo", "harmony"), ("harmony", "columbus")],
            "kibo",
            Command::Patrol(vec![r("kibo"), r("harmony")]),
            &[("harmony", "columbus")],
            true,
        ),
        // Starting in the trigger: the visit is owed at once, then the goal.
        (
            "spec_conditional_start_in_trigger",
            &[("kibo", "harmony"), ("harmony", "columbus")],
            "kibo",
            Command::GoTo(r("harmony")),
            &[("kibo", "columbus")],
            true,
        ),
    ];
    let opts = repair::solver_options();
    for (name, facts, start, command, orders, realizable) in cases {
        let task = Task {
            respond: orders
                .iter()
                .map(|(a, b)| Response {
                    trigger: a.to_string(),
                    target: b.to_string(),
                })
                .collect(),
            ..Task::new(command)
        };
        let s = repair::spec_for(&paper_world(facts), start, &task);
        let text = slugsin::write(&s);
        assert_eq!(slugsin::parse(&text).unwrap(), s);
        match gr1::synthesize(&s, &opts) {
            Outcome::Realizable(solved) => {
                assert!(realizable, "{name}: realizable");
                let st = solved.strategy().unwrap();
                gr1::explicit::Explicit::new(&s)
                    .unwrap()
                    .check(&st, gr1::Semantics::Robotics)
                    .unwrap();
            }
            Outcome::Unrealizable(_) => assert!(!realizable, "{name}: unrealizable"),
            Outcome::BudgetExceeded { .. } => panic!("{name}: budget"),
        }
        snap(name, &format!("# realizable: {realizable}\n{text}"));
    }
}
