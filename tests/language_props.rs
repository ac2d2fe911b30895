//! Property tests: the parser never panics, and every sentence the robot can generate
//! understands back to the symbol it says.

use proptest::prelude::*;
use specrepair::language::*;
use specrepair::world::*;

fn world() -> World {
    World::iss()
}

/// Words the grammar knows, mixed with noise, so random input reaches deep into the grammar.
const WORDS: &[&str] = &[
    "the",
    "kibo",
    "capsule",
    "is",
    "not",
    "n't",
    "connected",
    "to",
    "in",
    "go",
    "visit",
    "and",
    "then",
    "patrol",
    "avoid",
    "stay",
    "yes",
    "no",
    "it",
    "where",
    "are",
    "you",
    "laptop",
    "node",
    "2",
    "jem",
    "bridge",
    "?",
    ".",
    "isn't",
    "please",
    "out",
    "of",
    "cupola",
    "lab",
    "xyzzy",
];

fn target() -> impl Strategy<Value = Target> {
    let w = world();
    let regions: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    let objects: Vec<String> = w.objects().iter().map(|o| o.id.clone()).collect();
    prop_oneof![
        prop::sample::select(regions).prop_map(Target::Region),
        prop::sample::select(objects).prop_map(Target::Object),
    ]
}

fn region() -> impl Strategy<Value = String> {
    prop::sample::select(world().regions().iter().map(|r| r.id.clone()).collect::<Vec<_>>())
}

fn atom() -> impl Strategy<Value = Atom> {
    let w = world();
    let objects: Vec<String> = w.objects().iter().map(|o| o.id.clone()).collect();
    prop_oneof![
        (region(), region())
            .prop_filter("distinct", |(a, b)| a != b)
            .prop_map(|(a, b)| Atom::Connected(a, b)),
        (prop::sample::select(objects), region()).prop_map(|(o, r)| Atom::ObjectIn(o, r)),
    ]
}

fn symbol() -> impl Strategy<Value = Symbol> {
    prop_oneof![
        (atom(), any::<bool>()).prop_map(|(atom, holds)| Symbol::Declare(Fact { atom, holds })),
        atom().prop_map(Symbol::Ask),
        any::<bool>().prop_map(Symbol::Answer),
        Just(Symbol::Query(QueryKind::WhereAreYou)),
        prop::sample::select(world().objects().iter().map(|o| o.id.clone()).collect::<Vec<_>>())
            .prop_map(|o| Symbol::Query(QueryKind::WhereIs(o))),
        region().prop_map(|r| Symbol::Query(QueryKind::ConnectedTo(r))),
        region().prop_map(|r| Symbol::Query(QueryKind::AreYouIn(r))),
        region().prop_map(|r| Symbol::Query(QueryKind::RouteTo(r))),
        (region(), region())
            .prop_filter("two regions", |(a, b)| a != b)
            .prop_map(|(a, b)| Symbol::Query(QueryKind::RouteFrom(a, b))),
        region().prop_map(|r| Symbol::Query(QueryKind::ObjectsIn(r))),
        Just(Symbol::Query(QueryKind::Regions)),
        Just(Symbol::Query(QueryKind::World)),
        Just(Symbol::Query(QueryKind::Help)),
        Just(Symbol::Query(QueryKind::Doing)),
        target().prop_map(|t| Symbol::Query(QueryKind::About(t))),
        target().prop_map(|t| Symbol::Command(Command::GoTo(t))),
        prop::collection::vec(target(), 1..5).prop_map(|t| Symbol::Command(Command::Visit(t))),
        prop::collection::vec(target(), 1..5).prop_map(|t| Symbol::Command(Command::Patrol(t))),
        region().prop_map(|r| Symbol::Command(Command::Avoid(r))),
        region().prop_map(|r| Symbol::Command(Command::AvoidAlways(r))),
        region().prop_map(|r| Symbol::Command(Command::Allow(r))),
        region().prop_map(|r| Symbol::Command(Command::Stay(r))),
        (region(), region())
            .prop_filter("distinct", |(a, b)| a != b)
            .prop_map(|(trigger, target)| Symbol::Command(Command::Whenever { trigger, target })),
        Just(Symbol::Command(Command::Forget(None))),
        region().prop_map(|r| Symbol::Command(Command::Forget(Some(r)))),
    ]
}

/// Words that give a line its sense without the grammar's shapes, for the guesses' words.
const CUES: &[&str] = &[
    "proceed", "transit", "hold", "don't", "through", "via", "never", "always", "if", "then", "route", "lifted",
    "mated", "closed", "tell", "me", "we", "i", "crew", "harmony", "node", "3", "columbus", "destiny", "us", ",",
    "because", "standing",
];

/// Parts that say nothing of the order they follow.
const ASIDES: &[&str] = &[
    "the crew is busy",
    "best speed",
    "we're testing the fans",
    "the crew likes it that way",
];

/// The region ids a line names: those of its runs of up to four words that name a region.
fn named_regions(g: &Grammar, w: &World, line: &str) -> Vec<String> {
    let words: Vec<&str> = line
        .split(|c: char| !c.is_alphanumeric() && c != '\'')
        .filter(|s| !s.is_empty())
        .collect();
    let mut ids = Vec::new();
    for i in 0..words.len() {
        for j in i + 1..=(i + 4).min(words.len()) {
            if let Ok(id) = region_id(g, w, &words[i..j].join(" ")) {
                ids.push(id);
            }
        }
    }
    ids
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// A guess (a proposal, an aside, a skeleton) never speaks of a region the line does not
    /// name (the robot's own, which "hold your position" means, aside).
    #[test]
    fn guesses_never_invent_a_place(words in prop::collection::vec(prop::sample::select([WORDS, CUES].concat()), 1..14)) {
        let line = words.join(" ");
        let g = Grammar::builtin();
        let w = world();
        if let Some(guess) = guess(&g, &w, &line) {
            let said = format!("{:?}", guess.symbols);
            let named = named_regions(&g, &w, &line);
            for r in w.regions() {
                if Some(r.id.as_str()) != w.robot_region() && said.contains(&format!("\"{}\"", r.id)) {
                    prop_assert!(named.contains(&r.id), "{} -> {:?}", line, guess);
                }
            }
        }
    }

    /// What the robot says, with an aside after it, is acted on as said: understood, or read
    /// without the aside (which it then names).
    #[test]
    fn asides_change_nothing(
        sym in symbol().prop_filter("not an answer", |s| !matches!(s, Symbol::Answer(_) | Symbol::Unsure)),
        aside in prop::sample::select(ASIDES),
    ) {
        let g = Grammar::builtin();
        let w = world();
        let said = generate(&g, &w, &sym).expect("generates");
        let line = format!("{said}, {aside}");
        match read(&g, &w, &line, false) {
            Reading::Understood(syms) => prop_assert_eq!(syms, vec![sym], "{}", line),
            Reading::Guessed(guess) => {
                prop_assert!(guess.aside, "{}: {:?}", line, guess);
                prop_assert_eq!(guess.symbols, vec![sym], "{}", line);
            }
            other => prop_assert!(false, "{}: {:?}", line, other),
        }
    }

    /// What the robot says, after a timeline's stamp ("T+00:05 Step 1:", "14:30 GMT -"), is
    /// acted on as said, and the stamp is said as left out; a reply after one answers the same.
    #[test]
    fn stamps_change_nothing(
        sym in symbol(),
        (hh, mm) in (0u8..24, 0u8..60),
        step in 1u8..30,
        form in 0usize..4,
    ) {
        let g = Grammar::builtin();
        let w = world();
        let said = generate(&g, &w, &sym).expect("generates");
        let stamp = match form {
            0 => format!("T+{hh:02}:{mm:02} Step {step}"),
            1 => format!("{hh:02}:{mm:02} GMT"),
            2 => format!("Step {step} (T+{hh:02}:{mm:02})"),
            _ => format!("Timeline note {hh:02}:{mm:02}Z"),
        };
        let line = format!("{stamp}: {said}");
        let answer = matches!(sym, Symbol::Answer(_) | Symbol::Unsure);
        match read(&g, &w, &line, answer) {
            Reading::Guessed(guess) if !answer => {
                prop_assert!(guess.aside, "{}: {:?}", line, guess);
                prop_assert_eq!(guess.symbols, vec![sym], "{}", line);
                prop_assert_eq!(guess.unused, vec![stamp], "{}", line);
            }
            Reading::Answered(a) if answer => {
                prop_assert_eq!(a.symbols, vec![sym], "{}", line);
                prop_assert_eq!(a.unused, vec![stamp], "{}", line);
            }
            other => prop_assert!(false, "{}: {:?}", line, other),
        }
    }

    #[test]
    fn arbitrary_strings_never_panic(s in any::<String>()) {
        let _ = understand(&Grammar::builtin(), &world(), &s);
        let _ = understand_all(&Grammar::builtin(), &world(), &s);
    }

    /// Sentences joined by ". " or "; then " mean each sentence in turn (answers aside: "no.
    /// A is not connected to B" is one answer that restates its fact), the same sentence twice
    /// in a row once, an avoid of a region avoided for good once (for good); a one-shot avoid
    /// after ". " is for the motion command before it.
    #[test]
    fn joined_sentences_mean_each_in_turn(
        syms in prop::collection::vec(symbol().prop_filter("not an answer", |s| !matches!(s, Symbol::Answer(_) | Symbol::Unsure)), 1..4),
        semi in any::<bool>(),
    ) {
        let g = Grammar::builtin();
        let w = world();
        let said: Vec<String> = syms.iter().map(|s| generate(&g, &w, s).expect("generates")).collect();
        let line = said.join(if semi { "; then " } else { ". " });
        // The same sentence twice in a row is said once; so is an avoid of a region kept out
        // for good (a standing avoid right after a one-shot one of the same region replaces it).
        let mut once: Vec<Symbol> = Vec::new();
        for s in syms.clone() {
            let standing = |r: &str| once.iter().any(|a| matches!(a, Symbol::Command(Command::AvoidAlways(x)) if x == r));
            match &s {
                Symbol::Command(Command::Avoid(r)) if standing(r) => continue,
                Symbol::Command(Command::AvoidAlways(r)) if once.last() == Some(&Symbol::Command(Command::Avoid(r.clone()))) => {
                    once.pop();
                }
                _ => {}
            }
            if once.last() != Some(&s) {
                once.push(s);
            }
        }
        // After ". " (not "; then "), a one-shot avoid is for the command right before it:
        // it moves before that motion command.
        if !semi {
            let moves = |s: &Symbol| matches!(
                s,
                Symbol::Command(Command::GoTo(_) | Command::Visit(_) | Command::Patrol(_) | Command::Stay(_))
            );
            for i in 0..once.len() {
                let mut j = i;
                while matches!(once[j], Symbol::Command(Command::Avoid(_))) && j > 0 && moves(&once[j - 1]) {
                    once.swap(j - 1, j);
                    j -= 1;
                }
            }
        }
        prop_assert_eq!(understand_all(&g, &w, &line), Ok(once), "{}", line);
    }

    #[test]
    fn word_salad_never_panics(words in prop::collection::vec(prop::sample::select(WORDS), 0..60)) {
        let s = words.join(" ");
        let g = Grammar::builtin();
        match understand(&g, &world(), &s) {
            Ok(_) => {}
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn generated_sentences_parse_back(sym in symbol()) {
        let g = Grammar::builtin();
        let w = world();
        let s = generate(&g, &w, &sym).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(understand(&g, &w, &s), Ok(sym), "{}", s);
        // Case and punctuation do not matter.
        let shouted = format!("{}.", s.to_uppercase());
        prop_assert!(understand(&g, &w, &shouted).is_ok(), "{}", shouted);
    }
}
