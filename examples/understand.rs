//! What the shipped grammar makes of each line of stdin, in the default world, read as the
//! dialogue reads it (`language::read`): the symbols, else (for a line that starts with a tab:
//! a reply to a yes/no question the robot asked) the answer said first, else the guess the
//! robot would propose, else the error. For scoring operator sets by hand:
//! `cargo run --release --example understand < lines.txt`. With a directory as its argument
//! (`… --example understand grammar < lines.txt`) it reads the grammar files there at start
//! instead of the compiled-in ones, so that an edit of the lexicon is tried without a rebuild.

use specrepair::language::{Grammar, Reading, read};
use specrepair::world::World;
use std::io::BufRead;

fn main() {
    let grammar = match std::env::args().nth(1) {
        Some(dir) => match Grammar::load(&dir) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("understand: {e}");
                std::process::exit(2);
            }
        },
        None => Grammar::builtin(),
    };
    let world = World::iss();
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else { break };
        let (answering, line) = match line.strip_prefix('\t') {
            Some(rest) => (true, rest.to_string()),
            None => (false, line),
        };
        let said = if grammar.is_stop(&line) {
            "stop".to_string()
        } else {
            match read(&grammar, &world, &line, answering) {
                Reading::Understood(syms) => format!("{syms:?}"),
                Reading::Answered(a) => format!("answer-first {:?} unused {:?}", a.symbols, a.unused),
                Reading::Guessed(g) => format!(
                    "{} {:?} ({:?}) unused {:?}",
                    g.kind().name(),
                    g.reading,
                    g.symbols,
                    g.unused
                ),
                Reading::Refused(e) => format!("error {e}"),
            }
        };
        println!("{line}\t{said}");
    }
}
