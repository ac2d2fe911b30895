//! The last reading of a line the grammar refuses: its skeleton. Each sentence's names and the
//! words that carry an order, a fact or a question (by the lexicon's classes) are read in
//! order, every other word is left out, and the sentence is said again in the grammar's own
//! plain form ("Astrobee, Flight: egress Kibo, proceed to Harmony, expedite." → "go to Harmony").
//! The robot only ever proposes a skeleton; the person confirms it.
//!
//! Roles (lexicon classes): a motion verb (`goto`, `enter`, `visit`, `comeback`; `home`), `stay`,
//! `avoid`, `patrol`, lifting an avoid (`unavoid`, `sklift`), a standing order (`always`,
//! `never`, `skstanding`), a negation (`neg`, `never`, `nohatch`, "no"), `via`, a connection
//! (`connected`, `hatch`, `nohatch`), a condition (`cond`), a question (a question word, "?",
//! `skask`; `skroute`, `skwhere`), and what the robot cannot do (`unable`, `carry`: no skeleton).

use super::parse::Vocabulary;
use super::tokens::tokenize;

/// What a word (or phrase) of a sentence does in its skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Go,
    Home,
    Stay,
    Avoid,
    /// "X is off limits": an avoid said after its names.
    OffLimits,
    Patrol,
    Lift,
    /// "you may", "you can": lifting an avoid only with "again" ("you can enter columbus
    /// again"); else a request ("please you can go to columbus?").
    Permit,
    Again,
    Standing,
    /// "for the next command only", "just this once": not a standing order.
    OneShot,
    Neg,
    Via,
    Connect,
    /// A hatch said to be shut ("closed", "sealed"): not connected.
    Shut,
    Cond,
    Ask,
    /// "could you", "please": a question that is a request.
    Modal,
    Route,
    Where,
    /// "your current position": where the robot is.
    YourLoc,
    You,
    Unable,
    /// Carrying ("bring", "take"): no order has a skeleton with it, a question may.
    Carry,
    /// A region's name (the words as typed).
    Region,
    /// An object's name.
    Object,
}

/// Classes of each role, longest phrase first where they overlap.
const ROLES: &[(&str, Role)] = &[
    ("oneshot", Role::OneShot),
    ("unable", Role::Unable),
    ("carry", Role::Carry),
    ("nohatch", Role::Connect),
    ("hatch", Role::Connect),
    ("unavoid", Role::Lift),
    ("permit", Role::Permit),
    ("again", Role::Again),
    ("sklift", Role::Lift),
    ("never", Role::Standing),
    ("always", Role::Standing),
    ("skstanding", Role::Standing),
    ("avoid", Role::Avoid),
    ("avoiding", Role::Avoid),
    ("offlimits", Role::OffLimits),
    ("patrol", Role::Patrol),
    // "kibo harmony kibo harmony til i say stop" ("keep" alone is no patrol: "keep going to";
    // class `sknot`).
    ("repeatedly", Role::Patrol),
    ("stay", Role::Stay),
    ("home", Role::Home),
    ("comeback", Role::Go),
    ("visit", Role::Go),
    ("goto", Role::Go),
    ("enter", Role::Go),
    ("via", Role::Via),
    ("connected", Role::Connect),
    ("skshut", Role::Shut),
    ("cond", Role::Cond),
    ("skroute", Role::Route),
    // ("Plot a course from Columbus to Tranquility and put it on screen": a way asked, not
    // "plot a course", a go.)
    ("howfrom", Role::Route),
    ("skwhere", Role::Where),
    ("yourloc", Role::YourLoc),
    ("skask", Role::Ask),
    ("what", Role::Ask),
    ("modal", Role::Modal),
    ("please", Role::Modal),
    ("neg", Role::Neg),
    ("skneg", Role::Neg),
    ("skgo", Role::Go),
    ("you", Role::You),
];

/// First words that make a sentence a question.
const ASKING: &[&str] = &[
    "how", "where", "what", "which", "whats", "wheres", "is", "are", "does", "do",
];

/// A part of a sentence: its role, where it starts (token index), and its words as typed.
#[derive(Debug, Clone)]
struct Part {
    role: Role,
    at: usize,
    text: String,
    /// The part right before it is a negation ("don't go through unity").
    negated: bool,
    /// Whether a comma, "because" and the like separate it from the part before.
    new_clause: bool,
    /// The word before it (a determiner aside) is "in", "at", "inside" (class `in`).
    after_in: bool,
    /// The word before it (a determiner aside) is one the lexicon lacks ("non passare per
    /// destiny"): what it says of the name is not known.
    after_unknown: bool,
    /// Only words the lexicon lacks come before it, one or two ("tráeme la laptop"): an
    /// order in words it does not know.
    led_by_unknown: bool,
    /// Only words that join a list ("and", "the", "module") come between it and the part
    /// before ("the cupola this passage and make for unity": not so).
    glued: bool,
}

impl Part {
    /// Where the words after it start (its words as typed are one token each, as far as the
    /// skeleton counts).
    fn end(&self) -> usize {
        self.at + self.text.split_whitespace().count()
    }
}

/// The line said again in the grammar's plain form, one form per sentence that has one, or
/// None where a sentence with a name has none, or no sentence has one.
pub(super) fn skeleton(vocab: &Vocabulary, sentences: &[String]) -> Option<Vec<String>> {
    let mut out: Vec<String> = Vec::new();
    for s in sentences {
        // "stay in harmony. actually no, stay in unity": a sentence that starts with a
        // correction says the one meant instead of those before it; a correction inside a
        // sentence ("via unity, or rather via harmony, not unity") is not framed.
        let tokens = tokenize(s).ok()?;
        let words: Vec<&str> = tokens.iter().map(|t| t.text.as_str()).collect();
        // "Laptop. Go to the laptop. Go.": a sentence that only urges adds nothing.
        if vocab.is_phrase("urge", &words) {
            continue;
        }
        // "Go to kibo. Never mind.": a stop takes back what came before it.
        if vocab.is_phrase("stop", &words) {
            return None;
        }
        // One after a mark ("go to kibo, scratch that, go to columbus") says the rest instead
        // of what came before it.
        let corrects = |i: usize| vocab.longest_phrase("correction", &words[i..]);
        let marked = |i: usize| {
            i == 0
                || s.get(tokens[i - 1].span.end..tokens[i].span.start)
                    .is_some_and(|b| b.contains([',', ';', ':', '-', '\u{2013}', '\u{2014}', '\u{2026}']))
        };
        let mut from = None;
        let mut i = 0;
        while i < words.len() {
            match corrects(i) {
                0 => i += 1,
                _ if !marked(i) => return None,
                n => {
                    from = Some(i + n);
                    i += n;
                }
            }
        }
        let s = match from {
            None => s.as_str(),
            Some(n) if n < words.len() => {
                out.clear();
                &s[tokens[n].span.start..]
            }
            // "go to kibo. scratch that.": a sentence that is only a correction takes back
            // what came before it ("if you're not, never mind" takes back its own words).
            Some(_) if vocab.is_phrase("correction", &words) => return None,
            Some(_) => continue,
        };
        let parts = parts(vocab, s)?;
        let first = s.split_whitespace().next().unwrap_or_default().to_lowercase();
        let first = first.trim_matches(|c: char| !c.is_alphanumeric());
        let named = parts.iter().any(|p| matches!(p.role, Role::Region | Role::Object));
        // The first question word, or one a letter from it ("hw", "wher").
        let asked_at = tokenize(s).ok()?.iter().position(|t| super::asks_word(vocab, &t.text));
        let wh = asked_at.is_some();
        // "Tranquility. Don't go through Destiny this time.": a name said alone, in a line of
        // clipped orders, is where to go.
        let alone = match parts.as_slice() {
            [p] if matches!(p.role, Role::Region | Role::Object)
                && !s.contains('?')
                && words.iter().all(|w| {
                    p.text.to_lowercase().split_whitespace().any(|n| n == *w)
                        || ["det", "head", "please", "end"].iter().any(|c| vocab.in_class(c, w))
                }) =>
            {
                Some(format!("go to {}", said(p)))
            }
            _ => None,
        };
        let only_not = parts.iter().any(negates)
            && words.iter().all(|w| {
                NEGATING.contains(w)
                    || ["no", "do", "n't"].contains(w)
                    || ["end", "please", "timing"].iter().any(|c| vocab.in_class(c, w))
            });
        // "how do i get from no two to tranquility": a way from a place the skeleton does not
        // read is not the way from here.
        // ("… from here", "… from your present location": the way from where the robot is.)
        let from_unread = (0..words.len()).filter(|&f| vocab.in_class("from", words[f])).any(|f| {
            let to = (f + 1..words.len())
                .find(|&j| vocab.in_class("to", words[j]))
                .unwrap_or(words.len());
            !(f + 1..to).any(|j| {
                ["here", "herenp", "yourloc"]
                    .iter()
                    .any(|c| vocab.longest_phrase(c, &words[j..]) > 0)
            })
        });
        // ("Unity is not connected with Cupola, ok?": a mark after closing words asks for a
        // read-back, not about the fact.)
        let tag = s
            .trim_end_matches(|c: char| !c.is_alphanumeric())
            .rsplit([',', ';', ':'])
            .next()
            .map(super::words_of)
            .is_some_and(|w| {
                let w: Vec<&str> = w.iter().map(String::as_str).collect();
                !w.is_empty() && vocab.is_phrase("end", &w)
            });
        // ("i think columbus is connected to harmony? pretty sure": told, not asked.)
        let marked = s.contains('?') && (!tag || wh) && (wh || !super::believed(vocab, &words));
        let framed = alone.or_else(|| frame(&parts, marked || ASKING.contains(&first), wh));
        let framed = framed.filter(|f| !(from_unread && f.starts_with("how do i get to ")));
        // "I remember when they berthed Node 3 in 2010, what a week that was.": a question
        // about a connection asks before it says the connection.
        let told_first = asked_at.is_some_and(|w| parts.iter().any(|p| p.role == Role::Connect && p.at < w));
        let framed = framed.filter(|f| !(told_first && !s.contains('?') && f.starts_with("what is connected to ")));
        match framed {
            // "X is out of scope permanently. Don't enter it.": an avoid said for good and
            // again is said once, for good.
            Some(f) if out.iter().any(|o| o.strip_prefix("always ") == Some(f.as_str())) => {}
            Some(f)
                if f.starts_with("always avoid ")
                    && out
                        .last()
                        .is_some_and(|o| Some(o.as_str()) == f.strip_prefix("always ")) =>
            {
                out.pop();
                out.push(f);
            }
            Some(f) => out.push(f),
            // A sentence that names nothing is left out (a story, a sign-off); so is one that
            // names a place and says nothing of it, before an order ("we have a contingency
            // in the lab. get over to node 1"), not after one ("… step 3: conclude at node 1").
            // But an order that names nothing ("go check it out!") is not left out (one that
            // goes on with the last: "continue until directed to terminate").
            // ("go to kibo. not now.", "… Don't.": a sentence that only says "not" takes
            // back what came before it; "No ambulation." does not.)
            // ("Cupola is off limits. Always, this is permanent rule.": one that says only for
            // good makes the avoid before it for good.)
            None if !named
                && !only_not
                && !parts.first().is_some_and(|p| {
                    p.at == 0
                        && matches!(p.role, Role::Go | Role::Stay | Role::Avoid)
                        && !["continue", "carry on", "keep", "keep going"].contains(&p.text.to_lowercase().as_str())
                }) =>
            {
                let for_good = parts.iter().any(|p| p.role == Role::Standing)
                    && !parts
                        .iter()
                        .any(|p| matches!(p.role, Role::OneShot | Role::Neg) || negates(p));
                if let Some(last) = out.last_mut().filter(|o| for_good && o.starts_with("avoid ")) {
                    *last = format!("always {last}");
                }
            }
            None if out.is_empty()
                && parts.iter().all(|p| {
                    matches!(p.role, Role::Region | Role::Object | Role::You | Role::Modal) && !p.after_unknown
                }) => {}
            None => return None,
        }
    }
    (!out.is_empty()).then_some(out)
}

/// The sentence's parts in order (None: it tokenizes badly, or asks for what cannot be done).
fn parts(vocab: &Vocabulary, sentence: &str) -> Option<Vec<Part>> {
    // Notation ("in(kibo) -> goto(harmony)") is not read as English.
    if sentence.contains(['<', '>', '=', '(', ')', '{', '}', '[', ']', '|', '&']) {
        return None;
    }
    let tokens = tokenize(sentence).ok()?;
    // A word the lexicon lacks is read as the grammar's word it is a typo of ("conects").
    let corrected: Vec<String> = tokens
        .iter()
        .map(|t| match vocab.is_known(&t.text) || t.text.chars().count() < 5 {
            true => t.text.clone(),
            false => vocab
                .nearest_class_word(&t.text)
                // One letter off, never the first ("lying" is not "flying").
                .filter(|w| strsim::levenshtein(w, &t.text) == 1 && w.chars().next() == t.text.chars().next())
                .unwrap_or_else(|| t.text.clone()),
        })
        .collect();
    let words: Vec<&str> = corrected.iter().map(String::as_str).collect();
    let typed = |a: usize, b: usize| {
        sentence
            .get(tokens[a].span.start..tokens[b - 1].span.end)
            .unwrap_or_default()
            .to_string()
    };
    let mut parts: Vec<Part> = Vec::new();
    let mut i = 0;
    let mut boundary = false;
    while i < words.len() {
        if i > 0 {
            let between = sentence
                .get(tokens[i - 1].span.end..tokens[i].span.start)
                .unwrap_or_default();
            boundary |= between.contains([',', ':', '-']) || vocab.longest_phrase("subord", &words[i..]) > 0;
        }
        // "is off limits" is not "is off" (of "the cupola is off node 3").
        if vocab.in_class("cop", words[i]) && vocab.longest_phrase("offlimits", &words[i + 1..]) > 0 {
            i += 1;
            continue;
        }
        let name = vocab.longest_phrase("region", &words[i..]);
        let object = vocab.longest_phrase("object", &words[i..]);
        let (role, n) = if name.max(object) > 0 {
            (
                if object > name { Role::Object } else { Role::Region },
                name.max(object),
            )
        } else {
            ROLES
                .iter()
                .map(|&(c, r)| (r, vocab.longest_phrase(c, &words[i..])))
                .filter(|&(_, n)| n > 0)
                .max_by_key(|&(_, n)| n)
                .unwrap_or((Role::You, 0))
        };
        // "ye can gan back in tranquility noo": "you can" said another way lets the robot go,
        // as "you can" does (class `permit`), not a request.
        let role = match role {
            Role::Modal if n == 2 && vocab.in_class("you", words[i]) && vocab.in_class("canagain", words[i + 1]) => {
                Role::Permit
            }
            r => r,
        };
        // "the location of objects" is not the robot's location ("the location of the robot"
        // is).
        let whose = |j: usize| match words.get(j) {
            Some(w) if vocab.in_class("det", w) => words.get(j + 1).copied(),
            w => w.copied(),
        };
        if role == Role::YourLoc
            && words.get(i + n) == Some(&"of")
            && !whose(i + n + 1).is_some_and(|w| vocab.in_class("you", w))
        {
            i += n;
            continue;
        }
        // "no dramas", "no worries": a closing says no "no".
        if let n @ 1.. = super::no_closing(vocab, &words[i..]) {
            i += n;
            continue;
        }
        // "bring me the laptop" carries; "bring me to the cupola" goes.
        let role = match role {
            Role::Go
                if vocab.longest_phrase("carry", &words[i..]) == n
                    && !words.get(i + n).is_some_and(|w| vocab.in_class("to", w)) =>
            {
                Role::Carry
            }
            r => r,
        };
        let negation = words[i] == "no" || NEGATING.contains(&words[i]);
        // "passing through Tranquillity": a word the lexicon lacks where a way is named may be
        // a name it lacks.
        let after_via = parts.last().is_some_and(|p| p.role == Role::Via && p.at + 3 >= i);
        let capital = sentence
            .get(tokens[i].span.start..)
            .and_then(|s| s.chars().next())
            .is_some_and(char::is_uppercase);
        let name_like = capital || vocab.nearest_name_in_world(words[i]).is_some();
        // "go to the us lab than unit he than kibo": so may one right after a name, or a word
        // after it, in a list of them (a capitalised one, or one close to a name).
        let after_name = !boundary && parts.last().is_some_and(|p| p.role == Role::Region && i <= p.end() + 1);
        if n == 0 && (after_via || after_name) && !vocab.is_known(words[i]) && name_like {
            return None;
        }
        // "laptops sittin in tranquility, on its dock i reckon": a word the lexicon lacks that
        // is a typo of an object's name may be that object; the skeleton cannot tell which
        // object the line is about. (Not a short word: "deck" is no "dock".)
        if n == 0
            && words[i].chars().count() > 4
            && !vocab.is_known(words[i])
            && vocab
                .nearest_name_in_world(words[i])
                .is_some_and(|name| vocab.is_phrase("object", &name.split(' ').collect::<Vec<_>>()))
        {
            return None;
        }
        if n == 0 {
            if negation && double_negation(&parts, i) {
                return None;
            }
            if negation {
                parts.push(Part {
                    role: Role::Neg,
                    at: i,
                    text: words[i].to_string(),
                    negated: false,
                    new_clause: std::mem::take(&mut boundary),
                    after_in: false,
                    after_unknown: false,
                    led_by_unknown: false,
                    glued: false,
                });
            }
            i += 1;
            continue;
        }
        // A role's words where a phrase of class `sknot` at least as long starts: no role
        // ("keep" alone is no patrol; "the cargo's cleared out of tranquility" is no order).
        if vocab.longest_phrase("sknot", &words[i..]) >= n {
            i += n;
            continue;
        }
        // "i wait you there", "so i can film it": what the person does, not an order.
        // ("never go there again til i unban it": a lift the person will do is no lift.)
        let until_they = |i: usize| {
            super::by_person(&words, i, 1)
                && words[i.saturating_sub(3)..i]
                    .iter()
                    .any(|w| ["until", "till", "til", "unless"].contains(w))
        };
        let theirs = match role {
            Role::Go | Role::Stay | Role::Patrol | Role::Avoid | Role::Home => super::by_person(&words, i, 1),
            Role::Lift => until_they(i),
            Role::Unable | Role::Carry | Role::Ask => super::by_person(&words, i, 2),
            _ => false,
        };
        if theirs {
            i += n;
            continue;
        }
        // ("and tarry not", "stir not thence": a "not" right after a verb of staying negates
        // it.)
        if role == Role::Neg
            && words[i] == "not"
            && let Some(last) = parts.last_mut().filter(|p| p.end() == i && p.role == Role::Stay)
        {
            last.negated = true;
            i += n;
            continue;
        }
        if role == Role::Unable || (role == Role::Neg && double_negation(&parts, i)) {
            return None;
        }
        // ("never go there"; "by eod, route through node 3": a standing word that does not
        // negate negates nothing.)
        // ("Don't you ever go wanderin into Columbus": "don't" read as an avoid negates too,
        // and a standing word that is negated passes it on.)
        let negated = parts.last().is_some_and(|p| {
            let negating = match p.role {
                Role::Neg => true,
                Role::Avoid => negates(p),
                Role::Standing => negates(p) || p.negated,
                _ => false,
            };
            // (Counted from the part's end: "Don't you ever" is one part.)
            negating && p.end() + 2 >= i
        });
        let before = match i.checked_sub(1) {
            Some(b) if vocab.in_class("det", words[b]) => b.checked_sub(1),
            b => b,
        };
        parts.push(Part {
            role,
            at: i,
            text: typed(i, i + n),
            negated,
            new_clause: std::mem::take(&mut boundary),
            after_in: before.is_some_and(|b| vocab.in_class("in", words[b])),
            after_unknown: before.is_some_and(|b| !vocab.is_word(words[b])),
            led_by_unknown: (1..=2).contains(&i) && words[..i].iter().all(|w| !vocab.is_word(w)),
            glued: parts.last().is_none_or(|p| {
                words.get(p.end()..i).is_some_and(|gap| {
                    gap.iter()
                        .all(|w| ["cc", "det", "head"].iter().any(|c| vocab.in_class(c, w)))
                })
            }),
        });
        i += n;
    }
    // "don't" is read as one phrase of `avoid` ("don't go to") where the lexicon has it.
    Some(parts)
}

/// Words that negate what follows them (alone, or inside a part's phrase: "don't go").
const NEGATING: &[&str] = &["n't", "not", "never", "dont"];

/// Whether a part says "not" ("never", "don't go").
fn negates(p: &Part) -> bool {
    p.role == Role::Neg
        || p.text
            .to_lowercase()
            .split(|c: char| !c.is_alphanumeric() && c != '\'')
            .any(|w| NEGATING.contains(&w) || w == "no" || w.ends_with("n't"))
}

/// A name part as a plain form says it: an object with "the".
fn said(p: &Part) -> String {
    match p.role {
        Role::Object => format!("the {}", p.text),
        _ => p.text.clone(),
    }
}

/// Whether a negation at token `i` follows one right before it ("don't not go to the
/// cupola"): two negations are not framed.
fn double_negation(parts: &[Part], i: usize) -> bool {
    parts.last().is_some_and(|p| {
        let t = p.text.to_lowercase();
        let negates = p.role == Role::Neg || NEGATING.iter().any(|w| t.contains(w));
        negates && p.at + 3 >= i
    })
}

/// The plain form of one sentence's parts.
fn frame(parts: &[Part], question: bool, wh: bool) -> Option<String> {
    let has = |r: Role| parts.iter().any(|p| p.role == r);
    // "you don't need to avoid harmony anymore", "Columbus is no longer off limits": a negated
    // avoid lifts it, or means something the skeleton cannot say; it is never an avoid.
    if parts
        .windows(2)
        .any(|w| w[0].role == Role::Neg && matches!(w[1].role, Role::Avoid | Role::OffLimits))
    {
        return None;
    }
    let names: Vec<&Part> = parts.iter().filter(|p| p.role == Role::Region).collect();
    let object = parts.iter().find(|p| p.role == Role::Object);
    let negative = has(Role::Neg) || has(Role::Shut) || parts.iter().any(|p| p.text.to_lowercase().contains("no "));
    let asks = question || wh || has(Role::Ask);
    // Where a thing is, or the robot, only where the sentence asks it ("i heard you have to
    // be told where it is" asks nothing).
    let asked_where = (question || has(Role::Ask)) && has(Role::Where);
    // Names said one after another ("A and B", "A then B").
    let list = |ps: &[&Part], sep: &str| ps.iter().map(|p| said(p)).collect::<Vec<_>>().join(sep);
    let connect = has(Role::Connect) || has(Role::Shut);
    // Questions; a request put as one ("could you fly to the cupola?") is an order below, not
    // one with a question word ("why did you go to kibo?").
    if asks {
        let asked = match (object, names.as_slice()) {
            (Some(o), []) if asked_where => Some(format!("where is {}", said(o))),
            // ("what's connected to node 2, not counting kibo?" does not ask whether two are.)
            (None, [a, b]) if connect && !wh => Some(format!("is {} connected to {}", said(a), said(b))),
            // ("G'day mate, reckon you could zip over to Columbus?": a question word asks it.)
            (None, [a]) if connect && (wh || has(Role::Ask)) => Some(format!("what is connected to {}", said(a))),
            (None, [a]) if has(Role::Route) => Some(format!("how do i get to {}", said(a))),
            (None, []) if (asked_where && has(Role::You)) || ((question || has(Role::Ask)) && has(Role::YourLoc)) => {
                Some("where are you".to_string())
            }
            _ => None,
        };
        // Only a request ("could you fly to the cupola?") goes on to be an order.
        if asked.is_some() || wh || !has(Role::Modal) {
            return asked;
        }
    }
    if has(Role::Carry) {
        return None;
    }
    let motion = has(Role::Go) || has(Role::Stay) || has(Role::Patrol) || has(Role::Home);
    // Facts: two modules joined or not, or where an object is.
    if connect && !motion && !has(Role::Avoid) && names.len() >= 2 {
        if let [a, b] = names.as_slice() {
            let not = if negative { "not " } else { "" };
            return Some(format!("{} is {not}connected to {}", said(a), said(b)));
        }
        // "A is connected to B, and B is in turn connected to C", "A connects to B and B to
        // C": the names two by two, each pair a fact (all of them so, none negated).
        if names.len() % 2 == 1 || negative {
            return None;
        }
        let facts: Vec<String> = names
            .chunks(2)
            .map(|p| format!("{} is connected to {}", said(p[0]), said(p[1])))
            .collect();
        return Some(facts.join(". "));
    }
    // "if you are in A then go to B" (only to a region): A right after "in", a motion verb
    // between A and B. Any other line with "if", "once" or "when" has no skeleton (an "if"
    // inside a polite phrase counts: "i'd appreciate it if you would").
    let polite_if = parts
        .iter()
        .any(|p| p.role == Role::Modal && p.text.to_lowercase().split_whitespace().any(|w| w == "if"));
    if has(Role::Cond) || polite_if {
        let go_between = |a: &Part, b: &Part| parts.iter().any(|p| p.role == Role::Go && a.at < p.at && p.at < b.at);
        return match names.as_slice() {
            [a, b] if a.after_in && go_between(a, b) && object.is_none() => {
                Some(format!("if you are in {} then go to {}", said(a), said(b)))
            }
            _ => None,
        };
    }
    if let (Some(o), [a], false) = (object, names.as_slice(), motion || has(Role::Avoid)) {
        // ("tráeme la laptop porfa, la necesito aquí en el node 2": what the words before the
        // object say of it is not known.)
        return (!negative && !o.led_by_unknown).then(|| format!("{} is in {}", said(o), said(a)));
    }
    // Lifting a standing avoid.
    let again = has(Role::Again)
        || parts
            .iter()
            .any(|p| p.role == Role::Permit && p.text.to_lowercase().contains("again"));
    // "you can now go to Cupola, I have cleared it": the grammar reads "you can go to A" so
    // too (a permission right before the verb; "you can't" is no permission).
    let permits = parts
        .windows(2)
        .any(|w| w[0].role == Role::Permit && !w[0].negated && matches!(w[1].role, Role::Go));
    if (has(Role::Lift) || (has(Role::Permit) && again) || (permits && !negative && object.is_none()))
        && !has(Role::Avoid)
    {
        return match names.as_slice() {
            [a] => Some(format!("you may go to {} again", said(a))),
            _ => None,
        };
    }
    // What to keep out of: names after "avoid", or after a negated motion verb, in its clause.
    // Names before the first verb may go ("egress Kibo, proceed to Harmony"); a name after
    // one that no verb takes means there is no skeleton.
    let mut avoided: Vec<&Part> = Vec::new();
    let mut goals: Vec<&Part> = Vec::new();
    let mut vias: Vec<&Part> = Vec::new();
    let mut goal_object: Option<&Part> = None;
    let mut state: Option<Role> = None;
    let mut verbs = false;
    // A name left out before the first verb, not yet set apart from it by a comma.
    let mut loose = false;
    // Names since the last comma that no verb took ("columbus is off limits").
    let mut pending: Vec<&Part> = Vec::new();
    let mut last: Option<Role> = None;
    for p in parts {
        // "patrol destiny, unity and tranquility": a name after a name is in the same list.
        let listed = p.role == Role::Region && last == Some(Role::Region);
        let after_avoid = last == Some(Role::Avoid);
        if p.new_clause && state != Some(Role::Via) && !listed {
            state = None;
        }
        last = Some(p.role);
        loose &= !p.new_clause;
        if p.new_clause {
            pending.clear();
        }
        if p.role == Role::OffLimits {
            avoided.append(&mut pending);
            loose = false;
            continue;
        }
        if loose && matches!(p.role, Role::Go | Role::Stay | Role::Patrol | Role::Avoid | Role::Home) {
            return None;
        }
        match p.role {
            Role::Avoid => state = Some(Role::Avoid),
            Role::Go | Role::Stay | Role::Patrol | Role::Via if p.negated => state = Some(Role::Avoid),
            Role::Go | Role::Stay | Role::Patrol | Role::Home => state = Some(Role::Go),
            Role::Via if state != Some(Role::Avoid) => state = Some(Role::Via),
            // "you fly never more into the Tranquility": a negation after the verb keeps the
            // names after it out, as one before it does.
            Role::Neg | Role::Standing if state == Some(Role::Go) && negates(p) => state = Some(Role::Avoid),
            // "the dock in the jem": the object is the goal, the region where it is.
            Role::Object if state == Some(Role::Go) && goals.is_empty() => goal_object = Some(p),
            // "destiny, then unity, then back to the dock": one more goal.
            Role::Object if state == Some(Role::Go) => goals.push(p),
            Role::Region if goal_object.is_some() && state == Some(Role::Go) => {}
            Role::Region => match state {
                // ("steer clear of the cupola this passage and make for unity", "refrain
                // from entering harmony en route to kibo": a second name is avoided only in a
                // list, or after a verb of its own.)
                Some(Role::Avoid) if !(avoided.is_empty() || after_avoid || (listed && p.glued)) => return None,
                Some(Role::Avoid) => avoided.push(p),
                Some(Role::Via) => vias.push(p),
                Some(_) => goals.push(p),
                None if verbs => return None,
                None => {
                    loose = true;
                    pending.push(p);
                }
            },
            _ => {}
        }
        verbs |= state.is_some();
    }
    if goal_object.is_some() && !(goals.is_empty() && vias.is_empty() && avoided.is_empty()) {
        return None;
    }
    // "for the duration of the next command only": one-shot, whatever else it says.
    let standing = has(Role::Standing) && !has(Role::OneShot);
    let avoid = |a: &[&Part]| format!("{}avoid {}", if standing { "always " } else { "" }, list(a, " and "));
    let home = has(Role::Home) && goals.is_empty() && goal_object.is_none();
    // "visit a, b, and back home": home is a goal the form cannot say after others.
    if has(Role::Home) && !goals.is_empty() && !goals.iter().any(|p| p.role == Role::Object) {
        return None;
    }
    // ("… unto the Cupola, and tarry not!": a stay negated is none.)
    let stays = parts.iter().any(|p| p.role == Role::Stay && !p.negated);
    let go = match (goals.as_slice(), vias.as_slice()) {
        _ if has(Role::Patrol) => {
            // ("kibo harmony kibo harmony": each once.)
            let mut all: Vec<&Part> = Vec::new();
            for p in goals.iter().chain(&vias) {
                if !all.iter().any(|q| q.text.eq_ignore_ascii_case(&p.text)) {
                    all.push(p);
                }
            }
            (all.len() >= 2).then(|| format!("patrol {}", list(&all, " and ")))
        }
        ([], []) if home => Some("go home".to_string()),
        ([], []) if avoided.is_empty() => goal_object.map(|o| format!("go to {}", said(o))),
        ([], []) => None,
        // "head over by node 3": the one way is the goal.
        ([], [v]) if has(Role::Go) => Some(format!("go to {}", said(v))),
        _ if !motion => None,
        ([g], []) if stays => Some(format!("stay in {}", said(g))),
        ([g], []) => Some(format!("go to {}", said(g))),
        ([g], v) => Some(format!("go to {} via {}", said(g), list(v, " and "))),
        // ("keep going Columbus to Kibo and Kibo to Columbus": a region twice in a row is
        // there and back, no visit the form can say.)
        (g, []) if g.windows(2).any(|w| w[0].text.eq_ignore_ascii_case(&w[1].text)) => None,
        (g, []) if !stays => Some(format!("visit {}", list(g, " then "))),
        _ => None,
    };
    match (avoided.is_empty(), go) {
        (true, go) => go,
        // ("dont go straight to the lab, head thru Unity first then onto Destiny": a way
        // with no goal the form can say is no line to leave out.)
        (false, None) if goals.is_empty() && vias.is_empty() => Some(avoid(&avoided)),
        (false, None) => None,
        // A one-shot avoid is for the order it goes with; a standing one is said first.
        (false, Some(go)) if standing => Some(format!("{}. {go}", avoid(&avoided))),
        (false, Some(go)) => Some(format!("{go} avoiding {}", list(&avoided, " and "))),
    }
}
