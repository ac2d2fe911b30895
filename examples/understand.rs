//! What the shipped grammar makes of each line of stdin, in the default world: the symbols,
//! else the guess the robot would propose, else (as if it had asked a yes/no question) the
//! answer said first, else the error. For scoring operator sets by hand:
//! `cargo run --release --example understand < lines.txt`.

use specrepair::language::{Grammar, answer_first, guess, understand_all};
use specrepair::world::World;
use std::io::BufRead;

fn main() {
    let grammar = Grammar::builtin();
    let world = World::iss();
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else { break };
        let said = if grammar.is_stop(&line) {
            "stop".to_string()
        } else {
            match understand_all(&grammar, &world, &line) {
                Ok(syms) => format!("{syms:?}"),
                Err(e) => match (guess(&grammar, &world, &line), answer_first(&grammar, &world, &line)) {
                    (_, Some(a)) => format!("answer-first {:?} unused {:?}", a.symbols, a.unused),
                    (Some(g), None) => format!("guess {:?} ({:?}) unused {:?}", g.reading, g.symbols, g.unused),
                    (None, None) => format!("error {e}"),
                },
            }
        };
        println!("{line}\t{said}");
    }
}
