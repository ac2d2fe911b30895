//! The stdin/stdout protocol of `specrepair serve`: one utterance per input line, replies as
//! text lines (`robot: `, `error: `, `event: `, `failure: `; a line [`TEXT_END_OF_TURN`] after
//! the last reply of each turn) or as JSON lines with `kind`, `turn`, `text`, `inputs`,
//! `outputs`, `elapsed_ms` and `end_of_turn`. Every input line is a turn, numbered from 1, and
//! its last reply ends it. `PROTOCOL.md` describes the protocol in full. [`journal`] keeps what
//! the robot learns on disk, [`Robot`] shares it (and the robot) between sessions, and
//! [`daemon`] serves sessions on a Unix socket. Only this module (with
//! `adapters` and the binary) does IO.

// `daemon` and `journal` are namespaces of free functions (`daemon::run`, `daemon::connect`,
// `journal::line`, `journal::parse_line`: the two `parse_line`s would clash if re-exported).
pub mod daemon;
pub mod journal;
mod shared;

pub use daemon::{HungUp, Line, Peer, Socket, Tcp};
pub use journal::{Journal, Opened, Torn};
pub use shared::{
    Canceller, Link, Publisher, RECORD_BACKLOG, Robot, SOLVING_NICE, Session, SharedPlants, WATCH_BACKLOG, Watched,
};

use crate::dialogue::{Dialogue, Kind, MAX_LINE_BYTES, Reply};
use std::sync::atomic::Ordering;
use std::time::Instant;
use tokio::io::{AsyncBufReadExt, AsyncRead, AsyncWrite, AsyncWriteExt, BufReader};

/// Sets a session's stop flag and its link's cancel flag when dropped: `serve` leaving
/// (its client gone) stops the turn that still runs.
struct Cancel(std::sync::Arc<std::sync::atomic::AtomicBool>, Option<shared::Canceller>);

impl Drop for Cancel {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
        if let Some(c) = &self.1 {
            c.cancel();
        }
    }
}

/// The client of session `session` has gone during turn `turn`: stops the turn's flight and
/// interrupts its synthesis (`cancel`), waits for it to end (its replies go nowhere), and says
/// so in the log.
async fn abandon(
    session: u64,
    cancel: shared::Canceller,
    turn: u64,
    stop: &std::sync::atomic::AtomicBool,
    handle: tokio::task::JoinHandle<Dialogue>,
    mut rx: tokio::sync::mpsc::UnboundedReceiver<String>,
) -> std::io::Error {
    stop.store(true, Ordering::Relaxed);
    cancel.cancel();
    let _ = handle.await;
    let mut last = String::new();
    while let Ok(text) = rx.try_recv() {
        last = text;
    }
    tracing::info!(
        "session {session}: the client left during turn {turn}: its turn was cancelled and ended with {}",
        last.trim_end()
    );
    std::io::Error::new(std::io::ErrorKind::ConnectionAborted, "the client left mid-turn")
}

/// The next watched line of `link` (never ready without one).
async fn watched(link: &mut Option<shared::Link>) -> Option<shared::Watched> {
    match link.as_mut() {
        Some(l) => l.watched().await,
        None => std::future::pending().await,
    }
}

async fn write_watched<W: AsyncWrite + Unpin>(
    output: &mut W,
    w: &shared::Watched,
    format: Format,
) -> std::io::Result<()> {
    output.write_all(render_watched(w, format).as_bytes()).await?;
    output.flush().await
}

/// The next input line between turns, writing watched lines meanwhile.
async fn next_line<R: AsyncRead + Unpin, W: AsyncWrite + Unpin>(
    lines: &mut Lines<R>,
    link: &mut Option<shared::Link>,
    output: &mut W,
    format: Format,
) -> std::io::Result<Option<Result<Vec<u8>, usize>>> {
    loop {
        tokio::select! {
            l = lines.next() => return l,
            Some(w) = watched(link) => write_watched(output, &w, format).await?,
        }
    }
}

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `robot: …`, `error: …`, `event: …` lines.
    Text,
    /// One JSON object per line.
    Json,
}

/// The text format's end-of-turn marker: this line follows the last reply of every turn. No
/// reply line can look like it (reply lines start with a prefix such as `robot: `, continuation
/// lines with two spaces).
pub const TEXT_END_OF_TURN: &str = ".";

/// A reply as a JSON line: a session's own (`elapsed_ms`, no `session`) or a watched one
/// (`session`, no `elapsed_ms`).
#[derive(serde::Serialize)]
struct JsonReply<'a> {
    kind: Kind,
    #[serde(skip_serializing_if = "Option::is_none")]
    session: Option<u64>,
    turn: u64,
    text: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    inputs: Option<&'a [String]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    outputs: Option<&'a [String]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    elapsed_ms: Option<f64>,
    end_of_turn: bool,
}

impl<'a> JsonReply<'a> {
    fn new(reply: &'a Reply, turn: u64) -> JsonReply<'a> {
        let is_event = reply.kind == Kind::Event;
        JsonReply {
            kind: reply.kind,
            session: None,
            turn,
            text: &reply.text,
            inputs: is_event.then_some(reply.inputs.as_slice()),
            outputs: is_event.then_some(reply.outputs.as_slice()),
            elapsed_ms: None,
            end_of_turn: reply.end_of_turn,
        }
    }

    /// The line, newline included. Serializing these plain fields cannot fail; should it, the
    /// line still says so and keeps the turn's framing.
    fn line(&self) -> String {
        let mut s = serde_json::to_string(self).unwrap_or_else(|e| {
            let text = e.to_string();
            serde_json::to_string(&JsonReply {
                kind: Kind::Error,
                text: &text,
                inputs: None,
                outputs: None,
                ..*self
            })
            .unwrap_or_default()
        });
        s.push('\n');
        s
    }
}

/// Renders one reply to input line `turn` (1-based) in `format`, `elapsed_ms` after the line
/// arrived: exactly what `serve` writes for it, end-of-turn marker included.
pub fn render(reply: &Reply, format: Format, turn: u64, elapsed_ms: f64) -> String {
    match format {
        Format::Text => {
            let prefix = match reply.kind {
                Kind::Error => "error: ",
                Kind::Event => "event: ",
                Kind::Failure => "failure: ",
                _ => "robot: ",
            };
            let mut out = String::new();
            for (k, line) in reply.text.lines().enumerate() {
                if k == 0 {
                    out.push_str(prefix);
                } else {
                    out.push_str("  ");
                }
                out.push_str(line);
                out.push('\n');
            }
            // An `end` reply is the marker alone.
            if out.is_empty() && reply.kind != Kind::End {
                out.push_str(prefix);
                out.push('\n');
            }
            if reply.end_of_turn {
                out.push_str(TEXT_END_OF_TURN);
                out.push('\n');
            }
            out
        }
        Format::Json => JsonReply {
            elapsed_ms: Some((elapsed_ms * 1000.0).round() / 1000.0),
            ..JsonReply::new(reply, turn)
        }
        .line(),
    }
}

/// Renders a watched reply (another session's flight, `:watch`): as [`render`] for that
/// session's turn, with the session's number: in JSON a `session` field after `kind`, and
/// `end_of_turn` always `false` (the watcher's own turns are framed by its own replies); in
/// text the prefix `session N: ` before the reply's own, and no end-of-turn marker.
pub fn render_watched(w: &shared::Watched, format: Format) -> String {
    match format {
        Format::Text => {
            let reply = Reply {
                end_of_turn: false,
                ..w.reply.clone()
            };
            render(&reply, Format::Text, w.turn, 0.0)
                .lines()
                .map(|l| format!("session {}: {l}\n", w.session))
                .collect()
        }
        Format::Json => JsonReply {
            session: Some(w.session),
            end_of_turn: false,
            ..JsonReply::new(&w.reply, w.turn)
        }
        .line(),
    }
}

/// Input lines of at most `MAX_LINE_BYTES` (longer lines are consumed and returned as
/// `Err(len)`). [`Lines::next`] is cancel-safe: a partial line stays here when its future is
/// dropped (so `serve` can read while a command runs and stop reading when it ends).
struct Lines<R> {
    reader: BufReader<R>,
    buf: Vec<u8>,
    len: usize,
    saw_any: bool,
}

impl<R: AsyncRead + Unpin> Lines<R> {
    fn new(input: R) -> Lines<R> {
        Lines {
            reader: BufReader::new(input),
            buf: Vec::new(),
            len: 0,
            saw_any: false,
        }
    }

    /// The next line; `Ok(None)` at end of input.
    async fn next(&mut self) -> std::io::Result<Option<Result<Vec<u8>, usize>>> {
        loop {
            // The only await: nothing is consumed before it returns.
            let chunk = self.reader.fill_buf().await?;
            if chunk.is_empty() {
                return Ok(if std::mem::take(&mut self.saw_any) {
                    Some(self.take())
                } else {
                    None
                });
            }
            self.saw_any = true;
            let (part, done) = match chunk.iter().position(|&b| b == b'\n') {
                Some(i) => (&chunk[..i], Some(i + 1)),
                None => (chunk, None),
            };
            self.len += part.len();
            if self.len <= MAX_LINE_BYTES {
                self.buf.extend_from_slice(part);
            }
            let consumed = done.unwrap_or(chunk.len());
            self.reader.consume(consumed);
            if done.is_some() {
                self.saw_any = false;
                if self.buf.last() == Some(&b'\r') {
                    self.buf.pop();
                }
                return Ok(Some(self.take()));
            }
        }
    }

    fn take(&mut self) -> Result<Vec<u8>, usize> {
        let len = std::mem::take(&mut self.len);
        let buf = std::mem::take(&mut self.buf);
        if len > MAX_LINE_BYTES { Err(len) } else { Ok(buf) }
    }
}

/// A line read while a command runs, waiting for its turn. "stop" stops the command before
/// it: the running one, or the last one still waiting (which then starts stopped); its own
/// turn confirms where the robot came to rest.
enum Queued {
    /// A line; `true` when a "stop" came after it.
    Line(Result<Vec<u8>, usize>, bool),
    Stop,
}

/// Serves `dialogue` over `input`/`output` until end of input or `:quit`. Every input line is a
/// turn (numbered from 1: blank, comment, over-long and invalid lines count too) and gets at
/// least one reply; the last reply of the turn ends it. Each utterance is handled on a blocking
/// thread; its replies are written as they are produced (so execution events stream while the
/// robot flies). Input is read while a command runs: "stop" ([`crate::dialogue::is_stop`])
/// brings the robot to rest within one control tick, and other lines are answered, in order,
/// once the command's turn has ended. A patrol, which flies until stopped, is stopped by any
/// line ([`Dialogue::patrol_flag`]).
pub async fn serve<R, W>(dialogue: Dialogue, input: R, output: W, format: Format) -> std::io::Result<()>
where
    R: AsyncRead + Unpin,
    W: AsyncWrite + Unpin,
{
    serve_linked(dialogue, input, output, format, None).await
}

/// [`serve`] for a daemon connection with its [`shared::Link`]: also writes the watched lines
/// of other sessions' flights ([`render_watched`]) as they come, publishes this session's
/// flights, and when the client goes away mid-turn stops its flight and interrupts its
/// synthesis (the link's cancel flag) before returning.
pub async fn serve_linked<R, W>(
    mut dialogue: Dialogue,
    input: R,
    mut output: W,
    format: Format,
    mut link: Option<shared::Link>,
) -> std::io::Result<()>
where
    R: AsyncRead + Unpin,
    W: AsyncWrite + Unpin,
{
    // Whatever ends this session (the client gone, an IO error, the daemon shutting down)
    // stops the turn still running.
    let _cancel = Cancel(dialogue.stop_flag(), link.as_ref().map(|l| l.canceller()));
    let mut lines = Lines::new(input);
    let mut queued: std::collections::VecDeque<Queued> = std::collections::VecDeque::new();
    let mut eof = false;
    let stop = dialogue.stop_flag();
    let patrol = dialogue.patrol_flag();
    let mut turn = 0u64;
    loop {
        let item = match queued.pop_front() {
            Some(q) => q,
            None if eof => break,
            None => match next_line(&mut lines, &mut link, &mut output, format).await? {
                Some(l) => Queued::Line(l, false),
                None => break,
            },
        };
        turn += 1;
        let start = Instant::now();
        stop.store(matches!(item, Queued::Line(_, true)), Ordering::Relaxed);
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<String>();
        let mut publisher = link.as_ref().map(|l| l.publisher());
        let mut handle = tokio::task::spawn_blocking(move || {
            let mut emit = |r: Reply| {
                if let Some(p) = publisher.as_mut() {
                    p.reply(turn, &r);
                }
                let _ = tx.send(render(&r, format, turn, start.elapsed().as_secs_f64() * 1000.0));
            };
            match item {
                Queued::Line(Ok(bytes), _) => dialogue.handle_bytes(&bytes, &mut emit),
                Queued::Line(Err(len), _) => emit(Reply::new(
                    Kind::Error,
                    format!("line too long ({len} bytes; at most {MAX_LINE_BYTES})"),
                )),
                Queued::Stop => dialogue.confirm_stop(&mut emit),
            }
            dialogue
        });
        dialogue = loop {
            tokio::select! {
                Some(text) = rx.recv() => {
                    output.write_all(text.as_bytes()).await?;
                    output.flush().await?;
                }
                joined = &mut handle => {
                    let d = joined.map_err(std::io::Error::other)?;
                    while let Ok(text) = rx.try_recv() {
                        output.write_all(text.as_bytes()).await?;
                    }
                    output.flush().await?;
                    break d;
                }
                read = lines.next(), if !eof => match read? {
                    Some(Ok(bytes)) if crate::dialogue::is_stop(&String::from_utf8_lossy(&bytes)) => {
                        match queued.iter_mut().rev().find_map(|q| match q {
                            Queued::Line(_, then_stop) => Some(then_stop),
                            Queued::Stop => None,
                        }) {
                            Some(then_stop) => *then_stop = true,
                            None => stop.store(true, Ordering::Relaxed),
                        }
                        queued.push_back(Queued::Stop);
                    }
                    Some(l) => {
                        // A patrol flies until stopped: any other line ends it first.
                        if patrol.load(Ordering::Relaxed) {
                            stop.store(true, Ordering::Relaxed);
                        }
                        if let (Some(link), Ok(bytes)) = (&link, &l) {
                            link.record(bytes);
                        }
                        queued.push_back(Queued::Line(l, false));
                    }
                    None if let Some(l) = link.as_ref().filter(|l| l.hung_up()) => {
                        let (session, cancel) = (l.session(), l.canceller());
                        return Err(abandon(session, cancel, turn, &stop, handle, rx).await);
                    }
                    None => eof = true,
                },
                Some(w) = watched(&mut link) => write_watched(&mut output, &w, format).await?,
            }
        };
        if dialogue.wants_quit() {
            break;
        }
    }
    Ok(())
}
