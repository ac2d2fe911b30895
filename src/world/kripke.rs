//! The Kripke structure of permitted moves, read by spec generation.

/// Permitted moves between regions: state `i` is "the robot is in region `i`" (world order);
/// `successors(i)` are the regions it may move to next, itself always included.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Kripke {
    states: Vec<String>,
    successors: Vec<Vec<usize>>,
}

impl Kripke {
    /// From region ids and, per region, sorted successor indices.
    pub(crate) fn new(states: Vec<String>, successors: Vec<Vec<usize>>) -> Self {
        Kripke { states, successors }
    }

    /// Region ids, in world order.
    pub fn states(&self) -> &[String] {
        &self.states
    }

    /// Successor indices of state `i` (ascending, `i` included); empty for an out-of-range `i`.
    pub fn successor_indices(&self, i: usize) -> &[usize] {
        self.successors.get(i).map(Vec::as_slice).unwrap_or(&[])
    }

    /// Successor region ids of the region `id` (world order, `id` included); `None` for an
    /// unknown id.
    pub fn successors(&self, id: &str) -> Option<Vec<&str>> {
        let i = self.states.iter().position(|s| s == id)?;
        Some(self.successors[i].iter().map(|&j| self.states[j].as_str()).collect())
    }

    /// Whether one step from `from` to `to` is permitted.
    pub fn permits(&self, from: &str, to: &str) -> bool {
        self.successors(from).is_some_and(|s| s.contains(&to))
    }

    /// Every permitted move `(from, to)` between distinct regions, in world order.
    pub fn edges(&self) -> Vec<(&str, &str)> {
        let mut out = Vec::new();
        for (i, succ) in self.successors.iter().enumerate() {
            for &j in succ {
                if i != j {
                    out.push((self.states[i].as_str(), self.states[j].as_str()));
                }
            }
        }
        out
    }
}
