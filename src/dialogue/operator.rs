//! A simulated operator who knows the station and answers every question truthfully: for
//! tests and benchmarks of the dialogue at scale (how many questions a person is asked, how
//! long each reply takes). No IO: the truth is a function of the fact asked about.

use super::{Dialogue, Kind, Reply};
use crate::gr1::work_clock;
use crate::world::Atom;
use std::time::Instant;

/// One turn: what the operator said and what the robot replied, with the server time.
#[derive(Clone, Debug)]
pub struct Turn {
    /// The operator's line.
    pub said: String,
    /// The robot's replies.
    pub replies: Vec<Reply>,
    /// Seconds the dialogue took to handle the line.
    pub seconds: f64,
    /// CPU seconds of the calling thread for the line ([`crate::gr1::work_clock`]): what
    /// the dialogue itself spent, whatever else the machine runs.
    pub cpu_seconds: f64,
}

/// A command followed through: every turn until the robot stops asking.
#[derive(Clone, Debug)]
pub struct Conversation {
    /// The turns, the command first.
    pub turns: Vec<Turn>,
    /// Number of questions the robot asked.
    pub questions: usize,
    /// Whether it ended with the goal reached (`done`).
    pub done: bool,
}

impl Conversation {
    /// The longest turn, in seconds.
    pub fn slowest(&self) -> f64 {
        self.turns.iter().map(|t| t.seconds).fold(0.0, f64::max)
    }

    /// The last reply of the conversation.
    pub fn last(&self) -> Option<&Reply> {
        self.turns.last().and_then(|t| t.replies.last())
    }
}

/// Says `command`, then answers each question with `truth` until the robot stops asking, or
/// after `max_questions` (then `done` is false).
pub fn converse(d: &mut Dialogue, command: &str, truth: &dyn Fn(&Atom) -> bool, max_questions: usize) -> Conversation {
    let mut turns = Vec::new();
    let mut questions = 0;
    let mut line = command.to_string();
    loop {
        let mut replies = Vec::new();
        let (t, cpu) = (Instant::now(), work_clock());
        d.handle(&line, &mut |r| replies.push(r));
        let seconds = t.elapsed().as_secs_f64();
        let cpu_seconds = work_clock().saturating_sub(cpu).as_secs_f64();
        let asked = replies.iter().any(|r| r.kind == Kind::Question);
        let done = replies.iter().any(|r| r.kind == Kind::Done);
        turns.push(Turn {
            said: line.clone(),
            replies,
            seconds,
            cpu_seconds,
        });
        let pending = d.pending_question().cloned();
        match pending {
            Some(fact) if asked && questions < max_questions => {
                questions += 1;
                line = if truth(&fact.atom) == fact.holds { "yes" } else { "no" }.to_string();
            }
            _ => {
                return Conversation {
                    turns,
                    questions: questions + usize::from(asked),
                    done,
                };
            }
        }
    }
}
