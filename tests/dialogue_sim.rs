//! The paper's experiments flown in the simulators: the same dialogue and events as on the
//! world model, the robot ends at rest at the goal centroid (within the flight mode's position
//! tolerance, slower than the stopping threshold) in both engines, and impossible moves stop
//! with a `failure` reply while the dialogue goes on.

use specrepair::adapters::{SimKind, SimPlantFactory};
use specrepair::dialogue::{Dialogue, Kind, Reply};
use specrepair::language::Grammar;
use specrepair::sim::Station;
use specrepair::world::World;

fn paper_world() -> World {
    World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/worlds/kibo-harmony-columbus.toml"
    ))
    .unwrap()
}

fn talk(kind: Option<SimKind>, start: &str, lines: &[&str], trajectory: Option<std::path::PathBuf>) -> Vec<Reply> {
    let mut d = Dialogue::new(Grammar::builtin(), paper_world(), Some(start)).unwrap();
    if let Some(k) = kind {
        d = d.with_plants(Box::new(SimPlantFactory::new(k, 0.0, trajectory)));
    }
    let mut all = Vec::new();
    for l in lines {
        d.handle(l, &mut |r| all.push(r));
    }
    all
}

fn of_kind(r: &[Reply], kind: Kind) -> Vec<String> {
    r.iter().filter(|x| x.kind == kind).map(|x| x.text.clone()).collect()
}

fn events(r: &[Reply]) -> Vec<String> {
    of_kind(r, Kind::Event)
}

const E1: &[&str] = &[
    "the kibo capsule is connected to the harmony capsule",
    "the harmony capsule is connected to the columbus capsule",
    "go to the kibo capsule",
];
const E2: &[&str] = &[
    "the kibo capsule is connected to the harmony capsule",
    "go to the columbus capsule",
    "no",
    "yes",
];

/// Position and velocity of the trajectory's last row (columns as `PhysicalPlant::csv`).
fn end_state(csv: &str) -> ([f64; 3], [f64; 3]) {
    let last = csv.lines().last().unwrap();
    let f: Vec<f64> = last.split(',').skip(1).take(10).map(|x| x.parse().unwrap()).collect();
    ([f[0], f[1], f[2]], [f[7], f[8], f[9]])
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Flies the dialogue and returns the end position; checks events, `done`, and that the robot
/// ends within the nominal flight mode's position tolerance of the goal centroid with a speed
/// below the stopping threshold.
fn flown(kind: SimKind, name: &str, start: &str, lines: &[&str], goal: &str) -> [f64; 3] {
    let gnc = specrepair::sim::GncConfig::default_astrobee().unwrap();
    let tolerance_m = gnc.flight_mode("nominal").unwrap().tolerance_pos_m;
    let csv_path = std::env::temp_dir().join(format!("specrepair-{name}-{}.csv", std::process::id()));
    let abstract_run = talk(None, start, lines, None);
    let physical = talk(Some(kind), start, lines, Some(csv_path.clone()));
    assert!(of_kind(&physical, Kind::Failure).is_empty(), "{name}: {physical:?}");
    assert_eq!(
        events(&physical),
        events(&abstract_run),
        "{name}: same events as on the world model"
    );
    assert_eq!(
        physical.last().map(|r| r.kind),
        Some(Kind::Done),
        "{name}: {physical:?}"
    );
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let (p, v) = end_state(&csv);
    let c = Station::default_iss().unwrap().centroid(goal).unwrap();
    let d = norm([p[0] - c.x, p[1] - c.y, p[2] - c.z]);
    assert!(d <= tolerance_m, "{name}: ended {d:.3} m from the {goal} centroid");
    assert!(
        norm(v) < gnc.stopping_vel_thresh_m_s,
        "{name}: still moving at {:.4} m/s",
        norm(v)
    );
    let _ = std::fs::remove_file(csv_path);
    p
}

#[test]
fn e1_builtin() {
    flown(SimKind::Builtin, "e1-builtin", "columbus", E1, "kibo");
}

#[test]
fn e2_builtin() {
    flown(SimKind::Builtin, "e2-builtin", "kibo", E2, "columbus");
}

/// PyBullet flies E2 like the built-in simulator: the same events, and the two end states
/// agree to 1 cm. The bridge models the station's walls; the plant checks the bridge's contact
/// count after every tick and stops with a `failure` at the first contact, so `done` without
/// a failure means the count stayed zero for the whole flight.
#[test]
fn e2_pybullet() {
    let python = specrepair::adapters::python_from_env();
    let pybullet = flown(SimKind::PyBullet { python }, "e2-pybullet", "kibo", E2, "columbus");
    let builtin = flown(SimKind::Builtin, "e2-builtin-vs-pybullet", "kibo", E2, "columbus");
    let gap = norm([0, 1, 2].map(|k| pybullet[k] - builtin[k]));
    assert!(gap < 0.01, "end states {gap:.4} m apart: {pybullet:?} vs {builtin:?}");
}

/// The person claims a connection no hatch provides: the executor refuses to fly through the
/// wall and says so in a `failure`; the robot learns that the two are not connected (an
/// observation outranks what the person said), says so, and goes on with the command: with
/// another known way it flies it, without one it asks.
#[test]
fn impossible_move_is_learned_from() {
    type Case<'a> = (&'a [&'a str], &'a str, &'a str);
    let cases: &[Case] = &[
        (
            &[
                "the kibo capsule is connected to the columbus capsule",
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the columbus capsule",
                "go to the columbus capsule",
            ],
            "done: i am in the columbus capsule",
            "in_columbus go_columbus",
        ),
        (
            &[
                "the kibo capsule is connected to the columbus capsule",
                "go to the columbus capsule",
            ],
            "is the kibo capsule connected to the harmony capsule?",
            "in_kibo go_columbus",
        ),
    ];
    for (lines, last, last_event) in cases {
        let r = talk(Some(SimKind::Builtin), "kibo", lines, None);
        let failures = of_kind(&r, Kind::Failure);
        assert_eq!(failures.len(), 1, "{r:?}");
        assert!(failures[0].contains("no hatch joins them"), "{r:?}");
        assert!(of_kind(&r, Kind::Error).is_empty(), "{r:?}");
        let failure = r.iter().position(|x| x.kind == Kind::Failure).unwrap();
        assert!(!r[failure].end_of_turn, "the turn goes on: {r:?}");
        assert_eq!(
            r[failure + 1].text,
            "i found no hatch from the kibo capsule to the columbus capsule: i now know they are not connected, and i will look for another way"
        );
        let end = r.last().unwrap();
        assert!(end.end_of_turn && end.text == *last, "{r:?}");
        assert_eq!(events(&r).last().map(String::as_str), Some(*last_event), "{r:?}");
    }
}

/// What the flight showed outranks what the person says afterwards: told again that kibo and
/// columbus are connected, the robot keeps what it saw (one `info` sentence, nothing recorded),
/// asks its pending question again in the same turn, and `:world` lists the connection as seen
/// in flight, a statement that reads back as the fact it states.
#[test]
fn an_observation_outranks_the_person() {
    let r = talk(
        Some(SimKind::Builtin),
        "kibo",
        &[
            "the kibo capsule is connected to the columbus capsule",
            "go to the columbus capsule",
            "the kibo capsule is connected to the columbus capsule",
            ":world",
            "yes",
            "yes",
        ],
        None,
    );
    assert!(of_kind(&r, Kind::Error).is_empty(), "{r:?}");
    assert_eq!(of_kind(&r, Kind::Failure).len(), 1, "{r:?}");
    let question = "is the kibo capsule connected to the harmony capsule?";
    let kept = "i keep what i saw in flight: the kibo capsule is not connected to the columbus capsule";
    let k = r
        .iter()
        .position(|x| x.text == kept)
        .expect("the kept-observation sentence");
    assert_eq!(r[k].kind, Kind::Info, "{r:?}");
    assert!(!r[k].end_of_turn, "the turn goes on: {r:?}");
    assert_eq!(
        (r[k + 1].kind, r[k + 1].text.as_str()),
        (Kind::Question, question),
        "{r:?}"
    );
    assert!(r[k + 1].end_of_turn, "{r:?}");
    // The second statement was not acknowledged: only the first one was.
    assert_eq!(of_kind(&r, Kind::Ack).len(), 1, "{r:?}");
    let world = &r[k + 2].text;
    assert!(world.starts_with("world kibo-harmony-columbus"), "{world}");
    let seen: Vec<&str> = world
        .lines()
        .filter_map(|l| l.strip_prefix("seen in flight: "))
        .collect();
    assert_eq!(
        seen,
        ["the kibo capsule is not connected to the columbus capsule"],
        "{world}"
    );
    assert!(
        !world.contains("the kibo capsule is connected to the columbus capsule"),
        "{world}"
    );
    let fact = specrepair::world::Atom::connected("kibo", "columbus").fails();
    assert_eq!(
        specrepair::language::understand(&Grammar::builtin(), &paper_world(), seen[0]),
        Ok(specrepair::language::Symbol::Declare(fact))
    );
    // The command goes on with the answers, over harmony.
    assert_eq!(
        r.last().map(|x| x.text.as_str()),
        Some("done: i am in the columbus capsule"),
        "{r:?}"
    );
    assert_eq!(
        events(&r).last().map(String::as_str),
        Some("in_columbus go_columbus"),
        "{r:?}"
    );
}

/// A bridge that cannot start (no interpreter) is a `failure` after the plan, not a crash.
#[test]
fn missing_python_is_reported() {
    let r = talk(
        Some(SimKind::PyBullet {
            python: "/nonexistent/python3".into(),
        }),
        "kibo",
        &[
            "the kibo capsule is connected to the harmony capsule",
            "go to the harmony capsule",
            "where are you?",
        ],
        None,
    );
    let k = r.iter().position(|x| x.kind == Kind::Failure).expect("a failure reply");
    assert!(r[k].text.contains("/nonexistent/python3"), "{}", r[k].text);
    assert_eq!(r[k - 1].kind, Kind::Plan, "{r:?}");
    assert_eq!(r.last().unwrap().text, "i am in the kibo capsule");
}

/// A plant that dies mid-run (like a killed bridge) gives a `failure`; the next command gets
/// a fresh plant from the factory.
#[test]
fn dead_plant_is_replaced_on_next_command() {
    use specrepair::executor::PlantFactory;
    use specrepair::executor::{ExecError, Plant};
    struct Flaky {
        at: String,
        dies: bool,
    }
    impl Plant for Flaky {
        fn location(&self) -> String {
            self.at.clone()
        }
        fn advance(&mut self, target: &str) -> Result<String, ExecError> {
            if self.dies && target != self.at {
                return Err(ExecError::Sim("simulator failed: bridge exited (signal 9)".into()));
            }
            self.at = target.to_string();
            Ok(self.at.clone())
        }
    }
    struct Factory(usize);
    impl PlantFactory for Factory {
        fn make(&mut self, start: &str, _world: &World) -> Result<Box<dyn Plant + Send>, ExecError> {
            self.0 += 1;
            Ok(Box::new(Flaky {
                at: start.to_string(),
                dies: self.0 == 1,
            }))
        }
    }
    let mut d = Dialogue::new(Grammar::builtin(), paper_world(), Some("kibo"))
        .unwrap()
        .with_plants(Box::new(Factory(0)));
    let mut r = Vec::new();
    for l in [
        "the kibo capsule is connected to the harmony capsule",
        "go to the harmony capsule",
        "go to the harmony capsule",
    ] {
        d.handle(l, &mut |x| r.push(x));
    }
    assert!(
        of_kind(&r, Kind::Failure).iter().any(|e| e.contains("bridge exited")),
        "{r:?}"
    );
    assert_eq!(r.last().unwrap().kind, Kind::Done, "{r:?}");
    assert_eq!(d.location(), "harmony");
}

/// The executor tells each move where the robot goes next and settles once, at the end: a
/// plant that records its calls, on E1 and E2.
#[test]
fn moves_know_the_next_region_and_the_run_ends_settled() {
    use specrepair::executor::PlantFactory;
    use specrepair::executor::{ExecError, Plant};
    use std::sync::{Arc, Mutex};
    type Log = Arc<Mutex<Vec<String>>>;
    struct Recorder {
        at: String,
        log: Log,
    }
    impl Plant for Recorder {
        fn location(&self) -> String {
            self.at.clone()
        }
        fn advance(&mut self, target: &str) -> Result<String, ExecError> {
            self.advance_then(target, None)
        }
        fn advance_then(&mut self, target: &str, then: Option<&str>) -> Result<String, ExecError> {
            self.log
                .lock()
                .unwrap()
                .push(format!("{target} then {}", then.unwrap_or("-")));
            self.at = target.to_string();
            Ok(self.at.clone())
        }
        fn settle(&mut self) -> Result<(), ExecError> {
            self.log.lock().unwrap().push(format!("settle in {}", self.at));
            Ok(())
        }
    }
    struct Factory(Log);
    impl PlantFactory for Factory {
        fn make(&mut self, start: &str, _world: &World) -> Result<Box<dyn Plant + Send>, ExecError> {
            Ok(Box::new(Recorder {
                at: start.to_string(),
                log: self.0.clone(),
            }))
        }
    }
    let cases: [(&str, &[&str], &[&str]); 2] = [
        (
            "columbus",
            E1,
            &[
                "columbus then harmony",
                "harmony then kibo",
                "harmony then kibo",
                "kibo then -",
                "settle in kibo",
            ],
        ),
        (
            "kibo",
            E2,
            &[
                "kibo then harmony",
                "harmony then columbus",
                "harmony then columbus",
                "columbus then -",
                "settle in columbus",
            ],
        ),
    ];
    for (start, lines, expected) in cases {
        let log: Log = Arc::default();
        let mut d = Dialogue::new(Grammar::builtin(), paper_world(), Some(start))
            .unwrap()
            .with_plants(Box::new(Factory(log.clone())));
        let mut r = Vec::new();
        for l in lines {
            d.handle(l, &mut |x| r.push(x));
        }
        assert_eq!(r.last().map(|x| x.kind), Some(Kind::Done), "{r:?}");
        assert_eq!(*log.lock().unwrap(), expected, "{start}");
    }
}

/// A world file's `goal_attitude` (`[x, y, z, w]`, body to ISS) is how a flight that ends in
/// that region faces when `done` comes: E2 into Columbus with a 90° yaw ends within the flight
/// mode's `tolerance_att` of it (the trajectory CSV's last `qx,qy,qz,qw`), at the goal point,
/// in both engines; `:world` says the goal.
#[test]
fn world_goal_attitudes_are_how_flights_end() {
    let builtin = turned_flight(SimKind::Builtin, "builtin");
    let python = specrepair::adapters::python_from_env();
    let pybullet = turned_flight(SimKind::PyBullet { python }, "pybullet");
    let gap = norm([0, 1, 2].map(|k| pybullet[k] - builtin[k]));
    assert!(gap < 0.01, "end states {gap:.4} m apart: {pybullet:?} vs {builtin:?}");
}

/// E2 with Columbus's goal attitude a 90° yaw, flown in `kind`: the end position, after the
/// attitude and the goal point are checked.
fn turned_flight(kind: SimKind, name: &str) -> [f64; 3] {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/worlds/kibo-harmony-columbus.toml"
    ))
    .unwrap();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let world = World::from_toml(&text.replace(
        "id = \"columbus\"\n",
        &format!("id = \"columbus\"\ngoal_attitude = [0.0, 0.0, {h}, {h}]\n"),
    ))
    .unwrap();
    let csv_path = std::env::temp_dir().join(format!("specrepair-attitude-{name}-{}.csv", std::process::id()));
    let mut d = Dialogue::new(Grammar::builtin(), world, Some("kibo"))
        .unwrap()
        .with_plants(Box::new(SimPlantFactory::new(kind, 0.0, Some(csv_path.clone()))));
    let mut r = Vec::new();
    for l in E2 {
        d.handle(l, &mut |x| r.push(x));
    }
    assert_eq!(r.last().map(|x| x.kind), Some(Kind::Done), "{name}: {r:?}");
    assert_eq!(events(&r), events(&talk(None, "kibo", E2, None)), "{name}");
    let mut world = Vec::new();
    d.handle(":world", &mut |x| world.push(x.text));
    assert!(
        world
            .iter()
            .any(|t| t.contains("in the columbus capsule: facing [0, 0, 0.7071, 0.7071]")),
        "{name}: {world:?}"
    );
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let _ = std::fs::remove_file(&csv_path);
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .skip(4)
        .take(4)
        .map(|x| x.parse().unwrap())
        .collect();
    // The angle between two unit quaternions: 2 acos |<a, b>|.
    let dot = (last[2] * h + last[3] * h).abs().min(1.0);
    let error_rad = 2.0 * dot.acos();
    let gnc = specrepair::sim::GncConfig::default_astrobee().unwrap();
    let mode = gnc.flight_mode("nominal").unwrap();
    assert!(
        error_rad <= mode.tolerance_att_rad,
        "{name}: ended {error_rad:.4} rad off: {last:?}"
    );
    let (p, _) = end_state(&csv);
    let c = Station::default_iss().unwrap().centroid("columbus").unwrap();
    assert!(
        norm([p[0] - c.x, p[1] - c.y, p[2] - c.z]) <= mode.tolerance_pos_m,
        "{name}"
    );
    p
}

/// A world file's `goal_iss` is where a flight that ends in that region comes to rest; a goal
/// outside the module is a `failure` naming the region when the flight would start.
#[test]
fn world_goal_points_are_where_flights_end() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/worlds/kibo-harmony-columbus.toml"
    ))
    .unwrap();
    let with_goal = |goal: &str| {
        World::from_toml(&text.replace(
            "id = \"columbus\"\n",
            &format!("id = \"columbus\"\ngoal_iss = {goal}\n"),
        ))
        .unwrap()
    };
    let fly = |world: World| {
        let csv = std::env::temp_dir().join(format!("specrepair-goal-{}.csv", std::process::id()));
        let mut d = Dialogue::new(Grammar::builtin(), world, Some("kibo"))
            .unwrap()
            .with_plants(Box::new(SimPlantFactory::new(SimKind::Builtin, 0.0, Some(csv.clone()))));
        let mut r = Vec::new();
        for l in E2 {
            d.handle(l, &mut |x| r.push(x));
        }
        (r, std::fs::read_to_string(&csv).unwrap_or_default())
    };
    let goal = [10.9, 5.9, 4.85];
    let (r, csv) = fly(with_goal(&format!("{goal:?}")));
    assert_eq!(r.last().map(|x| x.kind), Some(Kind::Done), "{r:?}");
    let (p, _) = end_state(&csv);
    let d = norm([0, 1, 2].map(|k| p[k] - goal[k]));
    assert!(d <= 0.2, "ended {d:.3} m from the goal point");
    let (r, _) = fly(with_goal("[10.9, 30.0, 4.85]"));
    let failures = of_kind(&r, Kind::Failure);
    assert!(
        failures.len() == 1 && failures[0].contains("world region columbus") && failures[0].contains("goal"),
        "{r:?}"
    );
    assert_eq!(r.last().map(|x| x.kind), Some(Kind::Failure), "{r:?}");
}
