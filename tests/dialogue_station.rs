//! Truthful-operator dialogues at station scale, driven by the station's real hatch list
//! (`specs/stations/topology.toml`): on the seven-module world every start–goal pair, on the
//! 16-module station a session of five goals and the seven-hatch route to Prichal, on the
//! 40-bay map a cross-segment flight. Each must end with the robot at its goal, having
//! learned only true facts and flown only through real hatches; one transcript is a snapshot.

use specrepair::dialogue::{Conversation, converse};
use specrepair::dialogue::{Dialogue, Kind};
use specrepair::language::Grammar;
use specrepair::protocol::{Format, render};
use specrepair::world::{Atom, Knowledge, World};
use std::collections::BTreeSet;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn load(name: &str) -> (World, BTreeSet<(String, String)>) {
    let w = World::load(format!("{ROOT}/specs/worlds/{name}.toml")).expect("world");
    let h =
        specrepair::world::topology::hatches(format!("{ROOT}/specs/stations/topology.toml"), name).expect("topology");
    (w, h)
}

fn pair(a: &str, b: &str) -> (String, String) {
    if a < b {
        (a.into(), b.into())
    } else {
        (b.into(), a.into())
    }
}

/// Commands each goal in turn, answering truthfully; checks every conversation.
fn session(name: &str, start: &str, goals: &[&str]) -> (Dialogue, Vec<Conversation>) {
    let (w, truth) = load(name);
    let mut d = Dialogue::new(Grammar::builtin(), w.clone(), Some(start)).expect("dialogue");
    let is_true = |a: &Atom| specrepair::world::topology::holds(&truth, a);
    let mut out = Vec::new();
    for g in goals {
        let spoken = w.region_name(g).expect("goal region");
        let c = converse(&mut d, &format!("go to the {spoken}"), &is_true, 300);
        assert!(c.done, "{name}: {g}: {:?}", c.last());
        assert_eq!(d.location(), *g, "{name}: ended in the wrong region");
        // The flight: consecutive sensed regions are joined by real hatches.
        let mut last: Option<String> = None;
        for r in c
            .turns
            .iter()
            .flat_map(|t| &t.replies)
            .filter(|r| r.kind == Kind::Event)
        {
            let here = r
                .inputs
                .first()
                .expect("a sensed region")
                .trim_start_matches("in_")
                .to_string();
            if let Some(prev) = last.as_ref().filter(|p| **p != here) {
                assert!(
                    truth.contains(&pair(prev, &here)),
                    "{name}: flew {prev} -> {here}, no hatch"
                );
            }
            last = Some(here);
        }
        out.push(c);
    }
    // Only true facts were learned.
    for f in d.world().known_facts() {
        if let Atom::Connected(a, b) = &f.atom {
            assert_eq!(f.holds, truth.contains(&pair(a, b)), "{name}: learned {f:?}");
        }
    }
    (d, out)
}

#[test]
fn every_pair_of_the_seven_module_world() {
    let (w, truth) = load("iss");
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    let mut questions = 0;
    for s in &ids {
        for t in ids.iter().filter(|t| *t != s) {
            let (d, cs) = session("iss", s, &[t]);
            questions += cs[0].questions;
            // Every hatch the robot now knows is one it had to learn.
            let known = d.world().known_facts().iter().filter(|f| f.holds).count();
            assert!(
                cs[0].questions <= known + 1,
                "{s} -> {t}: {} questions, {known} facts",
                cs[0].questions
            );
        }
    }
    // Measured: 104 questions over the 42 pairs, each the route's hatches (the distance prior
    // of sessions 6-8: 120, one "no" on 16 pairs).
    assert!(questions <= 110, "{questions} questions");
    assert!(truth.len() == 6);
}

/// Hatches on the shortest true route from `s` to `t`.
fn route_len(truth: &BTreeSet<(String, String)>, s: &str, t: &str) -> usize {
    let mut dist = std::collections::BTreeMap::from([(s.to_string(), 0)]);
    let mut todo = std::collections::VecDeque::from([s.to_string()]);
    while let Some(r) = todo.pop_front() {
        let d = dist[&r];
        for (a, b) in truth {
            let o = if *a == r {
                b
            } else if *b == r {
                a
            } else {
                continue;
            };
            if !dist.contains_key(o) {
                dist.insert(o.clone(), d + 1);
                todo.push_back(o.clone());
            }
        }
    }
    dist[t]
}

/// Issue 12: on the 16-module station, for every start-goal pair (240), a truthful person is
/// asked at most the hatches on the true route plus 5.
#[test]
fn every_pair_of_the_full_station_within_the_route_and_five() {
    let (w, truth) = load("iss-full");
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    let mut questions = 0;
    for s in &ids {
        for t in ids.iter().filter(|t| *t != s) {
            let (_, cs) = session("iss-full", s, &[t]);
            let hatches = route_len(&truth, s, t);
            assert!(
                cs[0].questions <= hatches + 5,
                "{s} -> {t}: {} questions, {hatches} hatches on the route",
                cs[0].questions
            );
            questions += cs[0].questions;
        }
    }
    // Measured: 1,064 (the distance prior: 1,574, 62 pairs beyond the route + 5).
    assert!(questions <= 1100, "{questions} questions");
}

#[test]
fn a_session_on_the_full_station() {
    let (d, cs) = session("iss-full", "kibo", &["cupola", "beam", "quest", "zvezda", "prichal"]);
    let total: usize = cs.iter().map(|c| c.questions).sum();
    // Measured: 11 questions (the distance prior: 18).
    assert!(total <= 20, "{total} questions");
    let known: Vec<_> = d.world().known_facts().into_iter().filter(|f| f.holds).collect();
    assert!(known.len() >= 9, "{known:?}");
}

#[test]
fn seven_unknown_hatches_to_prichal() {
    let (w, _) = load("iss-full");
    let (_, cs) = session("iss-full", "kibo", &["prichal"]);
    let c = &cs[0];
    assert!(c.questions >= 7, "the route has seven hatches");
    let mut text = String::new();
    for t in &c.turns {
        text.push_str(&format!("human: {}\n", t.said));
        for r in &t.replies {
            text.push_str(&render(r, Format::Text, 0, 0.0));
        }
    }
    insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("station_prichal", text);
    });
    assert!(w.knowledge(&Atom::connected("nauka", "prichal")) == Ok(Knowledge::Unknown));
}

#[test]
fn across_the_us_segment_in_bays() {
    let (_, cs) = session("iss-bays", "kibo_bay7", &["cupola", "columbus_bay1"]);
    assert!(cs.iter().all(|c| c.questions > 0));
}
