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
    ];
    for (text, want) in cases {
        let got = load_err(text);
        assert!(got.contains(want), "{text:?}: {got:?} lacks {want:?}");
    }
    let e = World::load("/nonexistent/w.toml").unwrap_err().to_string();
    assert!(e.starts_with("/nonexistent/w.toml: "), "{e}");
}
