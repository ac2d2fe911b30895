//! The paper's experiments E1–E3 and more dialogues, as transcripts (insta snapshots under
//! `snapshots/`) with the robot's questions checked word for word.

use specrepair::dialogue::{Dialogue, Kind, Reply};
use specrepair::language::Grammar;
use specrepair::protocol::{Format, render};
use specrepair::world::World;

fn world(name: &str) -> World {
    World::load(format!("{}/specs/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))).expect("world loads")
}

/// Runs the human lines through a dialogue; returns the transcript and every reply.
fn talk(world_name: &str, start: &str, lines: &[&str]) -> (String, Vec<Reply>) {
    let mut d = Dialogue::new(Grammar::builtin(), world(world_name), Some(start)).expect("dialogue");
    let mut out = String::new();
    let mut all = Vec::new();
    for l in lines {
        all.extend(turn(&mut d, l, &mut out));
    }
    (out, all)
}

/// One human line through `d`: the line and the replies appended to the transcript `out`
/// (one `end` reply checked); returns the replies.
fn turn(d: &mut Dialogue, l: &str, out: &mut String) -> Vec<Reply> {
    out.push_str(&format!("human: {l}\n"));
    let mut replies = Vec::new();
    d.handle(l, &mut |r| {
        out.push_str(&render(&r, Format::Text, 0, 0.0));
        replies.push(r);
    });
    assert_one_end(l, &replies);
    replies
}

/// Every turn has at least one reply, and its last reply, and only that one, ends the turn.
fn assert_one_end(line: &str, turn: &[Reply]) {
    let ends: Vec<usize> = (0..turn.len()).filter(|&k| turn[k].end_of_turn).collect();
    assert_eq!(ends, [turn.len() - 1], "{line:?}: {turn:?}");
}

fn questions(replies: &[Reply]) -> Vec<&str> {
    replies
        .iter()
        .filter(|r| r.kind == Kind::Question)
        .map(|r| r.text.as_str())
        .collect()
}

fn events(replies: &[Reply]) -> Vec<&str> {
    replies
        .iter()
        .filter(|r| r.kind == Kind::Event)
        .map(|r| r.text.as_str())
        .collect()
}

fn snap(name: &str, text: &str) {
    insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(name, text);
    });
}

/// E1: two facts, then a command that is realizable at once.
#[test]
fn e1_paper() {
    let (t, r) = talk(
        "kibo-harmony-columbus",
        "columbus",
        &[
            "the Kibo capsule is connected to the Harmony capsule",
            "the Harmony capsule is connected to the Columbus capsule",
            "go to the Kibo capsule",
        ],
    );
    assert!(questions(&r).is_empty());
    assert_eq!(
        events(&r),
        [
            "in_columbus go_columbus",
            "in_columbus go_harmony",
            "in_harmony go_harmony",
            "in_harmony go_kibo",
            "in_kibo go_kibo"
        ]
    );
    assert_eq!(r.last().map(|x| x.kind), Some(Kind::Done));
    snap("dialogue_e1", &t);
}

/// E2: Table 2 word for word.
#[test]
fn e2_paper() {
    let (t, r) = talk(
        "kibo-harmony-columbus",
        "kibo",
        &[
            "the Kibo capsule is connected to the Harmony capsule",
            "go to the Columbus capsule",
            "no",
            "yes",
        ],
    );
    assert_eq!(
        questions(&r),
        [
            "is the kibo capsule connected to the columbus capsule?",
            "is the harmony capsule connected to the columbus capsule?"
        ]
    );
    assert_eq!(
        events(&r),
        [
            "in_kibo go_kibo",
            "in_kibo go_harmony",
            "in_harmony go_harmony",
            "in_harmony go_columbus",
            "in_columbus go_columbus"
        ]
    );
    snap("dialogue_e2", &t);
}

/// E3: Table 3 word for word.
#[test]
fn e3_paper() {
    let (t, r) = talk(
        "kibo-harmony-columbus",
        "kibo",
        &[
            "the Harmony capsule is connected to the Columbus capsule",
            "go to the Columbus capsule",
            "yes",
        ],
    );
    assert_eq!(questions(&r), ["is the harmony capsule connected to the kibo capsule?"]);
    assert_eq!(events(&r).last(), Some(&"in_columbus go_columbus"));
    snap("dialogue_e3", &t);
}

/// Data-driven dialogues in the seven-module world: (name, start, lines).
#[test]
fn iss_dialogues() {
    let cases: &[(&str, &str, &[&str])] = &[
        // Needs two facts: kibo-harmony and harmony-destiny; the person confirms both.
        ("iss_two_facts", "kibo", &["go to the destiny capsule", "yes", "yes"]),
        // The person says no, then yes.
        (
            "iss_no_then_yes",
            "kibo",
            &["go to the harmony capsule", "no", "yes", "yes"],
        ),
        // Cannot be repaired: every connection to the cupola is known false.
        (
            "iss_hopeless",
            "kibo",
            &[
                "the cupola is not connected to the kibo capsule",
                "the cupola is not connected to the harmony capsule",
                "the cupola is not connected to the columbus capsule",
                "the cupola is not connected to the destiny capsule",
                "the cupola is not connected to the unity capsule",
                "the cupola is not connected to the tranquility capsule",
                "go to the cupola",
            ],
        ),
        // A declarative while a question is pending is taken into account.
        (
            "iss_declarative_while_pending",
            "kibo",
            &[
                "go to the destiny capsule",
                "the harmony capsule is connected to the kibo capsule",
                "yes",
            ],
        ),
        // Bad input: each gets an error and the session goes on.
        (
            "iss_bad_input",
            "kibo",
            &[
                "",
                "levitate me",
                "yes",
                "go to the bridge",
                ":nonsense",
                "where are you?",
            ],
        ),
        // Object location unknown: asked about.
        (
            "iss_object",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "go to the laptop",
                "no",
                "yes",
            ],
        ),
        // Avoid, then a command.
        (
            "iss_avoid",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the destiny capsule",
                "avoid the destiny capsule",
                "go to the destiny capsule",
            ],
        ),
        // Patrol two modules: on the world model one lap, then on patrol until "stop"; a
        // second "stop" finds nothing moving; a new command ends a patrol too.
        (
            "iss_patrol",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "patrol the kibo capsule and the harmony capsule",
                "where are you?",
                "stop",
                "stop",
                "patrol the kibo capsule and the harmony capsule",
                "go to the kibo capsule",
                "stop",
            ],
        ),
        // Visit in sequence.
        (
            "iss_visit",
            "harmony",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the columbus capsule",
                "visit the kibo capsule and then the columbus capsule",
            ],
        ),
        // The person does not know: the robot looks for the next-best way without that fact.
        (
            "iss_unsure_next_best",
            "kibo",
            &["go to the destiny capsule", "i don't know", "yes"],
        ),
        // Every way needs what the person does not know: the robot says which fact.
        (
            "iss_unsure_needed",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the destiny capsule",
                "the destiny capsule is connected to the unity capsule",
                "the unity capsule is connected to the tranquility capsule",
                "the cupola is not connected to the kibo capsule",
                "the cupola is not connected to the harmony capsule",
                "the cupola is not connected to the columbus capsule",
                "the cupola is not connected to the destiny capsule",
                "the cupola is not connected to the unity capsule",
                "go to the cupola",
                "i have no idea",
                "maybe",
            ],
        ),
        // A command that names a region to avoid is a contradiction, said before any plan.
        (
            "iss_avoid_contradiction",
            "kibo",
            &["avoid the kibo capsule", "stay in the kibo capsule"],
        ),
        // A command dropped for a new one passes its avoid on to the new one.
        (
            "iss_avoid_survives_dropped_command",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the destiny capsule",
                "avoid the harmony capsule",
                "go to the columbus capsule",
                "go to the destiny capsule",
            ],
        ),
        // Questions about the world model, answered from what the robot knows; a question
        // pending from the robot stays pending.
        (
            "iss_queries",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the laptop is in the columbus capsule",
                "go to the destiny capsule",
                "where is the laptop?",
                "where is the dock?",
                "what is connected to harmony?",
                "which modules are connected to the lab?",
                "what modules do you know?",
                "yes",
            ],
        ),
        // Several sentences in one line: one turn, each sentence in order.
        (
            "iss_several_sentences",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule. the harmony capsule is connected to the destiny capsule. go to the destiny capsule",
                "go to the harmony capsule; then go to the kibo capsule",
            ],
        ),
        // Several facts in one statement, each acknowledged; the pending command goes on.
        (
            "iss_coordinated_facts",
            "kibo",
            &[
                "go to the destiny capsule",
                "the harmony capsule is connected to the kibo capsule and the destiny capsule",
                "kibo and harmony are connected",
            ],
        ),
        // A standing order holds for every command until it is cancelled; `:world` shows it.
        (
            "iss_standing_avoid",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the destiny capsule",
                "the kibo capsule is connected to the columbus capsule",
                "the columbus capsule is connected to the destiny capsule",
                "always avoid the harmony capsule",
                "go to the destiny capsule",
                "go to the kibo capsule",
                ":world",
                "go to the harmony capsule",
                "you may go to the harmony capsule again",
                "go to the harmony capsule",
            ],
        ),
        // Polite wrappers, other yes words, and an answer that restates the fact.
        (
            "iss_polite",
            "kibo",
            &[
                "could you please go to the destiny capsule?",
                "sure",
                "yes, the harmony capsule is connected to the destiny capsule",
            ],
        ),
        // Standing conditional orders: said back in `:world`, followed by every command (the
        // route to the lab keeps out of harmony, which would send the robot on to columbus),
        // contradictions said before synthesis, forgotten on request; social talk.
        (
            "iss_conditional",
            "kibo",
            &[
                "hello",
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the destiny capsule",
                "kibo is connected to columbus",
                "if you are in harmony then go to columbus",
                ":world",
                "go to the lab",
                "yes",
                "go to harmony",
                "always avoid columbus",
                "go to kibo",
                "patrol kibo and node 2",
                "stop",
                "forget the condition about columbus",
                "always avoid columbus",
                "whenever you are in kibo, go to columbus",
                "go to node 2 whenever you get to the lab",
                "forget the conditions",
                "when you get to node 2, stay there",
                "if the laptop is in kibo then go to kibo",
                "thanks, good job",
            ],
        ),
        // Issue 16's operator forms: questions about the robot and the known ways, standing
        // and one-shot orders about several regions, "stay here", stop words from the lexicon.
        (
            "iss_operator_forms",
            "kibo",
            &[
                "are you in kibo?",
                "are you in the lab?",
                "how do i get to the lab?",
                "kibo connects to harmony",
                "there is a hatch between node 2 and the lab",
                "the laptop's in node 2",
                "how do i get to the lab?",
                "what is in node 2?",
                "what is in the cupola?",
                "never enter the cupola",
                "avoid columbus and node 1",
                ":world",
                "go to the lab and stay there",
                "halt!",
                "stay here",
                "if you are in kibo then go to harmony",
                "fetch the laptop",
                "go to zvezda",
            ],
        ),
        // Session 17: the way between two regions (with a misspelt name: a question, answered
        // at once with the question it was taken as, see `Guess::question`), a line
        // of several sentences that stops, "never" after the verb (a standing avoid, taken at
        // once), a patrol said as visits "till i say stop", emoji.
        (
            "iss_operator_session17",
            "kibo",
            &[
                "kibo is connected to harmony",
                "harmony & destiny are connected",
                "how do i get from destiny to kibo?",
                "how do u get from kibo to destny",
                "visit kibo and harmony til i say stop 🚀",
                "stop. STOP. u r in my face",
                "From now on you fly never more into the Tranquility.",
                ":world",
            ],
        ),
        // Fresh operator lines (session 11): a word before the sentence, two orders in one
        // sentence, "what are you doing?" with and without a question pending, "can you get
        // to …?", "what do you know about …?", coming back, a name the world lacks.
        (
            "iss_operator_fresh",
            "kibo",
            &[
                "astrobee, what are you doing?",
                "fyi kibo is connected to harmony",
                "go to the lab but avoid columbus",
                "what are you doing?",
                "yes",
                "can you get to the cupola?",
                "what do you know about node 2?",
                "tell me about the laptop",
                "fly to node 2 and then come back here",
                "go to kibo avoiding the lab",
                "leonardo is connected to unity",
                "cancel that",
            ],
        ),
        // Several commands in one line: where a command asks first, the rest of the line waits
        // for it (the next command would drop the question), and follows in the answer's turn;
        // a new command drops both.
        (
            "iss_queued_commands",
            "kibo",
            &[
                "kibo is connected to harmony",
                "go to the lab. then go to kibo. harmony is connected to columbus",
                "yes",
                "go to the cupola, then go to node 2",
                "go to columbus",
            ],
        ),
        // A line understood only without a few words: the robot names them and asks whether
        // the rest was meant; "yes" does it, "no" asks for another way, anything else is taken
        // as it is. Where the rest only asks, the robot answers at once and says the question
        // it took the line as; where it is an order to go with nothing that could turn it
        // around, the robot goes at once, saying the order it took and that "stop" takes it
        // back; an order on a condition the same, saying that "forget the conditions" takes
        // it back, and an avoid or a permission, saying what takes it back. A name the world
        // lacks is said as it is.
        (
            "iss_did_you_mean",
            "kibo",
            &[
                "kibo is connected to harmony",
                "I want you go to harmny, ok",
                "yes",
                "Astrobee, send your location, over.",
                "keep going to harmony",
                "no",
                "whats ur status",
                "where are you?",
                "Would ya ever go over to Kibo there like, good lad",
                "If you're standin in Harmony right now, git on over to the JEM",
                "forget the conditions",
                "stay outta columbus for good, im not jokin ye",
                "ok columbus unbanned, u can go in again",
                "Astrobee, proceed to Zvezda, over.",
            ],
        ),
        // A reply that starts with its answer and goes on with more than the grammar reads is
        // that answer, and the robot says what it could not use; an answer with a statement
        // about another fact is both; a word that starts a command
        // ("ok") is not taken as yes. A typo of a grammar word is proposed corrected; a stop
        // phrase may come with a call sign and "over".
        (
            "iss_answer_first",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "go to the destiny capsule",
                "affirm, Node 2 and Lab share the forward hatch",
                "go to the columbus capsule",
                "nope kibo only hooks up to node 2",
                "idk ask someone else lol",
                "ok go to the kibo capsule",
                "is kibo conected to columbus",
                "yes",
                "Astrobee, disregard last command, over.",
            ],
        ),
        // Operators' habits: a correction ("node 1, sorry, the lab") is proposed corrected, an
        // explanation after "because" is left out of the proposal, a word the lexicon lacks at
        // the end ("speedily") is left out and said, a procedure's label is read past, an
        // order the robot cannot carry out at all is refused as such.
        (
            "iss_operator_habits",
            "kibo",
            &[
                "the kibo capsule is connected to the harmony capsule",
                "the harmony capsule is connected to the destiny capsule",
                "Please move to Node 1, sorry, the lab.",
                "yes",
                "go to node 2 because the crew is busy",
                "go to harmony speedily",
                "Astrobee, Flight: egress Node 2, proceed to the Lab, expedite.",
                "yes",
                "CAUTION: Do not enter Node 3 until further notice.",
                "take a picture of the earth for me!",
                "Astrobee hold position, all stop",
            ],
        ),
    ];
    for (name, start, lines) in cases {
        let (t, _) = talk("iss", start, lines);
        snap(name, &t);
    }
}

/// Data-driven: the kind and text of the last reply of a dialogue, for refusals (no repair
/// makes the command possible) as opposed to answers to queries, and the `end` of a comment.
/// A yes/no answer that contradicts what the robot saw in flight is not recorded: the reply
/// says so in the sentence it uses for a stated fact ("i keep what i saw in flight: …"), and
/// the repair goes on as for a stated fact. The observation arrives between the question and
/// the answer, as another session's flight would bring it (`Shared::learn` of an
/// `Learned::Observed` on a second session of the same `protocol::Robot`).
#[test]
fn an_answer_that_contradicts_an_observation() {
    use specrepair::dialogue::{Learned, Shared};
    use specrepair::protocol::Robot;
    use specrepair::world::Atom;
    let kc = || Atom::connected("kibo", "columbus");
    let facts = "the kibo capsule is connected to the harmony capsule";
    // (snapshot, lines before the observation, what was seen, lines after it, the final kind)
    let cases = [
        (
            "answer_contradicts_observation_yes",
            [facts, "go to the columbus capsule"],
            kc().fails(),
            vec!["yes", "yes"],
            Kind::Done,
        ),
        (
            "answer_contradicts_observation_no",
            [facts, "go to the columbus capsule"],
            kc().holds(),
            vec!["no"],
            Kind::Done,
        ),
    ];
    for (name, before, seen, after, last) in cases {
        let robot = Robot::new(world("kibo-harmony-columbus"), None).unwrap();
        let mut other = robot.session();
        let mut d = Dialogue::new(Grammar::builtin(), world("kibo-harmony-columbus"), Some("kibo"))
            .unwrap()
            .with_shared(Box::new(robot.session()));
        let mut out = String::new();
        for l in before {
            turn(&mut d, l, &mut out);
        }
        assert!(
            out.contains("robot: is the kibo capsule connected to the columbus capsule?"),
            "{out}"
        );
        other.learn(&Learned::Observed(seen.clone())).unwrap();
        out.push_str(&format!("(another session's flight: {seen})\n"));
        let mut replies = Vec::new();
        for l in &after {
            replies.extend(turn(&mut d, l, &mut out));
        }
        let kept = format!(
            "i keep what i saw in flight: the kibo capsule is {}connected to the columbus capsule",
            if seen.holds { "" } else { "not " }
        );
        assert_eq!(replies[0].kind, Kind::Info, "{name}: {out}");
        assert_eq!(replies[0].text, kept, "{name}");
        assert!(!replies[0].end_of_turn, "{name}: the repair goes on in the same turn");
        assert_eq!(replies.last().map(|r| r.kind), Some(last), "{name}: {out}");
        // Nothing of the answer was recorded: the robot's world keeps the observation.
        let w = robot.world();
        assert_eq!(
            w.source(&seen.atom),
            Some(specrepair::world::Source::Observed),
            "{name}"
        );
        assert!(w.known_facts().contains(&seen), "{name}");
        snap(name, &out);
    }
}

#[test]
fn final_reply_kinds() {
    let cupola_walled: Vec<String> = ["kibo", "harmony", "columbus", "destiny", "unity", "tranquility"]
        .iter()
        .map(|r| format!("the cupola is not connected to the {r} capsule"))
        .chain(["go to the cupola".to_string()])
        .collect();
    let cupola_walled: Vec<&str> = cupola_walled.iter().map(String::as_str).collect();
    let cases: &[(&str, &str, &[&str], Kind, &str)] = &[
        (
            "iss",
            "kibo",
            &cupola_walled,
            Kind::Refusal,
            "i cannot reach the cupola",
        ),
        (
            "iss",
            "kibo",
            &["avoid the destiny capsule", "go to the destiny capsule"],
            Kind::Refusal,
            "i cannot go to the destiny capsule",
        ),
        (
            "kibo-harmony-columbus",
            "kibo",
            &[
                "the harmony capsule is not connected to the columbus capsule",
                "the kibo capsule is not connected to the columbus capsule",
                "go to the columbus capsule",
            ],
            Kind::Refusal,
            "i cannot reach the columbus capsule",
        ),
        (
            "iss",
            "kibo",
            &["where are you?"],
            Kind::Answer,
            "i am in the kibo capsule",
        ),
        (
            "iss",
            "kibo",
            &["is the kibo capsule connected to the harmony capsule?"],
            Kind::Answer,
            "i do not know",
        ),
        ("iss", "kibo", &["# a comment: nothing to say"], Kind::End, ""),
        ("iss", "kibo", &["levitate me"], Kind::Error, "unknown word"),
    ];
    for (world_name, start, lines, kind, text) in cases {
        let (_, r) = talk(world_name, start, lines);
        let last = r.last().expect("a reply");
        assert_eq!(last.kind, *kind, "{lines:?}: {r:?}");
        assert!(last.text.starts_with(text), "{lines:?}: {:?}", last.text);
        if *kind == Kind::Refusal {
            assert!(r.iter().all(|x| x.kind != Kind::Answer), "{r:?}");
        }
    }
}
