//! Atoms, facts and three-valued knowledge.

use std::hash::{Hash, Hasher};

/// The paper's four categories of semantic symbols (Technical Approach, NLU).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Category {
    /// Entities (a laptop) or regions (the harmony capsule).
    Object,
    /// Connections between regions.
    Connectivity,
    /// Spatial relations between entities (an object is in a region).
    Spatial,
    /// Actions for the robot to execute (navigation).
    Action,
}

/// A ground proposition about the world whose truth the robot may or may not know.
///
/// `Connected` is unordered: `Connected(a, b) == Connected(b, a)` and both hash alike. The field
/// order is kept only for display (it is the order a sentence mentioned the regions in).
#[derive(Debug, Clone)]
pub enum Atom {
    /// The two regions (ids) share a passage the robot can move through.
    Connected(String, String),
    /// The object (id) is in the region (id).
    ObjectIn(String, String),
}

impl Atom {
    /// `Atom::Connected` from two region ids.
    pub fn connected(a: impl Into<String>, b: impl Into<String>) -> Self {
        Atom::Connected(a.into(), b.into())
    }

    /// `Atom::ObjectIn` from an object id and a region id.
    pub fn object_in(object: impl Into<String>, region: impl Into<String>) -> Self {
        Atom::ObjectIn(object.into(), region.into())
    }

    /// Connectivity or Spatial.
    pub fn category(&self) -> Category {
        match self {
            Atom::Connected(..) => Category::Connectivity,
            Atom::ObjectIn(..) => Category::Spatial,
        }
    }

    /// The fact that this atom holds.
    pub fn holds(self) -> Fact {
        Fact {
            atom: self,
            holds: true,
        }
    }

    /// The fact that this atom does not hold.
    pub fn fails(self) -> Fact {
        Fact {
            atom: self,
            holds: false,
        }
    }

    fn key(&self) -> (u8, &str, &str) {
        match self {
            Atom::Connected(a, b) if a <= b => (0, a, b),
            Atom::Connected(a, b) => (0, b, a),
            Atom::ObjectIn(o, r) => (1, o, r),
        }
    }
}

impl PartialEq for Atom {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}

impl Eq for Atom {}

impl PartialOrd for Atom {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Atom {
    /// Connected before ObjectIn, then by the unordered pair (smaller id first).
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.key().cmp(&other.key())
    }
}

impl Hash for Atom {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

impl std::fmt::Display for Atom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Atom::Connected(a, b) => write!(f, "connected({a}, {b})"),
            Atom::ObjectIn(o, r) => write!(f, "in({o}, {r})"),
        }
    }
}

/// An atom with a polarity: what a declarative sentence or a yes/no answer tells the robot.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Fact {
    /// The proposition.
    pub atom: Atom,
    /// `true`: the atom holds; `false`: it does not.
    pub holds: bool,
}

impl std::fmt::Display for Fact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.holds {
            write!(f, "{}", self.atom)
        } else {
            write!(f, "!{}", self.atom)
        }
    }
}

/// What the robot knows about an atom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Knowledge {
    /// Known to hold.
    True,
    /// Known not to hold.
    False,
    /// Not known either way: a candidate for a hypothetical world.
    Unknown,
}

impl Knowledge {
    /// `Some(true)`, `Some(false)` or `None`.
    pub fn as_bool(self) -> Option<bool> {
        match self {
            Knowledge::True => Some(true),
            Knowledge::False => Some(false),
            Knowledge::Unknown => None,
        }
    }
}

/// How adding a fact changed the world (an outcome, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Update {
    /// The atom was unknown and is now known.
    Added,
    /// The world already knew exactly this.
    Unchanged,
    /// The world believed the opposite; the new fact replaced it (the human is the authority
    /// over the world file and over what they said before; an observation over anything).
    Revised,
    /// The world believed the opposite from a source that outranks the new fact's (an
    /// observation in flight, [`Source::outranks`]): it keeps what it knew and nothing changed.
    Kept,
}

/// Where a known fact came from. An observation outranks what the person said and what the
/// world file describes ([`Source::outranks`]); between the file and the person the latest
/// word counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Source {
    /// The world file (or the regions and objects a [`World`](super::World) was built with).
    File,
    /// The person: a sentence that stated it, or the answer to a question.
    Person,
    /// The robot saw it in flight (a move the plant found no hatch for).
    Observed,
}

impl Source {
    /// Whether a fact from this source stands against a contradicting fact from `other`:
    /// only an observation does, and only against the file or the person.
    pub fn outranks(self, other: Source) -> bool {
        self == Source::Observed && other != Source::Observed
    }
}

/// A fact or query that names something the world does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FactError {
    /// No region with this id.
    #[error("no region \"{0}\" in this world")]
    UnknownRegion(String),
    /// No object with this id.
    #[error("no object \"{0}\" in this world")]
    UnknownObject(String),
    /// `Connected(a, a)`: a region is always reachable from itself, so this is not a fact.
    #[error("a region is always connected to itself (\"{0}\")")]
    SameRegion(String),
}
