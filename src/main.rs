//! The `specrepair` command line. Only this file, `protocol` and `adapters` do IO.

use clap::{Parser, Subcommand};
use specrepair::gr1::{self, Outcome, Semantics};
use specrepair::spec;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(
    name = "specrepair",
    version,
    about = "GR(1) synthesis with dialogue-based specification repair for Astrobee"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Synthesize a controller, as `slugs` does (same options, RESULT lines and outputs).
    Synth(SynthArgs),
    /// Compile a structured slugs file to .slugsin on stdout (read as structured slugs whatever
    /// its name, as slugs' compiler.py does: TuLiP passes an extension-less temp file).
    Compile {
        /// The structured slugs file.
        file: PathBuf,
    },
    /// Write `DIR/bin/slugs` and `DIR/tools/StructuredSlugsParser/compiler.py` launchers so
    /// that tools which call slugs (TuLiP, LTLMoP) run specrepair instead.
    SlugsShim {
        /// Folder to create the launchers in.
        dir: PathBuf,
    },
    /// Talk to the robot: utterances on stdin, replies on stdout.
    Serve(ServeArgs),
    /// Serve many sessions of one robot on a Unix socket (the `serve --json` protocol per
    /// connection; facts and the robot shared, motion one session at a time).
    Daemon(DaemonArgs),
    /// Talk to a daemon: utterances on stdin, replies on stdout in `serve`'s text form.
    Connect {
        /// The daemon's socket.
        #[arg(required_unless_present = "tcp", conflicts_with = "tcp")]
        socket: Option<PathBuf>,
        /// Connect to the daemon's loopback TCP address instead (e.g. 127.0.0.1:7000).
        #[arg(long, requires = "token_file")]
        tcp: Option<String>,
        /// The file whose first line is the daemon's token (with --tcp).
        #[arg(long = "token-file", requires = "tcp")]
        token_file: Option<PathBuf>,
    },
    /// Draw a trajectory CSV (from `serve --trajectory`) over the station's modules: top and
    /// side view, axes in metres, hatches, start and end, region events with their times.
    Plot {
        /// The trajectory CSV.
        file: PathBuf,
        /// The SVG to write.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
}

#[derive(clap::Args)]
struct ServeArgs {
    /// World model (TOML); default: specs/worlds/iss.toml, the seven US-segment modules.
    #[arg(long)]
    world: Option<PathBuf>,
    /// Region the robot starts in (default: the world's robot region).
    #[arg(long)]
    start: Option<String>,
    /// One JSON object per output line instead of text.
    #[arg(long)]
    json: bool,
    /// Execute in a simulator: `builtin` (Rust dynamics) or `pybullet`; default: the world
    /// model itself.
    #[arg(long, value_parser = ["none", "builtin", "pybullet"], default_value = "none")]
    sim: String,
    /// Python interpreter with pybullet, for `--sim pybullet` (default: $SPECREPAIR_PYTHON or
    /// python3).
    #[arg(long)]
    python: Option<PathBuf>,
    /// Write the flown trajectory (time, position, attitude, velocities, 12 thrusts) here, as
    /// the robot flies; a write error stops the flight with a `failure`.
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Draw the flown trajectory (as `specrepair plot`: top and side view, SVG) here after
    /// every command.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Pace the simulation at this multiple of real time (0 = as fast as possible).
    #[arg(long, default_value_t = 0.0)]
    speed: f64,
    /// Ask in the paper's order (world region order) instead of by the station's geometry
    /// (near, aligned, unblocked modules first).
    #[arg(long = "paper-order")]
    paper_order: bool,
    /// Repair engine: `guided` (route-guided, one verifying synthesis per question) or
    /// `search` (the earlier enumeration of 1-3 fact sets, a baseline).
    #[arg(long, default_value = "guided", value_parser = ["guided", "search"])]
    repair: String,
    /// Keep every acknowledged fact (and `:reset`) in this journal, synced before the
    /// acknowledgement; replayed on start.
    #[arg(long)]
    journal: Option<PathBuf>,
}

#[derive(clap::Args)]
struct DaemonArgs {
    /// The Unix socket to listen on (created mode 0600, removed on exit).
    #[arg(long)]
    socket: PathBuf,
    /// World model (TOML); default: specs/worlds/iss.toml, the seven US-segment modules.
    #[arg(long)]
    world: Option<PathBuf>,
    /// Region the robot starts in (default: the world's robot region).
    #[arg(long)]
    start: Option<String>,
    /// Keep every acknowledged fact (and `:reset`) in this journal, synced before the
    /// acknowledgement; replayed on start.
    #[arg(long)]
    journal: Option<PathBuf>,
    /// Ask in the paper's order (world region order) instead of by the station's geometry
    /// (near, aligned, unblocked modules first).
    #[arg(long = "paper-order")]
    paper_order: bool,
    /// Fly the robot in a simulator, one plant for all sessions: `builtin` (Rust dynamics)
    /// or `pybullet`; default: the world model itself.
    #[arg(long, value_parser = ["none", "builtin", "pybullet"], default_value = "none")]
    sim: String,
    /// Python interpreter with pybullet, for `--sim pybullet` (default: $SPECREPAIR_PYTHON or
    /// python3).
    #[arg(long)]
    python: Option<PathBuf>,
    /// Pace the simulation at this multiple of real time (0 = as fast as possible).
    #[arg(long, default_value_t = 0.0)]
    speed: f64,
    /// Also listen on this loopback TCP address (e.g. 127.0.0.1:7000; port 0: any free port,
    /// printed on start); needs --token-file.
    #[arg(long, requires = "token_file")]
    tcp: Option<String>,
    /// The token a TCP session must send as its first line (this file's first line; the file
    /// must be mode 600).
    #[arg(long = "token-file", requires = "tcp")]
    token_file: Option<PathBuf>,
    /// Serve at most this many sessions at once (fewer if the file-descriptor limit leaves no
    /// room); a connection past it gets an error and is closed.
    #[arg(long = "max-sessions", default_value_t = specrepair::protocol::daemon::MAX_SESSIONS as u64,
          value_parser = clap::value_parser!(u64).range(1..))]
    max_sessions: u64,
}

/// The simulator of `--sim` (`None` for the world model), checking a PyBullet bridge now so
/// that a missing Python or pybullet is reported at start-up.
fn sim_kind(sim: &str, python: Option<PathBuf>) -> Result<Option<specrepair::adapters::SimKind>, String> {
    use specrepair::adapters::{self, SimKind};
    Ok(match sim {
        "builtin" => Some(SimKind::Builtin),
        "pybullet" => {
            let python = python.unwrap_or_else(adapters::python_from_env);
            let cfg = adapters::PyBulletConfig {
                python: python.clone(),
                ..adapters::PyBulletConfig::astrobee().map_err(|e| e.to_string())?
            };
            adapters::PyBulletSim::start(&cfg).map_err(|e| format!("--sim pybullet: {e}"))?;
            Some(SimKind::PyBullet { python })
        }
        _ => None,
    })
}

/// The world file (or the embedded default) with the robot in `start` (any region name).
fn load_world(path: Option<&Path>, start: Option<&str>) -> Result<specrepair::world::World, String> {
    use specrepair::{language, world::World};
    let mut world = match path {
        Some(path) => World::load(path).map_err(|e| e.to_string())?,
        None => World::iss(),
    };
    if let Some(s) = start {
        let id = language::region_id(&specrepair::language::Grammar::builtin(), &world, s)
            .map_err(|e| format!("start region: {e}"))?;
        world.set_robot_region(&id).map_err(|e| format!("start region: {e}"))?;
    } else if world.robot_region().is_none()
        && let Some(first) = world.regions().first().map(|r| r.id.clone())
    {
        world.set_robot_region(&first).map_err(|e| e.to_string())?;
    }
    Ok(world)
}

/// The robot of `serve` and `daemon`: `world`, with the journal (if any) opened, its torn last
/// line reported and cut, and its entries replayed.
fn robot(world: specrepair::world::World, journal: Option<&Path>) -> Result<specrepair::protocol::Robot, String> {
    use specrepair::protocol::{Journal, Robot};
    let opened = match journal {
        None => None,
        Some(p) => {
            let o = Journal::open(p)?;
            if let Some(t) = &o.torn {
                eprintln!(
                    "warning: journal {}: torn last line {} ({} bytes at byte offset {}) cut off",
                    p.display(),
                    t.line,
                    t.len,
                    t.offset
                );
            }
            Some(o)
        }
    };
    Robot::new(world, opened)
}

fn repair_config(paper_order: bool, engine: &str) -> specrepair::repair::Config {
    use specrepair::repair;
    repair::Config {
        physical_prior: !paper_order,
        engine: if engine == "search" {
            repair::Engine::Search
        } else {
            repair::Engine::Guided
        },
        ..repair::Config::default()
    }
}

#[derive(clap::Args)]
struct SynthArgs {
    /// Input specification (.slugsin, or .structuredslugs) and optional output file.
    #[arg(num_args = 1..=2, required = true)]
    files: Vec<PathBuf>,
    /// Read the input as structured slugs whatever its name (not a slugs option).
    #[arg(long, conflicts_with = "slugsin")]
    structured: bool,
    /// Read the input as slugsin whatever its name (not a slugs option).
    #[arg(long)]
    slugsin: bool,
    /// Print an explicit-state strategy (slugs' text format).
    #[arg(long = "explicitStrategy")]
    explicit_strategy: bool,
    /// With --explicitStrategy: print slugs' JSON format.
    #[arg(long = "jsonOutput")]
    json_output: bool,
    /// Print the strategy as Graphviz DOT.
    #[arg(long = "dotOutput")]
    dot_output: bool,
    /// Robotics initial semantics: every admissible initial state must be winning.
    #[arg(long = "sysInitRoboticsSemantics")]
    robotics: bool,
    /// The system must not win by blocking the environment.
    #[arg(long = "cooperativeGR1Strategy")]
    cooperative: bool,
    /// For unrealizable specs, print an environment counterstrategy.
    #[arg(long = "counterStrategy")]
    counter_strategy: bool,
    /// Only decide realizability (the default unless a strategy option or OUTFILE is given).
    #[arg(long = "onlyRealizability")]
    only_realizability: bool,
    /// Node budget for the BDD table.
    #[arg(long = "nodeLimit", default_value_t = 1 << 25)]
    node_limit: usize,
    /// Time budget in seconds.
    #[arg(long = "timeLimit")]
    time_limit: Option<f64>,
    /// Worker threads per BDD operation once a spec needs the full node table (not a slugs
    /// option; less wall time for more CPU time).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: u32,
}

/// Reads the specification at `path` in `format` (default: the one its name says).
fn load_spec(path: &Path, format: Option<spec::Format>) -> Result<spec::Spec, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let text = String::from_utf8(bytes).map_err(|e| format!("{}: not valid UTF-8 ({e})", path.display()))?;
    let format = format.unwrap_or_else(|| spec::Format::from_name(&path.to_string_lossy()));
    spec::parse(format, &text).map_err(|e| format!("{}: {e}", path.display()))
}

/// slugs' verdict line, on stderr.
fn print_result(realizable: bool) {
    let verdict = if realizable { "realizable" } else { "unrealizable" };
    eprintln!("RESULT: Specification is {verdict}.");
}

fn budget_exceeded(exceeded: gr1::Exceeded, seconds: f64) -> String {
    format!("budget exceeded ({exceeded:?}) after {seconds:.3} s")
}

/// Makes `--timeLimit` a hard limit for the command line. The solver checks its deadline
/// between BDD operations, and one operation on a large spec can run for seconds (a 200 s
/// budget ended up to 12 s late), so this thread ends the process shortly after the deadline,
/// with the same message and exit status as the solver's own stop, unless the solver has
/// returned by then.
struct Watchdog(Arc<Mutex<bool>>);

/// How long after the deadline the watchdog waits for the solver's own, orderly stop.
const WATCHDOG_GRACE: Duration = Duration::from_millis(250);

impl Watchdog {
    fn start(limit: Duration) -> Watchdog {
        let done = Arc::new(Mutex::new(false));
        let seen = done.clone();
        let started = Instant::now();
        std::thread::spawn(move || {
            std::thread::sleep(limit + WATCHDOG_GRACE);
            let done = seen.lock().unwrap_or_else(|e| e.into_inner());
            if !*done {
                let msg = budget_exceeded(gr1::Exceeded::Time, started.elapsed().as_secs_f64());
                eprintln!("error: {msg}");
                std::process::exit(1);
            }
        });
        Watchdog(done)
    }

    /// The solver has returned: from here on the command ends by itself (if the watchdog is
    /// ending the process right now, this waits for that).
    fn finish(&self) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
    }
}

fn synth(a: SynthArgs) -> Result<(), String> {
    // The time limit covers reading the file too: the watchdog starts first, and the solver
    // gets what is left.
    let limit = a
        .time_limit
        .map(|s| {
            Duration::try_from_secs_f64(s)
                .map_err(|_| format!("--timeLimit must be a non-negative number of seconds, not {s}"))
        })
        .transpose()?;
    let started = Instant::now();
    let watchdog = limit.map(Watchdog::start);
    let format = if a.structured {
        Some(spec::Format::Structured)
    } else if a.slugsin {
        Some(spec::Format::Slugsin)
    } else {
        None
    };
    let spec = load_spec(&a.files[0], format)?;
    let opts = gr1::Options {
        semantics: if a.robotics {
            Semantics::Robotics
        } else {
            Semantics::Standard
        },
        cooperative: a.cooperative,
        node_limit: a.node_limit,
        time_limit: limit.map(|l| l.saturating_sub(started.elapsed())),
        // One spec per process: a spec that outgrows the 2^20 node table moves on sooner.
        grow_after: gr1::GROW_AFTER_CLI,
        threads: a.threads,
        ..Default::default()
    };
    let outfile = a.files.get(1);
    // LTLMoP's call pattern: a second file and no strategy option means "write the text
    // strategy there" (old slugs behaviour).
    let want_strategy = (a.explicit_strategy || a.dot_output || outfile.is_some()) && !a.only_realizability;
    if !want_strategy && !a.counter_strategy {
        // Verdict only, as plain `slugs FILE` computes: no strategy data, and the fixpoint
        // stops as soon as the initial states are lost.
        let started = Instant::now();
        let r = gr1::realizable(&spec, &opts);
        if let Some(w) = &watchdog {
            w.finish();
        }
        return match r {
            Ok(ok) => {
                print_result(ok);
                Ok(())
            }
            Err(exceeded) => Err(budget_exceeded(exceeded, started.elapsed().as_secs_f64())),
        };
    }
    let outcome = gr1::synthesize(&spec, &opts);
    // The verdict is in; strategy extraction checks the deadline between its (small) steps.
    if let Some(w) = &watchdog {
        w.finish();
    }
    let text = match &outcome {
        Outcome::BudgetExceeded { exceeded, seconds, .. } => {
            return Err(budget_exceeded(*exceeded, *seconds));
        }
        Outcome::Realizable(s) => {
            print_result(true);
            if want_strategy {
                let st = s
                    .strategy()
                    .map_err(|e| format!("budget exceeded ({e:?}) during strategy extraction"))?;
                Some(if a.dot_output {
                    st.to_dot()
                } else if a.json_output {
                    st.to_slugs_json()
                } else {
                    st.to_slugs_text()
                })
            } else {
                None
            }
        }
        Outcome::Unrealizable(s) => {
            print_result(false);
            if a.counter_strategy {
                let cs = s
                    .counterstrategy()
                    .map_err(|e| format!("budget exceeded ({e:?}) during counterstrategy extraction"))?;
                Some(cs.to_slugs_text())
            } else {
                None
            }
        }
    };
    if let Some(text) = text {
        match outfile {
            Some(p) => std::fs::write(p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))?,
            None => print!("{text}"),
        }
    }
    Ok(())
}

fn shim(dir: &Path) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate the specrepair binary: {e}"))?;
    let exe = exe.display().to_string().replace('\'', "'\\''");
    let bin = dir.join("bin");
    let tools = dir.join("tools").join("StructuredSlugsParser");
    for d in [&bin, &tools] {
        std::fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    let slugs = format!(
        "#!/bin/sh\n# Launcher written by `specrepair slugs-shim`: slugs' command line, served by specrepair.\nexec '{exe}' synth \"$@\"\n"
    );
    let compiler = format!(
        "#!/usr/bin/env python3\n# Launcher written by `specrepair slugs-shim`: slugs' structured compiler, served by specrepair.\nimport os, sys\nif __name__ == '__main__':\n    os.execv('{exe}', ['{exe}', 'compile'] + sys.argv[1:])\n"
    );
    let write = |p: PathBuf, text: String| -> Result<(), String> {
        std::fs::write(&p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755))
                .map_err(|e| format!("cannot chmod {}: {e}", p.display()))?;
        }
        Ok(())
    };
    write(bin.join("slugs"), slugs)?;
    write(tools.join("compiler.py"), compiler)?;
    println!(
        "wrote {} and {}",
        bin.join("slugs").display(),
        tools.join("compiler.py").display()
    );
    println!(
        "TuLiP: put {} first on PATH; LTLMoP: link {} to <LTLMoP>/src/etc/slugs/src/slugs",
        bin.display(),
        bin.join("slugs").display()
    );
    Ok(())
}

fn serve(a: ServeArgs) -> Result<(), String> {
    use specrepair::adapters::SimPlantFactory;
    use specrepair::{dialogue::Dialogue, language::Grammar, protocol};
    // Without --world: the default world embedded in the binary (specs/worlds/iss.toml).
    let world = load_world(a.world.as_deref(), a.start.as_deref())?;
    if !(a.speed >= 0.0 && a.speed.is_finite()) {
        return Err(format!("--speed must be a non-negative number, not {}", a.speed));
    }
    let robot = robot(world.clone(), a.journal.as_deref())?;
    let mut d = Dialogue::new(Grammar::builtin(), world, None)?
        .with_repair(repair_config(a.paper_order, &a.repair))
        .with_shared(Box::new(robot.session()));
    let kind = sim_kind(&a.sim, a.python)?;
    if let (Some(path), Some(_)) = (&a.trajectory, &kind) {
        // Check the file now, so an unwritable path is an error before the session starts
        // (each plant rewrites it from the header; a later write error is a `failure`).
        use std::io::Write as _;
        std::fs::File::create(path)
            .and_then(|mut f| {
                f.write_all(specrepair::executor::csv_header().as_bytes())?;
                f.flush()
            })
            .map_err(|e| format!("--trajectory {}: {e}", path.display()))?;
    }
    if let Some(kind) = kind {
        let mut factory = SimPlantFactory::new(kind, a.speed, a.trajectory);
        if let Some(plot) = a.plot {
            factory = factory.with_plot(plot);
        }
        d = d.with_plants(Box::new(factory));
    } else if a.trajectory.is_some() || a.plot.is_some() {
        return Err("--trajectory and --plot need --sim builtin or --sim pybullet".into());
    }
    let format = if a.json {
        protocol::Format::Json
    } else {
        protocol::Format::Text
    };
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| e.to_string())?;
    rt.block_on(protocol::serve(d, tokio::io::stdin(), tokio::io::stdout(), format))
        .map_err(|e| e.to_string())?;
    robot.flush()
}

fn daemon(a: DaemonArgs) -> Result<(), String> {
    use specrepair::adapters::SimPlantFactory;
    use specrepair::{dialogue::Dialogue, language::Grammar, protocol::daemon};
    use std::sync::atomic::AtomicBool;
    let world = load_world(a.world.as_deref(), a.start.as_deref())?;
    if !(a.speed >= 0.0 && a.speed.is_finite()) {
        return Err(format!("--speed must be a non-negative number, not {}", a.speed));
    }
    let mut robot = robot(world.clone(), a.journal.as_deref())?;
    if let Some(kind) = sim_kind(&a.sim, a.python)? {
        robot = robot.with_plants(Box::new(SimPlantFactory::new(kind, a.speed, None)));
    }
    let tcp = match (&a.tcp, &a.token_file) {
        (Some(addr), Some(file)) => Some(daemon::Tcp::bind(addr, file)?),
        _ => None,
    };
    let socket = daemon::Socket::bind(&a.socket)?;
    let grammar = Grammar::builtin();
    let config = repair_config(a.paper_order, "guided");
    // Each connection: its own dialogue (pending question, avoid list), the robot's session
    // and plant, a cancel flag for its syntheses.
    let session = |hung_up: daemon::HungUp| {
        let cancel = Arc::new(AtomicBool::new(false));
        let config = specrepair::repair::Config {
            cancel: Some(Arc::clone(&cancel)),
            ..config.clone()
        };
        let mut d = Dialogue::new(grammar.clone(), world.clone(), None)?.with_repair(config);
        if let Some(p) = robot.plants() {
            d = d.with_plants(Box::new(p));
        }
        let mut s = robot.session().with_stop(d.stop_flag());
        let link = s.link(grammar.clone(), cancel, hung_up);
        Ok((d.with_shared(Box::new(s)), link))
    };
    // Fails now, before serving, if a dialogue cannot be made in this world.
    Dialogue::new(grammar.clone(), world.clone(), None)?;
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| e.to_string())?;
    match &tcp {
        Some(t) => eprintln!(
            "specrepair daemon: listening on {} and on TCP {}",
            socket.path().display(),
            t.local_addr()?
        ),
        None => eprintln!("specrepair daemon: listening on {}", socket.path().display()),
    }
    let served = rt.block_on(daemon::run(
        &socket,
        tcp.as_ref(),
        usize::try_from(a.max_sessions).unwrap_or(usize::MAX),
        session,
    ));
    // Stopped accepting: give running turns a moment, then flush the journal and remove the
    // socket (dropping it).
    rt.shutdown_timeout(Duration::from_millis(500));
    let flushed = robot.flush();
    drop(socket);
    served.map_err(|e| e.to_string())?;
    flushed
}

fn connect(socket: Option<&Path>, tcp: Option<&str>, token_file: Option<&Path>) -> Result<(), String> {
    use specrepair::protocol::daemon::{self, Peer};
    let peer = match (socket, tcp, token_file) {
        (_, Some(addr), Some(file)) => Peer::Tcp(addr, daemon::read_token(file)?),
        (Some(path), _, _) => Peer::Unix(path),
        _ => return Err("connect needs the daemon's socket, or --tcp and --token-file".into()),
    };
    daemon::connect(peer, std::io::stdin().lock(), std::io::stdout())
}

fn plot(file: &Path, output: &Path) -> Result<(), String> {
    use specrepair::sim::{Station, plot_svg};
    let csv = std::fs::read_to_string(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let station = Station::default_iss().map_err(|e| e.to_string())?;
    let svg = plot_svg(&station, &csv).map_err(|e| format!("{}: {e}", file.display()))?;
    std::fs::write(output, svg).map_err(|e| format!("cannot write {}: {e}", output.display()))
}

fn main() -> ExitCode {
    // Diagnostics only on request (`SPECREPAIR_LOG=debug`): `synth`'s stderr must otherwise
    // hold nothing but slugs' `RESULT:` line.
    if let Ok(filter) = tracing_subscriber::EnvFilter::try_from_env("SPECREPAIR_LOG") {
        tracing_subscriber::fmt()
            .with_env_filter(filter)
            .with_writer(std::io::stderr)
            .with_target(false)
            .init();
    }
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Synth(a) => synth(a),
        Command::Compile { file } => {
            load_spec(&file, Some(spec::Format::Structured)).map(|s| print!("{}", spec::slugsin::write(&s)))
        }
        Command::SlugsShim { dir } => shim(&dir),
        Command::Serve(a) => serve(a),
        Command::Daemon(a) => daemon(a),
        Command::Connect {
            socket,
            tcp,
            token_file,
        } => connect(socket.as_deref(), tcp.as_deref(), token_file.as_deref()),
        Command::Plot { file, output } => plot(&file, &output),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Whatever an error quotes (a region name from the command line, text from a file),
            // no control character reaches the terminal.
            eprintln!("error: {}", spec::printable(&e));
            ExitCode::FAILURE
        }
    }
}
