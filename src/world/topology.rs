//! The true hatches of station worlds (`specs/stations/topology.toml`): what a truthful
//! operator knows, for tests and benchmarks. The robot's [`World`](super::World) never reads
//! it; it learns connections by being told or by asking.

use super::load::WorldError;
use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TopologyFile {
    world: Vec<Entry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    name: String,
    hatches: Vec<[String; 2]>,
}

/// Whether `atom` holds in a station whose true hatches are `hatches` (as [`hatches`] returns
/// them): a connection holds when it is a hatch; an object location is never known there.
pub fn holds(hatches: &BTreeSet<(String, String)>, atom: &super::Atom) -> bool {
    match atom {
        super::Atom::Connected(a, b) => hatches.contains(&(a.min(b).clone(), a.max(b).clone())),
        super::Atom::ObjectIn(..) => false,
    }
}

/// The hatches of the world called `name` in the topology file at `path`, as unordered pairs
/// (smaller id first). Errors name the file and say what is wrong (TOML syntax with line and
/// column, a missing or repeated world, a hatch from a region to itself, one listed twice).
pub fn hatches(path: impl AsRef<Path>, name: &str) -> Result<BTreeSet<(String, String)>, WorldError> {
    let path = path.as_ref();
    let fail = |reason: String| WorldError::Load {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let file: TopologyFile = toml::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let entries: Vec<&Entry> = file.world.iter().filter(|w| w.name == name).collect();
    let [entry] = entries[..] else {
        return Err(fail(format!(
            "expected one [[world]] named {name:?}, found {}",
            entries.len()
        )));
    };
    let mut out = BTreeSet::new();
    for [a, b] in &entry.hatches {
        if a == b {
            return Err(fail(format!("{name}: hatch from {a} to itself")));
        }
        let pair = if a < b {
            (a.clone(), b.clone())
        } else {
            (b.clone(), a.clone())
        };
        if !out.insert(pair) {
            return Err(fail(format!("{name}: hatch {a} - {b} listed twice")));
        }
    }
    Ok(out)
}

/// A generated station for checking the prior away from the ISS (issue 12): `modules`
/// cylinders of radius 2.1 m and length 3–13 m, grown from seed `seed`. Each new module docks
/// on a free port of an earlier one, on a station axis: an end port (along the parent's axis)
/// or a radial port at a random point along the parent; a module that would come within 4.2 m
/// of another's axis (or 2 m of its parent's) is not placed. The regions are listed in a
/// shuffled order (world order carries no hint); no connection is known. Returns the world
/// and its true hatches (the dockings), as [`hatches`] gives them. Fewer modules are placed
/// if the ports run out (after 10,000 tries).
pub fn grown(seed: u64, modules: usize) -> (super::World, BTreeSet<(String, String)>) {
    let mut state = seed ^ 0x9e37_79b9_7f4a_7c15;
    // SplitMix64: small, deterministic, no dependency.
    let mut next = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    const RADIUS: f64 = 2.1;
    // (centre, axis, length)
    let mut mods: Vec<([f64; 3], usize, f64)> = vec![([0.0; 3], (next() * 3.0) as usize % 3, 4.0 + 8.0 * next())];
    let mut used: Vec<Vec<usize>> = vec![Vec::new()];
    let mut docked: Vec<(usize, usize)> = Vec::new();
    let segment = |(c, axis, len): ([f64; 3], usize, f64)| {
        let (mut a, mut b) = (c, c);
        a[axis] -= len / 2.0;
        b[axis] += len / 2.0;
        (a, b)
    };
    let apart = |s: ([f64; 3], [f64; 3]), t: ([f64; 3], [f64; 3])| {
        let at =
            |(a, b): ([f64; 3], [f64; 3]), u: f64| -> [f64; 3] { std::array::from_fn(|k| a[k] + (b[k] - a[k]) * u) };
        let mut best = f64::INFINITY;
        for i in 0..=10 {
            for j in 0..=10 {
                let (p, q) = (at(s, i as f64 / 10.0), at(t, j as f64 / 10.0));
                best = best.min((0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt());
            }
        }
        best
    };
    let mut tries = 0;
    while mods.len() < modules && tries < 10_000 {
        tries += 1;
        let parent = ((next() * mods.len() as f64) as usize).min(mods.len() - 1);
        let port = ((next() * 6.0) as usize).min(5);
        let len = 3.0 + 10.0 * next();
        let along = 0.5 - next();
        if used[parent].contains(&port) {
            continue;
        }
        let (c, axis, plen) = mods[parent];
        let (dir_axis, sign) = (port / 2, if port.is_multiple_of(2) { 1.0 } else { -1.0 });
        let mut at = c;
        if dir_axis == axis {
            at[axis] += sign * plen / 2.0;
        } else {
            at[axis] += along * (plen - 2.0);
            at[dir_axis] += sign * RADIUS;
        }
        let mut centre = at;
        centre[dir_axis] += sign * len / 2.0;
        let new = segment((centre, dir_axis, len - 0.5));
        let clash = mods.iter().enumerate().any(|(k, m)| {
            let gap = apart(new, segment(*m));
            if k == parent { gap < 2.0 } else { gap < 2.0 * RADIUS }
        });
        if clash {
            continue;
        }
        mods.push((centre, dir_axis, len));
        used.push(vec![port ^ 1]);
        used[parent].push(port);
        docked.push((parent, mods.len() - 1));
    }
    // Shuffled names: module k of the growth is region `m{name[k]}`, listed in name order.
    let n = mods.len();
    let mut name: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = ((next() * (i + 1) as f64) as usize).min(i);
        name.swap(i, j);
    }
    let mut by_name = vec![0; n];
    for (k, &m) in name.iter().enumerate() {
        by_name[m] = k;
    }
    let mut text = format!("name = \"grown-{seed}\"\nrobot = \"m0\"\n");
    for &k in &by_name {
        let c = mods[k].0;
        text.push_str(&format!(
            "[[region]]\nid = \"m{}\"\nname = \"module {}\"\nposition_iss = [{:.3}, {:.3}, {:.3}]\n",
            name[k], name[k], c[0], c[1], c[2]
        ));
    }
    let world = super::World::from_toml(&text).expect("a generated world is valid");
    let id = |k: usize| format!("m{}", name[k]);
    let truth = docked
        .into_iter()
        .map(|(a, b)| {
            let (a, b) = (id(a), id(b));
            if a < b { (a, b) } else { (b, a) }
        })
        .collect();
    (world, truth)
}

/// A grid world's file, for tests and benchmarks: `cols` × `rows` modules `m0`… 6 m apart
/// (row by row, named "module 0"…), the robot in `m0`, and a known connection between the
/// neighbours `i` < `j` (right and down) for which `known(i, j)` holds; the others unknown.
pub fn grid_toml(cols: usize, rows: usize, known: impl Fn(usize, usize) -> bool) -> String {
    let mut t = String::from("name = \"grid\"\nrobot = \"m0\"\n");
    for i in 0..cols * rows {
        t.push_str(&format!(
            "[[region]]\nid = \"m{i}\"\nname = \"module {i}\"\nposition_iss = [{}.0, {}.0, 0.0]\n",
            6 * (i % cols),
            6 * (i / cols)
        ));
    }
    for i in 0..cols * rows {
        let right = (i % cols + 1 < cols).then_some(i + 1);
        let down = (i / cols + 1 < rows).then_some(i + cols);
        for j in right.into_iter().chain(down).filter(|&j| known(i, j)) {
            t.push_str(&format!(
                "[[connection]]\nbetween = [\"m{i}\", \"m{j}\"]\nconnected = true\n"
            ));
        }
    }
    t
}
