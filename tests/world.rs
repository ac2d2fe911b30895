//! World model: loading, three-valued knowledge, the candidate queue, the Kripke structure.

use specrepair::world::*;

fn paper() -> World {
    World::kibo_harmony_columbus()
}

fn ids(atoms: &[Atom]) -> Vec<String> {
    atoms.iter().map(|a| a.to_string()).collect()
}

#[test]
fn shipped_worlds_load_from_disk_like_builtin() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/worlds");
    assert_eq!(
        World::load(format!("{dir}/kibo-harmony-columbus.toml")).unwrap(),
        paper()
    );
    assert_eq!(World::load(format!("{dir}/iss.toml")).unwrap(), World::iss());
}

#[test]
fn paper_world_has_three_regions_in_order() {
    let w = paper();
    let r: Vec<&str> = w.regions().iter().map(|r| r.id.as_str()).collect();
    assert_eq!(r, ["kibo", "harmony", "columbus"]);
    assert_eq!(w.region_name("harmony"), Some("harmony capsule"));
    assert!(w.regions().iter().all(|r| r.position_iss.is_none()));
    assert_eq!(w.robot_region(), Some("kibo"));
    assert!(w.known_facts().is_empty());
}

#[test]
fn iss_world_has_seven_modules_with_centroids() {
    let w = World::iss();
    let r: Vec<&str> = w.regions().iter().map(|r| r.id.as_str()).collect();
    assert_eq!(
        r,
        [
            "kibo",
            "harmony",
            "columbus",
            "destiny",
            "unity",
            "tranquility",
            "cupola"
        ]
    );
    assert!(w.regions().iter().all(|r| r.position_iss.is_some()));
    assert_eq!(w.region("kibo").unwrap().position_iss, Some([10.9329, -7.1647, 4.8506]));
    assert_eq!(w.object("laptop").unwrap().region, None);
    assert_eq!(w.object("dock").unwrap().region.as_deref(), Some("kibo"));
    assert_eq!(w.unknown_connections().len(), 21);
}

#[test]
fn candidate_queue_is_pairs_in_lexicographic_index_order() {
    let mut w = paper();
    assert_eq!(
        ids(&w.unknown_connections()),
        [
            "connected(kibo, harmony)",
            "connected(kibo, columbus)",
            "connected(harmony, columbus)"
        ]
    );
    // E2: kibo-harmony known; E3: harmony-columbus known.
    w.add_fact(&Atom::connected("harmony", "kibo").holds()).unwrap();
    assert_eq!(
        ids(&w.unknown_connections()),
        ["connected(kibo, columbus)", "connected(harmony, columbus)"]
    );
    let mut w = paper();
    w.add_fact(&Atom::connected("harmony", "columbus").holds()).unwrap();
    assert_eq!(
        ids(&w.unknown_connections()),
        ["connected(kibo, harmony)", "connected(kibo, columbus)"]
    );
}

#[test]
fn connected_is_unordered() {
    assert_eq!(Atom::connected("a", "b"), Atom::connected("b", "a"));
    assert_ne!(Atom::connected("a", "b"), Atom::object_in("a", "b"));
    let mut w = paper();
    w.add_fact(&Atom::connected("columbus", "kibo").fails()).unwrap();
    assert_eq!(w.knowledge(&Atom::connected("kibo", "columbus")), Ok(Knowledge::False));
}

#[test]
fn knowledge_and_updates() {
    let mut w = paper();
    let kh = Atom::connected("kibo", "harmony");
    assert_eq!(w.knowledge(&kh), Ok(Knowledge::Unknown));
    assert_eq!(w.knowledge(&Atom::connected("kibo", "kibo")), Ok(Knowledge::True));
    assert_eq!(w.add_fact(&kh.clone().holds()), Ok(Update::Added));
    assert_eq!(w.add_fact(&kh.clone().holds()), Ok(Update::Unchanged));
    assert_eq!(w.knowledge(&kh), Ok(Knowledge::True));
    assert_eq!(w.add_fact(&kh.clone().fails()), Ok(Update::Revised));
    assert_eq!(w.knowledge(&kh), Ok(Knowledge::False));
    assert_eq!(
        w.add_fact(&Atom::connected("kibo", "kibo").holds()),
        Err(FactError::SameRegion("kibo".into()))
    );
    assert_eq!(
        w.knowledge(&Atom::connected("kibo", "bridge")),
        Err(FactError::UnknownRegion("bridge".into()))
    );
    assert_eq!(
        w.add_fact(&Atom::object_in("laptop", "kibo").holds()),
        Err(FactError::UnknownObject("laptop".into()))
    );
}

#[test]
fn an_object_is_in_one_region() {
    let mut w = World::iss();
    let lk = Atom::object_in("laptop", "kibo");
    let lc = Atom::object_in("laptop", "columbus");
    assert_eq!(w.knowledge(&lk), Ok(Knowledge::Unknown));
    w.add_fact(&lk.clone().fails()).unwrap();
    assert_eq!(w.knowledge(&lk), Ok(Knowledge::False));
    assert!(!w.unknown_atoms().contains(&lk));
    assert!(w.unknown_atoms().contains(&lc));
    assert_eq!(w.add_fact(&lc.clone().holds()), Ok(Update::Added));
    assert_eq!(w.knowledge(&lk), Ok(Knowledge::False));
    assert_eq!(w.knowledge(&Atom::object_in("laptop", "cupola")), Ok(Knowledge::False));
    assert_eq!(w.object("laptop").unwrap().region.as_deref(), Some("columbus"));
    assert!(!w.unknown_atoms().iter().any(|a| matches!(a, Atom::ObjectIn(..))));
    assert_eq!(w.add_fact(&lk.clone().holds()), Ok(Update::Revised));
    assert_eq!(w.knowledge(&lc), Ok(Knowledge::False));
}

#[test]
fn hypothetical_world_leaves_the_original_alone() {
    let w = paper();
    let h = w.with_fact(&Atom::connected("kibo", "columbus").holds()).unwrap();
    assert_eq!(
        w.knowledge(&Atom::connected("kibo", "columbus")),
        Ok(Knowledge::Unknown)
    );
    assert_eq!(h.knowledge(&Atom::connected("kibo", "columbus")), Ok(Knowledge::True));
}

#[test]
fn kripke_has_self_loops_and_known_edges() {
    let mut w = paper();
    let k = w.kripke();
    assert_eq!(k.states(), ["kibo", "harmony", "columbus"]);
    assert_eq!(k.successors("kibo"), Some(vec!["kibo"]));
    assert!(k.edges().is_empty());
    w.add_fact(&Atom::connected("kibo", "harmony").holds()).unwrap();
    w.add_fact(&Atom::connected("harmony", "columbus").holds()).unwrap();
    w.add_fact(&Atom::connected("kibo", "columbus").fails()).unwrap();
    let k = w.kripke();
    assert_eq!(k.successors("harmony"), Some(vec!["kibo", "harmony", "columbus"]));
    assert_eq!(k.successor_indices(0), [0, 1]);
    assert!(k.permits("columbus", "harmony"));
    assert!(!k.permits("kibo", "columbus"));
    assert_eq!(k.successors("bridge"), None);
    assert_eq!(
        k.edges(),
        [
            ("kibo", "harmony"),
            ("harmony", "kibo"),
            ("harmony", "columbus"),
            ("columbus", "harmony")
        ]
    );
}

#[test]
fn categories() {
    assert_eq!(Atom::connected("a", "b").category(), Category::Connectivity);
    assert_eq!(Atom::object_in("a", "b").category(), Category::Spatial);
}

fn load_err(text: &str) -> String {
    World::from_toml(text).unwrap_err().to_string()
}

#[test]
fn load_errors_say_where_and_why() {
    let cases: &[(&str, &str)] = &[
        ("name = ", "line 1, column 8"),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\n",
            "line 2, column 1: missing field `name`",
        ),
        ("name = \"w\"\nbogus = 1\n", "line 2, column 1: unknown field `bogus`"),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"a\"\n[[region]]\nid = \"a\"\nname = \"b\"\n",
            "id \"a\" is declared twice",
        ),
        (
            "name = \"w\"\n[[object]]\nid = \"o\"\nname = \"o\"\nregion = \"x\"\n",
            "object \"o\" is in unknown region \"x\"",
        ),
        (
            "name = \"w\"\n[[connection]]\nbetween = [\"a\", \"b\"]\nconnected = true\n",
            "no region \"a\"",
        ),
        ("name = \"w\"\nrobot = \"z\"\n", "robot: no region \"z\""),
        ("name = \"w\"\nhome = \"dock\"\n", "home: no region \"dock\""),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\n[[region]]\nid = \"b\"\nname = \"beta\"\naliases = [\"Alpha\"]\n",
            "region \"b\": \"Alpha\" already names region \"a\"",
        ),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\naliases = [\" \"]\n",
            "region \"a\": an empty name or alias",
        ),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\ngoal_iss = [1.0, nan, 2.0]\n",
            "region \"a\": goal_iss is not a finite point",
        ),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\ngoal_iss = [1.0, 2.0]\n",
            "line 5",
        ),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\ngoal_iss = [1.0, 2.0, 3.0, 4.0]\n",
            "line 5, column 12: invalid length 4, expected 3 numbers",
        ),
        (
            "name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\nposition_iss = [1.0, 2.0, 3.0, 4.0]\n",
            "line 5, column 16: invalid length 4, expected 3 numbers",
        ),
    ];
    for (text, want) in cases {
        let got = load_err(text);
        assert!(got.contains(want), "{text:?}: {got:?} lacks {want:?}");
    }
    let e = World::load("/nonexistent/w.toml").unwrap_err().to_string();
    assert!(e.starts_with("/nonexistent/w.toml: "), "{e}");
}

/// A region's `goal_attitude` is a unit quaternion `[x, y, z, w]` (body to ISS): finite, its
/// squared norm within `QUATERNION_NORM2_TOLERANCE` of 1, normalised; anything else is refused
/// naming the region, and a wrong length (also a longer array, which serde would cut) by the
/// line and column it is on.
#[test]
fn goal_attitudes_are_unit_quaternions() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // (the value in the file, the quaternion read or the error's text)
    let cases: &[(&str, Result<[f64; 4], &str>)] = &[
        ("[0.0, 0.0, 0.0, 1.0]", Ok([0.0, 0.0, 0.0, 1.0])),
        ("[0, 0, 0.7071068, 0.7071068]", Ok([0.0, 0.0, h, h])),
        // Typed to three decimals: |q|^2 = 0.9997, normalised.
        ("[0.0, 0.0, 0.707, 0.707]", Ok([0.0, 0.0, h, h])),
        ("[0.0, 0.0, -1.0, 0.0]", Ok([0.0, 0.0, -1.0, 0.0])),
        // |q|^2 = 1.0099 and 0.9901: just inside.
        ("[0.0, 0.0, 0.0, 1.00494]", Ok([0.0, 0.0, 0.0, 1.0])),
        ("[0.0, 0.0, 0.0, 0.99504]", Ok([0.0, 0.0, 0.0, 1.0])),
        // |q|^2 = 1.0201 and 0.9801: just outside.
        (
            "[0.0, 0.0, 0.0, 1.01]",
            Err("region \"a\": goal_attitude is not a unit quaternion [x, y, z, w]: its norm is 1.0100"),
        ),
        (
            "[0.0, 0.0, 0.0, 0.99]",
            Err("region \"a\": goal_attitude is not a unit quaternion [x, y, z, w]: its norm is 0.9900"),
        ),
        (
            "[0.0, 0.0, 0.0, 0.0]",
            Err("region \"a\": goal_attitude is not a unit quaternion [x, y, z, w]: its norm is 0.0000"),
        ),
        (
            "[1.0, 1.0, 1.0, 1.0]",
            Err("region \"a\": goal_attitude is not a unit quaternion [x, y, z, w]: its norm is 2.0000"),
        ),
        (
            "[0.0, nan, 0.0, 1.0]",
            Err("region \"a\": goal_attitude is not a finite quaternion"),
        ),
        (
            "[0.0, 0.0, inf, 1.0]",
            Err("region \"a\": goal_attitude is not a finite quaternion"),
        ),
        (
            "[0.0, 0.0, 1.0]",
            Err("line 5, column 17: invalid length 3, expected 4 numbers"),
        ),
        (
            "[0.0, 0.0, 0.0, 1.0, 0.0]",
            Err("line 5, column 17: invalid length 5, expected 4 numbers"),
        ),
        ("\"yaw 90\"", Err("line 5, column 17")),
    ];
    for (value, want) in cases {
        let text = format!("name = \"w\"\n[[region]]\nid = \"a\"\nname = \"alpha\"\ngoal_attitude = {value}\n");
        match (World::from_toml(&text), want) {
            (Ok(w), Ok(q)) => {
                let got = w.region("a").unwrap().goal_attitude.unwrap();
                let off = got.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(off < 1e-6, "{value}: read {got:?}, want {q:?}");
                let n2: f64 = got.iter().map(|v| v * v).sum();
                assert!((n2 - 1.0).abs() < 1e-12, "{value}: not normalised");
            }
            (Err(e), Err(why)) => {
                let e = e.to_string();
                assert!(e.contains(why), "{value}: {e:?} lacks {why:?}");
            }
            (got, want) => panic!("{value}: got {got:?}, want {want:?}"),
        }
    }
    assert_eq!(QUATERNION_NORM2_TOLERANCE, 0.01);
    // No goal attitude: none (the ISS frame's axes).
    assert!(paper().regions().iter().all(|r| r.goal_attitude.is_none()));
}

/// Each known fact keeps where it came from: the world file's connections and object places
/// are `File`, what the person says is `Person`, an observation is `Observed`; unknown atoms
/// have no source.
#[test]
fn facts_keep_their_source() {
    let toml = r#"
        name = "sources"
        robot = "kibo"
        [[region]]
        id = "kibo"
        name = "kibo capsule"
        [[region]]
        id = "harmony"
        name = "harmony capsule"
        [[region]]
        id = "columbus"
        name = "columbus capsule"
        [[object]]
        id = "laptop"
        name = "laptop"
        region = "columbus"
        [[connection]]
        between = ["kibo", "harmony"]
        connected = true
    "#;
    let mut w = World::from_toml(toml).unwrap();
    let (kh, hc, kc) = (
        Atom::connected("harmony", "kibo"),
        Atom::connected("harmony", "columbus"),
        Atom::connected("kibo", "columbus"),
    );
    assert_eq!(w.source(&kh), Some(Source::File));
    assert_eq!(w.source(&Atom::object_in("laptop", "columbus")), Some(Source::File));
    // Known not to be elsewhere, from the same source.
    assert_eq!(w.source(&Atom::object_in("laptop", "kibo")), Some(Source::File));
    assert_eq!(w.source(&hc), None);
    assert_eq!(w.source(&Atom::connected("kibo", "kibo")), None);
    assert_eq!(w.source(&Atom::connected("kibo", "mir")), None);
    assert_eq!(w.add_fact(&hc.clone().holds()), Ok(Update::Added));
    assert_eq!(w.source(&hc), Some(Source::Person));
    assert_eq!(
        w.add_fact_from(&kc.clone().fails(), Source::Observed),
        Ok(Update::Added)
    );
    assert_eq!(w.source(&kc), Some(Source::Observed));
    // Saying again what the file says leaves the file its source; seeing it makes it seen.
    assert_eq!(w.add_fact(&kh.clone().holds()), Ok(Update::Unchanged));
    assert_eq!(w.source(&kh), Some(Source::File));
    assert_eq!(
        w.add_fact_from(&hc.clone().holds(), Source::Observed),
        Ok(Update::Unchanged)
    );
    assert_eq!(w.source(&hc), Some(Source::Observed));
    assert_eq!(w.known_facts().len(), 4);
    // A hypothetical world is the person's.
    let h = paper().with_fact(&kc.clone().holds()).unwrap();
    assert_eq!(h.source(&kc), Some(Source::Person));
}

/// An observation outranks what the person said (and the world file): the person's
/// contradicting fact is kept out, the world unchanged. The person still revises the file and
/// themselves; an observation revises anything, another observation included.
#[test]
fn an_observation_outranks_the_person() {
    assert!(Source::Observed.outranks(Source::Person) && Source::Observed.outranks(Source::File));
    assert!(!Source::Person.outranks(Source::File) && !Source::File.outranks(Source::Person));
    assert!(!Source::Observed.outranks(Source::Observed));
    let mut w = paper();
    let kc = Atom::connected("kibo", "columbus");
    let kh = Atom::connected("kibo", "harmony");
    w.add_fact(&kc.clone().holds()).unwrap();
    // The flight found no hatch: the observation revises the person.
    assert_eq!(
        w.add_fact_from(&kc.clone().fails(), Source::Observed),
        Ok(Update::Revised)
    );
    let seen = w.clone();
    assert_eq!(w.add_fact(&kc.clone().holds()), Ok(Update::Kept));
    assert_eq!(w, seen);
    assert_eq!(w.knowledge(&kc), Ok(Knowledge::False));
    assert_eq!(w.source(&kc), Some(Source::Observed));
    assert!(!w.kripke().permits("kibo", "columbus"));
    // Agreeing with it changes nothing.
    assert_eq!(w.add_fact(&kc.clone().fails()), Ok(Update::Unchanged));
    assert_eq!(w.source(&kc), Some(Source::Observed));
    // A new observation may revise an old one.
    assert_eq!(
        w.add_fact_from(&kc.clone().holds(), Source::Observed),
        Ok(Update::Revised)
    );
    assert_eq!(w.knowledge(&kc), Ok(Knowledge::True));
    // The person revises the person, as before.
    w.add_fact(&kh.clone().holds()).unwrap();
    assert_eq!(w.add_fact(&kh.clone().fails()), Ok(Update::Revised));
    assert_eq!(w.source(&kh), Some(Source::Person));

    // Object places: seen in one region, the person cannot put it in another, nor take it
    // out of that one; an object seen not to be somewhere stays not there when the person
    // puts it elsewhere.
    let mut w = World::iss();
    let (lk, lc, lu) = (
        Atom::object_in("laptop", "kibo"),
        Atom::object_in("laptop", "columbus"),
        Atom::object_in("laptop", "cupola"),
    );
    w.add_fact_from(&lk.clone().holds(), Source::Observed).unwrap();
    let seen = w.clone();
    assert_eq!(w.add_fact(&lc.clone().holds()), Ok(Update::Kept));
    assert_eq!(w.add_fact(&lk.clone().fails()), Ok(Update::Kept));
    assert_eq!(w, seen);
    assert_eq!(w.source(&lc), Some(Source::Observed));
    let mut w = World::iss();
    w.add_fact_from(&lk.clone().fails(), Source::Observed).unwrap();
    w.add_fact(&lc.clone().holds()).unwrap();
    assert_eq!(w.source(&lc), Some(Source::Person));
    assert_eq!(w.source(&lu), Some(Source::Person));
    assert_eq!(w.source(&lk), Some(Source::Observed));
    assert_eq!(w.add_fact(&lk.clone().holds()), Ok(Update::Kept));
    assert_eq!(w.knowledge(&lc), Ok(Knowledge::True));
    // An object the file places is the person's to move.
    let mut w = World::iss();
    let dock = w.objects().iter().find(|o| o.region.is_some()).unwrap().clone();
    let at = dock.region.clone().unwrap();
    let elsewhere = w.regions().iter().find(|r| r.id != at).unwrap().id.clone();
    assert_eq!(w.source(&Atom::object_in(&dock.id, &at)), Some(Source::File));
    assert_eq!(
        w.add_fact(&Atom::object_in(&dock.id, &elsewhere).holds()),
        Ok(Update::Revised)
    );
    assert_eq!(w.source(&Atom::object_in(&dock.id, &at)), Some(Source::Person));
}
