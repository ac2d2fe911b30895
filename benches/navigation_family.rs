//! A seeded family of LTLMoP-style region-navigation GR(1) specifications (issue 17: "never
//! lose to slugs, on navigation specs"), shared by `benches/families.rs` and
//! `tests/navigation_family.rs` through `#[path]`.
//!
//! A spec is a robot in a region graph: `regions` points in the unit square, each joined to its
//! 2–3 nearest neighbours, components joined by their closest pairs (the TRUE adjacency).
//! Inputs `in_<r>` (the sensed region, one-hot) and `door_<k>`, outputs `go_<r>` (the commanded
//! region, one-hot).
//!
//! - `[ENV_INIT]`: the robot is in one of 1–3 start regions.
//! - `[SYS_INIT]`: nothing, any one command, "stay where you start", or any legal command from
//!   the start.
//! - `[ENV_TRANS]`: exactly one region is sensed next; a commanded move from `r` to `t` ends in
//!   `r` (under way) or `t` (per pair: `in_r ∧ go_t → in_r' ∨ in_t'`, or per target as
//!   `spec::robot` writes it: `go_t → ⋁_r (in_r ∧ in_r') ∨ in_t'`); "restricted" variants also
//!   keep the robot on the TRUE graph (`in_r → ⋁_{s ∈ N(r) ∪ {r}} in_s'`).
//! - `[SYS_TRANS]`: exactly one command; from `in_r'` only `go_t'` for `t` a KNOWN successor of
//!   `r` (the known graph drops 0–30% of the true edges, per direction or per edge) or `r`
//!   itself; a known edge guarded by a door may only be *started* while the door is open
//!   (`in_r' ∧ go_t' ∧ ¬go_t → door_k'`: a guard on every step would let the environment close
//!   the door behind every started move, so a guarded edge would be no edge at all).
//! - `[ENV_LIVENESS]`: the commanded move completes (`⋁_t go_t ∧ in_t'`); each door opens
//!   infinitely often ("fair"), or whenever the robot waits in front of it ("excuse":
//!   `door_k ∨ ¬⋁_r (in_r ∧ go_r)` over the door's source regions).
//! - `[SYS_LIVENESS]`: each of 1–3 goal regions is visited infinitely often (`in_g`).
//!
//! "Exactly one" over the next inputs and the next outputs (and the initial one-hot conditions)
//! is written one of three ways: one flat line, pairwise at-most-one lines plus an at-least-one
//! line, or a sequential counter in one memory buffer.
//!
//! The variant's knobs depend on the seed only, so one seed gives the same kind of spec at every
//! size; the geometry, the dropped edges, doors, starts and goals depend on seed and size.

#![allow(dead_code, clippy::needless_range_loop)]

use specrepair::spec::{Expr, Spec};

/// splitmix64: small, fast, and good enough to draw spec variants.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// `k` distinct items of `0..n`, in increasing order.
    pub fn choose(&mut self, n: usize, k: usize) -> Vec<usize> {
        let mut all: Vec<usize> = (0..n).collect();
        for i in 0..k.min(n) {
            let j = i + self.below(n - i);
            all.swap(i, j);
        }
        let mut out = all[..k.min(n)].to_vec();
        out.sort_unstable();
        out
    }
}

/// How an "exactly one" constraint is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OneHot {
    /// One line: `(v1 ∨ … ∨ vn) ∧ (v1 → ¬v2 ∧ … ∧ ¬vn) ∧ …`.
    Flat,
    /// One line `¬(vi ∧ vj)` per pair and one at-least-one line.
    Pairwise,
    /// One memory buffer: `s_i = s_{i-1} ∨ v_i`, `ok_i = ok_{i-1} ∧ ¬(s_{i-1} ∧ v_i)`, value
    /// `s_n ∧ ok_n`.
    Counter,
}

/// What the environment may do with the robot's position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// A commanded move from `r` to `t` ends in `r` or `t`.
    Free,
    /// Also: the next region is adjacent in the true graph.
    Restricted,
}

/// How the environment's move lines are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveLines {
    /// `in_r ∧ go_t → in_r' ∨ in_t'` for every pair `r ≠ t` (n² lines).
    PerPair,
    /// `go_t → ⋁_r (in_r ∧ in_r') ∨ in_t'` for every target (n lines, as `spec::robot`).
    PerTarget,
}

/// The environment goal of a door.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DoorMode {
    /// `door_k`: open infinitely often.
    Fair,
    /// `door_k ∨ ¬⋁_r (in_r ∧ go_r)`: open whenever the robot waits in front of it for ever.
    Excuse,
}

/// The system's initial condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SysInit {
    /// No `[SYS_INIT]` lines.
    Empty,
    /// Exactly one command, any.
    OneHot,
    /// Exactly one command: stay in the start region.
    Fixed,
    /// Exactly one command, a legal one from the start region (a known, unguarded successor or
    /// the start itself).
    Legal,
}

/// The knobs of one variant, drawn from the seed alone.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// How "exactly one" is written.
    pub one_hot: OneHot,
    /// Free or restricted motion.
    pub motion: Motion,
    /// Per pair or per target move lines.
    pub move_lines: MoveLines,
    /// Percentage of true edges (or edge directions) missing from the known graph, 0–30.
    pub drop_percent: u32,
    /// Whether each direction of an edge is dropped independently.
    pub directed: bool,
    /// Number of door-guarded known edges, 0–3 (fewer if the graph has fewer known edges).
    pub doors: usize,
    /// The doors' environment goal.
    pub door_mode: DoorMode,
    /// Number of start regions, 1–3.
    pub starts: usize,
    /// The system's initial condition.
    pub sys_init: SysInit,
    /// Number of goal regions, 1–3.
    pub goals: usize,
}

impl Variant {
    /// The variant of `seed`.
    pub fn draw(seed: u64) -> Variant {
        let mut rng = Rng::new(seed ^ 0x6e61_765f_6b6e_6f62);
        Variant {
            one_hot: [OneHot::Flat, OneHot::Pairwise, OneHot::Counter][rng.below(3)],
            motion: [Motion::Free, Motion::Restricted][rng.below(2)],
            move_lines: [MoveLines::PerPair, MoveLines::PerTarget][rng.below(2)],
            drop_percent: rng.below(31) as u32,
            directed: rng.chance(0.5),
            doors: rng.below(4),
            door_mode: [DoorMode::Fair, DoorMode::Excuse][rng.below(2)],
            starts: 1 + rng.below(3),
            sys_init: [SysInit::Empty, SysInit::OneHot, SysInit::Fixed, SysInit::Legal][rng.below(4)],
            goals: 1 + rng.below(3),
        }
    }
}

/// One member of the family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Params {
    /// Number of regions (at least 2).
    pub regions: usize,
    /// The seed: it draws the variant, and with `regions` the graph.
    pub seed: u64,
}

/// A region graph and what the robot knows of it.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// Region positions in the unit square.
    pub points: Vec<(f64, f64)>,
    /// The true adjacency (symmetric, no self-loops), sorted.
    pub adjacent: Vec<Vec<usize>>,
    /// The robot's known successors (a subset of `adjacent`), sorted.
    pub known: Vec<Vec<usize>>,
    /// Door-guarded known moves `(from, to, door)`.
    pub guarded: Vec<(usize, usize, usize)>,
    /// Number of doors.
    pub doors: usize,
    /// Start regions, sorted.
    pub starts: Vec<usize>,
    /// Goal regions, sorted.
    pub goals: Vec<usize>,
}

fn distance2(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl World {
    /// The world of `p` for variant `v`.
    pub fn draw(p: Params, v: &Variant) -> World {
        let n = p.regions.max(2);
        let mut rng = Rng::new(p.seed.wrapping_mul(0x0100_0000_01b3) ^ (n as u64).wrapping_mul(0x9E37_79B9));
        let points: Vec<(f64, f64)> = (0..n).map(|_| (rng.unit(), rng.unit())).collect();
        let mut edge = vec![vec![false; n]; n];
        let join = |edge: &mut Vec<Vec<bool>>, a: usize, b: usize| {
            edge[a][b] = true;
            edge[b][a] = true;
        };
        for i in 0..n {
            let k = 2 + rng.below(2);
            let mut others: Vec<usize> = (0..n).filter(|&j| j != i).collect();
            others.sort_by(|&a, &b| distance2(points[i], points[a]).total_cmp(&distance2(points[i], points[b])));
            for &j in others.iter().take(k) {
                join(&mut edge, i, j);
            }
        }
        // Join components by their closest pairs until the graph is connected.
        loop {
            let mut parent: Vec<usize> = (0..n).collect();
            for a in 0..n {
                for b in 0..n {
                    if edge[a][b] {
                        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                        parent[ra] = rb;
                    }
                }
            }
            let root0 = find(&mut parent, 0);
            let mut best: Option<(f64, usize, usize)> = None;
            for a in 0..n {
                if find(&mut parent, a) != root0 {
                    continue;
                }
                for b in 0..n {
                    if find(&mut parent, b) != root0 {
                        let d = distance2(points[a], points[b]);
                        if best.is_none_or(|(bd, _, _)| d < bd) {
                            best = Some((d, a, b));
                        }
                    }
                }
            }
            match best {
                Some((_, a, b)) => join(&mut edge, a, b),
                None => break,
            }
        }
        let adjacent: Vec<Vec<usize>> = (0..n).map(|a| (0..n).filter(|&b| edge[a][b]).collect()).collect();
        // The known graph: drop edges (or directions) with probability drop_percent.
        let p_drop = f64::from(v.drop_percent) / 100.0;
        let mut known_edge = edge.clone();
        for a in 0..n {
            for b in a + 1..n {
                if !edge[a][b] {
                    continue;
                }
                if v.directed {
                    known_edge[a][b] = !rng.chance(p_drop);
                    known_edge[b][a] = !rng.chance(p_drop);
                } else {
                    let keep = !rng.chance(p_drop);
                    known_edge[a][b] = keep;
                    known_edge[b][a] = keep;
                }
            }
        }
        let known: Vec<Vec<usize>> = (0..n).map(|a| (0..n).filter(|&b| known_edge[a][b]).collect()).collect();
        // Doors: distinct known edges; in the undirected variants a door guards both
        // directions.
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for a in 0..n {
            for &b in &known[a] {
                let pair = (a.min(b), a.max(b));
                if !pairs.contains(&pair) {
                    pairs.push(pair);
                }
            }
        }
        let mut guarded = Vec::new();
        let chosen = rng.choose(pairs.len(), v.doors);
        for (k, &i) in chosen.iter().enumerate() {
            let (a, b) = pairs[i];
            let (fwd, bwd) = (known_edge[a][b], known_edge[b][a]);
            if v.directed && fwd && bwd {
                // One direction only.
                if rng.chance(0.5) {
                    guarded.push((a, b, k));
                } else {
                    guarded.push((b, a, k));
                }
            } else {
                if fwd {
                    guarded.push((a, b, k));
                }
                if bwd {
                    guarded.push((b, a, k));
                }
            }
        }
        let starts = rng.choose(n, v.starts);
        let goals = rng.choose(n, v.goals);
        World {
            points,
            adjacent,
            known,
            guarded,
            doors: chosen.len(),
            starts,
            goals,
        }
    }
}

fn lit(name: &str, next: bool) -> Expr {
    if next { Expr::next(name) } else { Expr::var(name) }
}

/// "Exactly one of `names`" (primed when `next`), as `how` writes it: the lines to conjoin.
pub fn exactly_one(names: &[String], next: bool, how: OneHot) -> Vec<Expr> {
    let v = |i: usize| lit(&names[i], next);
    let n = names.len();
    match how {
        OneHot::Flat => {
            let at_most = (0..n).map(|i| v(i).implies(Expr::all((i + 1..n).map(|j| v(j).not()))));
            // The last implication is `vn -> 1`: left out.
            let at_most: Vec<Expr> = at_most.take(n.saturating_sub(1)).collect();
            vec![Expr::any((0..n).map(v)).and(Expr::all(at_most))]
        }
        OneHot::Pairwise => {
            let mut lines = vec![Expr::any((0..n).map(v))];
            for i in 0..n {
                for j in i + 1..n {
                    lines.push(v(i).and(v(j)).not());
                }
            }
            lines
        }
        OneHot::Counter => {
            if n == 0 {
                return vec![Expr::False];
            }
            // Element 2i: s_i (some of v_0..v_i); element 2i+1: ok_i (at most one of them).
            let mut items = vec![v(0), Expr::True];
            for i in 1..n {
                let s_prev = Expr::Recall(2 * (i - 1));
                items.push(s_prev.clone().or(v(i)));
                items.push(Expr::Recall(2 * i - 1).and(s_prev.and(v(i)).not()));
            }
            items.push(Expr::Recall(2 * (n - 1)).and(Expr::Recall(2 * n - 1)));
            vec![Expr::Memory(items)]
        }
    }
}

impl Params {
    /// The variant this seed draws.
    pub fn variant(&self) -> Variant {
        Variant::draw(self.seed)
    }

    /// The spec's name, e.g. `nav_n32_s7_pairwise_restricted_pairmoves_drop12dir_doors2fair_starts1_initlegal_goals2`.
    pub fn name(&self, v: &Variant, w: &World) -> String {
        let doors = match (w.doors, v.door_mode) {
            (0, _) => "doors0".to_string(),
            (k, DoorMode::Fair) => format!("doors{k}fair"),
            (k, DoorMode::Excuse) => format!("doors{k}excuse"),
        };
        format!(
            "nav_n{}_s{}_{}_{}_{}_drop{}{}_{doors}_starts{}_init{}_goals{}",
            w.adjacent.len(),
            self.seed,
            match v.one_hot {
                OneHot::Flat => "flat",
                OneHot::Pairwise => "pairwise",
                OneHot::Counter => "counter",
            },
            match v.motion {
                Motion::Free => "free",
                Motion::Restricted => "restricted",
            },
            match v.move_lines {
                MoveLines::PerPair => "pairmoves",
                MoveLines::PerTarget => "targetmoves",
            },
            v.drop_percent,
            if v.directed { "dir" } else { "undir" },
            w.starts.len(),
            match v.sys_init {
                SysInit::Empty => "empty",
                SysInit::OneHot => "onehot",
                SysInit::Fixed => "fixed",
                SysInit::Legal => "legal",
            },
            w.goals.len(),
        )
    }

    /// The world, the name and the spec.
    pub fn build(&self) -> (World, String, Spec) {
        self.build_variant(&self.variant())
    }

    /// [`Params::build`] with the seed's variant replaced by `v` (e.g. fewer doors, to stay
    /// within the brute-force solver's reach).
    pub fn build_variant(&self, v: &Variant) -> (World, String, Spec) {
        let v = v.clone();
        let w = World::draw(*self, &v);
        let name = self.name(&v, &w);
        let spec = spec_of(&v, &w);
        (w, name, spec)
    }
}

/// The specification of world `w` in variant `v`.
pub fn spec_of(v: &Variant, w: &World) -> Spec {
    let n = w.adjacent.len();
    let ins: Vec<String> = (0..n).map(|r| format!("in_{r}")).collect();
    let gos: Vec<String> = (0..n).map(|r| format!("go_{r}")).collect();
    let doors: Vec<String> = (0..w.doors).map(|k| format!("door_{k}")).collect();
    let in_ = |r: usize, next: bool| lit(&ins[r], next);
    let go = |r: usize, next: bool| lit(&gos[r], next);
    let mut spec = Spec {
        inputs: ins.iter().chain(&doors).cloned().collect(),
        outputs: gos.clone(),
        ..Spec::default()
    };

    // ENV_INIT: one-hot over the start regions.
    let starts: Vec<String> = w.starts.iter().map(|&s| ins[s].clone()).collect();
    spec.env_init
        .extend((0..n).filter(|r| !w.starts.contains(r)).map(|r| in_(r, false).not()));
    spec.env_init.extend(exactly_one(&starts, false, v.one_hot));

    // SYS_INIT.
    let legal_from = |r: usize| -> Vec<usize> {
        let mut t: Vec<usize> = w.known[r]
            .iter()
            .copied()
            .filter(|&t| !w.guarded.iter().any(|&(a, b, _)| (a, b) == (r, t)))
            .collect();
        t.push(r);
        t.sort_unstable();
        t
    };
    match v.sys_init {
        SysInit::Empty => {}
        SysInit::OneHot => spec.sys_init.extend(exactly_one(&gos, false, v.one_hot)),
        SysInit::Fixed => {
            spec.sys_init.extend(exactly_one(&gos, false, v.one_hot));
            for &s in &w.starts {
                spec.sys_init.push(in_(s, false).implies(go(s, false)));
            }
        }
        SysInit::Legal => {
            spec.sys_init.extend(exactly_one(&gos, false, v.one_hot));
            for &s in &w.starts {
                spec.sys_init
                    .push(in_(s, false).implies(Expr::any(legal_from(s).into_iter().map(|t| go(t, false)))));
            }
        }
    }

    // ENV_TRANS: one region sensed; moves end where they started or at their target.
    spec.env_trans.extend(exactly_one(&ins, true, v.one_hot));
    match v.move_lines {
        MoveLines::PerPair => {
            for r in 0..n {
                for t in (0..n).filter(|&t| t != r) {
                    spec.env_trans
                        .push(in_(r, false).and(go(t, false)).implies(in_(r, true).or(in_(t, true))));
                }
            }
        }
        MoveLines::PerTarget => {
            let stays = Expr::any((0..n).map(|r| in_(r, false).and(in_(r, true))));
            for t in 0..n {
                spec.env_trans
                    .push(go(t, false).implies(stays.clone().or(in_(t, true))));
            }
        }
    }
    if v.motion == Motion::Restricted {
        for r in 0..n {
            let next = w.adjacent[r].iter().copied().chain([r]).map(|s| in_(s, true));
            spec.env_trans.push(in_(r, false).implies(Expr::any(next)));
        }
    }

    // SYS_TRANS: one command; only known moves; a guarded move starts while its door is open.
    spec.sys_trans.extend(exactly_one(&gos, true, v.one_hot));
    for r in 0..n {
        let mut allowed = w.known[r].clone();
        allowed.push(r);
        allowed.sort_unstable();
        spec.sys_trans
            .push(in_(r, true).implies(Expr::any(allowed.into_iter().map(|t| go(t, true)))));
    }
    for &(r, t, k) in &w.guarded {
        let starts_move = Expr::all([in_(r, true), go(t, true), go(t, false).not()]);
        spec.sys_trans.push(starts_move.implies(Expr::next(doors[k].clone())));
    }

    // ENV_LIVENESS: the commanded move completes; doors open.
    spec.env_liveness
        .push(Expr::any((0..n).map(|t| go(t, false).and(in_(t, true)))));
    for (k, door) in doors.iter().enumerate() {
        match v.door_mode {
            DoorMode::Fair => spec.env_liveness.push(Expr::var(door.clone())),
            DoorMode::Excuse => {
                let mut sources: Vec<usize> = w.guarded.iter().filter(|g| g.2 == k).map(|g| g.0).collect();
                sources.dedup();
                let waits = Expr::any(sources.into_iter().map(|r| in_(r, false).and(go(r, false))));
                spec.env_liveness.push(Expr::var(door.clone()).or(waits.not()));
            }
        }
    }

    // SYS_LIVENESS: visit every goal infinitely often.
    spec.sys_liveness.extend(w.goals.iter().map(|&g| in_(g, false)));
    spec
}

/// The spec of `seed` with `regions` regions, and its name.
pub fn generate(seed: u64, regions: usize) -> (String, Spec) {
    let (_, name, spec) = Params { regions, seed }.build();
    (name, spec)
}

/// Every seed in `seeds` at every size in `sizes` (sizes outer, seeds inner).
pub fn family(seeds: std::ops::Range<u64>, sizes: &[usize]) -> Vec<(String, Spec)> {
    sizes
        .iter()
        .flat_map(|&n| seeds.clone().map(move |s| generate(s, n)))
        .collect()
}
