//! Benchmark: our solver side by side with the reference slugs, family by family, in one run
//! (issue 17: "never lose to slugs, on navigation specs above all").
//!
//! Run with `cargo bench --bench families`. The families:
//! - `corpus`: every `.slugsin` file of the vendored slugs corpus (`tests/data/slugs`) that
//!   slugs decided within `FAM_CORPUS_SLUGS_MAX` seconds in `expected.tsv` (default 60), both
//!   semantics, grouped as `corpus/cinderella`, `corpus/factory`, `corpus/moving_obstacle` and
//!   `corpus/examples`; solved as `specrepair synth` solves them;
//! - `navigation`: the seeded LTLMoP-style family of `benches/navigation_family.rs`, both
//!   semantics, one group per size (`navigation-32`…); solved as `specrepair synth` does;
//! - `robot`: the dialogue's own robot specs (`spec::robot::generate`): a chain and a grid of
//!   modules with every link known (the far end is reachable, realizable) and with the links
//!   across the middle unknown (unrealizable: the first synthesis of a repair), and the
//!   16-module station with its true hatches known, from the dock to every module; robotics
//!   semantics, solved as the dialogue solves them (`repair::solver_options`), and the strategy
//!   extracted when realizable (slugs computes its strategy too).
//!
//! Environment:
//! - `FAMILIES`: which families, comma-separated (default `corpus,navigation,robot`);
//! - `FAM_FILTER`: keep only rows whose name contains one of these comma-separated substrings;
//! - `NAV_SIZES`: region counts (default `16,32,64,128`); `NAV_SEEDS`: `a..b` or a list
//!   (default `0..4`);
//! - `ROBOT_SIZES`: module counts of the chain and the grid (default `16,32,64,128`);
//! - `FAM_LIMIT_S`: the budget per solve, ours and slugs' (default 60 s);
//! - `FAM_GROW_AFTER`: [`gr1::Options::grow_after`] (work) for the rows solved as `synth`
//!   solves them (default: the command line's, `GROW_AFTER_CLI`);
//! - `FAM_WRITE`: a directory to keep each generated spec in, as `<name>.slugsin` (to run it
//!   on its own, e.g. `specrepair synth`);
//! - `SLUGS`: a slugs binary to compare with (reference slugs a188d83, built from
//!   github.com/VerifiableRobotics/slugs; nothing in the repository needs it); without it
//!   only our side runs.
//!
//! Each row: family, spec, semantics, our verdict and wall seconds, slugs' verdict, wall
//! seconds and peak memory (`/usr/bin/time -f %M`), and the ratio ours/slugs (above 1: we are
//! slower). Then per family: verdict mismatches (must be 0), our budget errors, rows slugs
//! decided and we did not, and the geometric mean and worst of the ratio over the rows where
//! slugs took over 0.3 s; and a last summary of every family.

#[path = "navigation_family.rs"]
mod navigation_family;

use specrepair::gr1::{self, Semantics};
use specrepair::repair;
use specrepair::spec::robot::{self, Goal};
use specrepair::spec::{self, Spec, slugsin};
use specrepair::world::{Atom, Fact, World, topology};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Rows below this slugs time are too short for a meaningful ratio.
const RATIO_MIN_SLUGS_S: f64 = 0.3;

fn env_or(name: &str, default: &str) -> String {
    std::env::var(name)
        .ok()
        .filter(|s| !s.trim().is_empty())
        .unwrap_or_else(|| default.to_string())
}

fn parse_sizes(s: &str) -> Vec<usize> {
    s.split(',').filter_map(|x| x.trim().parse().ok()).collect()
}

fn parse_seeds(s: &str) -> Vec<u64> {
    match s.split_once("..") {
        Some((a, b)) => {
            let a: u64 = a.trim().parse().unwrap_or(0);
            let b: u64 = b.trim().parse().unwrap_or(a);
            (a..b).collect()
        }
        None => s.split(',').filter_map(|x| x.trim().parse().ok()).collect(),
    }
}

fn verdict_text(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "realizable",
        Some(false) => "unrealizable",
        None => "budget",
    }
}

/// How our side solves a row.
#[derive(Clone, Copy, PartialEq)]
enum Solver {
    /// As `specrepair synth` does: realizability.
    Cli,
    /// As the dialogue does: `repair::solver_options`, then the strategy when realizable.
    Dialogue,
}

/// One spec to run on both sides.
struct Case {
    family: String,
    name: String,
    spec: Spec,
    /// The spec's slugsin file when it already exists (the corpus); else it is written.
    file: Option<PathBuf>,
    semantics: Vec<Semantics>,
    solver: Solver,
}

fn corpus(filter: &dyn Fn(&str) -> bool) -> Vec<Case> {
    let root = Path::new(ROOT).join("tests/data/slugs");
    let max: f64 = env_or("FAM_CORPUS_SLUGS_MAX", "60").parse().unwrap_or(60.0);
    let tsv = std::fs::read_to_string(root.join("expected.tsv")).expect("expected.tsv");
    // file -> the semantics slugs decided within `max`.
    let mut rows: BTreeMap<String, Vec<Semantics>> = BTreeMap::new();
    for line in tsv.lines().skip(1) {
        let c: Vec<&str> = line.split('\t').collect();
        let Some(t) = c.get(3).and_then(|x| x.parse::<f64>().ok()) else {
            continue;
        };
        if !c[0].ends_with(".slugsin") || t > max || !filter(c[0]) {
            continue;
        }
        let sem = if c[1] == "robotics" {
            Semantics::Robotics
        } else {
            Semantics::Standard
        };
        rows.entry(c[0].to_string()).or_default().push(sem);
    }
    rows.into_iter()
        .filter_map(|(file, semantics)| {
            let path = root.join(&file);
            let text = std::fs::read_to_string(&path).ok()?;
            let spec = match spec::parse_named(&file, &text) {
                Ok(s) => s,
                Err(e) => {
                    println!("# {file}: {e}");
                    return None;
                }
            };
            let base = file.rsplit('/').next().unwrap_or(&file);
            let group = ["cinderella", "factory", "moving_obstacle"]
                .into_iter()
                .find(|g| base.starts_with(g))
                .unwrap_or("examples");
            Some(Case {
                family: format!("corpus/{group}"),
                name: file.trim_end_matches(".slugsin").to_string(),
                spec,
                file: Some(path),
                semantics,
                solver: Solver::Cli,
            })
        })
        .collect()
}

fn navigation(filter: &dyn Fn(&str) -> bool) -> Vec<Case> {
    let sizes = parse_sizes(&env_or("NAV_SIZES", "16,32,64,128"));
    let seeds = parse_seeds(&env_or("NAV_SEEDS", "0..4"));
    let mut out = Vec::new();
    for &n in &sizes {
        for &seed in &seeds {
            let (name, spec) = navigation_family::generate(seed, n);
            if filter(&name) {
                out.push(Case {
                    family: format!("navigation-{n}"),
                    name,
                    spec,
                    file: None,
                    semantics: vec![Semantics::Standard, Semantics::Robotics],
                    solver: Solver::Cli,
                });
            }
        }
    }
    out
}

/// A grid world of `cols` × `rows` modules, all links known or the links across its middle
/// column (between columns `cols/2 - 1` and `cols/2`) unknown.
fn grid_world(cols: usize, rows: usize, middle_unknown: bool) -> World {
    let cut = cols / 2;
    let text = topology::grid_toml(cols, rows, |i, j| !(middle_unknown && j == i + 1 && j % cols == cut));
    World::from_toml(&text).expect("grid world")
}

fn robot_case(family: &str, name: String, world: &World, start: &str, goal: &str) -> Case {
    Case {
        family: family.to_string(),
        name,
        spec: robot::generate(world, start, &Goal::Reach(vec![goal.to_string()]), &[], &[]),
        file: None,
        semantics: vec![Semantics::Robotics],
        solver: Solver::Dialogue,
    }
}

fn robots(filter: &dyn Fn(&str) -> bool) -> Vec<Case> {
    let sizes = parse_sizes(&env_or("ROBOT_SIZES", "16,32,64,128"));
    let mut out = Vec::new();
    for &n in &sizes {
        // A chain (one row) and a grid of about n modules (rows of 8, or 4 below 32).
        let width = if n >= 32 { n / 8 } else { n / 4 };
        for (kind, cols, rows) in [("chain", n, 1), ("grid", width.max(2), n / width.max(2))] {
            for middle_unknown in [false, true] {
                let w = grid_world(cols, rows, middle_unknown);
                let far = format!("m{}", cols * rows - 1);
                let name = format!("{kind}_{cols}x{rows}{}", if middle_unknown { "_cut" } else { "" });
                if filter(&name) {
                    out.push(robot_case(&format!("robot/{kind}-{n}"), name, &w, "m0", &far));
                }
            }
        }
    }
    // The 16-module station with its true hatches known: the dialogue's specs after a repair.
    let dir = Path::new(ROOT).join("specs");
    let mut w = World::load(dir.join("worlds/iss-full.toml")).expect("iss-full");
    for (a, b) in topology::hatches(dir.join("stations/topology.toml"), "iss-full").expect("hatches") {
        w.add_fact(&Fact {
            atom: Atom::connected(a.as_str(), b.as_str()),
            holds: true,
        })
        .expect("fact");
    }
    let start = w.robot_region().unwrap_or("kibo").to_string();
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    for goal in ids.iter().filter(|g| **g != start) {
        let name = format!("station_{start}_to_{goal}");
        if filter(&name) {
            out.push(robot_case("robot/station", name, &w, &start, goal));
        }
    }
    out
}

/// One run of slugs.
struct SlugsRun {
    /// `None`: killed at the limit, or no RESULT line.
    verdict: Option<bool>,
    /// "timeout", "error: …" or empty.
    note: String,
    seconds: f64,
    peak_kb: Option<u64>,
}

/// Runs `slugs [--sysInitRoboticsSemantics] file` under `/usr/bin/time`, in its own process
/// group, killed (the group) after `limit`.
fn run_slugs(slugs: &str, file: &Path, dir: &Path, robotics: bool, limit: Duration) -> SlugsRun {
    use std::os::unix::process::CommandExt;
    let mem = dir.join("slugs.mem");
    let err = dir.join("slugs.err");
    let stderr = match std::fs::File::create(&err) {
        Ok(f) => f,
        Err(e) => return failed(format!("error: {e}")),
    };
    let mut cmd = Command::new("/usr/bin/time");
    cmd.arg("-f").arg("%M").arg("-o").arg(&mem).arg(slugs);
    if robotics {
        cmd.arg("--sysInitRoboticsSemantics");
    }
    cmd.arg(file)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .process_group(0);
    let t0 = Instant::now();
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => return failed(format!("error: {e}")),
    };
    let mut timed_out = false;
    loop {
        match child.try_wait() {
            Ok(Some(_)) => break,
            Ok(None) if t0.elapsed() >= limit => {
                // The group: /usr/bin/time and slugs under it.
                let _ = Command::new("kill")
                    .args(["-KILL", "--", &format!("-{}", child.id())])
                    .status();
                let _ = child.wait();
                timed_out = true;
                break;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return failed(format!("error: {e}")),
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    let text = std::fs::read_to_string(&err).unwrap_or_default();
    let peak_kb = std::fs::read_to_string(&mem)
        .ok()
        .and_then(|m| m.lines().rev().find_map(|l| l.trim().parse().ok()));
    let _ = std::fs::remove_file(&err);
    let _ = std::fs::remove_file(&mem);
    let verdict = if text.contains("RESULT: Specification is unrealizable.") {
        Some(false)
    } else if text.contains("RESULT: Specification is realizable.") {
        Some(true)
    } else {
        None
    };
    let note = match (verdict, timed_out) {
        (Some(_), _) => String::new(),
        (None, true) => "timeout".to_string(),
        (None, false) => {
            let last = text
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("no RESULT line");
            format!("error: {}", last.trim())
        }
    };
    SlugsRun {
        verdict,
        note,
        seconds,
        peak_kb,
    }
}

fn failed(note: String) -> SlugsRun {
    SlugsRun {
        verdict: None,
        note,
        seconds: 0.0,
        peak_kb: None,
    }
}

/// What one size's rows add up to.
#[derive(Default)]
struct Summary {
    rows: usize,
    realizable: usize,
    unrealizable: usize,
    mismatches: Vec<String>,
    budget: Vec<String>,
    slugs_only: usize,
    ours_only: usize,
    slugs_errors: usize,
    /// (ratio, row) over rows with slugs above `RATIO_MIN_SLUGS_S`, both decided.
    ratios: Vec<(f64, String)>,
    ours_s: f64,
    slugs_s: f64,
}

impl Summary {
    fn print(&self, family: &str, with_slugs: bool) {
        let mut line = format!(
            "# {family}: {} rows ({} realizable, {} unrealizable), our budget errors {}, our total {:.2} s",
            self.rows,
            self.realizable,
            self.unrealizable,
            self.budget.len(),
            self.ours_s,
        );
        if with_slugs {
            let geomean = if self.ratios.is_empty() {
                "-".to_string()
            } else {
                let l: f64 = self.ratios.iter().map(|(r, _)| r.ln()).sum::<f64>() / self.ratios.len() as f64;
                format!("{:.3}", l.exp())
            };
            let worst = self
                .ratios
                .iter()
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .map_or("-".to_string(), |(r, row)| format!("{r:.3} ({row})"));
            line += &format!(
                "; slugs total {:.2} s; mismatches {}; slugs decided, we did not {}; we decided, slugs did not {}; \
                 slugs errors {}; ratio ours/slugs over {} rows with slugs > {RATIO_MIN_SLUGS_S} s: geomean {geomean}, worst {worst}",
                self.slugs_s,
                self.mismatches.len(),
                self.slugs_only,
                self.ours_only,
                self.slugs_errors,
                self.ratios.len(),
            );
        }
        println!("{line}");
        for m in &self.mismatches {
            println!("#   MISMATCH {m}");
        }
        for b in &self.budget {
            println!("#   budget {b}");
        }
    }
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("--list") {
        return;
    }
    let families = env_or("FAMILIES", "corpus,navigation,robot");
    let filter_text = env_or("FAM_FILTER", "");
    let filters: Vec<&str> = filter_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let filter = |name: &str| filters.is_empty() || filters.iter().any(|f| name.contains(f));
    let limit_s: f64 = env_or("FAM_LIMIT_S", "60").parse().unwrap_or(60.0);
    let run = Run {
        slugs: std::env::var("SLUGS").ok().filter(|s| !s.is_empty()),
        limit: Duration::from_secs_f64(limit_s),
        dir: std::env::temp_dir().join(format!("families_bench_{}", std::process::id())),
        keep: std::env::var("FAM_WRITE").ok().map(PathBuf::from),
        grow_after: std::env::var("FAM_GROW_AFTER")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(gr1::GROW_AFTER_CLI),
    };
    std::fs::create_dir_all(&run.dir).expect("temp dir");
    println!("family\tspec\tsemantics\tours\tours_s\tslugs\tslugs_s\tslugs_kb\tratio");
    let mut summaries: Vec<(String, Summary)> = Vec::new();
    for family in families.split(',').map(str::trim) {
        let cases = match family {
            "corpus" => corpus(&filter),
            "navigation" => navigation(&filter),
            "robot" => robots(&filter),
            other => {
                println!("# unknown family {other:?} (corpus, navigation, robot)");
                continue;
            }
        };
        // Each generator gives its families' cases one family after the other.
        for group in cases.chunk_by(|a, b| a.family == b.family) {
            let mut sum = Summary::default();
            for case in group {
                run.case(case, &mut sum);
            }
            sum.print(&group[0].family, run.slugs.is_some());
            summaries.push((group[0].family.clone(), sum));
        }
    }
    println!("# summary (limit {limit_s} s per solve)");
    for (family, s) in &summaries {
        s.print(family, run.slugs.is_some());
    }
    let _ = std::fs::remove_dir_all(&run.dir);
}

/// How the rows run: the slugs to compare with, the budget per solve, where generated specs
/// go (a temp dir, or `FAM_WRITE` to keep them), our table-growth work budget.
struct Run {
    slugs: Option<String>,
    limit: Duration,
    dir: PathBuf,
    keep: Option<PathBuf>,
    grow_after: u64,
}

impl Run {
    /// The slugsin file of `case` for slugs and `FAM_WRITE`: the corpus file itself, or the
    /// generated spec written once (`None` when nothing reads it).
    fn file(&self, case: &Case) -> Option<PathBuf> {
        if let Some(f) = &case.file {
            return Some(f.clone());
        }
        let dir = self.keep.as_ref().or(self.slugs.as_ref().map(|_| &self.dir))?;
        let path = dir.join(format!("{}.slugsin", case.name.replace('/', "_")));
        match std::fs::create_dir_all(dir).and_then(|()| std::fs::write(&path, slugsin::write(&case.spec))) {
            Ok(()) => Some(path),
            Err(e) => {
                println!("# {}: {e}", path.display());
                None
            }
        }
    }

    /// Runs one case in each of its semantics on both sides, prints its rows and adds them to
    /// its family's summary.
    fn case(&self, case: &Case, sum: &mut Summary) {
        let file = self.file(case);
        for &sem in &case.semantics {
            let sem_name = match sem {
                Semantics::Standard => "standard",
                Semantics::Robotics => "robotics",
            };
            let row = format!("{} {sem_name}", case.name);
            let (ours, ours_s) = self.solve(case, sem);
            let ours_text = match &ours {
                Ok(v) => verdict_text(Some(*v)).to_string(),
                Err(gr1::Exceeded::Nodes) => "budget:nodes".to_string(),
                Err(gr1::Exceeded::Time) => "budget:time".to_string(),
            };
            let ours = ours.ok();
            sum.rows += 1;
            sum.ours_s += ours_s;
            match ours {
                Some(true) => sum.realizable += 1,
                Some(false) => sum.unrealizable += 1,
                None => sum.budget.push(format!("{row}: {ours_text} after {ours_s:.1} s")),
            }
            let (mut sv, mut ss, mut skb, mut ratio) = (String::new(), String::new(), String::new(), String::new());
            if let (Some(slugs), Some(file)) = (&self.slugs, &file) {
                let run = run_slugs(slugs, file, &self.dir, sem == Semantics::Robotics, self.limit);
                sum.slugs_s += run.seconds;
                sv = match run.verdict {
                    Some(v) => verdict_text(Some(v)).to_string(),
                    None => run.note.clone(),
                };
                if run.note.starts_with("error") {
                    sum.slugs_errors += 1;
                }
                ss = format!("{:.3}", run.seconds);
                skb = run.peak_kb.map(|k| k.to_string()).unwrap_or_default();
                match (ours, run.verdict) {
                    (Some(a), Some(b)) => {
                        let r = ours_s / run.seconds.max(1e-3);
                        ratio = format!("{r:.3}");
                        if a != b {
                            sum.mismatches.push(format!("{row}: ours {a}, slugs {b}"));
                            ratio += "\tMISMATCH";
                        }
                        if run.seconds > RATIO_MIN_SLUGS_S {
                            sum.ratios.push((r, row.clone()));
                        }
                    }
                    (None, Some(_)) => sum.slugs_only += 1,
                    (Some(_), None) => sum.ours_only += 1,
                    (None, None) => {}
                }
            }
            println!(
                "{}\t{}\t{sem_name}\t{ours_text}\t{ours_s:.3}\t{sv}\t{ss}\t{skb}\t{ratio}",
                case.family, case.name
            );
        }
        if let (None, None, Some(file)) = (&case.file, &self.keep, &file) {
            let _ = std::fs::remove_file(file);
        }
    }

    /// Our side of one row: the verdict and the wall seconds.
    fn solve(&self, case: &Case, sem: Semantics) -> (Result<bool, gr1::Exceeded>, f64) {
        let limit = self.limit;
        let t0 = Instant::now();
        let out = match case.solver {
            Solver::Cli => {
                let opts = gr1::Options {
                    semantics: sem,
                    time_limit: Some(limit),
                    grow_after: self.grow_after,
                    ..Default::default()
                };
                gr1::realizable(&case.spec, &opts)
            }
            Solver::Dialogue => {
                let opts = gr1::Options {
                    semantics: sem,
                    time_limit: Some(limit),
                    ..repair::solver_options()
                };
                match gr1::synthesize(&case.spec, &opts) {
                    gr1::Outcome::Realizable(solved) => solved.strategy().map(|_| true),
                    gr1::Outcome::Unrealizable(_) => Ok(false),
                    gr1::Outcome::BudgetExceeded { exceeded, .. } => Err(exceeded),
                }
            }
        };
        (out, t0.elapsed().as_secs_f64())
    }
}
