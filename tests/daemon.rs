//! `specrepair daemon` and `specrepair connect` as real processes on a Unix socket: sessions
//! share the robot's knowledge but not their questions, the socket is private and cleaned up,
//! a second daemon refuses, hostile input gets errors; and the shared robot's motion lock.

use specrepair::dialogue::{Dialogue, Kind, Reply, Shared};
use specrepair::language::Grammar;
use specrepair::protocol::Robot;
use specrepair::world::World;
use std::io::{BufRead, BufReader, Write};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_specrepair");

fn world_file() -> String {
    format!("{}/specs/worlds/kibo-harmony-columbus.toml", env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    // Short: a socket path must fit sun_path (108 bytes).
    let d = std::env::temp_dir().join(format!("sr-d-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A daemon process, killed (if still running) when dropped.
struct Daemon(Child);

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn spawn(socket: &Path, extra: &[&str]) -> Child {
    Command::new(BIN)
        .args(["daemon", "--world", &world_file(), "--socket"])
        .arg(socket)
        .args(extra)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Starts a daemon and waits (at most 30 s: a PyBullet bridge starts first) until it accepts
/// connections.
fn daemon(socket: &Path, extra: &[&str]) -> Daemon {
    let mut d = Daemon(spawn(socket, extra));
    let start = Instant::now();
    while UnixStream::connect(socket).is_err() {
        if let Some(status) = d.0.try_wait().unwrap() {
            panic!("daemon exited: {status}");
        }
        assert!(start.elapsed() < Duration::from_secs(30), "no socket after 30 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    d
}

/// A daemon flying the built-in simulator (at 10x real time) from Kibo, with `extra` options.
fn sim_daemon(socket: &Path, extra: &[&str]) -> Daemon {
    let mut args = vec!["--start", "kibo", "--sim", "builtin", "--speed", "10"];
    args.extend_from_slice(extra);
    daemon(socket, &args)
}

fn wait_exit(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        assert!(start.elapsed() < limit, "process still running after {limit:?}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

struct Client {
    to: Box<dyn Write>,
    from: Box<dyn BufRead>,
    /// Watched lines (`:watch`) read so far.
    watched: Vec<serde_json::Value>,
}

impl Client {
    fn new(socket: &Path) -> Client {
        let s = UnixStream::connect(socket).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        Client {
            to: Box::new(s.try_clone().unwrap()),
            from: Box::new(BufReader::new(s)),
            watched: vec![],
        }
    }

    /// The next line, whatever it is.
    fn line(&mut self) -> serde_json::Value {
        let mut l = String::new();
        assert!(self.from.read_line(&mut l).unwrap() > 0, "connection closed");
        serde_json::from_str(&l).unwrap()
    }

    /// The next line of this session's own replies (watched lines are kept aside).
    fn reply(&mut self) -> serde_json::Value {
        loop {
            let v = self.line();
            if v.get("session").is_some() {
                self.watched.push(v);
            } else {
                return v;
            }
        }
    }

    /// Sends one line without reading.
    fn send(&mut self, line: &str) {
        self.to.write_all(line.as_bytes()).unwrap();
        self.to.write_all(b"\n").unwrap();
    }

    /// Sends one line (bytes, newline added) and reads the replies of its turn.
    fn turn(&mut self, line: &[u8]) -> Vec<serde_json::Value> {
        self.to.write_all(line).unwrap();
        self.to.write_all(b"\n").unwrap();
        self.rest_of_turn()
    }

    /// Reads replies up to the end of the turn.
    fn rest_of_turn(&mut self) -> Vec<serde_json::Value> {
        let mut out = vec![];
        loop {
            let v = self.reply();
            let end = v["end_of_turn"] == true;
            out.push(v);
            if end {
                return out;
            }
        }
    }

    /// The kind and text of a one-reply turn.
    fn one(&mut self, line: &str) -> (String, String) {
        let r = self.turn(line.as_bytes());
        assert_eq!(r.len(), 1, "{line:?}: {r:?}");
        (
            r[0]["kind"].as_str().unwrap().into(),
            r[0]["text"].as_str().unwrap().into(),
        )
    }
}

#[test]
fn two_clients_share_facts_but_not_questions() {
    let d = tmp("share");
    let sock = d.join("s");
    let _daemon = daemon(&sock, &["--start", "kibo"]);
    let mut a = Client::new(&sock);
    let mut b = Client::new(&sock);
    // A fact told by A is known to B.
    let (kind, _) = a.one("the kibo capsule is connected to the harmony capsule");
    assert_eq!(kind, "ack");
    let (kind, world) = b.one(":world");
    assert_eq!(kind, "info");
    assert!(
        world.contains("the kibo capsule is connected to the harmony capsule"),
        "{world}"
    );
    // A's question is A's: B has none to answer.
    let (kind, q) = a.one("go to the columbus capsule");
    assert_eq!(
        (kind.as_str(), q.as_str()),
        ("question", "is the kibo capsule connected to the columbus capsule?")
    );
    let (kind, _) = b.one("yes");
    assert_eq!(kind, "error");
    // B asks for itself, and its answer is shared; A's question is still open.
    let (kind, _) = b.one("go to the columbus capsule");
    assert_eq!(kind, "question");
    let (kind, q) = b.one("no");
    assert_eq!(
        (kind.as_str(), q.as_str()),
        ("question", "is the harmony capsule connected to the columbus capsule?")
    );
    let (_, world) = a.one(":world");
    assert!(
        world.contains("the kibo capsule is not connected to the columbus capsule"),
        "{world}"
    );
    // A answers its own question (the same fact B established) and goes on with the next.
    let (kind, q) = a.one("no");
    assert_eq!(
        (kind.as_str(), q.as_str()),
        ("question", "is the harmony capsule connected to the columbus capsule?")
    );
    // B's "yes" flies the robot; A sees where it went.
    let r = b.turn(b"yes");
    assert_eq!(r.last().unwrap()["kind"], "done", "{r:?}");
    assert_eq!(r[0]["turn"], 5);
    let (kind, here) = a.one("where are you?");
    assert_eq!(kind, "answer");
    assert!(here.contains("columbus"), "{here}");
}

#[test]
fn socket_is_private_and_removed_on_sigterm_and_the_journal_kept() {
    let d = tmp("term");
    let sock = d.join("s");
    let journal = d.join("j.jsonl");
    let mut daemon = daemon(&sock, &["--journal", journal.to_str().unwrap()]);
    let mode = std::fs::metadata(&sock).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600, "socket mode {mode:o}");
    let mut a = Client::new(&sock);
    assert_eq!(
        a.one("the harmony capsule is connected to the columbus capsule").0,
        "ack"
    );
    let status = Command::new("kill")
        .args(["-TERM", &daemon.0.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = wait_exit(&mut daemon.0, Duration::from_secs(5));
    assert!(exit.success(), "{exit}");
    assert!(!sock.exists(), "socket left behind");
    // The next daemon knows the fact, from the journal.
    let _daemon = self::daemon(&sock, &["--journal", journal.to_str().unwrap()]);
    let (_, world) = Client::new(&sock).one(":world");
    assert!(
        world.contains("the harmony capsule is connected to the columbus capsule"),
        "{world}"
    );
}

#[test]
fn a_second_daemon_refuses_and_a_stale_socket_is_replaced() {
    let d = tmp("second");
    let sock = d.join("s");
    let mut first = daemon(&sock, &[]);
    let mut second = spawn(&sock, &[]);
    let exit = wait_exit(&mut second, Duration::from_secs(5));
    assert!(!exit.success());
    let mut err = String::new();
    std::io::Read::read_to_string(&mut second.stderr.take().unwrap(), &mut err).unwrap();
    assert!(err.contains("another daemon is listening on"), "{err}");
    // The first is unharmed.
    assert_eq!(Client::new(&sock).one("where are you?").0, "answer");
    // Killed hard, the first leaves its socket file; nobody listens on it, so a new daemon
    // takes it over.
    first.0.kill().unwrap();
    first.0.wait().unwrap();
    assert!(sock.exists());
    let _third = daemon(&sock, &[]);
    assert_eq!(Client::new(&sock).one("where are you?").0, "answer");
    // A path that is not a socket is not replaced.
    let file = d.join("f");
    std::fs::write(&file, "keep me").unwrap();
    let mut fourth = spawn(&file, &[]);
    assert!(!wait_exit(&mut fourth, Duration::from_secs(5)).success());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
}

#[test]
fn hostile_input_gets_errors_and_the_daemon_keeps_serving() {
    let d = tmp("hostile");
    let sock = d.join("s");
    let _daemon = daemon(&sock, &[]);
    let mut a = Client::new(&sock);
    let big = vec![b'a'; 1 << 20];
    let r = a.turn(&big);
    assert_eq!(r.len(), 1);
    assert_eq!(r[0]["kind"], "error");
    assert!(
        r[0]["text"].as_str().unwrap().contains("line too long (1048576 bytes"),
        "{r:?}"
    );
    let r = a.turn(b"go to \xff\xfe");
    assert_eq!(r[0]["kind"], "error");
    assert!(r[0]["text"].as_str().unwrap().contains("not valid UTF-8"), "{r:?}");
    assert_eq!(a.one("where are you?").0, "answer");
    // A client that sends a command and leaves without reading, and one that leaves mid-line.
    {
        let mut gone = UnixStream::connect(&sock).unwrap();
        gone.write_all(b"the kibo capsule is connected to the columbus capsule\ngo to the columbus capsule\n")
            .unwrap();
    }
    {
        let mut gone = UnixStream::connect(&sock).unwrap();
        gone.write_all(b"the kibo capsule is conn").unwrap();
    }
    let mut b = Client::new(&sock);
    assert_eq!(b.one("where are you?").0, "answer");
    assert_eq!(a.one(":help").0, "info");
}

#[test]
fn sessions_past_the_limit_are_refused_at_once() {
    let d = tmp("limit");
    let sock = d.join("s");
    let _daemon = daemon(&sock, &["--max-sessions", "2"]);
    let mut a = Client::new(&sock);
    assert_eq!(a.one("where are you?").0, "answer");
    let mut b = Client::new(&sock);
    assert_eq!(b.one("where are you?").0, "answer");
    // The third is told why, at once and without a line of its own, and closed.
    let mut c = Client::new(&sock);
    let r = c.line();
    assert_eq!(
        (&r["kind"], &r["turn"], &r["end_of_turn"]),
        (&"error".into(), &0.into(), &true.into())
    );
    assert!(
        r["text"].as_str().unwrap().contains("too many sessions (2 open)"),
        "{r:?}"
    );
    let mut rest = String::new();
    assert_eq!(c.from.read_line(&mut rest).unwrap(), 0, "closed");
    // A session that ends frees its place.
    drop(a);
    let served = (0..100).any(|_| {
        let mut n = Client::new(&sock);
        n.send("where are you?");
        let ok = n.line()["kind"] == "answer";
        if !ok {
            std::thread::sleep(Duration::from_millis(50));
        }
        ok
    });
    assert!(served, "no place freed");
    assert_eq!(b.one(":help").0, "info");
}

#[test]
fn connect_speaks_the_text_form() {
    let d = tmp("connect");
    let sock = d.join("s");
    let _daemon = daemon(&sock, &["--start", "kibo"]);
    let mut child = Command::new(BIN)
        .arg("connect")
        .arg(&sock)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"the kibo capsule is connected to the harmony capsule\n# a comment\ngo to the harmony capsule\n:quit\nnever sent\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        "robot: ok: the kibo capsule is connected to the harmony capsule\n.\n.\n\
         robot: i can do that: the kibo capsule, then the harmony capsule\n\
         event: in_kibo go_kibo\nevent: in_kibo go_harmony\nevent: in_harmony go_harmony\n\
         robot: done: i am in the harmony capsule\n.\nrobot: bye\n.\n"
    );
    // No daemon: a clear error.
    let out = Command::new(BIN).arg("connect").arg(d.join("none")).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot connect to"));
}

fn kinds(d: &mut Dialogue, line: &str) -> Vec<(Kind, String)> {
    let mut out = vec![];
    d.handle(line, &mut |r: Reply| out.push((r.kind, r.text)));
    out
}

#[test]
fn one_session_moves_the_robot_at_a_time() {
    let world = World::load(Path::new(&world_file())).unwrap();
    let robot = Robot::new(world.clone(), None).unwrap();
    let mut s1 = robot.session();
    let mut s2 = robot.session();
    s1.begin_motion().unwrap();
    assert_eq!(robot.mover(), Some(s1.id()));
    assert_eq!(s2.begin_motion(), Err(s1.id()));
    // A dialogue on another session is refused while s1 moves the robot, but still learns.
    let mut d = Dialogue::new(Grammar::builtin(), world, None)
        .unwrap()
        .with_shared(Box::new(robot.session()));
    assert_eq!(
        kinds(&mut d, "the kibo capsule is connected to the harmony capsule")[0].0,
        Kind::Ack
    );
    let r = kinds(&mut d, "go to the harmony capsule");
    assert_eq!(r.last().unwrap().0, Kind::Refusal, "{r:?}");
    assert_eq!(
        r.last().unwrap().1,
        format!(
            "the robot is busy: session {} is commanding it; try again when it is done",
            s1.id()
        )
    );
    assert_eq!(kinds(&mut d, "where are you?")[0].0, Kind::Answer);
    // s1's motion ends in harmony: everyone sees it, and the robot is free again.
    s1.end_motion("harmony");
    assert_eq!(robot.mover(), None);
    assert_eq!(robot.world().robot_region(), Some("harmony"));
    let r = kinds(&mut d, "go to the kibo capsule");
    assert_eq!(
        r.first().unwrap().1,
        "i can do that: the harmony capsule, then the kibo capsule"
    );
    assert_eq!(r.last().unwrap().0, Kind::Done, "{r:?}");
    s2.begin_motion().unwrap();
    // A session that goes away gives the robot up.
    drop(s2);
    assert_eq!(robot.mover(), None);
}

fn texts(replies: &[serde_json::Value]) -> Vec<String> {
    replies
        .iter()
        .map(|v| format!("{}: {}", v["kind"].as_str().unwrap(), v["text"].as_str().unwrap()))
        .collect()
}

const FACTS: &str =
    "the kibo capsule is connected to the harmony capsule. the harmony capsule is connected to the columbus capsule";

/// Starts session `a`'s flight from kibo to columbus (built-in simulator at ten times real
/// time: it leaves kibo after about 3 s) and reads its plan and first events: the robot is
/// on its way out of kibo.
fn take_off(a: &mut Client) {
    assert_eq!(a.turn(FACTS.as_bytes()).len(), 2);
    a.send("go to the columbus capsule");
    let first: Vec<serde_json::Value> = (0..3).map(|_| a.reply()).collect();
    assert_eq!(
        texts(&first),
        [
            "plan: i can do that: the kibo capsule, then the harmony capsule, then the columbus capsule",
            "event: in_kibo go_kibo",
            "event: in_kibo go_harmony"
        ]
    );
}

/// `daemon --sim builtin`: one simulated robot for all sessions. While session 1 flies it,
/// session 2's command is refused as busy but its fact is acknowledged and journaled at once;
/// session 3 watches the flight; session 2's "stop" stops session 1's flight (both get a
/// reply saying where the robot is), and session 2 then flies the same robot from there.
#[test]
fn sim_robot_is_shared_watched_and_stopped_from_any_session() {
    let d = tmp("sim");
    let sock = d.join("s");
    let journal = d.join("j.jsonl");
    let j = journal.to_str().unwrap();
    let _daemon = sim_daemon(&sock, &["--journal", j]);
    let mut a = Client::new(&sock);
    let mut b = Client::new(&sock);
    let mut c = Client::new(&sock);
    assert_eq!(
        texts(&c.turn(b":watch")),
        ["info: watching: you will see every flight another session commands"]
    );
    take_off(&mut a);
    let (kind, busy) = b.one("go to the harmony capsule");
    assert_eq!(kind, "refusal");
    assert_eq!(
        busy,
        "the robot is busy: session 2 is commanding it; try again when it is done"
    );
    // A fact from another session during the flight: acknowledged and on disk now.
    assert_eq!(
        b.one("the kibo capsule is not connected to the columbus capsule").0,
        "ack"
    );
    let on_disk = std::fs::read_to_string(&journal).unwrap();
    assert!(
        on_disk.ends_with("{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":false}\n"),
        "{on_disk}"
    );
    assert_eq!(
        texts(&b.turn(b"stop")),
        ["info: stopped session 2's flight: i am in the kibo capsule"]
    );
    assert_eq!(texts(&a.rest_of_turn()), ["info: stopped: i am in the kibo capsule"]);
    // The watcher saw the whole flight, as session 2's turn 2 (session 1 was the probe that
    // saw the daemon up).
    let mut watched = vec![c.line()];
    while watched.last().unwrap()["kind"] == "plan" || watched.last().unwrap()["kind"] == "event" {
        watched.push(c.line());
    }
    assert!(
        watched
            .iter()
            .all(|v| v["session"] == 2 && v["turn"] == 2 && v["end_of_turn"] == false)
    );
    assert_eq!(
        texts(&watched),
        [
            "plan: i can do that: the kibo capsule, then the harmony capsule, then the columbus capsule",
            "event: in_kibo go_kibo",
            "event: in_kibo go_harmony",
            "info: stopped: i am in the kibo capsule"
        ]
    );
    // The robot is free again and flies for session 2 from where it stopped.
    let r = b.turn(b"go to the harmony capsule");
    assert_eq!(
        r[0]["text"],
        "i can do that: the kibo capsule, then the harmony capsule"
    );
    assert_eq!(r.last().unwrap()["text"], "done: i am in the harmony capsule", "{r:?}");
    // Nobody flies: "stop" says so, in every session.
    assert_eq!(
        texts(&a.turn(b"stop")),
        ["info: i am not moving: i am in the harmony capsule"]
    );
    assert_eq!(
        texts(&c.turn(b":unwatch")),
        ["info: no longer watching other sessions' flights"]
    );
    // `:reset` from another session puts the robot back at its start: the next flight, with
    // session 3's plant handle from before, starts a fresh simulator there.
    assert_eq!(a.one(":reset").0, "info");
    assert_eq!(b.one(FACTS.split(". ").next().unwrap()).0, "ack");
    let r = b.turn(b"go to the harmony capsule");
    assert_eq!(
        r[0]["text"],
        "i can do that: the kibo capsule, then the harmony capsule"
    );
    assert_eq!(r.last().unwrap()["text"], "done: i am in the harmony capsule", "{r:?}");
}

/// A client that leaves mid-flight stops its flight: the robot comes to rest where it is
/// (still in kibo) and is free for the next session at once; without the cancel the flight
/// would go on to columbus and the next command would start there.
#[test]
fn a_client_gone_mid_flight_stops_the_robot() {
    let d = tmp("gone");
    let sock = d.join("s");
    let _daemon = sim_daemon(&sock, &[]);
    let mut a = Client::new(&sock);
    take_off(&mut a);
    drop(a);
    let mut b = Client::new(&sock);
    let start = Instant::now();
    let r = loop {
        let r = b.turn(b"go to the harmony capsule");
        if r[0]["kind"] != "refusal" {
            break r;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "still busy: {r:?}");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(
        r[0]["text"], "i can do that: the kibo capsule, then the harmony capsule",
        "{r:?}"
    );
    assert_eq!(r.last().unwrap()["kind"], "done", "{r:?}");
}

/// The daemon's stderr line that says where it listens.
fn listening(daemon: &mut Daemon) -> String {
    let mut err = BufReader::new(daemon.0.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    line
}

/// `--tcp` on loopback with `--token-file`: the first line must be the token (a wrong one is
/// an error and the connection is closed); a non-loopback address, a token file others can
/// read and `--tcp` alone are refused at start. `connect --tcp` speaks the text form.
#[test]
fn tcp_sessions_need_the_token() {
    use std::net::TcpStream;
    let d = tmp("tcp");
    let sock = d.join("s");
    let token = d.join("token");
    std::fs::write(&token, "s3cret-token\n").unwrap();
    std::fs::set_permissions(&token, std::fs::Permissions::from_mode(0o600)).unwrap();
    let t = token.to_str().unwrap();
    let mut daemon = daemon(&sock, &["--start", "kibo", "--tcp", "127.0.0.1:0", "--token-file", t]);
    let line = listening(&mut daemon);
    let addr = line.trim().rsplit(' ').next().unwrap().to_string();
    assert!(addr.starts_with("127.0.0.1:"), "{line}");
    let tcp = |first: &str| -> (Client, serde_json::Value) {
        let s = TcpStream::connect(&addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let mut c = Client {
            to: Box::new(s.try_clone().unwrap()),
            from: Box::new(BufReader::new(s)),
            watched: vec![],
        };
        c.send(first);
        let r = c.reply();
        (c, r)
    };
    for wrong in ["s3cret-tokeN", "s3cret", "", "where are you?"] {
        let (mut c, r) = tcp(wrong);
        assert_eq!(
            (&r["kind"], &r["turn"], &r["text"]),
            (
                &"error".into(),
                &0.into(),
                &"wrong token: the first line must be the daemon's token".into()
            ),
            "{wrong:?}"
        );
        let mut rest = String::new();
        assert_eq!(c.from.read_line(&mut rest).unwrap_or(0), 0, "not closed: {rest}");
    }
    let (mut c, r) = tcp("s3cret-token");
    assert_eq!(r["kind"], "info", "{r}");
    assert!(
        r["text"]
            .as_str()
            .unwrap()
            .starts_with("authenticated: you are session "),
        "{r}"
    );
    let r = c.turn(b"where are you?");
    assert_eq!(
        (&r[0]["turn"], &r[0]["text"]),
        (&1.into(), &"i am in the kibo capsule".into())
    );
    // connect --tcp.
    let mut child = Command::new(BIN)
        .args(["connect", "--tcp", &addr, "--token-file", t])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"where are you?\n").unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        "robot: i am in the kibo capsule\n.\n"
    );
    // Refused at start.
    let open = d.join("open");
    std::fs::write(&open, "tok\n").unwrap();
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o644)).unwrap();
    let o = open.to_str().unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["--tcp", "0.0.0.0:0", "--token-file", t], "not a loopback address"),
        (
            &["--tcp", "192.168.1.1:7000", "--token-file", t],
            "not a loopback address",
        ),
        (
            &["--tcp", "127.0.0.1:0", "--token-file", o],
            "open to others (mode 644)",
        ),
        (&["--tcp", "127.0.0.1:0"], "--token-file"),
    ];
    for (k, (args, why)) in cases.iter().enumerate() {
        let mut p = spawn(&d.join(format!("r{k}")), args);
        assert!(!wait_exit(&mut p, Duration::from_secs(5)).success(), "{args:?}");
        let mut err = String::new();
        std::io::Read::read_to_string(&mut p.stderr.take().unwrap(), &mut err).unwrap();
        assert!(err.contains(why), "{args:?}: {err}");
    }
}

/// `connect` after `:watch` keeps printing the flights other sessions command, in the text
/// form with the commanding session's number, until the daemon closes.
#[test]
fn connect_watches_flights() {
    let d = tmp("watch");
    let sock = d.join("s");
    let mut daemon = daemon(&sock, &["--start", "kibo"]);
    let mut child = Command::new(BIN)
        .arg("connect")
        .arg(&sock)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b":watch\n").unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert_eq!(
        line,
        "robot: watching: you will see every flight another session commands\n"
    );
    out.read_line(&mut line).unwrap();
    let mut a = Client::new(&sock);
    a.one("the kibo capsule is connected to the harmony capsule");
    assert_eq!(a.turn(b"go to the harmony capsule").last().unwrap()["kind"], "done");
    let status = Command::new("kill")
        .args(["-TERM", &daemon.0.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    wait_exit(&mut daemon.0, Duration::from_secs(5));
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut out, &mut rest).unwrap();
    assert!(child.wait().unwrap().success());
    assert_eq!(
        rest,
        "session 3: robot: i can do that: the kibo capsule, then the harmony capsule\n\
         session 3: event: in_kibo go_kibo\nsession 3: event: in_kibo go_harmony\n\
         session 3: event: in_harmony go_harmony\nsession 3: robot: done: i am in the harmony capsule\n"
    );
}

/// A daemon session's syntheses stop when its cancel flag is set (its client gone): the
/// command is refused as out of time instead of planned.
#[test]
fn a_cancelled_session_stops_synthesizing() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let world = World::load(Path::new(&world_file())).unwrap();
    let cancel = Arc::new(AtomicBool::new(false));
    let config = specrepair::repair::Config {
        cancel: Some(Arc::clone(&cancel)),
        ..Default::default()
    };
    let mut d = Dialogue::new(Grammar::builtin(), world, Some("kibo"))
        .unwrap()
        .with_repair(config);
    kinds(&mut d, "the kibo capsule is connected to the harmony capsule");
    cancel.store(true, Ordering::Relaxed);
    assert_eq!(
        kinds(&mut d, "go to the harmony capsule"),
        [(
            Kind::Refusal,
            "i cannot decide how to do that from the kibo capsule: the solver ran out of time".to_string()
        )]
    );
    cancel.store(false, Ordering::Relaxed);
    assert_eq!(kinds(&mut d, "go to the harmony capsule").last().unwrap().0, Kind::Done);
}

/// A 16 × 16 grid of modules 6 m apart, every link known except those across its middle
/// column: the first question about "go to module 255" takes seconds of synthesis.
fn big_grid(path: &Path) {
    let n = 16;
    let across_the_middle = |i: usize, j: usize| j == i + 1 && i % n == n / 2 - 1;
    let t = specrepair::world::topology::grid_toml(n, n, |i, j| !across_the_middle(i, j));
    std::fs::write(path, t).unwrap();
}

/// A client that leaves during a long synthesis interrupts it: the daemon's log says the
/// turn was cancelled and ended as out of time (uncancelled, it ends with a question after
/// seconds), and the daemon goes on serving.
#[test]
fn a_client_gone_mid_synthesis_interrupts_it() {
    let d = tmp("synth");
    let sock = d.join("s");
    let world = d.join("grid.toml");
    big_grid(&world);
    let mut child = Daemon(
        Command::new(BIN)
            .args(["daemon", "--world", world.to_str().unwrap(), "--socket"])
            .arg(&sock)
            .env("SPECREPAIR_LOG", "info")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let (tx, log) = std::sync::mpsc::channel::<String>();
    let err = child.0.stderr.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(err).lines() {
            let Ok(l) = l else { return };
            if tx.send(l).is_err() {
                return;
            }
        }
    });
    assert!(log.recv().unwrap().contains("listening on"));
    let mut a = Client::new(&sock);
    a.send("go to module 255");
    std::thread::sleep(Duration::from_millis(300));
    drop(a);
    let line = log.recv_timeout(Duration::from_secs(120)).unwrap();
    assert!(
        line.contains("session 1: the client left during turn 1: its turn was cancelled and ended with"),
        "{line}"
    );
    assert!(line.contains("the solver ran out of time"), "{line}");
    assert_eq!(Client::new(&sock).one("where are you?").0, "answer");
}

/// `daemon --sim pybullet` (needs `SPECREPAIR_PYTHON`, as `scripts/test.sh` sets): two
/// sessions fly one PyBullet robot in turn, the second from where the first left it.
#[test]
fn pybullet_robot_is_shared() {
    let d = tmp("pyb");
    let sock = d.join("s");
    let _daemon = daemon(&sock, &["--start", "kibo", "--sim", "pybullet"]);
    let mut a = Client::new(&sock);
    let mut b = Client::new(&sock);
    a.one("the kibo capsule is connected to the harmony capsule");
    let r = a.turn(b"go to the harmony capsule");
    assert_eq!(r.last().unwrap()["text"], "done: i am in the harmony capsule", "{r:?}");
    let r = b.turn(b"go to the kibo capsule");
    assert_eq!(
        r[0]["text"], "i can do that: the harmony capsule, then the kibo capsule",
        "{r:?}"
    );
    assert_eq!(r.last().unwrap()["text"], "done: i am in the kibo capsule", "{r:?}");
    assert_eq!(a.one("where are you?").1, "i am in the kibo capsule");
}

/// A fact a session states while its own command flies is recorded at once (journal, shared
/// world: another session knows it before the flight ends), and acknowledged in its own turn
/// after the flight's turn; the journal holds it once.
#[test]
fn facts_told_during_the_own_flight_are_shared_at_once() {
    let d = tmp("early");
    let sock = d.join("s");
    let journal = d.join("j.jsonl");
    let j = journal.to_str().unwrap();
    let _daemon = sim_daemon(&sock, &["--journal", j]);
    let mut a = Client::new(&sock);
    let mut b = Client::new(&sock);
    take_off(&mut a);
    a.send("the kibo capsule is not connected to the columbus capsule");
    let fact = "the kibo capsule is not connected to the columbus capsule";
    let start = Instant::now();
    while !b.one(":world").1.contains(fact) {
        assert!(start.elapsed() < Duration::from_secs(30), "not shared");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(b.one("stop").1, "stopped session 2's flight: i am in the kibo capsule");
    assert_eq!(texts(&a.rest_of_turn()), ["info: stopped: i am in the kibo capsule"]);
    let r = a.rest_of_turn();
    assert_eq!(texts(&r), [format!("ack: ok: {fact}")]);
    assert_eq!(r[0]["turn"], 3);
    let on_disk = std::fs::read_to_string(&journal).unwrap();
    let entry = r#"{"entry":"connected","a":"kibo","b":"columbus","holds":false}"#;
    assert_eq!(on_disk.matches(entry).count(), 1, "{on_disk}");
}
