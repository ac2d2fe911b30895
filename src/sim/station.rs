//! The ISS US segment: modules with keep-in (free-space) boxes, volume centroids and the hatch
//! passages joining them, in the ISS frame. Numbers from NASA Astrobee flight software
//! (Apache-2.0): keep-in boxes from `astrobee/gds_configs/IssWorld/keepins/keepin.json`;
//! centroids and hatch passages computed from them (see `specs/stations/iss.json`).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;

use super::error::{LoadError, all_finite, parse_json, read_text};

/// Radius within which the robot senses itself in a module (the paper's rule) \[m\].
pub const SENSOR_RADIUS_M: f64 = 2.0;

/// An axis-aligned box in the ISS frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner \[m\].
    pub min_iss: Vector3<f64>,
    /// Upper corner \[m\].
    pub max_iss: Vector3<f64>,
}

impl Aabb {
    /// True when `p` lies in the box (boundary included).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|k| p[k] >= self.min_iss[k] && p[k] <= self.max_iss[k])
    }
}

/// One module.
#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    /// Region id used by specifications (lowercase, one word, e.g. `kibo`).
    pub id: String,
    /// Full name.
    pub name: String,
    /// Other names (lowercase), including the reference id (e.g. `jem`).
    pub synonyms: Vec<String>,
    /// Keep-in boxes: the free volume of the module.
    pub keepin_boxes: Vec<Aabb>,
    /// Volume centroid of the keep-in boxes [m, ISS].
    pub centroid_iss: Vector3<f64>,
}

/// A hatch passage joining two modules.
#[derive(Clone, Debug, PartialEq)]
pub struct Hatch {
    /// The two module ids.
    pub modules: [String; 2],
    /// Passage centre: the point to fly through [m, ISS].
    pub centre_iss: Vector3<f64>,
    /// Passage volume (intersection of the touching keep-in boxes).
    pub passage: Aabb,
    /// Crossing axis (0 = x, 1 = y, 2 = z).
    pub axis: usize,
}

/// The station model.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    /// Modules in file order.
    pub modules: Vec<Module>,
    /// Hatches.
    pub hatches: Vec<Hatch>,
    /// Robot planning collision radius \[m\] (0.25, `iss.config`).
    pub robot_collision_radius_m: f64,
}

#[derive(Deserialize)]
struct BoxFile {
    min_m: [f64; 3],
    max_m: [f64; 3],
}

#[derive(Deserialize)]
struct ModuleFile {
    id: String,
    name: String,
    synonyms: Vec<String>,
    keepin_boxes: Vec<BoxFile>,
    centroid_m: [f64; 3],
}

#[derive(Deserialize)]
struct HatchFile {
    modules: [String; 2],
    centre_m: [f64; 3],
    min_m: [f64; 3],
    max_m: [f64; 3],
    axis: String,
}

#[derive(Deserialize)]
struct StationFile {
    robot_collision_radius_m: f64,
    modules: Vec<ModuleFile>,
    hatches: Vec<HatchFile>,
}

fn aabb(path: &Path, what: &str, min: [f64; 3], max: [f64; 3]) -> Result<Aabb, LoadError> {
    if !all_finite(&min) || !all_finite(&max) || (0..3).any(|k| min[k] > max[k]) {
        return Err(LoadError::invalid(path, format!("{what}: box needs finite min <= max")));
    }
    Ok(Aabb {
        min_iss: Vector3::from(min),
        max_iss: Vector3::from(max),
    })
}

impl Station {
    /// Repository path of the shipped station file (its text is embedded in the binary; errors in it
    /// name this path).
    pub fn default_path() -> PathBuf {
        PathBuf::from("specs/stations/iss.json")
    }

    /// Loads the shipped ISS model.
    pub fn default_iss() -> Result<Station, LoadError> {
        Station::parse(include_str!("../../specs/stations/iss.json"), &Station::default_path())
    }

    /// Loads a station JSON file (see `specs/stations/iss.json`).
    pub fn load(path: &Path) -> Result<Station, LoadError> {
        Station::parse(&read_text(path)?, path)
    }

    /// Parses the text of a station file; errors name `path`.
    pub fn parse(text: &str, path: &Path) -> Result<Station, LoadError> {
        let f: StationFile = parse_json(text, path)?;
        let mut modules: Vec<Module> = Vec::new();
        for m in f.modules {
            let id = m.id.to_lowercase();
            if id.is_empty() || modules.iter().any(|o| o.id == id) {
                return Err(LoadError::invalid(
                    path,
                    format!("module id {id:?} is empty or repeated"),
                ));
            }
            let boxes = m
                .keepin_boxes
                .iter()
                .map(|b| aabb(path, &id, b.min_m, b.max_m))
                .collect::<Result<Vec<_>, _>>()?;
            if boxes.is_empty() || !all_finite(&m.centroid_m) {
                return Err(LoadError::invalid(
                    path,
                    format!("module {id}: needs boxes and a centroid"),
                ));
            }
            modules.push(Module {
                id,
                name: m.name,
                synonyms: m.synonyms.iter().map(|s| s.to_lowercase()).collect(),
                keepin_boxes: boxes,
                centroid_iss: Vector3::from(m.centroid_m),
            });
        }
        let mut hatches = Vec::new();
        for h in f.hatches {
            let ids = h.modules.clone().map(|s| s.to_lowercase());
            for id in &ids {
                if !modules.iter().any(|m| &m.id == id) {
                    return Err(LoadError::invalid(path, format!("hatch names unknown module {id}")));
                }
            }
            let axis = match h.axis.as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => {
                    return Err(LoadError::invalid(
                        path,
                        format!("hatch axis {other:?} is not x, y or z"),
                    ));
                }
            };
            if !all_finite(&h.centre_m) {
                return Err(LoadError::invalid(path, "hatch centre is not finite"));
            }
            hatches.push(Hatch {
                passage: aabb(path, "hatch", h.min_m, h.max_m)?,
                modules: ids,
                centre_iss: Vector3::from(h.centre_m),
                axis,
            });
        }
        if !(f.robot_collision_radius_m.is_finite() && f.robot_collision_radius_m >= 0.0) {
            return Err(LoadError::invalid(path, "robot_collision_radius_m must be >= 0"));
        }
        Ok(Station {
            modules,
            hatches,
            robot_collision_radius_m: f.robot_collision_radius_m,
        })
    }

    /// A module by id or synonym (case-insensitive).
    pub fn module(&self, name: &str) -> Option<&Module> {
        let n = name.to_lowercase();
        self.modules
            .iter()
            .find(|m| m.id == n)
            .or_else(|| self.modules.iter().find(|m| m.synonyms.contains(&n)))
    }

    /// Centroid of a module by id or synonym.
    pub fn centroid(&self, name: &str) -> Option<Vector3<f64>> {
        self.module(name).map(|m| m.centroid_iss)
    }

    /// The hatch joining two modules (ids or synonyms, either order).
    pub fn hatch_between(&self, a: &str, b: &str) -> Option<&Hatch> {
        let (a, b) = (&self.module(a)?.id, &self.module(b)?.id);
        self.hatches
            .iter()
            .find(|h| (&h.modules[0] == a && &h.modules[1] == b) || (&h.modules[0] == b && &h.modules[1] == a))
    }

    /// True when `p` lies in some keep-in box.
    pub fn contains_point(&self, p: &Vector3<f64>) -> bool {
        self.modules.iter().flat_map(|m| &m.keepin_boxes).any(|b| b.contains(p))
    }

    /// Keep-in check for a robot of radius `radius_m` centred at `p`: the centre and the 26
    /// points at distance `radius_m` along the box axes, edge and corner diagonals must each lie
    /// in some keep-in box (the union of boxes is not convex, so no single box need hold all).
    pub fn is_free(&self, p: &Vector3<f64>, radius_m: f64) -> bool {
        // Fast path: one box holds the whole sphere.
        let r = Vector3::repeat(radius_m);
        let inside_one = self.modules.iter().flat_map(|m| &m.keepin_boxes).any(|b| {
            Aabb {
                min_iss: b.min_iss + r,
                max_iss: b.max_iss - r,
            }
            .contains(p)
        });
        if inside_one {
            return true;
        }
        if !self.contains_point(p) {
            return false;
        }
        for dx in -1i32..=1 {
            for dy in -1i32..=1 {
                for dz in -1i32..=1 {
                    if (dx, dy, dz) == (0, 0, 0) {
                        continue;
                    }
                    let d = Vector3::new(dx as f64, dy as f64, dz as f64).normalize() * radius_m;
                    if !self.contains_point(&(p + d)) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// The module whose centroid is nearest to `p`.
    pub fn nearest_module(&self, p: &Vector3<f64>) -> Option<&Module> {
        self.modules
            .iter()
            .min_by(|a, b| (a.centroid_iss - p).norm().total_cmp(&(b.centroid_iss - p).norm()))
    }

    /// The sensed region: the module whose centroid is within [`SENSOR_RADIUS_M`] of `p`; when
    /// two qualify (Node 3 and the Cupola overlap) the nearer centroid wins. `None` between modules.
    pub fn sensed_module(&self, p: &Vector3<f64>) -> Option<&Module> {
        self.nearest_module(p)
            .filter(|m| (m.centroid_iss - p).norm() <= SENSOR_RADIUS_M)
    }

    /// The point on `module`'s side of hatch `h` where a crossing along the hatch's axis begins
    /// or ends: the passage centre offset along the axis toward the module's centroid by half
    /// the axial distance to it, at most 1.2 m.
    pub fn approach(&self, h: &Hatch, module: &str) -> Option<Vector3<f64>> {
        let centroid = self.centroid(module)?;
        let (c, k) = (h.centre_iss, h.axis);
        let d = centroid[k] - c[k];
        let mut p = c;
        p[k] += d.signum() * (0.5 * d.abs()).min(1.2);
        Some(p)
    }

    /// Waypoints from module `from`'s centroid through the hatch to module `to`'s centroid,
    /// crossing the hatch along its axis: a point on each side of the passage centre
    /// ([`Station::approach`]). `None` when no hatch joins the modules. The first point is
    /// `from`'s centroid.
    pub fn route(&self, from: &str, to: &str) -> Option<Vec<Vector3<f64>>> {
        let h = self.hatch_between(from, to)?;
        Some(vec![
            self.centroid(from)?,
            self.approach(h, from)?,
            h.centre_iss,
            self.approach(h, to)?,
            self.centroid(to)?,
        ])
    }

    /// Waypoints of one move, hatch to hatch: through the hatch from `from` into `to` (its two
    /// [`Station::approach`] points and its centre), then, when the robot will go on from `to`
    /// to `then` through another hatch, to that hatch's approach point on `to`'s side;
    /// otherwise (no `then`, or `then` is `from`: the robot will come straight back through
    /// the hatch it entered by, and turns at the goal point) to `goal_iss`, the goal point
    /// in `to`. Where the straight line between the
    /// two approach points inside `to` is not free for a robot of `radius_m`, the path goes
    /// through `to`'s centroid. `None` when no hatch joins `from` and `to`.
    pub fn passage(
        &self,
        from: &str,
        to: &str,
        then: Option<&str>,
        goal_iss: Vector3<f64>,
        radius_m: f64,
    ) -> Option<Vec<Vector3<f64>>> {
        let h = self.hatch_between(from, to)?;
        let inside = self.approach(h, to)?;
        let mut points = vec![self.approach(h, from)?, h.centre_iss, inside];
        match then
            .filter(|t| *t != from)
            .and_then(|t| Some((self.hatch_between(to, t)?, t)))
        {
            Some((next, _)) => {
                let exit = self.approach(next, to)?;
                if !self.segment_free(&inside, &exit, radius_m) {
                    points.push(self.centroid(to)?);
                }
                points.push(exit);
            }
            None => points.push(goal_iss),
        }
        Some(points)
    }

    /// Keep-in check along the straight segment `a`-`b`: [`Station::is_free`] at both ends and
    /// at points at most a fifth of `radius_m` (or 1 cm) apart.
    pub fn segment_free(&self, a: &Vector3<f64>, b: &Vector3<f64>, radius_m: f64) -> bool {
        let step = (radius_m / 5.0).max(0.01);
        let n = ((b - a).norm() / step).ceil().max(1.0) as usize;
        (0..=n).all(|i| self.is_free(&(a + (b - a) * (i as f64 / n as f64)), radius_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_move_that_comes_straight_back_turns_at_the_goal_point() {
        let s = Station::default_iss().unwrap();
        let goal = s.centroid("kibo").unwrap();
        let r = s.robot_collision_radius_m;
        let back = s.passage("harmony", "kibo", Some("harmony"), goal, r).unwrap();
        assert_eq!(back.last(), Some(&goal));
        let through = s.passage("kibo", "harmony", Some("columbus"), goal, r).unwrap();
        let exit = s.approach(s.hatch_between("harmony", "columbus").unwrap(), "harmony");
        assert_eq!(through.last(), exit.as_ref());
    }

    #[test]
    fn seven_modules_six_hatches() {
        let s = Station::default_iss().unwrap();
        let ids: Vec<_> = s.modules.iter().map(|m| m.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "destiny",
                "unity",
                "harmony",
                "tranquility",
                "columbus",
                "kibo",
                "cupola"
            ]
        );
        assert_eq!(s.hatches.len(), 6);
        assert_eq!(s.module("JEM").unwrap().id, "kibo");
        assert_eq!(s.module("node 2").unwrap().id, "harmony");
        assert_eq!(s.centroid("kibo").unwrap(), Vector3::new(10.9303, -7.2954, 4.8506));
        assert!(s.hatch_between("harmony", "kibo").is_some());
        assert!(s.hatch_between("kibo", "harmony").is_some());
        assert!(s.hatch_between("kibo", "columbus").is_none());
        assert!(s.hatch_between("kibo", "nowhere").is_none());
    }

    #[test]
    fn centroids_and_routes_are_inside_keepin() {
        let s = Station::default_iss().unwrap();
        let r = s.robot_collision_radius_m;
        for m in &s.modules {
            assert!(s.is_free(&m.centroid_iss, r), "{}", m.id);
            assert_eq!(s.sensed_module(&m.centroid_iss).unwrap().id, m.id);
        }
        for h in &s.hatches {
            let pts = s.route(&h.modules[0], &h.modules[1]).unwrap();
            for w in pts.windows(2) {
                for i in 0..=100 {
                    let p = w[0] + (w[1] - w[0]) * (i as f64 / 100.0);
                    assert!(s.is_free(&p, r), "{:?} at {p:?}", h.modules);
                }
            }
        }
    }

    #[test]
    fn keepin_rejects_walls() {
        let s = Station::default_iss().unwrap();
        // Straight line from Columbus to Kibo leaves the station.
        assert!(!s.contains_point(&Vector3::new(10.9, 0.0, 8.0)));
        let near_wall = Vector3::new(10.9, 7.2, 4.85); // Columbus box y max 7.335
        assert!(s.contains_point(&near_wall) && !s.is_free(&near_wall, 0.25));
    }

    #[test]
    fn bad_station_files_are_errors() {
        let dir = std::env::temp_dir().join(format!("specrepair-station-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.json");
        std::fs::write(&f, r#"{"robot_collision_radius_m":0.25,"modules":[],"hatches":[{"modules":["a","b"],"centre_m":[0,0,0],"min_m":[0,0,0],"max_m":[1,1,1],"axis":"x"}]}"#).unwrap();
        let e = Station::load(&f).unwrap_err();
        assert!(
            e.to_string().contains("s.json") && e.to_string().contains("unknown module"),
            "{e}"
        );
        std::fs::write(&f, "{").unwrap();
        assert!(matches!(Station::load(&f), Err(LoadError::Parse { .. })));
    }
}
