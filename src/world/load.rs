//! Reading a [`World`] from TOML (`specs/worlds/*.toml`).
//!
//! ```toml
//! name = "kibo-harmony-columbus"
//! robot = "kibo"                      # optional: the robot's region
//! home = "dock"                       # optional: where "go home" goes (a region or object)
//!
//! [[region]]                          # file order is the world's region order
//! id = "kibo"
//! name = "kibo capsule"               # spoken name, without determiner
//! position_iss = [10.93, -7.16, 4.85] # optional centroid, ISS frame, metres
//! goal_iss = [11.25, -6.95, 4.49]     # optional: where a flight that ends here comes to rest
//! goal_attitude = [0, 0, 0.7071068, 0.7071068] # optional: how it faces there (see below)
//!
//! [[object]]
//! id = "laptop"
//! name = "laptop"
//! region = "kibo"                     # optional: known location
//!
//! [[connection]]                      # optional known connectivity
//! between = ["kibo", "harmony"]
//! connected = true
//! ```
//!
//! `goal_attitude` is the robot's attitude at rest at the end of a flight that ends in the
//! region: a unit quaternion `[x, y, z, w]` (scalar last), body to ISS — it rotates body-frame
//! vectors into the ISS frame, the orientation of the body in the ISS frame, as in Astrobee's
//! pose messages (`geometry_msgs/Pose` orientation, `x y z w` as in its Lua config and launch
//! files; `doc/general_documentation/conventions.md` of NASA's `astrobee`) and in our
//! trajectory CSV's `qx,qy,qz,qw`. ISS frame: x forward, y starboard, z nadir (deck); body
//! frame: x forward, y starboard, z down. The example is a 90° yaw (about z): the body's x
//! axis points to ISS +y (starboard). Without it the robot stays aligned with the ISS frame
//! (`[0, 0, 0, 1]`). Each number must be finite and the squared norm within
//! [`QUATERNION_NORM2_TOLERANCE`] of 1 (tf2's test); it is normalised.

use std::path::{Path, PathBuf};

use serde::de::Error as _;
use serde::{Deserialize, Deserializer};

use super::excerpt::{MAX_EXCERPT_CHARS, push_printable};
use super::fact::{Atom, Fact, Source};
use super::model::{Object, Region, World};

/// Why a world could not be built or loaded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WorldError {
    /// Reading or parsing a world file failed; `reason` has line and column where the TOML
    /// parser gave them.
    #[error("{}: {reason}", path.display())]
    Load {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The world's content is inconsistent (duplicate id, unknown region, …).
    #[error("invalid world: {reason}")]
    Invalid {
        /// What went wrong.
        reason: String,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    name: String,
    #[serde(default)]
    robot: Option<String>,
    #[serde(default)]
    home: Option<String>,
    #[serde(default)]
    region: Vec<RegionEntry>,
    #[serde(default)]
    object: Vec<ObjectEntry>,
    #[serde(default)]
    connection: Vec<ConnectionEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RegionEntry {
    id: String,
    name: String,
    #[serde(default, deserialize_with = "exactly::<_, 3>")]
    position_iss: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exactly::<_, 3>")]
    goal_iss: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exactly::<_, 4>")]
    goal_attitude: Option<[f64; 4]>,
    #[serde(default)]
    aliases: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectEntry {
    id: String,
    name: String,
    #[serde(default)]
    region: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionEntry {
    between: [String; 2],
    connected: bool,
}

/// An array of exactly `N` numbers: serde's fixed-size arrays take the first `N` of a longer
/// TOML array and drop the rest, so `goal_iss = [1, 2, 3, 4]` would read as `[1, 2, 3]`. The
/// error is serde's, so it says the line and column.
fn exactly<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    let Some(v) = Option::<Vec<f64>>::deserialize(d)? else {
        return Ok(None);
    };
    let n = v.len();
    <[f64; N]>::try_from(v)
        .map(Some)
        .map_err(|_| D::Error::invalid_length(n, &format!("{N} numbers").as_str()))
}

/// How far a goal attitude's squared norm may lie from 1 before it is refused rather than
/// normalised: 0.01, tf2's `QUATERNION_NORMALIZATION_TOLERANCE` (`10e-3`, `ros/geometry2`
/// `tf2/src/buffer_core.cpp`, which refuses a transform whose `|q|^2` is further from 1),
/// the transform library Astrobee's flight software uses. It accepts quaternions typed to three
/// decimals (`[0, 0, 0.707, 0.707]`, `|q|^2 = 0.9997`).
pub const QUATERNION_NORM2_TOLERANCE: f64 = 0.01;

/// The unit quaternion `[x, y, z, w]` for a world file's `goal_attitude`, or why not.
fn unit_quaternion(q: [f64; 4]) -> Result<[f64; 4], String> {
    if q.iter().any(|v| !v.is_finite()) {
        return Err("goal_attitude is not a finite quaternion".to_string());
    }
    let norm2: f64 = q.iter().map(|v| v * v).sum();
    if (norm2 - 1.0).abs() > QUATERNION_NORM2_TOLERANCE {
        return Err(format!(
            "goal_attitude is not a unit quaternion [x, y, z, w]: its norm is {:.4}",
            norm2.sqrt()
        ));
    }
    Ok(q.map(|v| v / norm2.sqrt()))
}

/// `message` with every quoted part (`"…"` or `` `…` ``, as serde and our own messages quote
/// values) cut to [`MAX_EXCERPT_CHARS`] characters plus `…`, and control characters escaped
/// as every error message's quote is (`world::excerpt`).
fn shorten_quotes(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(1024));
    let mut quote: Option<char> = None;
    let mut kept = 0;
    let mut escaped = false;
    for c in message.chars() {
        let inside = quote.is_some();
        let closes = inside && !escaped && Some(c) == quote;
        escaped = inside && !escaped && c == '\\';
        if closes {
            quote = None;
        } else if !inside && matches!(c, '"' | '`') {
            quote = Some(c);
            kept = 0;
        } else if inside {
            kept += 1;
            if kept == MAX_EXCERPT_CHARS + 1 {
                out.push('…');
            }
            if kept > MAX_EXCERPT_CHARS {
                continue;
            }
        }
        push_printable(&mut out, c);
    }
    out
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let prefix = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = prefix.matches('\n').count() + 1;
    let column = prefix.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

impl World {
    /// Load a world file. Errors carry the path and the reason (with line and column for TOML
    /// syntax and schema errors).
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| WorldError::Load {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        World::from_toml(&text).map_err(|e| WorldError::Load {
            path: path.to_path_buf(),
            reason: match e {
                WorldError::Invalid { reason } | WorldError::Load { reason, .. } => reason,
            },
        })
    }

    /// Parse a world from TOML text (the format of [`World::load`]). Values from the file that
    /// an error quotes are shortened to 40 characters, control characters escaped.
    pub fn from_toml(text: &str) -> Result<World, WorldError> {
        World::from_toml_unquoted(text).map_err(|e| match e {
            WorldError::Invalid { reason } => WorldError::Invalid {
                reason: shorten_quotes(&reason),
            },
            other => other,
        })
    }

    fn from_toml_unquoted(text: &str) -> Result<World, WorldError> {
        let file: WorldFile = toml::from_str(text).map_err(|e| {
            let reason = match e.span() {
                Some(span) => {
                    let (line, column) = line_column(text, span.start);
                    format!("line {line}, column {column}: {}", e.message())
                }
                None => e.message().to_string(),
            };
            WorldError::Invalid { reason }
        })?;
        if let Some(r) = file
            .region
            .iter()
            .find(|r| r.goal_iss.is_some_and(|g| g.iter().any(|v| !v.is_finite())))
        {
            return Err(WorldError::Invalid {
                reason: format!("region {:?}: goal_iss is not a finite point", r.id),
            });
        }
        let mut attitudes = Vec::with_capacity(file.region.len());
        for r in &file.region {
            attitudes.push(
                r.goal_attitude
                    .map(unit_quaternion)
                    .transpose()
                    .map_err(|why| WorldError::Invalid {
                        reason: format!("region {:?}: {why}", r.id),
                    })?,
            );
        }
        // Every name and alias says one region only.
        let mut said: std::collections::HashMap<String, &str> = std::collections::HashMap::new();
        for r in &file.region {
            for n in std::iter::once(&r.name).chain(&r.aliases) {
                let key = n.trim().to_lowercase();
                if key.is_empty() {
                    return Err(WorldError::Invalid {
                        reason: format!("region {:?}: an empty name or alias", r.id),
                    });
                }
                if let Some(other) = said.insert(key, &r.id)
                    && other != r.id
                {
                    return Err(WorldError::Invalid {
                        reason: format!("region {:?}: {n:?} already names region {other:?}", r.id),
                    });
                }
            }
        }
        let regions = file
            .region
            .into_iter()
            .zip(attitudes)
            .map(|(r, goal_attitude)| Region {
                id: r.id,
                name: r.name,
                position_iss: r.position_iss,
                goal_iss: r.goal_iss,
                goal_attitude,
                aliases: r.aliases,
            })
            .collect();
        let objects = file
            .object
            .into_iter()
            .map(|o| Object {
                id: o.id,
                name: o.name,
                region: o.region,
            })
            .collect();
        let mut world = World::new(file.name, regions, objects)?;
        for c in file.connection {
            let [a, b] = c.between;
            let fact = Fact {
                atom: Atom::Connected(a, b),
                holds: c.connected,
            };
            world
                .add_fact_from(&fact, Source::File)
                .map_err(|e| WorldError::Invalid {
                    reason: format!("connection {}: {e}", fact.atom),
                })?;
        }
        if let Some(r) = file.robot {
            world.set_robot_region(&r).map_err(|e| WorldError::Invalid {
                reason: format!("robot: {e}"),
            })?;
        }
        if let Some(h) = file.home {
            world.set_home(&h).map_err(|e| WorldError::Invalid {
                reason: format!("home: {e}"),
            })?;
        }
        Ok(world)
    }

    /// The paper's world (`specs/worlds/kibo-harmony-columbus.toml`, compiled in): kibo,
    /// harmony, columbus in that order, no connection known, robot in kibo.
    pub fn kibo_harmony_columbus() -> World {
        World::from_toml(include_str!("../../specs/worlds/kibo-harmony-columbus.toml"))
            .expect("the shipped world file is valid (tested)")
    }

    /// The default world (`specs/worlds/iss.toml`, compiled in): the seven US-segment modules
    /// with centroids, no connection known.
    pub fn iss() -> World {
        World::from_toml(include_str!("../../specs/worlds/iss.toml")).expect("the shipped world file is valid (tested)")
    }
}

#[cfg(test)]
mod tests {
    use super::shorten_quotes;

    /// Quoted values are cut at 40 characters; control characters are escaped inside quotes and
    /// out, as every other error message's quotes are.
    #[test]
    fn quotes_are_short_and_printable() {
        let long = "x".repeat(100);
        let cases = [
            (
                format!("unknown region `{long}`"),
                format!("unknown region `{}…`", "x".repeat(40)),
            ),
            (
                "bad \"a\u{1b}[31m\" here\t".to_string(),
                "bad \"a\\u{1b}[31m\" here\\t".to_string(),
            ),
            ("no quotes".to_string(), "no quotes".to_string()),
            (
                "escaped \"a\\\"b\" quote".to_string(),
                "escaped \"a\\\"b\" quote".to_string(),
            ),
        ];
        for (message, want) in cases {
            assert_eq!(shorten_quotes(&message), want, "{message:?}");
        }
    }
}
