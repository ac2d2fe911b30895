//! `specrepair daemon`: the `serve --json` protocol on a Unix socket, one session per
//! connection, all sessions on one [`Robot`](super::shared::Robot); and `specrepair connect`,
//! the text form of the protocol over such a socket.

use super::{Format, render, serve};
use crate::dialogue::{Dialogue, Kind, Reply};
use std::io::{BufRead, Write};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};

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

/// Serves `socket` until SIGTERM or SIGINT: each connection gets a dialogue from `session` (an
/// error drops the connection)
/// (which should give each one its own [`Session`](super::shared::Session) of the robot) and
/// speaks the JSON protocol of `serve --json` on its own task, its turns on blocking threads.
/// A connection's IO error (a client gone mid-turn) ends that connection only. Returns on the
/// signal, having stopped accepting.
pub async fn run(socket: &Socket, session: impl Fn() -> Result<Dialogue, String>) -> std::io::Result<()> {
    use tokio::signal::unix::{SignalKind, signal};
    socket.listener.set_nonblocking(true)?;
    let listener = tokio::net::UnixListener::from_std(socket.listener.try_clone()?)?;
    let mut term = signal(SignalKind::terminate())?;
    let mut int = signal(SignalKind::interrupt())?;
    loop {
        tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => {
                    let dialogue = match session() {
                        Ok(d) => d,
                        Err(e) => {
                            tracing::warn!("cannot start a session: {e}");
                            continue;
                        }
                    };
                    tokio::spawn(async move {
                        let (r, w) = stream.into_split();
                        if let Err(e) = serve(dialogue, r, w, Format::Json).await {
                            tracing::debug!("connection ended: {e}");
                        }
                    });
                }
                Err(e) => {
                    // E.g. out of file descriptors: wait a little instead of spinning.
                    tracing::warn!("accept: {e}");
                    tokio::time::sleep(std::time::Duration::from_millis(50)).await;
                }
            },
            _ = term.recv() => return Ok(()),
            _ = int.recv() => return Ok(()),
        }
    }
}

/// Reads one protocol reply (a JSON line of `serve --json`).
pub fn parse_reply(line: &str) -> Result<(Reply, u64), String> {
    #[derive(serde::Deserialize)]
    struct Wire {
        kind: Kind,
        turn: u64,
        text: String,
        #[serde(default)]
        inputs: Vec<String>,
        #[serde(default)]
        outputs: Vec<String>,
        end_of_turn: bool,
    }
    let w: Wire =
        serde_json::from_str(line).map_err(|e| format!("not a reply ({e}): {}", crate::spec::excerpt(line)))?;
    Ok((
        Reply {
            kind: w.kind,
            text: w.text,
            inputs: w.inputs,
            outputs: w.outputs,
            end_of_turn: w.end_of_turn,
        },
        w.turn,
    ))
}

/// `specrepair connect`: sends each line of `input` to the daemon at `path` and writes its
/// replies to `output` in `serve`'s text form ([`render`], `.` after each turn), waiting for
/// each turn's end before sending the next line. Ends at the end of `input` or when the daemon
/// closes the connection (`:quit`).
pub fn connect(path: &Path, mut input: impl BufRead, mut output: impl Write) -> Result<(), String> {
    let stream = UnixStream::connect(path).map_err(|e| format!("cannot connect to {}: {e}", path.display()))?;
    let mut to = stream.try_clone().map_err(|e| e.to_string())?;
    let mut from = std::io::BufReader::new(stream);
    let io = |e: std::io::Error| e.to_string();
    let mut line = Vec::new();
    let mut reply = String::new();
    loop {
        line.clear();
        if input.read_until(b'\n', &mut line).map_err(io)? == 0 {
            return Ok(());
        }
        if line.last() != Some(&b'\n') {
            line.push(b'\n');
        }
        if to.write_all(&line).is_err() {
            // The daemon closed the connection.
            return Ok(());
        }
        loop {
            reply.clear();
            match from.read_line(&mut reply) {
                Ok(0) => return Ok(()),
                Ok(_) => {}
                // The daemon closed the session (`:quit`) with our next line unread.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => return Ok(()),
                Err(e) => return Err(e.to_string()),
            }
            let (r, turn) = parse_reply(reply.trim_end())?;
            output
                .write_all(render(&r, Format::Text, turn, 0.0).as_bytes())
                .map_err(io)?;
            output.flush().map_err(io)?;
            if r.end_of_turn {
                break;
            }
        }
    }
}
