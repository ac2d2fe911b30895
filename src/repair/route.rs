//! The relaxation that guides repair: the robot's goal as a route problem on the region graph.
//!
//! The robot specifications of `spec::robot` let the robot move only along permitted moves
//! (self-loops and known-true connections), and the environment only delays moves, never
//! diverts them. So whether a goal can be achieved in a world is a graph question: a route
//! from the start through the stops (in order for a visit, all of them for a patrol) that
//! enters no avoided region. Unknown facts are edges (or target entries) with a price, the
//! prior cost of assuming them; the cheapest route is the cheapest repair candidate, which
//! [`super::diagnose`] then verifies by one synthesis.
//!
//! Prices are compared as `(prior cost, number of facts, sum of queue positions)`: with no
//! prior this is fewest facts first, then the earliest in the paper's candidate queue.
//!
//! A search checks its graph's cancel flag ([`Graph::with_cancel`]) every [`CHECK_EVERY`]
//! states and then gives up with [`Exceeded::Time`], as a synthesis does.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::gr1::Exceeded;

/// States a search settles between two checks of the cancel flag.
pub const CHECK_EVERY: usize = 4096;

/// The price of a set of facts (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Price {
    /// Sum of the facts' prior costs.
    pub cost: f64,
    /// Number of facts.
    pub facts: usize,
    /// Sum of the facts' queue positions (tie-break: the paper's order).
    pub queue: usize,
}

impl Price {
    fn add(self, o: Price) -> Price {
        Price {
            cost: self.cost + o.cost,
            facts: self.facts + o.facts,
            queue: self.queue + o.queue,
        }
    }

    fn cmp(&self, o: &Price) -> Ordering {
        self.cost
            .total_cmp(&o.cost)
            .then(self.facts.cmp(&o.facts))
            .then(self.queue.cmp(&o.queue))
    }
}

/// The region graph of one world, with candidate facts as priced edges and target entries.
#[derive(Clone, Debug)]
pub struct Graph {
    /// `adj[r]`: `(neighbour, candidate fact)`; `None` for a known connection.
    adj: Vec<Vec<(usize, Option<usize>)>>,
    /// Whether the robot may enter the region (false: the person said to avoid it).
    enterable: Vec<bool>,
    /// Price of each candidate fact on its own.
    price: Vec<Price>,
    /// Set from another thread: searches stop with [`Exceeded::Time`].
    cancel: Option<Arc<AtomicBool>>,
}

/// One stop of a route: any of these regions, each entered as a target either for free
/// (`None`) or by assuming a candidate fact (an object's unknown location).
pub type Stop = Vec<(usize, Option<usize>)>;

/// What the route must do.
#[derive(Clone, Debug)]
pub enum Shape {
    /// Visit the stops in this order (a single stop: reach it).
    Ordered(Vec<Stop>),
    /// Visit every stop, in any order, and be able to come back (a patrol): the start and
    /// one region of each stop connected.
    All(Vec<Stop>),
}

impl Graph {
    /// A graph over `n` regions; `costs[k]` is the prior cost of candidate fact `k` (its queue
    /// position is `k`).
    pub fn new(n: usize, costs: &[f64]) -> Graph {
        Graph {
            adj: vec![Vec::new(); n],
            enterable: vec![true; n],
            price: costs
                .iter()
                .enumerate()
                .map(|(k, &cost)| Price {
                    cost,
                    facts: 1,
                    queue: k,
                })
                .collect(),
            cancel: None,
        }
    }

    /// The same graph, whose searches stop with [`Exceeded::Time`] once `cancel` is set.
    pub fn with_cancel(mut self, cancel: Option<Arc<AtomicBool>>) -> Graph {
        self.cancel = cancel;
        self
    }

    fn check(&self) -> Result<(), Exceeded> {
        match &self.cancel {
            Some(c) if c.load(std::sync::atomic::Ordering::Relaxed) => Err(Exceeded::Time),
            _ => Ok(()),
        }
    }

    /// Adds an undirected edge, known (`None`) or a candidate fact.
    pub fn edge(&mut self, a: usize, b: usize, fact: Option<usize>) {
        self.adj[a].push((b, fact));
        self.adj[b].push((a, fact));
    }

    /// Forbids entering region `r`.
    pub fn forbid(&mut self, r: usize) {
        self.enterable[r] = false;
    }

    fn fact_price(&self, f: Option<usize>) -> Price {
        f.map_or_else(Price::default, |k| self.price[k])
    }

    /// Dijkstra over `(region, layer)` states from `sources`; `usable(fact)` says which
    /// candidate facts may be assumed; `advance(region, layer)` lists the layer changes a
    /// region allows (to `layer + 1`, with the fact that entry needs). Returns the best
    /// predecessor map and prices.
    fn search(
        &self,
        layers: usize,
        sources: &[(usize, usize)],
        usable: &dyn Fn(usize) -> bool,
        advance: &dyn Fn(usize, usize) -> Vec<Option<usize>>,
    ) -> Result<Search, Exceeded> {
        let n = self.adj.len();
        let idx = |r: usize, l: usize| l * n + r;
        let mut best: Vec<Option<Price>> = vec![None; n * layers];
        let mut pred: Vec<Option<(usize, Option<usize>)>> = vec![None; n * layers];
        let mut heap = BinaryHeap::new();
        for &(r, l) in sources {
            best[idx(r, l)] = Some(Price::default());
            heap.push(Entry(Price::default(), idx(r, l)));
        }
        let mut popped = 0usize;
        while let Some(Entry(p, s)) = heap.pop() {
            popped += 1;
            if popped.is_multiple_of(CHECK_EVERY) {
                self.check()?;
            }
            if best[s].is_some_and(|b| b.cmp(&p) == Ordering::Less) {
                continue;
            }
            let (r, l) = (s % n, s / n);
            let mut relax = |t: usize, via: Option<usize>, heap: &mut BinaryHeap<Entry>| {
                let q = p.add(self.fact_price(via));
                if best[t].is_none_or(|b| q.cmp(&b) == Ordering::Less) {
                    best[t] = Some(q);
                    pred[t] = Some((s, via));
                    heap.push(Entry(q, t));
                }
            };
            for &(t, via) in &self.adj[r] {
                if self.enterable[t] && via.is_none_or(usable) {
                    relax(idx(t, l), via, &mut heap);
                }
            }
            if l + 1 < layers {
                for via in advance(r, l) {
                    if via.is_none_or(usable) {
                        relax(idx(r, l + 1), via, &mut heap);
                    }
                }
            }
        }
        Ok(Search { best, pred })
    }

    /// The facts of the cheapest route of `shape` from `start` using only the candidate facts
    /// `usable` allows, or `None` if there is no route. The facts are in route order, each
    /// once. `Err(Exceeded::Time)` when cancelled.
    pub fn route(
        &self,
        start: usize,
        shape: &Shape,
        usable: &dyn Fn(usize) -> bool,
    ) -> Result<Option<Vec<usize>>, Exceeded> {
        self.check()?;
        let n = self.adj.len();
        let mut facts: Vec<usize> = Vec::new();
        let push = |fs: Vec<usize>, facts: &mut Vec<usize>| {
            for f in fs {
                if !facts.contains(&f) {
                    facts.push(f);
                }
            }
        };
        match shape {
            Shape::Ordered(stops) => {
                let layers = stops.len() + 1;
                let advance = |r: usize, l: usize| -> Vec<Option<usize>> {
                    stops[l].iter().filter(|(x, _)| *x == r).map(|&(_, f)| f).collect()
                };
                let s = self.search(layers, &[(start, 0)], usable, &advance)?;
                let Some((_, goal)) = s.cheapest((layers - 1) * n..layers * n) else {
                    return Ok(None);
                };
                push(s.path_facts(goal), &mut facts);
            }
            Shape::All(stops) => {
                // Nearest insertion: grow a tree from the start, each time by the cheapest path
                // to a stop not yet in it (a Steiner-tree heuristic; the result is minimised
                // and verified by the caller).
                let at_start = |stop: &Stop| -> Option<Option<usize>> {
                    stop.iter()
                        .filter(|&&(x, f)| x == start && f.is_none_or(usable))
                        .map(|&(_, f)| f)
                        .min_by(|a, b| self.fact_price(*a).cmp(&self.fact_price(*b)))
                };
                // An avoided start can be left but not entered again: either every stop is
                // kept by staying there, or the patrol lives in the part of the graph the
                // robot moves to, which no stop entered at the start belongs to.
                let sealed = !self.enterable[start];
                if sealed && let Some(entries) = stops.iter().map(at_start).collect::<Option<Vec<_>>>() {
                    push(entries.into_iter().flatten().collect(), &mut facts);
                    return Ok(Some(facts));
                }
                let mut tree = if sealed {
                    vec![start]
                } else {
                    self.reached(start, &facts)
                };
                let mut todo: Vec<&Stop> = stops.iter().collect();
                while !todo.is_empty() {
                    let sources: Vec<(usize, usize)> = tree.iter().map(|&r| (r, 0)).collect();
                    let mut best: Option<(Price, usize, usize, Vec<usize>)> = None;
                    for (k, stop) in todo.iter().enumerate() {
                        // Layer 0: walking from the tree; layer 1: the stop entered.
                        let advance = |r: usize, _: usize| -> Vec<Option<usize>> {
                            if sealed && r == start {
                                return Vec::new();
                            }
                            stop.iter().filter(|(x, _)| *x == r).map(|&(_, f)| f).collect()
                        };
                        let s = self.search(2, &sources, usable, &advance)?;
                        let Some((p, goal)) = s.cheapest(n..2 * n) else {
                            continue;
                        };
                        if best.as_ref().is_none_or(|(bp, ..)| p.cmp(bp) == Ordering::Less) {
                            best = Some((p, k, goal % n, s.path_facts(goal)));
                        }
                    }
                    let Some((_, k, entered, fs)) = best else {
                        return Ok(None);
                    };
                    push(fs, &mut facts);
                    todo.remove(k);
                    let root = if sealed { entered } else { start };
                    tree = self.reached(root, &facts);
                }
            }
        }
        Ok(Some(facts))
    }

    /// Regions reachable from `start` over known connections and the facts `facts`.
    fn reached(&self, start: usize, facts: &[usize]) -> Vec<usize> {
        let mut seen = vec![false; self.adj.len()];
        seen[start] = true;
        let mut todo = vec![start];
        let mut out = vec![start];
        while let Some(r) = todo.pop() {
            for &(t, via) in &self.adj[r] {
                if !seen[t] && self.enterable[t] && via.is_none_or(|f| facts.contains(&f)) {
                    seen[t] = true;
                    out.push(t);
                    todo.push(t);
                }
            }
        }
        out
    }

    /// The cheapest route's facts, with every fact removed that the route does not need
    /// (tried most expensive first): a minimal set, by construction of the checks.
    /// `Err(Exceeded::Time)` when cancelled.
    pub fn minimal_route(
        &self,
        start: usize,
        shape: &Shape,
        usable: &dyn Fn(usize) -> bool,
    ) -> Result<Option<Vec<usize>>, Exceeded> {
        let Some(mut facts) = self.route(start, shape, usable)? else {
            return Ok(None);
        };
        let mut by_price = facts.clone();
        by_price.sort_by(|&a, &b| self.price[b].cmp(&self.price[a]));
        for f in by_price {
            let without: Vec<usize> = facts.iter().copied().filter(|&g| g != f).collect();
            if self.route(start, shape, &|g| without.contains(&g))?.is_some() {
                facts = without;
            }
        }
        Ok(Some(facts))
    }

    /// The prior cost of candidate fact `f`.
    pub fn cost(&self, f: usize) -> f64 {
        self.price[f].cost
    }
}

struct Search {
    best: Vec<Option<Price>>,
    pred: Vec<Option<(usize, Option<usize>)>>,
}

impl Search {
    fn path_facts(&self, mut t: usize) -> Vec<usize> {
        let mut out = Vec::new();
        while let Some((s, via)) = self.pred[t] {
            out.extend(via);
            t = s;
        }
        out.reverse();
        out
    }

    /// The cheapest reached state among `states` (the lowest state on equal prices).
    fn cheapest(&self, states: std::ops::Range<usize>) -> Option<(Price, usize)> {
        states
            .filter_map(|t| self.best[t].map(|p| (p, t)))
            .min_by(|(p, a), (q, b)| p.cmp(q).then(a.cmp(b)))
    }
}

#[derive(PartialEq)]
struct Entry(Price, usize);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the cheapest entry must compare greatest.
        o.0.cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
