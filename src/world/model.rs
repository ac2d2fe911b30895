//! Regions, objects and the [`World`] that holds what the robot knows about them.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use super::fact::{Atom, Fact, FactError, Knowledge, Source, Update};
use super::kripke::Kripke;
use super::load::WorldError;

/// A region the robot can be in (an ISS module).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Stable identifier, lowercase, used in specs (`in_kibo`, `go_kibo`): e.g. `"kibo"`.
    pub id: String,
    /// The name the robot uses when it speaks, without determiner: e.g. `"kibo capsule"`.
    pub name: String,
    /// Centroid in the ISS world frame, metres; `None` where the world has no geometry.
    pub position_iss: Option<[f64; 3]>,
    /// Where a flight that ends in this region comes to rest (ISS frame, metres); `None`: the
    /// station model's centroid of the module.
    pub goal_iss: Option<[f64; 3]>,
    /// The attitude a flight that ends in this region turns to before it comes to rest: a unit
    /// quaternion `[x, y, z, w]` (scalar last), body to ISS, as in Astrobee's pose messages
    /// (the world file format is in `src/world/load.rs`); `None`: aligned with the ISS frame.
    pub goal_attitude: Option<[f64; 4]>,
    /// Other names a person may use for it (the world file's `aliases`, e.g. `"quest"` for
    /// the quest airlock), understood like the lexicon's synonyms.
    pub aliases: Vec<String>,
}

/// An entity in the world (e.g. a laptop).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Object {
    /// Stable identifier: e.g. `"laptop"`.
    pub id: String,
    /// The name the robot uses when it speaks, without determiner: e.g. `"laptop"`.
    pub name: String,
    /// The region (id) the object is known to be in; `None`: unknown.
    pub region: Option<String>,
}

/// The robot's model of the world: fixed regions and objects plus three-valued knowledge of
/// connectivity (unordered region pairs) and object locations, and the robot's region.
/// Beside the truth of each known fact it keeps where the fact came from ([`World::source`]):
/// an observation in flight outranks what the person said ([`Source::outranks`]).
///
/// Cloning is cheap (regions are shared; knowledge is a few small maps), so a hypothetical world
/// is `world.with_fact(fact)`.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    name: String,
    regions: Arc<[Region]>,
    objects: Vec<Object>,
    /// Key `(i, j)` with `i < j`, indices into `regions`: whether they are connected, and
    /// where that came from.
    connected: BTreeMap<(usize, usize), (bool, Source)>,
    /// Where each object's known region (`objects[i].region`, where it is `Some`) came from.
    located: Vec<Source>,
    /// `(object index, region index)` known *not* to hold, and where that came from.
    not_in: BTreeMap<(usize, usize), Source>,
    robot: Option<usize>,
    /// Where "go home" goes: a region or object id (the dock), if the world names one.
    home: Option<String>,
}

impl World {
    /// A world with these regions and objects, no connection known and the robot nowhere.
    /// The objects' regions are the world file's facts ([`Source::File`]).
    ///
    /// Errors when ids repeat (regions and objects share one namespace) or an object's region
    /// is not one of `regions`.
    pub fn new(name: impl Into<String>, regions: Vec<Region>, objects: Vec<Object>) -> Result<World, WorldError> {
        let invalid = |reason: String| Err(WorldError::Invalid { reason });
        let mut seen = BTreeSet::new();
        for id in regions.iter().map(|r| &r.id).chain(objects.iter().map(|o| &o.id)) {
            if id.is_empty() {
                return invalid("an id is empty".to_string());
            }
            if !seen.insert(id.clone()) {
                return invalid(format!("id \"{id}\" is declared twice"));
            }
        }
        for o in &objects {
            if let Some(r) = &o.region
                && !regions.iter().any(|x| &x.id == r)
            {
                return invalid(format!("object \"{}\" is in unknown region \"{r}\"", o.id));
            }
        }
        Ok(World {
            name: name.into(),
            regions: regions.into(),
            located: vec![Source::File; objects.len()],
            objects,
            connected: BTreeMap::new(),
            not_in: BTreeMap::new(),
            robot: None,
            home: None,
        })
    }

    /// The world's name (from its file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Regions in the world's order (file order); this order drives the candidate queue.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// Objects in file order, each with its currently known region.
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// The region with this id.
    pub fn region(&self, id: &str) -> Option<&Region> {
        self.regions.iter().find(|r| r.id == id)
    }

    /// Index of the region in [`World::regions`].
    pub fn region_index(&self, id: &str) -> Option<usize> {
        self.regions.iter().position(|r| r.id == id)
    }

    /// The region's spoken name, e.g. `"kibo capsule"`.
    pub fn region_name(&self, id: &str) -> Option<&str> {
        self.region(id).map(|r| r.name.as_str())
    }

    /// The object with this id.
    pub fn object(&self, id: &str) -> Option<&Object> {
        self.objects.iter().find(|o| o.id == id)
    }

    /// The object's spoken name, e.g. `"laptop"`.
    pub fn object_name(&self, id: &str) -> Option<&str> {
        self.object(id).map(|o| o.name.as_str())
    }

    /// The region (id) the robot is in, if known.
    pub fn robot_region(&self) -> Option<&str> {
        self.robot.map(|i| self.regions[i].id.as_str())
    }

    /// Where "go home" goes (a region or object id), if the world names it.
    pub fn home(&self) -> Option<&str> {
        self.home.as_deref()
    }

    /// Names the robot's home: a region or an object of this world (e.g. its dock).
    pub fn set_home(&mut self, id: &str) -> Result<(), FactError> {
        if self.object(id).is_none() {
            self.index(id)?;
        }
        self.home = Some(id.to_string());
        Ok(())
    }

    /// Put the robot in a region.
    pub fn set_robot_region(&mut self, id: &str) -> Result<(), FactError> {
        self.robot = Some(self.index(id)?);
        Ok(())
    }

    fn index(&self, id: &str) -> Result<usize, FactError> {
        self.region_index(id)
            .ok_or_else(|| FactError::UnknownRegion(id.to_string()))
    }

    fn object_index(&self, id: &str) -> Result<usize, FactError> {
        self.objects
            .iter()
            .position(|o| o.id == id)
            .ok_or_else(|| FactError::UnknownObject(id.to_string()))
    }

    fn pair(&self, a: &str, b: &str) -> Result<(usize, usize), FactError> {
        let (i, j) = (self.index(a)?, self.index(b)?);
        Ok((i.min(j), i.max(j)))
    }

    /// What the robot knows about an atom. A region is always connected to itself.
    pub fn knowledge(&self, atom: &Atom) -> Result<Knowledge, FactError> {
        match atom {
            Atom::Connected(a, b) => {
                let (i, j) = self.pair(a, b)?;
                if i == j {
                    return Ok(Knowledge::True);
                }
                Ok(match self.connected.get(&(i, j)) {
                    Some((true, _)) => Knowledge::True,
                    Some((false, _)) => Knowledge::False,
                    None => Knowledge::Unknown,
                })
            }
            Atom::ObjectIn(o, r) => {
                let (oi, ri) = (self.object_index(o)?, self.index(r)?);
                Ok(match &self.objects[oi].region {
                    Some(known) if known == r => Knowledge::True,
                    Some(_) => Knowledge::False,
                    None if self.not_in.contains_key(&(oi, ri)) => Knowledge::False,
                    None => Knowledge::Unknown,
                })
            }
        }
    }

    /// Where the robot's knowledge of `atom` came from; `None` where it does not know it (or
    /// the atom names something this world does not have, or a region with itself, which is
    /// no fact). An object known to be in one region is known not to be in the others from
    /// the same source; where a second source also says it is not there, the one that
    /// outranks counts.
    pub fn source(&self, atom: &Atom) -> Option<Source> {
        match atom {
            Atom::Connected(a, b) => self.connected.get(&self.pair(a, b).ok()?).map(|&(_, s)| s),
            Atom::ObjectIn(o, r) => {
                let (oi, ri) = (self.object_index(o).ok()?, self.index(r).ok()?);
                let located = self.objects[oi].region.as_ref().map(|_| self.located[oi]);
                if self.objects[oi].region.as_deref() == Some(r.as_str()) {
                    return located;
                }
                match (self.not_in.get(&(oi, ri)).copied(), located) {
                    (Some(said), Some(derived)) if derived.outranks(said) => Some(derived),
                    (said, derived) => said.or(derived),
                }
            }
        }
    }

    /// Add what the person said (a sentence or an answer): [`World::add_fact_from`] with
    /// [`Source::Person`].
    pub fn add_fact(&mut self, fact: &Fact) -> Result<Update, FactError> {
        self.add_fact_from(fact, Source::Person)
    }

    /// Add a fact that came from `source`. An object is in one region at a time, so
    /// `ObjectIn(o, r)` holding makes every other region of `o` known false. A fact that
    /// contradicts what the world knew replaces it ([`Update::Revised`]) unless what the world
    /// knew came from a source that outranks this one ([`Source::outranks`]: an observation
    /// against the person or the file), which it keeps ([`Update::Kept`]). A fact the world
    /// already knew is [`Update::Unchanged`]; an observation of it becomes its source.
    pub fn add_fact_from(&mut self, fact: &Fact, source: Source) -> Result<Update, FactError> {
        let before = self.knowledge(&fact.atom)?;
        if let Atom::Connected(a, b) = &fact.atom
            && a == b
        {
            return Err(FactError::SameRegion(a.clone()));
        }
        let update = match before.as_bool() {
            None => Update::Added,
            Some(known) => {
                let old = self.source(&fact.atom).unwrap_or(Source::File);
                if known == fact.holds && !source.outranks(old) {
                    return Ok(Update::Unchanged);
                }
                if known != fact.holds && old.outranks(source) {
                    return Ok(Update::Kept);
                }
                if known == fact.holds {
                    Update::Unchanged
                } else {
                    Update::Revised
                }
            }
        };
        match &fact.atom {
            Atom::Connected(a, b) => {
                let key = self.pair(a, b)?;
                self.connected.insert(key, (fact.holds, source));
            }
            Atom::ObjectIn(o, r) => {
                let (oi, ri) = (self.object_index(o)?, self.index(r)?);
                if fact.holds {
                    // What was seen of the object's other regions still holds.
                    self.not_in
                        .retain(|&(x, y), s| x != oi || (y != ri && *s == Source::Observed));
                    self.objects[oi].region = Some(r.clone());
                    self.located[oi] = source;
                } else {
                    if self.objects[oi].region.as_deref() == Some(r.as_str()) {
                        self.objects[oi].region = None;
                    }
                    self.not_in.insert((oi, ri), source);
                }
            }
        }
        Ok(update)
    }

    /// A copy of this world with one more fact (as the person's, [`World::add_fact`]): a
    /// hypothetical world.
    pub fn with_fact(&self, fact: &Fact) -> Result<World, FactError> {
        let mut w = self.clone();
        w.add_fact(fact)?;
        Ok(w)
    }

    /// Unknown connectivity atoms, the paper's candidate queue: pairs `(i, j)`, `i < j`, of
    /// region indices in lexicographic order `(0,1), (0,2), …, (1,2), …`; each atom names the
    /// regions in world order.
    pub fn unknown_connections(&self) -> Vec<Atom> {
        let n = self.regions.len();
        let mut out = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if !self.connected.contains_key(&(i, j)) {
                    out.push(Atom::connected(&self.regions[i].id, &self.regions[j].id));
                }
            }
        }
        out
    }

    /// Every unknown atom: [`World::unknown_connections`], then for each object (file order)
    /// with an unknown region, `ObjectIn(object, region)` for each region (world order) not
    /// known false.
    pub fn unknown_atoms(&self) -> Vec<Atom> {
        let mut out = self.unknown_connections();
        for (oi, o) in self.objects.iter().enumerate() {
            if o.region.is_some() {
                continue;
            }
            for (ri, r) in self.regions.iter().enumerate() {
                if !self.not_in.contains_key(&(oi, ri)) {
                    out.push(Atom::object_in(&o.id, &r.id));
                }
            }
        }
        out
    }

    /// Every atom the world can express (known or not), in the order of
    /// [`World::unknown_atoms`]: all region pairs, then all object–region pairs.
    pub fn atoms(&self) -> Vec<Atom> {
        let n = self.regions.len();
        let mut out = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                out.push(Atom::connected(&self.regions[i].id, &self.regions[j].id));
            }
        }
        for o in self.objects.iter() {
            for r in self.regions.iter() {
                out.push(Atom::object_in(&o.id, &r.id));
            }
        }
        out
    }

    /// Everything known, as facts: connections (pair order), then object locations.
    pub fn known_facts(&self) -> Vec<Fact> {
        let mut out: Vec<Fact> = self
            .connected
            .iter()
            .map(|(&(i, j), &(holds, _))| Fact {
                atom: Atom::connected(&self.regions[i].id, &self.regions[j].id),
                holds,
            })
            .collect();
        for (oi, o) in self.objects.iter().enumerate() {
            if let Some(r) = &o.region {
                out.push(Atom::object_in(&o.id, r).holds());
            }
            for &(_, ri) in self.not_in.keys().filter(|(x, _)| *x == oi) {
                out.push(Atom::object_in(&o.id, &self.regions[ri].id).fails());
            }
        }
        out
    }

    /// Whether the region has a known-true connection to some other region ("given"
    /// information in the given-before-new order of generated questions).
    pub fn has_known_connection(&self, id: &str) -> bool {
        let Some(i) = self.region_index(id) else {
            return false;
        };
        self.connected
            .iter()
            .any(|(&(a, b), &(holds, _))| holds && (a == i || b == i))
    }

    /// The permitted moves: from each region to itself and to every region it is known to be
    /// connected to.
    pub fn kripke(&self) -> Kripke {
        let n = self.regions.len();
        let mut successors: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for (&(i, j), &(holds, _)) in &self.connected {
            if holds {
                successors[i].push(j);
                successors[j].push(i);
            }
        }
        for s in &mut successors {
            s.sort_unstable();
        }
        Kripke::new(self.regions.iter().map(|r| r.id.clone()).collect(), successors)
    }
}
