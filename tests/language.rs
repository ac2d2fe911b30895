//! Language: understanding (data-driven one-liners), error messages, generation round trips
//! and snapshots of parse trees and generated questions.

use specrepair::language::*;
use specrepair::world::*;

fn show(s: &Symbol) -> String {
    let t = |x: &Target| match x {
        Target::Region(r) => r.clone(),
        Target::Object(o) => format!("object {o}"),
    };
    let list = |xs: &[Target]| xs.iter().map(t).collect::<Vec<_>>().join(", ");
    match s {
        Symbol::Declare(f) => format!("declare {f}"),
        Symbol::DeclareAll(fs) => format!(
            "declare {}",
            fs.iter().map(ToString::to_string).collect::<Vec<_>>().join("; ")
        ),
        Symbol::Ask(a) => format!("ask {a}"),
        Symbol::Answer(b) => format!("answer {b}"),
        Symbol::Unsure => "unsure".to_string(),
        Symbol::Query(QueryKind::WhereAreYou) => "query where".to_string(),
        Symbol::Query(QueryKind::AreYouIn(r)) => format!("query in {r}"),
        Symbol::Query(QueryKind::RouteTo(r)) => format!("query route {r}"),
        Symbol::Query(QueryKind::RouteFrom(a, b)) => format!("query route {a} to {b}"),
        Symbol::Query(QueryKind::ObjectsIn(r)) => format!("query objects {r}"),
        Symbol::Query(QueryKind::WhereIs(o)) => format!("query where {o}"),
        Symbol::Query(QueryKind::ConnectedTo(r)) => format!("query connected {r}"),
        Symbol::Query(QueryKind::Regions) => "query regions".to_string(),
        Symbol::Query(QueryKind::World) => "query world".to_string(),
        Symbol::Query(QueryKind::Help) => "query help".to_string(),
        Symbol::Query(QueryKind::Doing) => "query doing".to_string(),
        Symbol::Query(QueryKind::About(x)) => format!("query about {}", t(x)),
        Symbol::Command(Command::GoTo(x)) => format!("go {}", t(x)),
        Symbol::Command(Command::Visit(xs)) => format!("visit {}", list(xs)),
        Symbol::Command(Command::Patrol(xs)) => format!("patrol {}", list(xs)),
        Symbol::Command(Command::Avoid(r)) => format!("avoid {r}"),
        Symbol::Command(Command::AvoidAlways(r)) => format!("always avoid {r}"),
        Symbol::Command(Command::Allow(r)) => format!("allow {r}"),
        Symbol::Command(Command::Stay(r)) => format!("stay {r}"),
        Symbol::Command(Command::Whenever { trigger, target }) => format!("whenever {trigger} go {target}"),
        Symbol::Command(Command::Forget(None)) => "forget conditions".to_string(),
        Symbol::Command(Command::Forget(Some(r))) => format!("forget conditions about {r}"),
        Symbol::Social(Social::Hello) => "social hello".to_string(),
        Symbol::Social(Social::Thanks) => "social thanks".to_string(),
        Symbol::Social(Social::Praise) => "social praise".to_string(),
        Symbol::Social(Social::Bye) => "social bye".to_string(),
    }
}

fn understood(world: &World, input: &str) -> String {
    match understand(&Grammar::builtin(), world, input) {
        Ok(s) => show(&s),
        Err(e) => format!("error: {e}"),
    }
}

/// Understand `input` in the ISS world and compare with `expected`.
#[track_caller]
fn check(input: &str, expected: &str) {
    assert_eq!(understood(&World::iss(), input), expected, "input: {input:?}");
}

/// The same in the paper's three-module world.
#[track_caller]
fn check_paper(input: &str, expected: &str) {
    assert_eq!(
        understood(&World::kibo_harmony_columbus(), input),
        expected,
        "input: {input:?}"
    );
}

#[test]
fn declaratives() {
    check(
        "the kibo capsule is connected to the harmony capsule",
        "declare connected(kibo, harmony)",
    );
    check(
        "The Kibo capsule is connected to the Harmony capsule.",
        "declare connected(kibo, harmony)",
    );
    check(
        "the harmony capsule is connected to the columbus capsule",
        "declare connected(harmony, columbus)",
    );
    check(
        "the kibo capsule is not connected to the columbus capsule",
        "declare !connected(kibo, columbus)",
    );
    check(
        "the kibo capsule isn't connected to the columbus capsule",
        "declare !connected(kibo, columbus)",
    );
    check(
        "the kibo capsule isn’t connected to the columbus capsule",
        "declare !connected(kibo, columbus)",
    );
    check("jem is connected to node 2", "declare connected(kibo, harmony)");
    check(
        "the kibo module is joined to harmony",
        "declare connected(kibo, harmony)",
    );
    check(
        "the japanese experiment module is linked with node two",
        "declare connected(kibo, harmony)",
    );
    check("the lab is connected to node 1", "declare connected(destiny, unity)");
    check(
        "the u.s. lab is connected to the unity node",
        "declare connected(destiny, unity)",
    );
    check(
        "node 3 is connected to the cupola",
        "declare connected(tranquility, cupola)",
    );
    check("the laptop is in the kibo capsule", "declare in(laptop, kibo)");
    check(
        "the laptop is not in the columbus capsule",
        "declare !in(laptop, columbus)",
    );
    check("the computer is inside jem", "declare in(laptop, kibo)");
    check(
        "  THE   LAPTOP is in   the Columbus Capsule!!! ",
        "declare in(laptop, columbus)",
    );
}

#[test]
fn commands() {
    check("go to the columbus capsule", "go columbus");
    check("Go to the Columbus capsule.", "go columbus");
    check("please fly to node 2", "go harmony");
    check("go to the laptop", "go object laptop");
    check("move into the cupola", "go cupola");
    check("go to the dock", "go object dock");
    check(
        "visit the kibo capsule and then the columbus capsule",
        "visit kibo, columbus",
    );
    check(
        "visit kibo then harmony and then the lab",
        "visit kibo, harmony, destiny",
    );
    check("go to jem and then the laptop", "visit kibo, object laptop");
    check("visit the laptop", "visit object laptop");
    check(
        "patrol the kibo capsule and the harmony capsule",
        "patrol kibo, harmony",
    );
    check(
        "patrol node 1 and node 2 and node 3",
        "patrol unity, harmony, tranquility",
    );
    check("avoid the columbus capsule", "avoid columbus");
    check("stay out of the columbus capsule", "avoid columbus");
    check("keep out of the lab", "avoid destiny");
    check("stay in the kibo capsule", "stay kibo");
    check("remain in node 2", "stay harmony");
    // Polite and modal wrappers.
    for polite in [
        "can you go to columbus?",
        "could you please go to the columbus capsule?",
        "would you fly to columbus please",
        "i want you to go to columbus",
        "i would like you to go to columbus now",
        "i'd like you to go to columbus.",
        "please go to columbus, thanks",
        "go to columbus now",
        "go to columbus for me please",
        "kindly go to columbus",
    ] {
        check(polite, "go columbus");
    }
    check("could you visit kibo and then harmony?", "visit kibo, harmony");
    check("can you patrol node 1 and node 2 please", "patrol unity, harmony");
    check("will you stay in kibo", "stay kibo");
    check("i need you to avoid the lab", "avoid destiny");
    // Staying and patrolling said other ways.
    for (said, meaning) in [
        ("go to columbus and stay there", "stay columbus"),
        ("go to the lab and stay put", "stay destiny"),
        ("infinitely often visit kibo and harmony", "patrol kibo, harmony"),
        ("keep visiting kibo and harmony", "patrol kibo, harmony"),
        ("repeatedly visit the lab and the cupola", "patrol destiny, cupola"),
    ] {
        check(said, meaning);
    }
    // Standing orders.
    for (order, meaning) in [
        ("always avoid the lab", "always avoid destiny"),
        ("from now on avoid node 2", "always avoid harmony"),
        ("never go to the cupola", "always avoid cupola"),
        ("don't ever go to columbus", "always avoid columbus"),
        ("you may go to the lab again", "allow destiny"),
        ("you can go to the cupola now", "allow cupola"),
        ("stop avoiding node 2", "allow harmony"),
        ("it's ok to go to columbus", "allow columbus"),
    ] {
        check(order, meaning);
    }
}

#[test]
fn answers_and_queries() {
    check("yes", "answer true");
    check("Yes.", "answer true");
    check("yep", "answer true");
    check("yes it is", "answer true");
    check("yes, they are", "answer true");
    check("no", "answer false");
    check("nope", "answer false");
    check("No, it isn't.", "answer false");
    check("no it is not", "answer false");
    for yes in [
        "y",
        "ok",
        "okay",
        "sure",
        "of course",
        "right",
        "that's right",
        "true",
        "correct",
        "Sure!",
    ] {
        check(yes, "answer true");
    }
    for no in [
        "n",
        "false",
        "not at all",
        "no way",
        "definitely not",
        "it is not",
        "it isn't",
    ] {
        check(no, "answer false");
    }
    for unsure in [
        "i don't know",
        "I do not know.",
        "don't know",
        "not sure",
        "i'm not sure",
        "maybe",
        "no idea",
        "i have no idea",
        "dunno",
        "i can't say",
        "hard to say",
    ] {
        check(unsure, "unsure");
    }
    // An answer that restates the fact: the statement counts.
    check("yes, kibo is connected to harmony", "declare connected(kibo, harmony)");
    check(
        "no, the kibo capsule is not connected to the columbus capsule",
        "declare !connected(kibo, columbus)",
    );
    check("where are you?", "query where");
    check("Where are you", "query where");
    check(
        "is the kibo capsule connected to the columbus capsule?",
        "ask connected(kibo, columbus)",
    );
    check("is the laptop in the kibo capsule?", "ask in(laptop, kibo)");
    // Questions about the world model.
    for (q, meaning) in [
        ("where is the laptop?", "query where laptop"),
        ("where's the laptop", "query where laptop"),
        ("Where is the dock?", "query where dock"),
        ("what is connected to harmony?", "query connected harmony"),
        ("which modules are connected to the lab?", "query connected destiny"),
        ("what modules do you know?", "query regions"),
        ("which regions are there", "query regions"),
        ("help", "query help"),
        ("what can you do?", "query help"),
        ("where am i?", "query where"),
    ] {
        check(q, meaning);
    }
    check("where is kibo?", "error: \"kibo\" at column 10: expected an object");
}

#[test]
fn errors_say_which_word_and_what_was_expected() {
    check(
        "levitate to kibo",
        "error: unknown word \"levitate\" at column 1: expected a command verb (go, visit, patrol, avoid, stay), a noun phrase, yes/no, or a question",
    );
    // The paper's world names no home.
    check_paper(
        "go home",
        "error: \"go home\" at column 1: expected a world with a home (this one names none: a world file's `home` says where it is)",
    );
    check(
        "go to the bridge",
        "error: \"the bridge\" at column 7 is not a region or object this world knows (it knows kibo, harmony, columbus, destiny, unity, tranquility, cupola, the laptop, the dock)",
    );
    check(
        "go to the Bridge of the ship",
        "error: unexpected word \"of\" at column 18: expected a word, a noun (capsule, module), \"in\", \"and\", a noun phrase, \"please\", \"via\", \"again\", a command verb (go, visit, patrol, avoid, stay), \"avoiding\", \"to get to\", \"if\", or the end of the sentence",
    );
    // Coordinated facts: one statement, several facts (or a clear error).
    for (said, meaning) in [
        ("kibo and harmony are connected", "declare connected(kibo, harmony)"),
        (
            "columbus is connected to harmony and kibo",
            "declare connected(columbus, harmony); connected(columbus, kibo)",
        ),
        (
            "node 1 and node 3 are not connected to the cupola",
            "declare !connected(unity, cupola); !connected(tranquility, cupola)",
        ),
        (
            "the laptop and the dock are in kibo",
            "declare in(laptop, kibo); in(dock, kibo)",
        ),
        (
            "kibo and harmony are connected to columbus and the lab",
            "error: \"columbus and the lab\" at column 35: expected one region (or one subject)",
        ),
        ("kibo is connected", "error: \"kibo\" at column 1: expected two regions"),
    ] {
        check(said, meaning);
    }
    // Typos get the nearest name or word.
    for (typo, said) in [
        (
            "go to the cupolla",
            "error: \"the cupolla\" at column 7 is not a region or object this world knows (did you mean \"cupola\"?)",
        ),
        (
            "go to the harmoney capsule",
            "error: \"the harmoney capsule\" at column 7 is not a region or object this world knows (did you mean \"harmony\"?)",
        ),
        (
            "go to cupolla",
            "error: \"cupolla\" at column 7 is not a region or object this world knows (did you mean \"cupola\"?)",
        ),
        (
            "vist kibo",
            "error: unknown word \"vist\" at column 1: expected a command verb (go, visit, patrol, avoid, stay), a noun phrase, yes/no, or a question (did you mean \"visit\"?)",
        ),
        // Nothing close: no guess, the names the world knows.
        (
            "go to the zvezda module",
            "error: \"the zvezda module\" at column 7 is not a region or object this world knows (it knows kibo, harmony, columbus, destiny, unity, tranquility, cupola, the laptop, the dock)",
        ),
        (
            "go to node 22",
            "error: \"node 22\" at column 7 is not a region or object this world knows (did you mean \"node 2\"?)",
        ),
        // A word the grammar allows there, close to the one written ("too" is "to" said long).
        ("go too kibo", "go kibo"),
        (
            "go tow kibo",
            "error: unknown word \"tow\" at column 4: expected \"to\", a noun phrase, \"home\", or \"via\" (did you mean \"to\"?)",
        ),
    ] {
        check(typo, said);
    }
    check(
        "go to",
        "error: incomplete sentence after \"go to\": expected a noun phrase",
    );
    check("go kibo", "go kibo");
    check(
        "",
        "error: empty sentence: expected a command verb (go, visit, patrol, avoid, stay), a noun phrase, yes/no, or a question",
    );
    check(
        "?!.",
        "error: empty sentence: expected a command verb (go, visit, patrol, avoid, stay), a noun phrase, yes/no, or a question",
    );
    check(
        "go to the kibo capsule speedily",
        "error: unknown word \"speedily\" at column 24: expected \"and\", a noun phrase, a region, a command verb (go, visit, patrol, avoid, stay), \"please\", \"via\", \"again\", \"avoiding\", \"to get to\", \"if\", or the end of the sentence",
    );
    check(
        "the kibo capsule is blah",
        "error: unknown word \"blah\" at column 21: expected \"allowed\", \"off limits\", \"not\", \"also\", \"connected\", \"in\", or \"where\"",
    );
    check(
        "go to kibo \u{7} once",
        "error: invalid character '\\u{7}' at column 12",
    );
    // Symbols and emoji are punctuation; "&" is "and".
    check("go to kibo $ once 🚀", "go kibo");
    check("kibo & harmony are connected", "declare connected(kibo, harmony)");
    check(
        "the kibo capsule is in the harmony capsule",
        "error: \"the kibo capsule\" at column 1: expected an object",
    );
    check(
        "the laptop is connected to kibo",
        "error: \"the laptop\" at column 1: expected a region",
    );
    check(
        "avoid the laptop",
        "error: \"the laptop\" at column 7: expected a region, not an object",
    );
    check(
        "stay in kibo and harmony",
        "error: \"kibo and harmony\" at column 9: expected one region",
    );
    check(
        "yes it isn't",
        "error: \"yes it isn't\" contradicts itself: answer yes or no (did you mean \"yes\", \"no\" or \"i don't know\"?)",
    );
    check(
        "no it is",
        "error: \"no it is\" contradicts itself: answer yes or no (did you mean \"yes\", \"no\" or \"i don't know\"?)",
    );
    check_paper(
        "go to the cupola",
        "error: \"the cupola\" at column 7 is not a region or object this world knows (it knows kibo, harmony, columbus)",
    );
    check_paper(
        "go to the laptop",
        "error: \"the laptop\" at column 7 is not a region or object this world knows (it knows kibo, harmony, columbus)",
    );
    let long = "go ".repeat(100);
    check(&long, "error: sentence too long: 100 words, at most 40 are understood");
}

#[test]
fn world_names_are_words_without_a_lexicon_entry() {
    let w = World::from_toml(
        "name = \"w\"\n[[region]]\nid = \"galley\"\nname = \"galley module\"\n[[region]]\nid = \"hold\"\nname = \"cargo hold\"\n[[object]]\nid = \"wrench\"\nname = \"red wrench\"\n",
    )
    .unwrap();
    assert_eq!(understood(&w, "go to the galley module"), "go galley");
    assert_eq!(
        understood(&w, "the galley is connected to the cargo hold"),
        "declare connected(galley, hold)"
    );
    assert_eq!(understood(&w, "go to the red wrench"), "go object wrench");
    let g = Grammar::builtin();
    assert_eq!(
        generate_question(&g, &w, &Atom::connected("galley", "hold")),
        "is the galley module connected to the cargo hold?"
    );
}

fn paper_with(facts: &[(&str, &str)]) -> World {
    let mut w = World::kibo_harmony_columbus();
    for (a, b) in facts {
        w.add_fact(&Atom::connected(*a, *b).holds()).unwrap();
    }
    w
}

#[test]
fn paper_e2_questions() {
    let g = Grammar::builtin();
    let mut w = paper_with(&[("kibo", "harmony")]);
    let queue = w.unknown_connections();
    assert_eq!(
        generate_question(&g, &w, &queue[0]),
        "is the kibo capsule connected to the columbus capsule?"
    );
    w.add_fact(&queue[0].clone().fails()).unwrap();
    assert_eq!(
        generate_question(&g, &w, &queue[1]),
        "is the harmony capsule connected to the columbus capsule?"
    );
}

#[test]
fn paper_e3_question() {
    let g = Grammar::builtin();
    let w = paper_with(&[("harmony", "columbus")]);
    let queue = w.unknown_connections();
    assert_eq!(
        generate_question(&g, &w, &queue[0]),
        "is the harmony capsule connected to the kibo capsule?"
    );
}

#[test]
fn given_before_new_otherwise_world_order() {
    let g = Grammar::builtin();
    let w = World::kibo_harmony_columbus();
    let q = |w: &World, a: &str, b: &str| generate_question(&g, w, &Atom::connected(a, b));
    assert_eq!(
        q(&w, "columbus", "kibo"),
        "is the kibo capsule connected to the columbus capsule?"
    );
    let w2 = paper_with(&[("columbus", "harmony"), ("kibo", "harmony")]);
    assert_eq!(
        q(&w2, "columbus", "kibo"),
        "is the kibo capsule connected to the columbus capsule?"
    );
    let w3 = paper_with(&[("columbus", "harmony")]);
    assert_eq!(
        q(&w3, "kibo", "columbus"),
        "is the columbus capsule connected to the kibo capsule?"
    );
    let iss = World::iss();
    assert_eq!(
        generate_question(&g, &iss, &Atom::object_in("laptop", "kibo")),
        "is the laptop in the kibo capsule?"
    );
}

/// Every atom of both worlds, in several states of knowledge: the question and both statements
/// understand back to exactly the symbol they say.
#[test]
fn generation_round_trips_for_every_atom() {
    let g = Grammar::builtin();
    let worlds = [
        World::kibo_harmony_columbus(),
        paper_with(&[("kibo", "harmony")]),
        paper_with(&[("harmony", "columbus")]),
        World::iss(),
        World::iss()
            .with_fact(&Atom::connected("destiny", "unity").holds())
            .unwrap(),
    ];
    for w in &worlds {
        for atom in w.atoms() {
            let q = try_generate_question(&g, w, &atom).unwrap();
            assert_eq!(understand(&g, w, &q), Ok(Symbol::Ask(atom.clone())), "{q}");
            for holds in [true, false] {
                let fact = Fact {
                    atom: atom.clone(),
                    holds,
                };
                let s = generate_statement(&g, w, &fact).unwrap();
                assert_eq!(understand(&g, w, &s), Ok(Symbol::Declare(fact)), "{s}");
            }
        }
    }
}

#[test]
fn statements_and_replies() {
    let g = Grammar::builtin();
    let w = World::iss();
    let say = |f: Fact| generate_statement(&g, &w, &f).unwrap();
    assert_eq!(
        say(Atom::connected("kibo", "harmony").holds()),
        "the kibo capsule is connected to the harmony capsule"
    );
    assert_eq!(
        say(Atom::connected("harmony", "kibo").fails()),
        "the harmony capsule is not connected to the kibo capsule"
    );
    assert_eq!(
        say(Atom::object_in("laptop", "cupola").holds()),
        "the laptop is in the cupola"
    );
    assert_eq!(describe_location(&g, &w), "i am in the kibo capsule");
    let cmd = |c: Command| generate(&g, &w, &Symbol::Command(c)).unwrap();
    let r = |x: &str| Target::Region(x.to_string());
    assert_eq!(cmd(Command::GoTo(Target::Object("laptop".into()))), "go to the laptop");
    assert_eq!(
        cmd(Command::Visit(vec![r("kibo"), r("cupola")])),
        "visit the kibo capsule and then the cupola"
    );
    assert_eq!(
        cmd(Command::Patrol(vec![r("kibo"), r("unity")])),
        "patrol the kibo capsule and the unity capsule"
    );
    assert_eq!(cmd(Command::Avoid("columbus".into())), "avoid the columbus capsule");
    assert_eq!(cmd(Command::Stay("destiny".into())), "stay in the destiny capsule");
    assert_eq!(
        cmd(Command::Whenever {
            trigger: "kibo".into(),
            target: "unity".into()
        }),
        "if you are in the kibo capsule then go to the unity capsule"
    );
    assert_eq!(cmd(Command::Forget(None)), "forget the conditions");
    assert_eq!(
        cmd(Command::Forget(Some("cupola".into()))),
        "forget the conditions about the cupola"
    );
    assert_eq!(generate(&g, &w, &Symbol::Answer(false)).unwrap(), "no");
    assert_eq!(
        generate(&g, &w, &Symbol::Query(QueryKind::WhereAreYou)).unwrap(),
        "where are you?"
    );
    assert!(generate(&g, &w, &Symbol::Command(Command::Avoid("bridge".into()))).is_err());
    assert!(try_generate_question(&g, &w, &Atom::connected("kibo", "bridge")).is_err());
}

#[test]
fn grammar_directory_loads_like_builtin() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/grammar");
    let g = Grammar::load(dir).unwrap();
    let w = World::iss();
    let s = "visit jem and then the laptop";
    assert_eq!(understand(&g, &w, s), understand(&Grammar::builtin(), &w, s));
    let e = Grammar::load("/nonexistent").unwrap_err().to_string();
    assert!(e.starts_with("/nonexistent/grammar.txt: "), "{e}");
}

const CORPUS: &[&str] = &[
    "the kibo capsule is connected to the harmony capsule",
    "the harmony capsule is not connected to the columbus capsule",
    "the laptop is in the kibo capsule",
    "go to the columbus capsule",
    "please go to the laptop",
    "visit jem and then node 2",
    "patrol the kibo capsule and the harmony capsule",
    "avoid the columbus capsule",
    "stay out of the lab",
    "stay in the kibo capsule",
    "yes",
    "no it isn't",
    "where are you?",
    "is the kibo capsule connected to the columbus capsule?",
    "is the laptop in the cupola?",
    "go to the bridge",
];

#[test]
fn parse_tree_snapshots() {
    let g = Grammar::builtin();
    let w = World::iss();
    let mut out = String::new();
    for s in CORPUS {
        let tree = parse(&g, &w, s)
            .map(|t| t.to_string())
            .unwrap_or_else(|e| e.to_string());
        out.push_str(&format!("{s}\n  {tree}\n  {}\n", understood(&w, s)));
    }
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("parse_trees", out);
    });
}

#[test]
fn question_snapshots() {
    let g = Grammar::builtin();
    let mut out = String::new();
    for w in [
        World::kibo_harmony_columbus(),
        paper_with(&[("kibo", "harmony")]),
        World::iss(),
    ] {
        out.push_str(&format!(
            "# {} known: {:?}\n",
            w.name(),
            w.known_facts().iter().map(ToString::to_string).collect::<Vec<_>>()
        ));
        for a in w.unknown_atoms() {
            out.push_str(&format!("{a}: {}\n", generate_question(&g, &w, &a)));
        }
    }
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("questions", out);
    });
}

#[test]
fn stop_words_come_from_the_lexicon() {
    let g = Grammar::builtin();
    for s in [
        "stop",
        "Halt!",
        "cancel",
        "abort",
        "freeze",
        "stop now",
        "please stop",
        "stop moving",
        "halt here",
        "cancel that",
        "never mind",
        "scratch that",
        // Several, and a call sign or closing word around them.
        "please cancel",
        "stop stop stop",
        "wait wait stop!!",
        "nvm cancel that",
        "Astrobee, disregard last command, over.",
        "Astrobee hold position, all stop",
        "STOP STOP omg",
        // Several sentences: one stops, no other names a place or gives an order.
        "stop. STOP. u r in my face",
        "stop! what are you doing?",
        "Thank you, that is quite enough now, Astrobee; please stop right where you are.",
        // A stop, then a few words the lexicon lacks (or the stop again).
        "Whoa! Stop theer, stop!",
        "Stop! Stop immediately, pleese.",
        "stop dude",
        // A stop's word said loudly among words of no other order.
        "STOP!! Halt right where you are, in the name of all that is holy",
        "Ei stop! stop there now!!",
        "PARA PARA PARA stop!!",
        "Attention, this is an immediate stop. Stop all movement NOW, thank you.",
        "Don't stop. Wait, actually, yes, stop.",
        "HOLD IT! Stop! Stop the bidding, freeze!",
    ] {
        assert!(g.is_stop(s) && specrepair::dialogue::is_stop(s), "{s}");
    }
    for s in [
        "stop avoiding kibo",
        "go to kibo",
        "stop by the lab",
        "astrobee, over",
        "hold position",
        "please",
        "",
        "stopping",
        "Stop. Go home.",
        "stop. go to kibo",
        "stop; the lab is off limits",
        // Words the lexicon knows after the stop's word make it an order.
        "wait here",
        "cancel all conditions",
        "hold in n3",
        "stop avoiding it",
        "stop zorp kibo",
        // A stop's word that is no stop: denied, waited for, asked, a telegram's full stop.
        "never stop patrolling",
        "keep going, don't stop",
        "Don't you dare stop",
        "patrol kibo and harmony till i say stop",
        "why did you stop",
        "did you stop?",
        "stop avoiding it",
        "AFFIRMATIVE STOP",
        "REQ YOUR PRESENT POSN STOP",
        "if you see the crew, stop",
    ] {
        assert!(!g.is_stop(s) && !specrepair::dialogue::is_stop(s), "{s}");
    }
}

#[test]
fn adversarial_input_is_fast() {
    let g = Grammar::builtin();
    let w = World::iss();
    let inputs = [
        format!("visit {}kibo", "kibo and ".repeat(19)),
        format!("visit {}kibo", "the kibo capsule and then ".repeat(9)),
        format!("go to the {}", "bridge ".repeat(37)),
        format!("the {} is connected to the kibo capsule", "x ".repeat(33)),
        "and ".repeat(40),
        "the ".repeat(40),
    ];
    for s in &inputs {
        let t = std::time::Instant::now();
        let _ = understand(&g, &w, s);
        assert!(t.elapsed().as_millis() < 500, "{s}: {:?}", t.elapsed());
    }
}

#[test]
fn grammar_file_errors_name_file_and_line() {
    let dir = std::env::temp_dir().join(format!("specrepair-grammar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/grammar");
    for f in ["lexicon.toml", "generation.toml"] {
        std::fs::copy(format!("{src}/{f}"), dir.join(f)).unwrap();
    }
    let cases = [
        (
            "S -> NP\nNP -> @nosuch\n",
            "grammar.txt:2: @nosuch is not a class of lexicon.toml",
        ),
        ("S -> NQ\n", "grammar.txt:1: no rule NQ"),
        ("S = NP\n", "grammar.txt:1: cannot read"),
        ("NP -> @det\n", "no rule S"),
        (
            "S -> NP\nNP -> @det\ndescribe X \"x\"\n",
            "grammar.txt:3: describe: no rule X",
        ),
    ];
    for (text, want) in cases {
        std::fs::write(dir.join("grammar.txt"), text).unwrap();
        let e = Grammar::load(&dir).unwrap_err().to_string();
        assert!(e.contains(want), "{text:?}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A world file's `aliases` are understood like the lexicon's synonyms (the full station's
/// modules by their NASA names).
#[test]
fn world_aliases_are_understood() {
    let w = World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/worlds/iss-full.toml")).unwrap();
    for (said, meaning) in [
        ("go to quest", "go quest"),
        ("go to the airlock", "go quest"),
        ("go to the quest airlock", "go quest"),
        ("go to the service module", "go zvezda"),
        ("go to the fgb", "go zarya"),
        ("visit mrm 1 and then mrm2", "visit rassvet, poisk"),
        (
            "the pmm is connected to node 3",
            "declare connected(leonardo, tranquility)",
        ),
    ] {
        assert_eq!(understood(&w, said), meaning, "{said:?}");
    }
}

/// The operator corpus (`tests/data/utterances/operator.tsv`): lines an operator might type
/// in the seven-module world, each with what it must be understood as (`show`'s form, or
/// `stop` for the dialogue's stop words), `reject TEXT` where no understanding is right (a
/// name the world lacks, a typo, an order the robot cannot carry out: the error must contain
/// TEXT, e.g. the suggestion), or `error` (meant something that is not understood yet: the
/// line stays, so that the coverage figure is honest). Every error must propose something: a
/// "did you mean", the names the world knows, or what the grammar expected.
/// `UTTERANCES_BLESS=1` rewrites `error` lines that are now understood and `reject` lines'
/// texts from what is understood today (review the diff: a wrong understanding must never be
/// blessed).
#[test]
fn operator_corpus() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/utterances/operator.tsv");
    let text = std::fs::read_to_string(path).expect("corpus");
    let world = World::iss();
    let grammar = Grammar::builtin();
    let (mut understood_n, mut rejected_n, mut total, mut wrong) = (0, 0, 0, Vec::new());
    // Lines understood only without a few words, which the robot proposes for a yes
    // (`language::guess`): "guess READING".
    let mut guessed_n = 0;
    // Replies to a question understood by their answer first ("answer-first FORM").
    let mut answered_n = 0;
    // Lines understood without asides ("aside READING"), counted as understood.
    let mut aside_n = 0;
    // Questions understood without a few words, answered at once ("took READING"), counted
    // as understood.
    let mut took_n = 0;
    // Orders to go somewhere understood without a few words, acted on at once ("went
    // READING"), counted as understood.
    let mut went_n = 0;
    let mut blessed = String::new();
    let suggests = |e: &str| {
        e.contains("did you mean")
            || e.contains("(it knows ")
            || e.contains(": expected ")
            || e.contains("(say \"help\")")
    };
    let (mut slowest, mut spent) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
    // As meant and in all at the line that ends the sets held to 90 % (see the corpus).
    let mut held: Option<(usize, usize)> = None;
    for line in text.lines() {
        if line.starts_with(HELD_MARK) {
            held = Some((understood_n + rejected_n + answered_n, total));
        }
        if line.starts_with('#') || line.trim().is_empty() {
            blessed.push_str(line);
            blessed.push('\n');
            continue;
        }
        let (utterance, expected) = line.split_once('\t').unwrap_or((line, ""));
        // A stop word is read before understanding (as the dialogue does); a line may hold
        // several sentences (as the dialogue reads it).
        // The best of three runs (the machine may be busy with other work).
        let mut took = std::time::Duration::MAX;
        for _ in 0..3 {
            let start = std::time::Instant::now();
            let _ = understand_all(&grammar, &world, utterance);
            took = took.min(start.elapsed());
        }
        let understood = understand_all(&grammar, &world, utterance);
        spent += took;
        slowest = slowest.max(took);
        let got = match understood {
            _ if grammar.is_stop(utterance) => "stop".to_string(),
            Ok(syms) => syms.iter().map(show).collect::<Vec<_>>().join(" | "),
            Err(e) => format!("error: {e}"),
        };
        total += 1;
        let error = got.strip_prefix("error: ");
        // The dialogue proposes a guess where there is one, else the error's suggestion.
        let guess = error.and_then(|_| specrepair::language::guess(&grammar, &world, utterance));
        // A reply to the robot's question that starts with its answer (`answer_first`).
        let answered = error.and_then(|_| specrepair::language::answer_first(&grammar, &world, utterance));
        let answered = answered.map(|a| {
            let syms = a.symbols.iter().map(show).collect::<Vec<_>>().join(" | ");
            let unused: Vec<String> = a.unused.iter().map(|u| format!("{u:?}")).collect();
            format!("answer-first {syms}; not used: {}", unused.join(", "))
        });
        if let Some(form) = expected.strip_prefix("answer-first ") {
            answered_n += 1;
            if answered.as_deref().and_then(|a| a.strip_prefix("answer-first ")) != Some(form) {
                wrong.push(format!("{utterance:?}: expected {expected:?}, got {answered:?}"));
            }
            blessed.push_str(&format!("{utterance}\t{expected}\n"));
            continue;
        }
        if let Some(e) = error
            && guess.is_none()
            && answered.is_none()
            && !suggests(e)
        {
            wrong.push(format!("{utterance:?}: the error proposes nothing: {e:?}"));
        }
        // "guess READING" is proposed for a yes; "aside READING" is acted on (the words left
        // out are asides, `Guess::aside`), and "took READING" is answered at once (a question,
        // `Guess::question`): both count as understood.
        let proposed = ["guess", "aside", "took", "went"].into_iter().find_map(|k| {
            expected
                .strip_prefix(k)
                .and_then(|r| r.strip_prefix(' '))
                .map(|r| (k, r))
        });
        if let Some((kind, reading)) = proposed {
            match kind {
                "guess" => guessed_n += 1,
                "aside" => (understood_n, aside_n) = (understood_n + 1, aside_n + 1),
                "went" => (understood_n, went_n) = (understood_n + 1, went_n + 1),
                _ => (understood_n, took_n) = (understood_n + 1, took_n + 1),
            }
            if guess.as_ref().map(|g| (g.kind().name(), g.reading.as_str())) != Some((kind, reading)) {
                wrong.push(format!("{utterance:?}: expected {expected:?}, got {guess:?}"));
            }
            blessed.push_str(&format!("{utterance}\t{expected}\n"));
            continue;
        }
        let ok = match (expected.strip_prefix("reject"), error) {
            (Some(needle), Some(e)) => {
                rejected_n += 1;
                e.contains(needle.trim())
            }
            (Some(_), None) => false,
            (None, Some(_)) => expected == "error",
            (None, None) => {
                understood_n += 1;
                got == expected
            }
        };
        let bless_guess = guess.as_ref().map(|g| format!("{} {}", g.kind().name(), g.reading));
        blessed.push_str(&format!(
            "{utterance}\t{}\n",
            match (error, &bless_guess) {
                (None, _) if expected == "error" => got.as_str(),
                (Some(_), _) if expected == "error" && answered.is_some() => answered.as_deref().unwrap_or_default(),
                (Some(_), Some(g)) if expected == "error" => g.as_str(),
                _ => expected,
            }
        ));
        if !ok {
            wrong.push(format!("{utterance:?}: expected {expected:?}, got {got:?}"));
        }
    }
    if std::env::var("UTTERANCES_BLESS").is_ok() {
        std::fs::write(path, blessed).expect("bless");
        return;
    }
    let gaps = total - understood_n - rejected_n - guessed_n - answered_n;
    let mean = spent / total as u32;
    eprintln!(
        "operator corpus: {total} lines, {understood_n} understood ({aside_n} without asides, {took_n} questions and {went_n} orders without a few words), {rejected_n} rejected as they should be \
         (with a suggestion), {answered_n} replies understood by the answer they start with, \
         {guessed_n} understood without a few words (the robot asks), {gaps} not understood yet; \
         {} as meant ({:.1}%); understanding took {mean:?} a line on average, {slowest:?} at \
         most (best of 3 runs each)",
        understood_n + rejected_n + answered_n,
        100.0 * (understood_n + rejected_n + answered_n) as f64 / total as f64
    );
    // Optimised builds only: understanding stays under a millisecond a line on average.
    if !cfg!(debug_assertions) {
        assert!(mean.as_micros() < 1000, "understanding took {mean:?} a line on average");
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // The sets fixed where they failed (A–N) stay at 90 % as meant; the whole corpus, with
    // the sets scored at first contact after them (O-T in session 14, U-X in session 15,
    // Y-AB in session 16, AC-AD in session 17), just under its figures of session 17:
    // floors against silent loss, not the goal.
    let (held_meant, held_total) = held.expect("the corpus marks the sets held to 90 %");
    eprintln!(
        "sets A-N: {held_meant} of {held_total} as meant ({:.1}%)",
        100.0 * held_meant as f64 / held_total as f64
    );
    assert!(
        held_meant * 10 >= held_total * 9,
        "fewer than 90% of sets A-N handled as meant"
    );
    // Floors for the whole corpus, lowered as harder fresh sets come in (session 18: sets AG to
    // AK, with long academic sentences and dialects; session 19: AL to AN, with formal
    // courtesy, legalese and the verb last; session 20: AO to AU, with Singlish, patois,
    // Taglish and a stenographer's shorthand; session 21: AV to AX, added with few fixes,
    // two of them held out to measure the cue readings, AY to BA, held out for both steps,
    // and BB to BD, held out for the whole session, with Hinglish; session 22: BE, BF, BI
    // and BJ, with Trinidadian, Geordie and Rioplatense Spanish, fixed where they failed,
    // BG and BH held out, and the sets' refusals that are right counted as such; session 23:
    // BK and BL, with a sermon, cabin announcements and Miami Spanish, fixed where they
    // failed, BM and BN held out; session 24: raised to 70.5 %, as questions read without a
    // few words are answered at once; session 25: raised to 74.5 %, as orders to go read
    // without a few words, with nothing that could turn them around, are acted on at once;
    // session 26: raised to 78 %, as orders on a condition, stays, avoids and permissions read
    // so are acted on at once too);
    // every line is still checked one by one above, so no
    // line that worked can stop working unseen.
    let meant = understood_n + rejected_n + answered_n;
    assert!(
        meant * 1000 >= total * 780,
        "fewer than 78% of the corpus handled as meant"
    );
    assert!(
        (meant + guessed_n) * 1000 >= total * 895,
        "fewer than 89.5% of the corpus handled as meant or proposed"
    );
}

/// The corpus line that ends the sets held to 90 % as meant (A–N, each fixed where it
/// failed); the sets after it were scored at first contact and are held to floors.
const HELD_MARK: &str = "# (The lines above";

/// A guess never leaves out a name or a word that turns a line around ("not", "never", "no",
/// "avoid"), never guesses for a line that is understood or that names what the world lacks,
/// and leaves out as few words as it can.
#[test]
fn guesses_keep_names_and_polarity() {
    let g = Grammar::builtin();
    let w = World::iss();
    let guess = |s: &str| specrepair::language::guess(&g, &w, s);
    for (line, reading, unused) in [
        ("I want you go to node 2", "you go to node 2", &["I", "want"][..]),
        (
            "Astrobee, send your location, over.",
            "Astrobee your location over",
            &["send"],
        ),
        (
            "kibo and columbus are not connected at each other",
            "kibo and columbus are not connected each other",
            &["at"],
        ),
    ] {
        let got = guess(line).unwrap_or_else(|| panic!("no guess for {line:?}"));
        let got_unused: Vec<&str> = got.unused.iter().map(String::as_str).collect();
        assert_eq!(
            (got.reading.as_str(), got_unused.as_slice()),
            (reading, unused),
            "{line:?}"
        );
    }
    for line in [
        "go to kibo",
        "go to zvezda",
        "blah blah blah blah",
        "never blah go to kibo",
    ] {
        let got = guess(line);
        assert!(
            got.as_ref().is_none_or(|g| g.unused.iter().all(|u| u != "never")),
            "{line:?}: {got:?}"
        );
        if line != "never blah go to kibo" {
            assert!(got.is_none(), "{line:?}: {got:?}");
        }
    }
    // "not" is never left out, so a negative line cannot turn positive.
    let got = guess("kibo is not blah connected to harmony").expect("a guess");
    assert!(got.reading.contains("not"), "{got:?}");
    // Without its question word a question is never proposed as an order or a statement, and
    // a part between commas that is one name of a list is never left out.
    let got = guess("how quick come to the cupola");
    assert!(
        got.as_ref()
            .is_none_or(|g| g.symbols.iter().all(|s| matches!(s, Symbol::Query(_)))),
        "{got:?}"
    );
    for line in [
        "where blah go to the cupola",
        "visit: lab, node1, node3",
        "patrol jem <-> node2",
        "in(kibo) -> goto(harmony)",
    ] {
        let got = guess(line);
        assert!(got.is_none(), "{line:?}: {got:?}");
    }
    // A question word may go where what is left is still a question.
    let got = guess("whats ur status").expect("a guess");
    assert!(got.symbols.iter().all(|s| matches!(s, Symbol::Query(_))), "{got:?}");
    // A part with a name may go where it is an explanation, not another order.
    let got = guess("Please head over to Columbus, that's where I left the laptop.").expect("a guess");
    assert_eq!(got.reading, "Please head over to Columbus");
    let got = guess("go to the cupola, but then head over to the lab blah");
    assert!(got.as_ref().is_none_or(|g| g.reading.contains("lab")), "{got:?}");
}

/// The last guess, a line's skeleton (`language::guess`): its names and the words that give
/// it its sense, said again in the grammar's plain form; none where a name would be lost, for
/// notation, for a condition it cannot place, or for carrying.
#[test]
fn skeletons_say_the_line_again_plainly() {
    let g = Grammar::builtin();
    let w = World::iss();
    for (line, reading) in [
        (
            "Astrobee, Flight: egress Kibo, proceed to Harmony, expedite.",
            Some("go to Harmony"),
        ),
        (
            "We have a contingency in the Lab. Get over to Node 1 and hold there until I call you.",
            Some("stay in Node 1"),
        ),
        (
            "Please go to Japanese module, I wait you there.",
            Some("go to Japanese module"),
        ),
        (
            "Is connected Unity with Destiny?",
            Some("is Unity connected to Destiny"),
        ),
        ("any idea where my laptop ended up", Some("where is the laptop")),
        (
            "Provide the complete route, listed module by module, that you would take from your present location to Node 3.",
            Some("how do i get to Node 3"),
        ),
        (
            "Commence a patrol of the Destiny, Unity and Tranquility modules in sequence, repeating the circuit until told.",
            Some("patrol Destiny and Unity and Tranquility"),
        ),
        (
            "Be advised: the JEM is connected to Node 2, and Node 2 is in turn connected to Node 1.",
            Some("JEM is connected to Node 2. Node 2 is connected to Node 1"),
        ),
        (
            "If you are in Harmony, please go after to the Cupola.",
            Some("if you are in Harmony then go to Cupola"),
        ),
        (
            "Don't go through Unity this time, somebody's got that hatch stuffed with cargo bags, just find another way to Tranquility.",
            Some("go to Tranquility avoiding Unity"),
        ),
        (
            "Until such time as this is rescinded, you are to avoid Columbus in all route planning.",
            Some("always avoid Columbus"),
        ),
        (
            "Columbus is clear, lifting the restriction. You are go for COL.",
            Some("you may go to Columbus again"),
        ),
        (
            "Upon completion, return to the docking station in the JPM for recharge; do not deviate.",
            Some("go to the docking station"),
        ),
        (
            "Step 1: proceed to Harmony. Step 2: conclude at Node 1 and await instructions.",
            Some("go to Harmony. go to Node 1"),
        ),
        // After "first", "after" is "then" (the cue reading).
        (
            "Fly first to Harmony, after to Columbus, after return in Kibo.",
            Some("visit harmony then columbus then kibo"),
        ),
        // A later sentence with a name it cannot read, notation, a condition with no place,
        // carrying: none.
        ("in(kibo) -> goto(harmony)", None),
        (
            "Would you kindly stop by the US Lab first and then, once you have finished there, carry on to Node 1?",
            None,
        ),
        ("grab the med kit from unity, bring it over to kibo", None),
        // A sentence that starts with a correction says the one meant; one inside a sentence,
        // two negations, and a question word with two names are not framed.
        ("Stay in harmony. Actually no, stay in Unity.", Some("stay in Unity")),
        ("go to kibo, scratch that, go to columbus", Some("go to columbus")),
        ("Go to destiny via unity, or rather via harmony, not unity.", None),
        ("Don't not go to the cupola.", None),
        ("What's connected to Node 2, not counting Kibo?", None),
        // A name said alone among clipped orders is where to go; an order that names nothing
        // is not left out; a sentence that only urges is.
        (
            "Tranquility. Don't go through Destiny this time.",
            Some("go to Tranquility. avoid Destiny"),
        ),
        ("Laptop. Go to the laptop. Go.", Some("go to the Laptop")),
        ("Ciao Astrobee! Buongiorno from Columbus.", None),
        (
            "My info sheet says the laptop is in Columbus today. Go check it out!",
            None,
        ),
        // "bring me the laptop" carries ("bring me to the cupola" goes).
        ("Could you bring me the laptop, pretty please, so I can work?", None),
    ] {
        let got = specrepair::language::guess(&g, &w, line);
        match reading {
            Some(r) => {
                let got = got.unwrap_or_else(|| panic!("no guess for {line:?}"));
                assert_eq!(
                    (got.reading.as_str(), got.aside, got.unused.len()),
                    (r, false, 0),
                    "{line:?}"
                );
            }
            None => assert!(got.is_none(), "{line:?}: {got:?}"),
        }
    }
}

/// A guess whose words left out are asides is acted on (`Guess::aside`); one that leaves out a
/// part that names, orders, asks, negates or says when is only proposed.
#[test]
fn only_asides_are_left_out_without_asking() {
    let g = Grammar::builtin();
    let w = World::iss();
    for (line, reading, aside) in [
        ("proceed to the laptop, best regards", "proceed to the laptop", true),
        ("stay in kibo, the crew is sleeping", "stay in kibo", true),
        ("go to node 2 because the crew is busy", "go to node 2", true),
        (
            "what is connected to harmony? say me all.",
            "what is connected to harmony",
            true,
        ),
        // A part that asks the robot to keep what the line says.
        (
            "Harmony is not connected to the Cupola, take note",
            "harmony is not connected to the cupola",
            true,
        ),
        // A particle of speech, a word the lexicon lacks at the edge of a part.
        (
            "If you are in Columbus then go to Destiny paa",
            "if you are in columbus then go to destiny",
            true,
        ),
        (
            "Massa what are the things you can do?",
            "what are the things you can do",
            true,
        ),
        // Not one that denies, nor one that sounds like a denial.
        ("go to kibo nahin", "go to kibo", false),
        ("go to kibo nevermore", "go to kibo", false),
        // Not whole parts: words out of the middle of one.
        ("go to kibo quickly", "go to kibo", false),
        // A part with a name, a verb, "not", a time, a number, a question word, "or".
        (
            "go to the cupola, that's where i left the laptop",
            "go to the cupola",
            false,
        ),
        ("go to kibo, but only after lunch", "go to kibo", false),
        ("go to kibo, not right away", "go to kibo", false),
        ("go to kibo, crew needs you there at 1400", "go to kibo", false),
        ("go to kibo, how long will that take", "go to kibo", false),
        ("go to kibo, or somewhere quiet", "go to kibo", false),
        ("go to kibo, then wait", "go to kibo", false),
    ] {
        let got = specrepair::language::guess(&g, &w, line);
        let got = got.as_ref().map(|x| (x.reading.to_lowercase(), x.aside));
        match aside {
            true => assert_eq!(got, Some((reading.to_string(), true)), "{line:?}"),
            // Proposed, or not read at all.
            false => assert!(got.as_ref().is_none_or(|(_, a)| !a), "{line:?}: {got:?}"),
        }
    }
}

/// How the dialogue reads a line (`language::read`), for the families of session 15's fresh
/// sets: a timeline's stamp left out, what the robot cannot do refused (never proposed
/// without it), answers that differ refused, not knowing taken from any part of a reply, a
/// correction kept, and no typo read by dropping a word's first letters.
#[test]
fn lines_are_read_as_the_dialogue_reads_them() {
    let g = Grammar::builtin();
    let w = World::iss();
    let shown = |syms: &[Symbol]| syms.iter().map(show).collect::<Vec<_>>().join(" | ");
    for (line, answering, expected) in [
        // Stamps: acted on without them, and said as left out.
        (
            "T+00:05 Step 1: ASTROBEE TRANSLATE TO HARMONY",
            false,
            "aside go harmony; left out \"T+00:05 Step 1\"",
        ),
        (
            "Step 2 (T+00:12): Proceed to Destiny via Harmony.",
            false,
            "aside visit harmony, destiny; left out \"Step 2 (T+00:12)\"",
        ),
        (
            "Config update 10:02Z: Node 1 <-> Node 3 connected",
            false,
            "aside declare connected(unity, tranquility); left out \"Config update 10:02Z\"",
        ),
        ("T+00:03 confirm: YES", true, "answer answer true"),
        // Not a stamp: no time in it ("Step 3:" is the grammar's label), or nothing after it.
        ("Step 3: go to kibo", false, "go kibo"),
        ("14:30", false, "error"),
        // The stamp is not what is wrong: the error is the rest's.
        (
            "Step 13, T+02:10: Astrobee capture imagery of Cupola windows",
            false,
            "error \"capture imagery\" at column 28 is not something i can do",
        ),
        // What the robot cannot do, where an order's verb or the thing made stands.
        (
            "Please open the Lukendeckel to Node 1, ja?",
            false,
            "error \"open\" at column 8 is not something i can do",
        ),
        (
            "can you grab me a picture of earth from the cupola",
            false,
            "error \"grab me a picture\" at column 9 is not something i can do",
        ),
        (
            "Could you snap me a picture out of the Cupola?",
            false,
            "error \"snap me a picture\" at column 11 is not something i can do",
        ),
        (
            "Can you bring me the laptop to Kibo?",
            false,
            "error \"Can you bring me the laptop to Kibo\" at column 1: expected an order to go somewhere: i cannot carry things",
        ),
        (
            "Please bring laptop to me in Node 3.",
            false,
            "error \"bring laptop\" at column 8 is not something i can do",
        ),
        // A verb of what the robot cannot do with nothing after it in its part opens nothing.
        (
            "A tasting flight, if you please: Kibo to open, then Harmony for the mid-palate, and finish long and elegant in Destiny.",
            false,
            "error unexpected word \"flight\"",
        ),
        // Not an order to the robot, not a thing to carry.
        (
            "go to the cupola so we can take pictures",
            false,
            "guess go cupola; left out \"so we can take pictures\"",
        ),
        ("take me to the cupola", false, "go cupola"),
        ("take it back to your dock", false, "go object dock"),
        // Answers that differ, in one line, answer nothing.
        (
            "no... actually wait, yes, it is.",
            true,
            "error \"no... actually wait, yes, it is.\" contradicts itself",
        ),
        ("no. well, yes, sorry, it is", true, "error"),
        // Not knowing, in any part of a reply.
        (
            "Stand by... Houston has no data on that one, unknown.",
            true,
            "answer unsure",
        ),
        (
            "I wouldn't say yes, I wouldn't say no, I honestly don't know.",
            true,
            "answer unsure",
        ),
        ("yes, no, i don't know", true, "error"),
        // A correction marker is never left out by a guess: what it says instead is proposed.
        (
            "Avoid destiny — scratch that, avoid columbus, just for this next move.",
            false,
            "guess avoid columbus; left out ",
        ),
        // Sentences that say nothing to act on are left out as asides; a stop, a correction
        // or a bare "not" after an order is not one.
        (
            "Be advised: the JEM is connected to Node 2, and Node 2 is in turn connected to Node 1; record both.",
            false,
            "guess declare connected(kibo, harmony) | declare connected(harmony, unity); left out \"record both\"",
        ),
        (
            "Could you go to Tranquility? I keep mixing them up. Sorry to be a pain.",
            false,
            "aside go tranquility; left out \"I keep mixing them up\", \"Sorry to be a pain\"",
        ),
        (
            "Sorry, I changed my mind, I think it's fine for you to go in the Cupola again now. Sorry for the confusion!",
            false,
            "guess allow cupola; left out \"Sorry for the confusion\"",
        ),
        ("Go to kibo. Never mind.", false, "error"),
        // A closing that makes the order standing is no aside.
        (
            "Avoid kibo, crew's busy. Until further notice.",
            false,
            "aside always avoid kibo; left out \"crew's busy\"",
        ),
        ("Go to kibo. I changed my mind.", false, "error"),
        ("go to kibo. scratch that.", false, "error"),
        ("go to kibo. not now.", false, "error"),
        ("go to kibo. Don't.", false, "error"),
        (
            "Hold position in the Cupola. No ambulation.",
            false,
            "guess stay cupola; left out ",
        ),
        // Sounds that fill a pause are not words of the line.
        ("could you, um, just stay in destiny?", false, "stay destiny"),
        // Standing words that do not negate ("by EOD") make no avoid of a way.
        (
            "Need you in the Cupola by EOD, route through Node 3 please, thx",
            false,
            "guess visit tranquility, cupola; left out ",
        ),
        // A condition of several words stays in a guess.
        (
            "In the case where you are in the Unity, you go to the Destiny.",
            false,
            "whenever unity go destiny",
        ),
        // "unconnected" is not a typo of "connected".
        (
            "Harmony is not unconnected to Columbus.",
            false,
            "error unknown word \"unconnected\" at column 16: expected \"also\", \"connected\", or \"in\"",
        ),
        // Sentences that only urge add nothing.
        (
            "Node 2 is NOT connected to the Cupola. Get it right.",
            false,
            "declare !connected(harmony, cupola)",
        ),
        ("Go to Columbus. Now.", false, "go columbus"),
        // A fact said with a question mark asks whether it holds; a question mark after a
        // part that names nothing asks for a read-back.
        ("UNITY HARMONY CONNECTED??", false, "ask connected(unity, harmony)"),
        ("kibo is connected to harmony?", false, "ask connected(kibo, harmony)"),
        (
            "columbus is connected to harmony and kibo?",
            false,
            "ask connected(columbus, harmony) | ask connected(columbus, kibo)",
        ),
        ("the laptop is in kibo?", false, "ask in(laptop, kibo)"),
        (
            "Astrobee, Houston, be advised the laptop is located in Destiny, copy?",
            false,
            "declare in(laptop, destiny)",
        ),
        (
            "kibo is connected to harmony",
            false,
            "declare connected(kibo, harmony)",
        ),
        // "every module" without a verb names modules (a question); with one, each other module.
        ("all modules adjacent to harmony", false, "query connected harmony"),
        (
            "every module is connected to cupola",
            false,
            "declare connected(kibo, cupola); connected(harmony, cupola); connected(columbus, cupola); \
             connected(destiny, cupola); connected(unity, cupola); connected(tranquility, cupola)",
        ),
        ("kibo is connected to kibo", false, "error"),
        // One-shot words make no standing order, in a guess or a skeleton.
        (
            "The robot shall, for the duration of the next command only, refrain from entering the Unity module.",
            false,
            "aside avoid unity;",
        ),
        (
            "for the duration of the EVA, avoid unity",
            false,
            "guess always avoid unity;",
        ),
        // A name a letter or two off is read as the world's name, and the line proposed.
        ("go to destny via harmny", false, "guess visit harmony, destiny;"),
        ("go to node 22", false, "error \"node 22\" at column 7 is not a region"),
        // The way between two regions; with a misspelt name, proposed.
        (
            "how do i get from columbus to the cupola?",
            false,
            "query route columbus to cupola",
        ),
        (
            "how do i get to the cupola from columbus",
            false,
            "query route columbus to cupola",
        ),
        (
            "how do u even get from columbus to tranquilty",
            false,
            "took query route columbus to tranquility;",
        ),
        // A question read without a few words is answered at once ("took"); not where the
        // words left out stop, set a condition, or order something about a place.
        (
            "any idea where thon laptop's got to?",
            false,
            "took query where laptop;",
        ),
        ("whats ur status", false, "took query doing; left out \"whats\", \"ur\""),
        ("where r u at, hold up", false, "guess query where;"),
        ("where is the laptop, i forget it", false, "guess query where laptop;"),
        (
            "If it is not too great an imposition, would you be good enough to tell me which modules adjoin Harmony?",
            false,
            "guess query connected harmony;",
        ),
        // A word that may be an object's name ("laptops") leaves the skeleton no object to
        // place: not "the dock is in tranquility".
        ("laptops sittin in tranquility, on its dock i reckon", false, "error"),
        ("which module is connecting with unity?", false, "query connected unity"),
        (
            "node 1 and node 3 is connected each other",
            false,
            "declare connected(unity, tranquility)",
        ),
        ("buggered if i know mate", true, "unsure"),
        // A new order said unsure is no "i don't know" to the robot's question.
        ("go to kibo, I guess", true, "aside go kibo;"),
        // Nor one only guessed (its reading is proposed, as without the question).
        (
            "sorry, um, could you maybe patrol between Harmony and Columbus? until I say stop, I guess",
            true,
            "guess patrol harmony, columbus;",
        ),
        // A yes said by no plain word ("sure"), then not knowing, is not knowing; a plain yes
        // with a doubt is a yes.
        ("Sure I havent a clue, God knows", true, "answer unsure"),
        ("sure, i dunno", true, "answer unsure"),
        ("yes, though i'm not sure", true, "answer answer true"),
        // Sentences understood on their own, without those not understood at all.
        (
            "What's the dope, kid? What do you know so far?",
            false,
            "took query world; left out \"What's the dope, kid\"",
        ),
        (
            "Columbus is no longer off limits. You may enter it again.",
            false,
            "guess allow columbus; left out \"You may enter it again\"",
        ),
        // A question after a comma is a sentence too.
        (
            "where are you, what are you doing",
            false,
            "took query where | query doing;",
        ),
        (
            "Pray, what is your repertoire? What can you do, what do you know?",
            false,
            "took query help | query world; left out \"Pray\", \"what is your repertoire\"",
        ),
        // Not where one left out names a place.
        (
            "What's the dope in harmony, kid? What do you know so far?",
            false,
            "error",
        ),
        // An order to go, guessed with nothing that could turn it around, is acted on at once
        // ("went"): to the places the line names, in the order it names them (or the goal
        // first, with "via").
        (
            "Would ya ever go over to Kibo there like, good lad",
            false,
            "went go kibo;",
        ),
        // (A question tagged on at the end, or in a stay a verb of moving negated, says
        // nothing against it.)
        (
            "Head off down to Columbus so, but go by way of Harmony won't ya",
            false,
            "went visit harmony, columbus;",
        ),
        (
            "stay put there in Destiny now and dont stir",
            false,
            "went stay destiny;",
        ),
        (
            "head to columbus but go thru harmony first yeah",
            false,
            "went visit harmony, columbus;",
        ),
        (
            "keep goin back an forth between the Cupola and Node 3 til I tell ya to stop, like a sheepdog",
            false,
            "went patrol cupola, tranquility;",
        ),
        (
            "Can you fly to the cupola so we can see Earth?",
            false,
            "went go cupola;",
        ),
        // A name with an "s" for "'s" before where it is; the columns stay.
        ("kibos connected to harmony", false, "declare connected(kibo, harmony)"),
        ("the laptops in kibo", false, "declare in(laptop, kibo)"),
        (
            "kibos connected to zvezda",
            false,
            "error \"zvezda\" at column 20 is not a region or object this world knows (it knows kibo, harmony, columbus, destiny, unity, tranquility, cupola, the laptop, the dock)",
        ),
        // A way said after the goal, in an order of its own, is the way there.
        (
            "Take yourself to Kibo, and do go via Harmony, there's a good machine.",
            false,
            "went visit harmony, kibo;",
        ),
        ("go to Kibo and go via Harmony", false, "visit harmony, kibo"),
        ("Harmony through, Destiny go please.", false, "visit harmony, destiny"),
        // An order on a condition: its words before the place it is on; a stay's time that
        // lasts until the person says otherwise, a verb of moving negated after it.
        (
            "If you're standin in Harmony right now, git on over to the JEM",
            false,
            "went whenever harmony go kibo;",
        ),
        (
            "if ya in node 2 mate, scoot over to the jem",
            false,
            "went whenever harmony go kibo;",
        ),
        (
            "Please remain in Harmony itself until further update.",
            false,
            "went stay harmony;",
        ),
        (
            "HOLD YOUR POSITION IN HARMONY! YOU DO NOT MOVE!",
            false,
            "went stay harmony;",
        ),
        // Not with a word that could turn it around: a negation, a time, a permission, a
        // one-shot, a question, a place the order leaves out, a typo of a name.
        // (Its negation makes it an avoid, taken as one.)
        (
            "Don't you ever go wanderin into Columbus again",
            false,
            "went always avoid columbus;",
        ),
        (
            "go node 3 pls, crew needs you there at 1400",
            false,
            "guess go tranquility;",
        ),
        ("go to kibo and columbus at the same time", false, "guess"),
        (
            "Whey, ye can gan back in Tranquility noo, it's canny",
            false,
            "guess go tranquility;",
        ),
        // An order that keeps a region out, for once or for good, or lets it in again: where
        // the line says nothing against it.
        (
            "Upon this one journey only, shun thou the Cupola; hereafter 'tis no matter.",
            false,
            "went avoid cupola;",
        ),
        (
            "stay outta columbus for good, im not jokin ye",
            false,
            "went always avoid columbus;",
        ),
        ("ok destiny unbanned, u can go in again", false, "went allow destiny;"),
        // (Not where it says both once and for good, allows in an avoid, negates in a
        // permission, or names another place.)
        (
            "This your next journey, dont enter Unity at all. Just this once ok",
            false,
            "guess avoid unity;",
        ),
        (
            "skip kibo this one trip, it is permitted next time",
            false,
            "guess avoid kibo;",
        ),
        ("never go in kibo again, you can go to columbus", false, "guess"),
        // (A short tag that asks nothing may end it; a question may not.)
        (
            "Herh! from today never you enter the cupola again, you hear?",
            false,
            "went always avoid cupola;",
        ),
        (
            "just for the next trip, could you maybe not go through destiny? only this once",
            false,
            "guess avoid destiny;",
        ),
        ("keep going to kibo", false, "guess go kibo;"),
        // (A condition after the place it is on, or a second one, is another condition; a
        // time in a stay that is not how long it lasts.)
        (
            "if you're standin in harmony, git on over to the jem if it's open",
            false,
            "guess",
        ),
        ("git on over to the jem if you're standin in harmony", false, "guess"),
        ("just hang about in destiny until 1400", false, "guess"),
        ("yeh can go to columbus", false, "guess go columbus;"),
        ("Please move to Node 1, sorry, Node 3.", false, "guess go tranquility;"),
        ("go to tranquilty thx", false, "guess go tranquility;"),
        (
            "You keep going Columbus to Kibo and Kibo to Columbus, until I am telling stop",
            false,
            "guess",
        ),
        // Between two regions until the person says so: a patrol, whatever its verb.
        (
            "walk between destiny and unity until i say so",
            false,
            "guess patrol destiny, unity;",
        ),
        (
            "ping-pong between kibo and harmony till i tell you",
            false,
            "went patrol kibo, harmony;",
        ),
        // One region said where it is, then not to move: a stay there (not "don't go into X").
        (
            "Sit tight right there in the US Lab and don't go nowhere",
            false,
            "guess stay destiny;",
        ),
        (
            "please be in harmony module and don't go anywhere",
            false,
            "went stay harmony;",
        ),
        ("kibo, dont go", false, "error"),
        (
            "run the line between Unity and Destiny, up and down, till i blow the whistle",
            false,
            "went patrol unity, destiny;",
        ),
        // An answer is said first in its part (but after words the lexicon lacks).
        ("STOAP!! haud it right there!!", false, "error"),
        ("Ben oui, obviously, câline", false, "guess answer true;"),
        // A "not" right after a verb of staying negates it.
        (
            "Hie thee hence unto the Cupola, good sprite, and tarry not!",
            false,
            "guess go cupola;",
        ),
        (
            "Abide thou within Columbus, and stir not thence.",
            false,
            "went stay columbus;",
        ),
        // A lift the person will do is no lift; "ya can", "tha can" permit.
        (
            "destiny is banned fr, never go there again til i unban it",
            false,
            "went always avoid destiny;",
        ),
        ("ya can go back in columbus", false, "allow columbus"),
        // "move it" with no thing named hurries; with one, it carries.
        ("MOVE IT TO THE CUPOLA, NOW!!!", false, "guess go cupola;"),
        (
            "grab the laptop and move it to kibo",
            false,
            "error \"grab the laptop and move it to kibo\" at column 1: expected an order to go somewhere",
        ),
        // What the person believes, said rising, is told, not asked.
        (
            "i think columbus is connected to harmony?",
            false,
            "declare connected(columbus, harmony)",
        ),
        (
            "i think columbus is connected to harmony? pretty sure, anyway",
            false,
            "guess declare connected(columbus, harmony);",
        ),
        ("kibo is connected to harmony?", false, "ask connected(kibo, harmony)"),
        // How or when to go, between the verb and where to (class `manner`).
        ("fly now to the kibo module", false, "go kibo"),
        ("go quickly to kibo via harmony", false, "visit harmony, kibo"),
        (
            "Fly first to the Unity, then to the Destiny",
            false,
            "visit unity, destiny",
        ),
        // An order after a condition that cannot be followed is said as such, not as missing.
        (
            "if you are in destiny, haul yer bones to harmony",
            false,
            "error \"haul yer bones to harmony\" at column 24: expected an order to go somewhere",
        ),
        // "Don't you ever" (one standing part) negates the verb after it.
        (
            "Don't you ever go wanderin into Columbus again, not till I say so.",
            false,
            "went always avoid columbus;",
        ),
        // When a condition holds, said inside it (class `presently`).
        (
            "If now you are in Columbus, then go to Kibo.",
            false,
            "whenever columbus go kibo",
        ),
        (
            "if you are actually in unity, fly to tranquility",
            false,
            "whenever unity go tranquility",
        ),
        // A one-shot order said in parts, before or after it; never with a standing avoid.
        (
            "For the next flight only, please do not enter the Cupola.",
            false,
            "avoid cupola",
        ),
        ("avoid kibo during this leg", false, "avoid kibo"),
        ("always avoid kibo for the next trip only", false, "error"),
        ("always avoid kibo for this trip", false, "guess avoid kibo;"),
        ("you may go to kibo again this time", false, "guess allow kibo;"),
        ("how do i get from kibo to kibo", false, "error"),
        // A negation after the verb keeps the place out ("never" said German-style).
        (
            "From now on you fly never more into the Tranquility.",
            false,
            "went always avoid tranquility;",
        ),
        // Again and again until told to stop: a patrol, not one visit.
        ("visit kibo and harmony til i say stop", false, "patrol kibo, harmony"),
        (
            "keep going kibo harmony kibo harmony til i say stop",
            false,
            "went patrol kibo, harmony;",
        ),
        // Emoji and symbols are punctuation; "&&" is "and".
        ("ya 👍", true, "answer true"),
        (
            "destiny && harmony connected?",
            false,
            "ask connected(destiny, harmony)",
        ),
        // Two edits in a short word keep its first letter: "drill" is not "chill" (stay).
        (
            "drill: depress in destiny. stay out of destiny",
            false,
            "guess avoid destiny;",
        ),
    ] {
        let got = match read(&g, &w, line, answering) {
            Reading::Understood(syms) => shown(&syms),
            Reading::Answered(a) => format!("answer {}", shown(&a.symbols)),
            Reading::Guessed(x) => format!(
                "{} {}; left out {}",
                x.kind().name(),
                shown(&x.symbols),
                x.unused.iter().map(|u| format!("{u:?}")).collect::<Vec<_>>().join(", ")
            ),
            Reading::Refused(e) => format!("error {e}"),
        };
        assert!(
            got.starts_with(expected),
            "{line:?}: got {got:?}, expected {expected:?}"
        );
    }
}

/// Where no other reading is found, the kind of order or question a line's cue words say is
/// proposed over the regions it names, said plainly; a line whose words say more than the cue
/// (a "not", an avoid, an object, a condition, a carried thing, a question asked of a move)
/// gets none.
#[test]
fn cue_words_propose_the_plain_line() {
    let g = Grammar::builtin();
    let w = World::iss();
    let guess = |s: &str| specrepair::language::guess(&g, &w, s);
    for (line, reading) in [
        (
            "Lay in a patrol pattern: Destiny, Harmony, Kibo. Maintain it until I say otherwise, Ensign.",
            "patrol destiny and harmony and kibo",
        ),
        (
            "Work the line — Kibo, Harmony, Columbus, keep circlin til I say 86 it.",
            "patrol kibo and harmony and columbus",
        ),
        (
            "Order up: Destiny, then Unity, then Harmony, in that order, fire!",
            "visit destiny then unity then harmony",
        ),
        (
            "Please make a Rundflug: Kibo, Harmony, Columbus and then back to Kibo.",
            "visit kibo then harmony then columbus then kibo",
        ),
        (
            "From Destiny go to Kibo, how to go?",
            "how do i get from destiny to kibo",
        ),
        (
            "From Columbus to Cupola the road how is it, explain me.",
            "how do i get from columbus to cupola",
        ),
        (
            "Paano ka pupunta sa Destiny from where you are? Anong route?",
            "how do i get to destiny",
        ),
        ("Oi, 'op over to Columbus for us, there's a good lad", "go to columbus"),
        ("Zorp on to the Cupola, kid. Through Unity.", "go to cupola via unity"),
        (
            "Blah: Harmony first, then Destiny, then home to Kibo. In that order. No detours.",
            "visit harmony then destiny then kibo",
        ),
        (
            "Keep goin round Kibo an Harmony an Columbus til I tells ya to give it up.",
            "patrol kibo and harmony and columbus",
        ),
        (
            "Right b'y, I wants you to go to Columbus first, den Harmony, den back over to Kibo.",
            "visit columbus then harmony then kibo",
        ),
    ] {
        let got = guess(line).unwrap_or_else(|| panic!("no guess for {line:?}"));
        assert_eq!((got.reading.as_str(), got.aside), (reading, false), "{line:?}");
    }
    for line in [
        "blorps conected to harmony",
        "blah blah kibo then harmony blah, but not harmony",
        "blah kibo then harmony if blah",
        "blah blah to kibo?",
        "blah to kibo again",
        "blah blah kibo harmony",
        // A copula that asks sets no avoid (no guess reads one without the "is").
        "is the cupola forbidden?",
        "is the cupola off limits?",
    ] {
        let got = guess(line);
        assert!(got.is_none(), "{line:?}: {got:?}");
    }
}

/// Words that are no place this world knows are left out of a guess only where they stand
/// where no place would, in a line that names one; a line that asks stays a question.
#[test]
fn words_of_no_place_are_left_out_only_where_no_place_stands() {
    means_each(&[
        (
            "The laptop, my people, resteth in the Destiny lab. Write it upon your heart.",
            "declare in(laptop, destiny)",
        ),
        (
            "Which chambers of this great house are joined unto Destiny? Testify!",
            "query connected destiny",
        ),
        (
            "How do I get from Kibo ovah to Tranquility?",
            "query route kibo to tranquility",
        ),
    ]);
    let g = Grammar::builtin();
    let w = World::iss();
    for line in [
        "go to zvezda",
        "visit kibo and zvezda",
        "keep out of leonardo",
        "go to kibo then the galley",
        "Please proceed to the Zvezda Service Module, then Kibo.",
        "The laptop. Elusive as ever. Where might it be hiding?",
        // A sentence asked with a question word is proposed as no order.
        "And the laptop... where has that dear thing been laid down to age?",
        // A line that ends asking is proposed as no answer.
        "oye y donde tu estas?",
        // No typo of a name: "node zorp" is not "node2" (found by the property test).
        "node node zorp",
        "node node bridge isn't jem mated",
    ] {
        let got = specrepair::language::guess(&g, &w, line);
        assert!(got.is_none(), "{line:?}: {got:?}");
    }
}

/// Guesses that once said the opposite of the line, or another order: each line's guess
/// means what the line means.
#[test]
fn guesses_mean_what_the_line_means() {
    means_each(&[
        // A negated "off limits" lifts the avoid (it was proposed as an avoid).
        (
            "Columbus is no longer off limits. You may enter it again.",
            "allow columbus",
        ),
        // "for good" in a sentence of its own makes the avoid before it standing.
        (
            "Cupola is forbidden for you. Always, this is permanent rule.",
            "always avoid cupola",
        ),
        ("Cupola is off limits blah. permanent", "always avoid cupola"),
        ("avoid kibo blah. not permanently though", "avoid kibo"),
        // "basha" is no typo of "base" (the dock).
        ("where you are now ya basha?", "query where"),
        // Keeping going between regions patrols them.
        (
            "Keep going between Node 2 and Node 3 and the Cupola, don't stop until I tell you khalas",
            "patrol harmony, tranquility, cupola",
        ),
        // A way asked with a question word the lexicon spells otherwise.
        ("How'd I get to the Cupola from here la?", "query route cupola"),
        // A goal, then a way passed by.
        (
            "Ey podna, head to the Cupola but pass by Node 1 on the way, yeah.",
            "visit unity, cupola",
        ),
        // "at all" says how much, not for how long: the avoid is one-shot, and "just this
        // once" keeps it so (it was proposed as a standing one).
        ("dont enter Unity at all", "avoid unity"),
        (
            "This your next journey, dont enter Unity at all. Just this once ok",
            "avoid unity",
        ),
        ("dont enter Unity at all times", "always avoid unity"),
        // The verb said last (Hungarian, Korean, Turkish order).
        (
            "If in Harmony you are, then to Destiny go.",
            "whenever harmony go destiny",
        ),
        ("Into Cupola never you go", "always avoid cupola"),
        // A region twice in a row is there and back: a patrol, no visit.
        (
            "You keep going Columbus to Kibo and Kibo to Columbus, until I am telling stop",
            "patrol columbus, kibo",
        ),
        // A connection had, a favour asked.
        ("Which modules have a connection to Node 2?", "query connected harmony"),
        (
            "do us a favour an go to destiny, then harmony, then the cupola after",
            "visit destiny, harmony, cupola",
        ),
        // Archaic speech: "thou", "art", "shalt".
        ("where art thou", "query where"),
        ("thou shalt go to kibo", "go kibo"),
        // A question asked politely is the question.
        ("Please where is the laptop", "query where laptop"),
        ("kindly which modules are connected to Kibo?", "query connected kibo"),
    ]);
}

/// Each line (said while no question is open) [`meant`] as its case says.
fn means_each(cases: &[(&str, &str)]) {
    let g = Grammar::builtin();
    let w = World::iss();
    for (line, expected) in cases {
        assert_eq!(meant(&g, &w, line), *expected, "{line:?}");
    }
}

/// What a line said while no question is open means: its symbols, understood or guessed, or
/// the other reading.
fn meant(g: &Grammar, w: &World, line: &str) -> String {
    let shown = |syms: &[Symbol]| syms.iter().map(show).collect::<Vec<_>>().join(" | ");
    match read(g, w, line, false) {
        Reading::Understood(s) => shown(&s),
        Reading::Guessed(x) => shown(&x.symbols),
        other => format!("{other:?}"),
    }
}

/// A line that asks the robot to keep what it says states its facts, its question marks
/// and all ("…, that Kibo is connected to Harmony? Please remember that.").
#[test]
fn a_line_to_be_remembered_states_its_facts() {
    means_each(&[
        (
            "So I was told, and I think this is right, that Kibo is connected to Harmony? Please remember that.",
            "declare connected(kibo, harmony)",
        ),
        (
            "Kibo is connected to Harmony? note it",
            "declare connected(kibo, harmony)",
        ),
        ("Kibo is connected to Harmony?", "ask connected(kibo, harmony)"),
        ("is kibo connected to harmony? log it", "ask connected(kibo, harmony)"),
    ]);
    let g = Grammar::builtin();
    let w = World::iss();
    // The entry points read it alike: `guess` (the corpus's) proposes the fact too.
    let line = "So I was told that Kibo is connected to Harmony? Please remember that. Blah blah.";
    let got = specrepair::language::guess(&g, &w, line).expect("a guess");
    assert_eq!(
        got.symbols.iter().map(show).collect::<Vec<_>>(),
        ["declare connected(kibo, harmony)"],
        "{got:?}"
    );
}

/// A reply taken by the answer it starts with: never where the first word starts something
/// else ("ok", "right", "skip"), never for a line that is understood, and never a second
/// answer (it would answer the next question).
#[test]
fn answers_first_only_where_the_answer_is_plain() {
    let g = Grammar::builtin();
    let w = World::iss();
    let first = |s: &str| specrepair::language::answer_first(&g, &w, s);
    for line in [
        "ok go home little guy",
        "ok lift the keep-out on node 1, you're clear to transit it",
        "skip node1 this time, just get to the cupola blah",
        "right, go to kibo blah",
        "yes",
        "no, kibo is not connected to harmony",
        "go to kibo",
        // Cue words that say no one answer (`answer_cued`), or say it about something else.
        "yes, no, blah",
        "i would say yes but i'm not sure blah",
        "blah yes, if the hatch is open",
        "what do you no so far",
        "Our newsroom has no confirmation on that at this time.",
        "Blah tunderin, I never knew dat, my son.",
        "blah yes, go to kibo",
        // Knowing denied, but of the fact, not the knowing.
        "know it's not",
        "God knows, not me",
    ] {
        assert_eq!(first(line), None, "{line:?}");
    }
    // The one answer that a reply's cue words say, the whole line unused.
    for (line, answer) in [
        ("blah yes", Symbol::Answer(true)),
        ("it's a yes from me", Symbol::Answer(true)),
        (
            "I s'pose dey is, yeah, right next to one anudder.",
            Symbol::Answer(true),
        ),
        ("I'm being told that's not the case. Negative.", Symbol::Answer(false)),
        ("Hapana, those two are not connected.", Symbol::Answer(false)),
        ("Sijui bwana, I am not sure of that one.", Symbol::Unsure),
        ("Jeez, I dunno, I'm not shuah kid.", Symbol::Unsure),
        // Knowing denied: before a word of knowing a fact, or ending the reply after one.
        ("I'm sorry, I don't have that information at this time.", Symbol::Unsure),
        ("Only the Good Lord knows that, for I surely do not", Symbol::Unsure),
        ("haven't a baldy notion mate", Symbol::Unsure),
    ] {
        let got = first(line).unwrap_or_else(|| panic!("{line:?}: no answer"));
        assert_eq!(
            (got.symbols, got.unused),
            (vec![answer], vec![line.to_string()]),
            "{line:?}"
        );
    }
    for (line, answer, unused) in [
        (
            "nope kibo only hooks up to node two blah",
            Symbol::Answer(false),
            &["kibo only hooks up to node two blah"][..],
        ),
        (
            "affirm, cupola's on the node 3 nadir port, over",
            Symbol::Answer(true),
            &["cupola's on the node 3 nadir port, over"],
        ),
        (
            "Honestly, I'm not entirely certain, so I'd rather not guess.",
            Symbol::Unsure,
            &[],
        ),
    ] {
        let got = first(line).unwrap_or_else(|| panic!("{line:?}: no answer"));
        assert_eq!(got.symbols, vec![answer], "{line:?}");
        assert_eq!(got.unused, unused, "{line:?}");
    }
}
