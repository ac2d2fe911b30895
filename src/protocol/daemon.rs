//! `specrepair daemon`: the `serve --json` protocol on a Unix socket, one session per
//! connection, all sessions on one [`Robot`](super::shared::Robot); and `specrepair connect`,
//! the text form of the protocol over such a socket.

use super::shared::Link;
use super::{Format, render, serve_linked};
use crate::dialogue::{Dialogue, Kind, Reply};
use std::io::{BufRead, Write};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The daemon's listening socket; the socket file is removed when this is dropped.
pub struct Socket {
    listener: std::os::unix::net::UnixListener,
    path: PathBuf,
}

impl Socket {
    /// Binds a Unix socket at `path`, readable and writable by its owner only (mode 0600). A
    /// socket file nobody listens on (left by a daemon that died) is replaced; a live daemon on
    /// it, or a path that is not a socket, is an error.
    pub fn bind(path: &Path) -> Result<Socket, String> {
        let p = path.display();
        if let Ok(meta) = std::fs::symlink_metadata(path) {
            if !meta.file_type().is_socket() {
                return Err(format!("{p} exists and is not a socket; not replacing it"));
            }
            match UnixStream::connect(path) {
                Ok(_) => return Err(format!("another daemon is listening on {p}")),
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {
                    std::fs::remove_file(path).map_err(|e| format!("cannot remove the stale socket {p}: {e}"))?;
                }
                Err(e) => return Err(format!("{p}: {e}")),
            }
        }
        let listener = std::os::unix::net::UnixListener::bind(path).map_err(|e| format!("cannot bind {p}: {e}"))?;
        let socket = Socket {
            listener,
            path: path.to_path_buf(),
        };
        // The file is created with the umask's mode (connecting needs write permission, which
        // the usual umask already denies group and others); now owner only.
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600))
            .map_err(|e| format!("cannot make {p} mode 0600: {e}"))?;
        Ok(socket)
    }

    /// The socket file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for Socket {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Tells, once a connection's input has ended, whether its client has gone (the argument of
/// [`Session::link`](super::shared::Session::link)).
pub type HungUp = Box<dyn Fn() -> bool + Send>;

/// The daemon's loopback TCP listener and the token its sessions must send first.
pub struct Tcp {
    listener: std::net::TcpListener,
    token: Vec<u8>,
}

/// How long a TCP client has to send its token line.
const TOKEN_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

impl Tcp {
    /// Listens on `addr`, which must be a loopback address (`127.0.0.1:PORT`, `[::1]:PORT`;
    /// port 0: any free port), for sessions that start with the token kept in `token_file`
    /// (its first line; the file must not be readable by group or others).
    pub fn bind(addr: &str, token_file: &Path) -> Result<Tcp, String> {
        let a: std::net::SocketAddr = addr
            .parse()
            .map_err(|_| format!("--tcp {addr}: not an address and port such as 127.0.0.1:7000"))?;
        if !a.ip().is_loopback() {
            return Err(format!(
                "--tcp {addr}: not a loopback address; the daemon only listens on 127.0.0.1 or ::1"
            ));
        }
        let token = read_token(token_file)?;
        let listener = std::net::TcpListener::bind(a).map_err(|e| format!("cannot listen on {addr}: {e}"))?;
        Ok(Tcp { listener, token })
    }

    /// The address it listens on (with the port chosen for port 0).
    pub fn local_addr(&self) -> Result<std::net::SocketAddr, String> {
        self.listener.local_addr().map_err(|e| e.to_string())
    }
}

/// The token kept in `file`: its first line, without surrounding white space. The file must
/// not be readable or writable by group or others, and the token must not be empty.
pub fn read_token(file: &Path) -> Result<Vec<u8>, String> {
    let t = file.display();
    let meta = std::fs::metadata(file).map_err(|e| format!("--token-file {t}: {e}"))?;
    let mode = meta.permissions().mode() & 0o777;
    if mode & 0o077 != 0 {
        return Err(format!(
            "--token-file {t}: open to others (mode {mode:o}); make it mode 600"
        ));
    }
    let text = std::fs::read(file).map_err(|e| format!("--token-file {t}: {e}"))?;
    let token = text.split(|&b| b == b'\n').next().unwrap_or_default().trim_ascii();
    if token.is_empty() {
        return Err(format!("--token-file {t}: no token on its first line"));
    }
    Ok(token.to_vec())
}

/// Whether `given` is `token`, in time that depends on `given`'s length only.
fn same_token(given: &[u8], token: &[u8]) -> bool {
    let mut diff = u8::from(given.len() != token.len());
    for (k, g) in given.iter().enumerate() {
        diff |= g ^ token.get(k).copied().unwrap_or(!g);
    }
    std::hint::black_box(diff) == 0
}

/// Reads the first line of a TCP session, byte by byte (so that nothing after it is taken
/// from the stream), at most `MAX_LINE_BYTES`, within [`TOKEN_WAIT`].
async fn token_line(stream: &mut tokio::net::TcpStream) -> Option<Vec<u8>> {
    use tokio::io::AsyncReadExt;
    let read = async {
        let mut line = Vec::new();
        loop {
            let b = stream.read_u8().await.ok()?;
            if b == b'\n' {
                if line.last() == Some(&b'\r') {
                    line.pop();
                }
                return Some(line);
            }
            if line.len() >= crate::dialogue::MAX_LINE_BYTES {
                return None;
            }
            line.push(b);
        }
    };
    tokio::time::timeout(TOKEN_WAIT, read).await.ok().flatten()
}

/// Whether the peer of the socket `fd` has closed it (hung up), not only shut down its
/// sending side: a Unix stream socket reports `POLLHUP` then.
fn peer_closed(fd: std::os::fd::RawFd) -> bool {
    let mut p = libc::pollfd {
        fd,
        events: 0,
        revents: 0,
    };
    // SAFETY: one valid pollfd for the duration of the call, no wait; `fd` is the socket of
    // a connection that `serve` still holds.
    let n = unsafe { libc::poll(&mut p, 1, 0) };
    n == 1 && p.revents & (libc::POLLHUP | libc::POLLERR) != 0
}

/// Sessions a daemon serves at once unless told otherwise (`daemon --max-sessions`). Each
/// holds a dialogue of its own (2,000 idle sessions took 797 MB, about 0.4 MB each) and a file
/// descriptor; past the limit, or past what the process's file-descriptor limit leaves room
/// for, a connection is told so and closed at once, so that a flood of idle connections
/// neither exhausts memory nor leaves later clients waiting in the listen queue (with 1,500
/// held under a 1,024-descriptor limit, a new client got no answer within 30 s).
pub const MAX_SESSIONS: usize = 64;

/// Descriptors kept free of sessions (the journal, the listeners, a bridge's pipes).
const RESERVED_FDS: usize = 32;

/// The most sessions this process can hold: `wanted`, but no more than its soft
/// file-descriptor limit leaves room for (at least one).
pub fn session_limit(wanted: usize) -> usize {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: one valid rlimit for the call to fill.
    let fds = if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) } == 0 {
        usize::try_from(lim.rlim_cur).unwrap_or(usize::MAX)
    } else {
        usize::MAX
    };
    wanted.min(fds.saturating_sub(RESERVED_FDS)).max(1)
}

/// One session's place among the `open` ones; freed when the session ends.
struct Slot(Arc<std::sync::atomic::AtomicUsize>);

impl Slot {
    /// A place, if fewer than `max` are taken.
    fn take(open: &Arc<std::sync::atomic::AtomicUsize>, max: usize) -> Option<Slot> {
        use std::sync::atomic::Ordering::SeqCst;
        open.fetch_update(SeqCst, SeqCst, |n| (n < max).then_some(n + 1))
            .ok()
            .map(|_| Slot(Arc::clone(open)))
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

/// A place for a new connection, with the connection; `None` when every place is taken, the
/// connection then being told so and closed ([`refuse`]) on a task of its own.
fn admit<S>(open: &Arc<std::sync::atomic::AtomicUsize>, max: usize, stream: S) -> Option<(Slot, S)>
where
    S: tokio::io::AsyncWrite + Unpin + Send + 'static,
{
    match Slot::take(open, max) {
        Some(slot) => Some((slot, stream)),
        None => {
            tokio::spawn(refuse(stream, max));
            None
        }
    }
}

/// After a failed `accept` (e.g. out of file descriptors): waits a little instead of spinning.
async fn accept_failed(e: std::io::Error) {
    tracing::warn!("accept: {e}");
    tokio::time::sleep(std::time::Duration::from_millis(50)).await;
}

/// Tells a connection past the session limit so (one `error`, turn 0) and closes it.
async fn refuse<S: tokio::io::AsyncWrite + Unpin>(mut stream: S, max: usize) {
    use tokio::io::AsyncWriteExt;
    let r = Reply::new(Kind::Error, format!("too many sessions ({max} open): try again later"));
    let line = render(&r, Format::Json, 0, 0.0);
    // A client that does not read must not hold the refusal up.
    let _ = tokio::time::timeout(TOKEN_WAIT, stream.write_all(line.as_bytes())).await;
    let _ = stream.shutdown().await;
}

/// Serves `socket` (and `tcp`, if given) until SIGTERM or SIGINT, at most `max_sessions`
/// connections at once (see [`MAX_SESSIONS`]; the ones past it get an `error` and are
/// closed): each connection gets a
/// dialogue and link from `session` (an error drops the connection; each should have its
/// own [`Session`](super::shared::Session) of the robot) and speaks the JSON protocol of
/// `serve --json` ([`serve_linked`]) on its own task, its turns on blocking threads. A TCP
/// connection first sends the token: a wrong one gets an `error` (turn 0) and is closed, the
/// right one an `info` (turn 0) naming the session. A connection's IO error (a client gone
/// mid-turn) ends that connection only, cancelling its turn. Returns on the signal, having
/// stopped accepting.
pub async fn run(
    socket: &Socket,
    tcp: Option<&Tcp>,
    max_sessions: usize,
    session: impl Fn(HungUp) -> Result<(Dialogue, Link), String>,
) -> std::io::Result<()> {
    let max = session_limit(max_sessions);
    let open = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    use std::os::fd::AsRawFd;
    use tokio::signal::unix::{SignalKind, signal};
    socket.listener.set_nonblocking(true)?;
    let listener = tokio::net::UnixListener::from_std(socket.listener.try_clone()?)?;
    let tcp = match tcp {
        Some(t) => {
            t.listener.set_nonblocking(true)?;
            Some((
                tokio::net::TcpListener::from_std(t.listener.try_clone()?)?,
                Arc::new(t.token.clone()),
            ))
        }
        None => None,
    };
    let accept_tcp = async || match &tcp {
        Some((l, _)) => l.accept().await.map(|(s, _)| s),
        None => std::future::pending().await,
    };
    let mut term = signal(SignalKind::terminate())?;
    let mut int = signal(SignalKind::interrupt())?;
    loop {
        tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => {
                    let Some((slot, stream)) = admit(&open, max, stream) else {
                        continue;
                    };
                    let fd = stream.as_raw_fd();
                    let (dialogue, link) = match session(Box::new(move || peer_closed(fd))) {
                        Ok(d) => d,
                        Err(e) => {
                            tracing::warn!("cannot start a session: {e}");
                            continue;
                        }
                    };
                    tokio::spawn(async move {
                        let _slot = slot;
                        let (r, w) = stream.into_split();
                        if let Err(e) = serve_linked(dialogue, r, w, Format::Json, Some(link)).await {
                            tracing::debug!("connection ended: {e}");
                        }
                    });
                }
                Err(e) => accept_failed(e).await,
            },
            accepted = accept_tcp() => match accepted {
                Ok(stream) => {
                    let Some((slot, mut stream)) = admit(&open, max, stream) else {
                        continue;
                    };
                    let token = tcp.as_ref().map(|(_, t)| Arc::clone(t)).unwrap_or_default();
                    // TCP cannot tell a client that only stopped sending from one that left:
                    // the end of its input is the end of the session.
                    let made = session(Box::new(|| true));
                    tokio::spawn(async move {
                        use tokio::io::AsyncWriteExt;
                        let _slot = slot;
                        let given = token_line(&mut stream).await;
                        let ok = given.as_deref().is_some_and(|g| same_token(g, &token));
                        let (dialogue, link) = match made {
                            Ok(d) if ok => d,
                            Ok(_) => {
                                let r = Reply::new(Kind::Error, "wrong token: the first line must be the daemon's token");
                                let _ = stream.write_all(render(&r, Format::Json, 0, 0.0).as_bytes()).await;
                                return;
                            }
                            Err(e) => {
                                tracing::warn!("cannot start a session: {e}");
                                return;
                            }
                        };
                        let r = Reply::new(Kind::Info, format!("authenticated: you are session {}", link.session()));
                        if stream.write_all(render(&r, Format::Json, 0, 0.0).as_bytes()).await.is_err() {
                            return;
                        }
                        let (r, w) = stream.into_split();
                        if let Err(e) = serve_linked(dialogue, r, w, Format::Json, Some(link)).await {
                            tracing::debug!("connection ended: {e}");
                        }
                    });
                }
                Err(e) => accept_failed(e).await,
            },
            _ = term.recv() => return Ok(()),
            _ = int.recv() => return Ok(()),
        }
    }
}

/// One line a daemon writes: a reply of this session's turn `turn`, or (with `session`) a
/// watched reply of that session's turn `turn`.
#[derive(Clone, Debug)]
pub struct Line {
    /// The reply.
    pub reply: Reply,
    /// The turn it belongs to.
    pub turn: u64,
    /// For a watched reply: the session whose flight it is.
    pub session: Option<u64>,
}

/// Reads one protocol line (a JSON line of `serve --json`, or a watched reply).
pub fn parse_line(line: &str) -> Result<Line, String> {
    #[derive(serde::Deserialize)]
    struct Wire {
        kind: Kind,
        #[serde(default)]
        session: Option<u64>,
        turn: u64,
        text: String,
        #[serde(default)]
        inputs: Vec<String>,
        #[serde(default)]
        outputs: Vec<String>,
        end_of_turn: bool,
    }
    let w: Wire = serde_json::from_str(line).map_err(|e| {
        let why = crate::spec::shortened(&e.to_string(), crate::spec::MAX_QUOTED_CHARS);
        format!("not a reply ({why}): {}", crate::spec::excerpt(line))
    })?;
    Ok(Line {
        reply: Reply {
            kind: w.kind,
            text: w.text,
            inputs: w.inputs,
            outputs: w.outputs,
            end_of_turn: w.end_of_turn,
        },
        turn: w.turn,
        session: w.session,
    })
}

/// Where `specrepair connect` talks to: the daemon's Unix socket, or its TCP address with the
/// token to send first.
pub enum Peer<'a> {
    /// The Unix socket.
    Unix(&'a Path),
    /// A loopback TCP address (`127.0.0.1:7000`) and the token.
    Tcp(&'a str, Vec<u8>),
}

/// `specrepair connect`: sends each line of `input` to the daemon at `peer` and writes its
/// replies to `output` in `serve`'s text form ([`render`], `.` after each turn), waiting for
/// each turn's end before sending the next line; watched replies (`:watch`) are written as
/// they come ([`render_watched`](super::render_watched)). Ends at the end of `input` (once
/// its last turn has ended; after a successful `:watch`, only when the daemon closes the
/// connection) or when the daemon closes the connection (`:quit`). Over TCP the token goes
/// first; a refused token is an error.
pub fn connect(peer: Peer, mut input: impl BufRead, output: impl Write + Send + 'static) -> Result<(), String> {
    let (mut to, from): (Box<dyn Write>, Box<dyn std::io::Read + Send>) = match peer {
        Peer::Unix(path) => {
            let stream = UnixStream::connect(path).map_err(|e| format!("cannot connect to {}: {e}", path.display()))?;
            (
                Box::new(stream.try_clone().map_err(|e| e.to_string())?),
                Box::new(stream),
            )
        }
        Peer::Tcp(addr, token) => {
            let mut stream =
                std::net::TcpStream::connect(addr).map_err(|e| format!("cannot connect to {addr}: {e}"))?;
            stream
                .write_all(&[token.as_slice(), b"\n"].concat())
                .map_err(|e| e.to_string())?;
            let mut from = std::io::BufReader::new(stream.try_clone().map_err(|e| e.to_string())?);
            let mut first = String::new();
            from.read_line(&mut first).map_err(|e| e.to_string())?;
            let l = parse_line(first.trim_end())?;
            if l.reply.kind != Kind::Info {
                return Err(format!("{addr}: {}", l.reply.text));
            }
            (Box::new(stream), Box::new(from))
        }
    };
    let io = |e: std::io::Error| e.to_string();
    // The reader thread writes every line as it comes and tells the sender when a turn has
    // ended (`Some(the kind of its first reply)`) or the connection closed (`None`).
    let (ended, turns) = std::sync::mpsc::channel::<Result<Option<Kind>, String>>();
    std::thread::spawn(move || {
        let mut output = output;
        let mut from = std::io::BufReader::new(from);
        let mut reply = String::new();
        let mut first: Option<Kind> = None;
        let r: Result<(), String> = loop {
            reply.clear();
            match from.read_line(&mut reply) {
                Ok(0) => break Ok(()),
                Ok(_) => {}
                // The daemon closed the session (`:quit`) with our next line unread.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => break Ok(()),
                Err(e) => break Err(e.to_string()),
            }
            let l = match parse_line(reply.trim_end()) {
                Ok(l) => l,
                Err(e) => break Err(e),
            };
            let text = match l.session {
                Some(session) => super::render_watched(
                    &super::shared::Watched {
                        session,
                        turn: l.turn,
                        reply: l.reply.clone(),
                    },
                    Format::Text,
                ),
                None => render(&l.reply, Format::Text, l.turn, 0.0),
            };
            if let Err(e) = output.write_all(text.as_bytes()).and_then(|()| output.flush()) {
                break Err(e.to_string());
            }
            if l.session.is_none() {
                let kind = *first.get_or_insert(l.reply.kind);
                if l.reply.end_of_turn {
                    first = None;
                    if ended.send(Ok(Some(kind))).is_err() {
                        return;
                    }
                }
            }
        };
        let _ = ended.send(r.map(|()| None));
    });
    let mut line = Vec::new();
    let mut watching = false;
    loop {
        line.clear();
        if input.read_until(b'\n', &mut line).map_err(io)? == 0 {
            break;
        }
        if line.last() != Some(&b'\n') {
            line.push(b'\n');
        }
        let said = String::from_utf8_lossy(&line).trim().to_string();
        if to.write_all(&line).and_then(|()| to.flush()).is_err() {
            // The daemon closed the connection.
            return Ok(());
        }
        match turns.recv() {
            Ok(Ok(Some(kind))) => match said.as_str() {
                ":watch" if kind == Kind::Info => watching = true,
                ":unwatch" if kind == Kind::Info => watching = false,
                _ => {}
            },
            Ok(Ok(None)) | Err(_) => return Ok(()),
            Ok(Err(e)) => return Err(e),
        }
    }
    if watching {
        // Keep showing the flights until the daemon closes the connection.
        loop {
            match turns.recv() {
                Ok(Ok(Some(_))) => {}
                Ok(Ok(None)) | Err(_) => return Ok(()),
                Ok(Err(e)) => return Err(e),
            }
        }
    }
    Ok(())
}
