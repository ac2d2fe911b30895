//! PyBullet as an out-of-process [`Simulator`].
//!
//! [`PyBulletSim`] spawns `adapters/pybullet/bridge.py` (embedded in the binary as
//! [`BRIDGE_SOURCE`], or a given file) under a Python interpreter and speaks the bridge's
//! JSON-lines protocol over its stdin/stdout (the protocol is documented in the bridge's
//! docstring). The bridge only does physics: it loads the robot URDF, applies the wrench of
//! the 12 nozzle forces Rust asks for, and reports the body-origin state. Nozzle geometry
//! travels in the `configure` request, so allocation and control stay in Rust. Both ends
//! poll for a little while before they sleep on the pipe (see `read_reply`): a flight is
//! one request and one reply per control tick.
//!
//! Errors: a missing interpreter, an interpreter without `pybullet`, a bridge that dies
//! during start-up or speaks another protocol version give [`SimError::Unavailable`]; a
//! bridge that dies, hangs or breaks the protocol mid-run gives [`SimError::Failed`] with
//! the exit status and the tail of its stderr.

use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::os::fd::AsRawFd;
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::{Value, json};

use crate::sim::NOZZLES;
use crate::sim::Propulsion;
use crate::sim::RigidState;
use crate::sim::RobotModel;
use crate::sim::{Aabb, Station};
use crate::sim::{SimError, Simulator, check_step};

/// Protocol version this adapter speaks; the bridge reports its own in `hello`.
pub const PROTOCOL_VERSION: u64 = 1;

/// Thread-count variables of the BLAS libraries NumPy may load, set to 1 for the bridge
/// unless the caller's environment sets them.
const BLAS_THREAD_VARS: [&str; 3] = ["OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"];

/// Source of the bridge, embedded so an installed binary needs no repository checkout.
pub const BRIDGE_SOURCE: &str = include_str!("../../adapters/pybullet/bridge.py");

/// Environment variable naming the Python interpreter (see `adapters/pybullet/setup.sh`).
pub const PYTHON_ENV: &str = "SPECREPAIR_PYTHON";

/// How much of the bridge's stderr is kept for error messages \[bytes\].
const STDERR_TAIL_BYTES: usize = 4096;

/// The interpreter named by `SPECREPAIR_PYTHON`, or `python3`.
pub fn python_from_env() -> PathBuf {
    std::env::var_os(PYTHON_ENV)
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("python3"))
}

/// Where the nozzles sit and which way they push, in the body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct NozzleGeometry {
    /// Nozzle positions relative to the body origin \[m\].
    pub positions_body_m: [Vector3<f64>; NOZZLES],
    /// Unit direction of the force each nozzle exerts on the robot (opposite its exhaust).
    pub force_dirs_body: [Vector3<f64>; NOZZLES],
}

impl NozzleGeometry {
    /// The nozzle geometry of a propulsion model (NASA's order: PMC1 = starboard #1..#6,
    /// PMC2 = port #7..#12 for Astrobee).
    pub fn from_propulsion(propulsion: &Propulsion) -> Result<NozzleGeometry, SimError> {
        if propulsion.nozzles.len() != NOZZLES {
            return Err(SimError::Unavailable(format!(
                "propulsion model has {} nozzles, the simulator interface has {NOZZLES}",
                propulsion.nozzles.len()
            )));
        }
        let n = &propulsion.nozzles;
        Ok(NozzleGeometry {
            positions_body_m: std::array::from_fn(|i| n[i].position_body_m),
            force_dirs_body: std::array::from_fn(|i| n[i].force_dir_body),
        })
    }
}

/// The keep-in boxes of every module of a station, for [`PyBulletConfig::walls`].
pub fn station_keepin_boxes(station: &Station) -> Vec<Aabb> {
    station
        .modules
        .iter()
        .flat_map(|m| m.keepin_boxes.iter().copied())
        .collect()
}

/// How to start the bridge and what world it builds.
#[derive(Clone, Debug)]
pub struct PyBulletConfig {
    /// Python interpreter (a name looked up on `PATH`, or a path).
    pub python: PathBuf,
    /// Bridge script to run; `None` runs the embedded [`BRIDGE_SOURCE`].
    pub bridge_script: Option<PathBuf>,
    /// Robot URDF (single floating base link; its inertial block is used as is).
    pub urdf: PathBuf,
    /// Nozzle geometry, body frame.
    pub nozzles: NozzleGeometry,
    /// Keep-in (free-space) boxes, ISS frame, to enclose with static collision walls;
    /// empty for free space.
    pub walls: Vec<Aabb>,
    /// Thickness of the wall slabs \[m\].
    pub wall_thickness_m: f64,
    /// Longest PyBullet step \[s\]; each `step` is split into equal substeps no longer
    /// than this. The default 0.008 s is the Gazebo physics step of NASA's ISS world.
    pub max_substep_s: f64,
    /// How long to wait for any one reply before declaring the bridge hung.
    pub reply_timeout: Duration,
}

impl PyBulletConfig {
    /// The shipped Astrobee (`specs/robots/astrobee.urdf` and its propulsion model) in free
    /// space; see [`PyBulletConfig::new`] for the other defaults.
    pub fn astrobee() -> Result<PyBulletConfig, SimError> {
        let propulsion = Propulsion::default_astrobee()
            .map_err(|e| SimError::Unavailable(format!("Astrobee propulsion model: {e}")))?;
        // The bridge loads the URDF from a file: the shipped one is embedded in the binary,
        // so it is written out (once per process) instead of read from the source tree.
        let urdf = std::env::temp_dir().join(format!("specrepair-astrobee-{}.urdf", std::process::id()));
        if std::fs::read_to_string(&urdf).ok().as_deref() != Some(RobotModel::DEFAULT_URDF) {
            std::fs::write(&urdf, RobotModel::DEFAULT_URDF)
                .map_err(|e| SimError::Unavailable(format!("writing the Astrobee URDF to {}: {e}", urdf.display())))?;
        }
        Ok(PyBulletConfig::new(urdf, NozzleGeometry::from_propulsion(&propulsion)?))
    }

    /// A robot in free space (no walls), interpreter from [`python_from_env`], embedded
    /// bridge, 0.008 s substeps, 30 s reply timeout.
    pub fn new(urdf: impl Into<PathBuf>, nozzles: NozzleGeometry) -> PyBulletConfig {
        PyBulletConfig {
            python: python_from_env(),
            bridge_script: None,
            urdf: urdf.into(),
            nozzles,
            walls: Vec::new(),
            wall_thickness_m: 0.05,
            max_substep_s: 0.008,
            reply_timeout: Duration::from_secs(30),
        }
    }
}

/// What the bridge reported at start-up.
#[derive(Clone, Debug, PartialEq)]
pub struct BridgeInfo {
    /// PyBullet version string (e.g. `3.2.7`).
    pub pybullet_version: String,
    /// Python version running the bridge.
    pub python_version: String,
    /// Mass PyBullet uses \[kg\].
    pub mass_kg: f64,
    /// Centre of mass PyBullet uses, body frame \[m\].
    pub com_body_m: Vector3<f64>,
    /// Principal moments of inertia PyBullet uses \[kg m^2\].
    pub inertia_diag_kg_m2: Vector3<f64>,
    /// Number of static wall slabs built from the keep-in boxes.
    pub wall_slabs: usize,
}

/// The PyBullet bridge process, driven as a [`Simulator`].
pub struct PyBulletSim {
    child: Child,
    stdin: Option<ChildStdin>,
    stdout: ChildStdout,
    /// Bytes read from the bridge's stdout after the last complete reply line.
    pending: Vec<u8>,
    stderr_tail: Arc<Mutex<VecDeque<u8>>>,
    stderr_thread: Option<JoinHandle<()>>,
    timeout: Duration,
    python: PathBuf,
    info: BridgeInfo,
    state: RigidState,
    last_contacts: usize,
    dead: Option<String>,
}

impl PyBulletSim {
    /// Starts the bridge, checks its protocol version and loads the world.
    pub fn start(config: &PyBulletConfig) -> Result<PyBulletSim, SimError> {
        let mut cmd = Command::new(&config.python);
        cmd.arg("-u");
        match &config.bridge_script {
            Some(path) => cmd.arg(path),
            None => cmd.arg("-c").arg(BRIDGE_SOURCE),
        };
        cmd.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
        // NumPy (which pybullet imports) starts an OpenBLAS thread pool whose idle threads
        // spin: a tenth of a flight's CPU time on two cores, taken from the controller that
        // waits on every reply. The bridge does no linear algebra in NumPy; one thread.
        for var in BLAS_THREAD_VARS {
            if std::env::var_os(var).is_none() {
                cmd.env(var, "1");
            }
        }
        let python = config.python.display().to_string();
        let mut child = cmd.spawn().map_err(|e| {
            SimError::Unavailable(if e.kind() == ErrorKind::NotFound {
                format!(
                    "Python interpreter `{python}` not found (set {PYTHON_ENV} to the path \
                     printed by adapters/pybullet/setup.sh)"
                )
            } else {
                format!("cannot start Python interpreter `{python}`: {e}")
            })
        })?;
        let stdin = child.stdin.take();
        let stdout = child.stdout.take().expect("piped stdout");
        let stderr = child.stderr.take().expect("piped stderr");

        let stderr_tail = Arc::new(Mutex::new(VecDeque::new()));
        let tail = Arc::clone(&stderr_tail);
        let stderr_thread = std::thread::spawn(move || {
            let mut stderr = stderr;
            let mut buf = [0u8; 1024];
            while let Ok(n @ 1..) = stderr.read(&mut buf) {
                let mut tail = tail.lock().unwrap_or_else(|e| e.into_inner());
                tail.extend(&buf[..n]);
                let excess = tail.len().saturating_sub(STDERR_TAIL_BYTES);
                tail.drain(..excess);
            }
        });

        let mut sim = PyBulletSim {
            child,
            stdin,
            stdout,
            pending: Vec::new(),
            stderr_tail,
            stderr_thread: Some(stderr_thread),
            timeout: config.reply_timeout,
            python: config.python.clone(),
            info: BridgeInfo {
                pybullet_version: String::new(),
                python_version: String::new(),
                mass_kg: 0.0,
                com_body_m: Vector3::zeros(),
                inertia_diag_kg_m2: Vector3::zeros(),
                wall_slabs: 0,
            },
            state: RigidState::at_rest(Vector3::zeros()),
            last_contacts: 0,
            dead: None,
        };
        // Anything that goes wrong before the world is loaded means "no PyBullet here".
        let to_unavailable = |e: SimError| match e {
            SimError::Failed(m) => SimError::Unavailable(m),
            other => other,
        };
        let hello = sim.request(&json!({"cmd": "hello"})).map_err(to_unavailable)?;
        let protocol = hello.get("protocol").and_then(Value::as_u64);
        if protocol != Some(PROTOCOL_VERSION) {
            return Err(SimError::Unavailable(format!(
                "PyBullet bridge speaks protocol {}, this build expects \
                 {PROTOCOL_VERSION} (reply: {})",
                protocol.map_or("(none)".to_owned(), |p| p.to_string()),
                crate::spec::shortened(&hello.to_string(), crate::spec::MAX_QUOTED_CHARS)
            )));
        }
        sim.info.pybullet_version = str_field(&hello, "pybullet");
        sim.info.python_version = str_field(&hello, "python");

        let urdf = std::fs::canonicalize(&config.urdf)
            .map_err(|e| SimError::Unavailable(format!("URDF {}: {e}", config.urdf.display())))?;
        let walls: Vec<Value> = config
            .walls
            .iter()
            .map(|b| json!({"min_m": v3(&b.min_iss), "max_m": v3(&b.max_iss)}))
            .collect();
        let configured = sim
            .request(&json!({
                "cmd": "configure",
                "urdf": urdf,
                "nozzles": {
                    "positions_body_m": config.nozzles.positions_body_m.iter().map(v3).collect::<Vec<_>>(),
                    "force_dirs_body": config.nozzles.force_dirs_body.iter().map(v3).collect::<Vec<_>>(),
                },
                "walls": walls,
                "wall_thickness_m": config.wall_thickness_m,
                "max_substep_s": config.max_substep_s,
            }))
            .map_err(to_unavailable)?;
        sim.info.mass_kg = configured["mass_kg"].as_f64().unwrap_or(f64::NAN);
        sim.info.com_body_m = vec3_field(&configured, "com_body_m").map_err(to_unavailable)?;
        sim.info.inertia_diag_kg_m2 = vec3_field(&configured, "inertia_diag_kg_m2").map_err(to_unavailable)?;
        sim.info.wall_slabs = configured["wall_slabs"].as_u64().unwrap_or(0) as usize;
        let state = sim.state;
        sim.reset(&state).map_err(to_unavailable)?;
        Ok(sim)
    }

    /// What the bridge reported at start-up.
    pub fn info(&self) -> &BridgeInfo {
        &self.info
    }

    /// Process id of the bridge.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Contact points between the robot and the walls after the last step.
    pub fn last_contacts(&self) -> usize {
        self.last_contacts
    }

    /// Sends one request and waits for its reply; `ok: false` replies become errors.
    fn request(&mut self, msg: &Value) -> Result<Value, SimError> {
        if let Some(why) = &self.dead {
            return Err(SimError::Failed(why.clone()));
        }
        let cmd = msg["cmd"].as_str().unwrap_or("?").to_owned();
        let mut line = msg.to_string();
        line.push('\n');
        // A write error means the bridge is gone; reading below then finds the pipe closed
        // (or finds the bridge's last words, e.g. the import error line).
        let write_ok = self
            .stdin
            .as_mut()
            .is_some_and(|w| w.write_all(line.as_bytes()).and_then(|()| w.flush()).is_ok());
        let reply = match self.read_reply(Instant::now() + self.timeout) {
            Reply::Line(reply) => reply,
            Reply::Timeout => {
                return Err(self.kill_and_die(format!(
                    "PyBullet bridge gave no reply to `{cmd}` within {:?}",
                    self.timeout
                )));
            }
            Reply::Closed => {
                let how = if write_ok { "" } else { " (its stdin is closed)" };
                return Err(self.die(format!("PyBullet bridge died during `{cmd}`{how}")));
            }
        };
        let value: Value = serde_json::from_str(&reply).map_err(|e| {
            self.kill_and_die(format!(
                "PyBullet bridge protocol violation: reply to `{cmd}` is not JSON ({}): {}",
                crate::spec::shortened(&e.to_string(), crate::spec::MAX_QUOTED_CHARS),
                crate::spec::shortened(&reply, crate::spec::MAX_QUOTED_CHARS)
            ))
        })?;
        match value.get("ok").and_then(Value::as_bool) {
            Some(true) => Ok(value),
            Some(false) => {
                // The bridge's own words, control characters escaped.
                let kind = crate::spec::printable(&str_field(&value, "error"));
                let message = crate::spec::printable(&str_field(&value, "message"));
                if kind == "import" {
                    Err(SimError::Unavailable(format!(
                        "pybullet is not importable by `{}`: {message} (install it with \
                         adapters/pybullet/setup.sh and set {PYTHON_ENV})",
                        self.python.display()
                    )))
                } else {
                    Err(SimError::Failed(format!(
                        "PyBullet bridge refused `{cmd}` ({kind}): {message}"
                    )))
                }
            }
            None => Err(self.kill_and_die(format!(
                "PyBullet bridge protocol violation: reply to `{cmd}` has no `ok`: {}",
                crate::spec::shortened(&reply, crate::spec::MAX_QUOTED_CHARS)
            ))),
        }
    }

    /// Reads the next reply line (without its line end), waiting until `deadline`.
    ///
    /// The reply is read on the calling thread, and for up to [`SPIN`] the wait polls the pipe
    /// without sleeping; only then does it sleep in `poll(2)`. A step's reply comes some
    /// 60 µs after the request, and on the 2-core VM we measure on, waking a sleeping
    /// thread from the other core costs more than that: a ping-pong over pipes took 140–170
    /// µs per round trip with both ends sleeping, 26–29 µs with the waiting end polling.
    /// (Until now a reader thread forwarded each line over a channel: a second wake-up.)
    fn read_reply(&mut self, deadline: Instant) -> Reply {
        let spin_until = Instant::now() + SPIN;
        let mut chunk = [0u8; 8192];
        loop {
            if let Some(end) = self.pending.iter().position(|&b| b == b'\n') {
                let line: Vec<u8> = self.pending.drain(..=end).collect();
                let text = String::from_utf8_lossy(&line[..end]);
                return Reply::Line(text.trim_end_matches('\r').to_owned());
            }
            let now = Instant::now();
            if now >= deadline {
                return Reply::Timeout;
            }
            let wait_ms = if now < spin_until {
                0
            } else {
                i32::try_from((deadline - now).as_millis() + 1).unwrap_or(i32::MAX)
            };
            let mut fd = libc::pollfd {
                fd: self.stdout.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd, and the fd is the child's stdout, open while self lives.
            let ready = unsafe { libc::poll(&mut fd, 1, wait_ms) };
            if ready < 0 && std::io::Error::last_os_error().kind() != ErrorKind::Interrupted {
                return Reply::Closed;
            }
            if ready <= 0 {
                continue;
            }
            match self.stdout.read(&mut chunk) {
                Ok(0) => return Reply::Closed,
                Ok(n) => self.pending.extend_from_slice(&chunk[..n]),
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(_) => return Reply::Closed,
            }
        }
    }

    /// Kills the bridge (it hung or broke the protocol) and builds the error.
    fn kill_and_die(&mut self, what: String) -> SimError {
        let _ = self.child.kill();
        let _ = self.child.wait();
        self.finish_death(what, "killed by the adapter".into())
    }

    /// Marks the bridge dead and builds the error: what happened, exit status, stderr tail.
    fn die(&mut self, what: String) -> SimError {
        self.stdin = None;
        let status = match wait_with_timeout(&mut self.child, Duration::from_secs(2)) {
            Some(s) => describe_status(s),
            None => {
                let _ = self.child.kill();
                let _ = self.child.wait();
                "did not exit, killed".into()
            }
        };
        self.finish_death(what, status)
    }

    fn finish_death(&mut self, what: String, status: String) -> SimError {
        self.stdin = None;
        if let Some(t) = self.stderr_thread.take() {
            let _ = t.join();
        }
        let tail = {
            let tail = self.stderr_tail.lock().unwrap_or_else(|e| e.into_inner());
            String::from_utf8_lossy(&tail.iter().copied().collect::<Vec<u8>>()).into_owned()
        };
        let tail = tail.trim();
        let msg = if tail.is_empty() {
            format!("{what}; {status}; stderr empty")
        } else {
            format!("{what}; {status}; stderr tail:\n{tail}")
        };
        self.dead = Some(msg.clone());
        SimError::Failed(msg)
    }
}

/// The robot's state in a bridge reply (`{"state": {"time_s", "position_iss_m",
/// "attitude_xyzw", "velocity_iss_m_s", "omega_body_rad_s"}}`): finite numbers and an
/// attitude quaternion that can be normalised, or a protocol violation that quotes at most
/// [`crate::spec::MAX_QUOTED_CHARS`] characters of the state.
pub fn read_state(reply: &Value) -> Result<RigidState, SimError> {
    let s = &reply["state"];
    let bad = |what: &str| {
        SimError::Failed(format!(
            "PyBullet bridge protocol violation: state without valid {what}: {}",
            crate::spec::shortened(&s.to_string(), crate::spec::MAX_QUOTED_CHARS)
        ))
    };
    let q = s["attitude_xyzw"]
        .as_array()
        .filter(|a| a.len() == 4)
        .and_then(|a| a.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
        .map(|q| Quaternion::new(q[3], q[0], q[1], q[2]))
        .filter(|q| q.norm().is_finite() && q.norm() > 1e-9)
        .ok_or_else(|| bad("attitude_xyzw"))?;
    let state = RigidState {
        time_s: s["time_s"]
            .as_f64()
            .filter(|t| t.is_finite())
            .ok_or_else(|| bad("time_s"))?,
        position_iss: vec3_field(s, "position_iss_m")?,
        attitude_iss_from_body: UnitQuaternion::from_quaternion(q),
        velocity_iss: vec3_field(s, "velocity_iss_m_s")?,
        omega_body: vec3_field(s, "omega_body_rad_s")?,
    };
    Ok(state)
}

impl Simulator for PyBulletSim {
    fn reset(&mut self, state: &RigidState) -> Result<(), SimError> {
        let q = state.attitude_iss_from_body.quaternion();
        let reply = self.request(&json!({
            "cmd": "reset",
            "state": {
                "time_s": state.time_s,
                "position_iss_m": v3(&state.position_iss),
                "attitude_xyzw": [q.i, q.j, q.k, q.w],
                "velocity_iss_m_s": v3(&state.velocity_iss),
                "omega_body_rad_s": v3(&state.omega_body),
            }
        }))?;
        self.state = read_state(&reply)?;
        self.last_contacts = 0;
        Ok(())
    }

    fn step(&mut self, thrusts_n: &[f64; NOZZLES], dt_s: f64) -> Result<RigidState, SimError> {
        check_step(thrusts_n, dt_s)?;
        let reply = self.request(&json!({"cmd": "step", "thrusts_n": thrusts_n, "dt_s": dt_s}))?;
        self.state = read_state(&reply)?;
        self.last_contacts = reply["contacts"].as_u64().unwrap_or(0) as usize;
        Ok(self.state)
    }

    fn state(&self) -> RigidState {
        self.state
    }

    fn contacts(&self) -> usize {
        self.last_contacts
    }
}

impl Drop for PyBulletSim {
    fn drop(&mut self) {
        if self.dead.is_none()
            && let Some(w) = self.stdin.as_mut()
        {
            let _ = w.write_all(b"{\"cmd\": \"quit\"}\n").and_then(|()| w.flush());
        }
        self.stdin = None; // EOF also ends the bridge
        if wait_with_timeout(&mut self.child, Duration::from_secs(2)).is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// How long [`PyBulletSim::read_reply`] polls for a reply before it sleeps.
const SPIN: Duration = Duration::from_millis(2);

/// What [`PyBulletSim::read_reply`] got.
enum Reply {
    Line(String),
    Timeout,
    Closed,
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn str_field(v: &Value, key: &str) -> String {
    v.get(key).and_then(Value::as_str).unwrap_or_default().to_owned()
}

fn vec3_field(v: &Value, key: &str) -> Result<Vector3<f64>, SimError> {
    v.get(key)
        .and_then(Value::as_array)
        .filter(|a| a.len() == 3)
        .and_then(|a| Some(Vector3::new(a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?)))
        .filter(|x| x.iter().all(|c| c.is_finite()))
        .ok_or_else(|| {
            SimError::Failed(format!(
                "PyBullet bridge protocol violation: `{key}` is not 3 numbers in {}",
                crate::spec::shortened(&v.to_string(), crate::spec::MAX_QUOTED_CHARS)
            ))
        })
}

fn wait_with_timeout(child: &mut Child, timeout: Duration) -> Option<ExitStatus> {
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return Some(status),
            Ok(None) if start.elapsed() < timeout => std::thread::sleep(Duration::from_millis(5)),
            _ => return None,
        }
    }
}

fn describe_status(status: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            return format!("exited on signal {sig}");
        }
    }
    match status.code() {
        Some(code) => format!("exit status {code}"),
        None => format!("{status}"),
    }
}
