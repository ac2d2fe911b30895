//! SVG drawing of a recorded trajectory over the station: a top view (ISS x-y plane, looking
//! along +z: x to the right, y down) and a side view (x-z plane, looking along -y: x to the
//! right, z down), with axes in metres, a scale bar, keep-in boxes, hatches, start and end
//! markers and each region event labelled with its time.

use std::fmt::Write as _;

use nalgebra::Vector3;

use super::station::{Aabb, Station};

/// Why a trajectory CSV could not be plotted.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The header lacks a required column.
    #[error("trajectory CSV has no column {0:?}")]
    MissingColumn(String),
    /// A data row is malformed.
    #[error("trajectory CSV line {line}: {reason}")]
    BadRow {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The CSV has no data rows.
    #[error("trajectory CSV has no data rows")]
    Empty,
}

const PX_PER_M: f64 = 40.0;
/// Room left of a view for the vertical axis labels \[px\].
const LEFT_PX: f64 = 56.0;
/// Room right of a view \[px\].
const RIGHT_PX: f64 = 110.0;
/// Room above a view for its title \[px\].
const TITLE_PX: f64 = 30.0;
/// Room below a view for the horizontal axis and the scale bar \[px\].
const BOTTOM_PX: f64 = 58.0;
/// Axis tick spacing \[m\].
const TICK_M: f64 = 2.0;
/// Length of the scale bar \[m\].
const SCALE_BAR_M: f64 = 2.0;

/// One recorded sample of the trajectory CSV.
struct Sample {
    time_s: Option<f64>,
    position_iss: Vector3<f64>,
    region: Option<String>,
}

/// Reads the columns `x_iss_m`, `y_iss_m`, `z_iss_m` (required), `time_s` and `region`
/// (optional) of a trajectory CSV.
fn samples(trajectory_csv: &str) -> Result<Vec<Sample>, PlotError> {
    let mut lines = trajectory_csv.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or(PlotError::Empty)?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let need = |name: &str| col(name).ok_or_else(|| PlotError::MissingColumn(name.to_string()));
    let (cx, cy, cz) = (need("x_iss_m")?, need("y_iss_m")?, need("z_iss_m")?);
    let (ct, cr) = (col("time_s"), col("region"));
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        let bad = |reason: String| PlotError::BadRow { line: k + 2, reason };
        let get = |c: usize| -> Result<f64, PlotError> {
            let f = fields.get(c).ok_or_else(|| bad(format!("missing field {}", c + 1)))?;
            let v: f64 = f.trim().parse().map_err(|_| bad(format!("{f:?} is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("{f:?} is not finite")))
            }
        };
        let region = match cr {
            Some(c) => Some(
                fields
                    .get(c)
                    .ok_or_else(|| bad(format!("missing field {}", c + 1)))?
                    .trim()
                    .to_string(),
            ),
            None => None,
        };
        out.push(Sample {
            time_s: ct.map(get).transpose()?,
            position_iss: Vector3::new(get(cx)?, get(cy)?, get(cz)?),
            region,
        });
    }
    if out.is_empty() {
        return Err(PlotError::Empty);
    }
    Ok(out)
}

/// Where a region event happened: the first sample of each run of equal sensed regions (the
/// CSV's `region` column, the executor's 2.0 m rule), or of the nearest module when the CSV has
/// no such column.
struct RegionEvent {
    index: usize,
    region: String,
}

fn region_events(station: &Station, samples: &[Sample]) -> Vec<RegionEvent> {
    let mut events: Vec<RegionEvent> = Vec::new();
    for (index, s) in samples.iter().enumerate() {
        let region = match &s.region {
            Some(r) => Some(r.clone()),
            None => station.nearest_module(&s.position_iss).map(|m| m.id.clone()),
        };
        if let Some(region) = region
            && events.last().is_none_or(|e| e.region != region)
        {
            events.push(RegionEvent { index, region });
        }
    }
    events
}

/// Labels already placed in a view, as boxes \[px\], so that later ones can avoid them.
#[derive(Default)]
struct Labels {
    boxes: Vec<(f64, f64, f64, f64)>,
}

impl Labels {
    /// Approximate box of `text` at font size 11 with its baseline at `y`, starting at `x`
    /// (`end`: ending at `x`).
    fn extent(text: &str, x: f64, y: f64, end: bool) -> (f64, f64, f64, f64) {
        let w = 6.2 * text.chars().count() as f64;
        let x0 = if end { x - w } else { x };
        (x0, y - 11.0, x0 + w, y + 2.0)
    }

    /// The first baseline among `y + dy` for the offsets 0, +13, -13, +26, ... px whose box
    /// meets no placed label; it is placed.
    fn place(&mut self, text: &str, x: f64, y: f64, end: bool) -> f64 {
        let free = |b: &(f64, f64, f64, f64), boxes: &[(f64, f64, f64, f64)]| {
            boxes
                .iter()
                .all(|o| b.2 <= o.0 || o.2 <= b.0 || b.3 <= o.1 || o.3 <= b.1)
        };
        let mut chosen = y;
        for k in 0..24 {
            let dy = 13.0 * ((k + 1) / 2) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
            let b = Labels::extent(text, x, y + dy, end);
            if free(&b, &self.boxes) {
                chosen = y + dy;
                break;
            }
        }
        self.boxes.push(Labels::extent(text, x, chosen, end));
        chosen
    }
}

/// One projection of the station: which ISS axes run right and down on the page.
struct View {
    title: &'static str,
    right: usize,
    down: usize,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    top_px: f64,
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

impl View {
    fn px(&self, p: &Vector3<f64>) -> (f64, f64) {
        (
            LEFT_PX + (p[self.right] - self.lo[self.right]) * PX_PER_M,
            self.top_px + TITLE_PX + (p[self.down] - self.lo[self.down]) * PX_PER_M,
        )
    }

    fn width_px(&self) -> f64 {
        (self.hi[self.right] - self.lo[self.right]) * PX_PER_M
    }

    fn height_px(&self) -> f64 {
        (self.hi[self.down] - self.lo[self.down]) * PX_PER_M
    }

    /// Total height of the view with its title and axes \[px\].
    fn outer_height_px(&self) -> f64 {
        TITLE_PX + self.height_px() + BOTTOM_PX
    }

    fn rect(&self, svg: &mut String, b: &Aabb, style: &str, title: &str) {
        let (x0, y0) = self.px(&b.min_iss);
        let (x1, y1) = self.px(&b.max_iss);
        let _ = writeln!(
            svg,
            r#"<rect x="{x0:.1}" y="{y0:.1}" width="{:.1}" height="{:.1}" {style}><title>{title}</title></rect>"#,
            x1 - x0,
            y1 - y0
        );
    }

    /// Frame, ticks every [`TICK_M`] with labels in metres, axis names, scale bar.
    fn axes(&self, svg: &mut String) {
        let (x0, y0) = (LEFT_PX, self.top_px + TITLE_PX);
        let (w, h) = (self.width_px(), self.height_px());
        let _ = writeln!(
            svg,
            r##"<text x="{x0:.1}" y="{:.1}" font-family="sans-serif" font-size="14" font-weight="bold" fill="#222222">{}</text>"##,
            self.top_px + 20.0,
            self.title
        );
        let _ = writeln!(
            svg,
            r##"<rect x="{x0:.1}" y="{y0:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#888888" stroke-width="1"/>"##
        );
        let ticks = |lo: f64, hi: f64| {
            let first = (lo / TICK_M).ceil() as i64;
            let last = (hi / TICK_M).floor() as i64;
            (first..=last).map(|k| k as f64 * TICK_M).collect::<Vec<f64>>()
        };
        for v in ticks(self.lo[self.right], self.hi[self.right]) {
            let x = x0 + (v - self.lo[self.right]) * PX_PER_M;
            let _ = writeln!(
                svg,
                r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#888888"/><text x="{x:.1}" y="{:.1}" font-family="sans-serif" font-size="11" fill="#444444" text-anchor="middle">{v:.0}</text>"##,
                y0 + h,
                y0 + h + 5.0,
                y0 + h + 17.0
            );
        }
        for v in ticks(self.lo[self.down], self.hi[self.down]) {
            let y = y0 + (v - self.lo[self.down]) * PX_PER_M;
            let _ = writeln!(
                svg,
                r##"<line x1="{:.1}" y1="{y:.1}" x2="{x0:.1}" y2="{y:.1}" stroke="#888888"/><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" fill="#444444" text-anchor="end">{v:.0}</text>"##,
                x0 - 5.0,
                x0 - 8.0,
                y + 4.0
            );
        }
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="12" fill="#444444" text-anchor="middle">{} [m] (ISS)</text>"##,
            x0 + w / 2.0,
            y0 + h + 32.0,
            AXIS_NAMES[self.right]
        );
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="12" fill="#444444" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">{} [m] (ISS)</text>"##,
            x0 - 38.0,
            y0 + h / 2.0,
            x0 - 38.0,
            y0 + h / 2.0,
            AXIS_NAMES[self.down]
        );
        // Scale bar, bottom right.
        let (bx1, by) = (x0 + w, y0 + h + 44.0);
        let bx0 = bx1 - SCALE_BAR_M * PX_PER_M;
        let _ = writeln!(
            svg,
            r##"<g id="scale-bar"><line x1="{bx0:.1}" y1="{by:.1}" x2="{bx1:.1}" y2="{by:.1}" stroke="#000000" stroke-width="3"/><line x1="{bx0:.1}" y1="{:.1}" x2="{bx0:.1}" y2="{:.1}" stroke="#000000"/><line x1="{bx1:.1}" y1="{:.1}" x2="{bx1:.1}" y2="{:.1}" stroke="#000000"/><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" fill="#000000" text-anchor="end">{SCALE_BAR_M:.0} m</text></g>"##,
            by - 4.0,
            by + 4.0,
            by - 4.0,
            by + 4.0,
            bx0 - 6.0,
            by + 4.0
        );
    }

    fn draw(&self, svg: &mut String, station: &Station, samples: &[Sample], events: &[RegionEvent]) {
        let _ = writeln!(svg, r#"<g id="{}">"#, self.title.split(' ').next().unwrap_or("view"));
        self.axes(svg);
        for m in &station.modules {
            for b in &m.keepin_boxes {
                self.rect(
                    svg,
                    b,
                    r##"fill="#e8eef7" stroke="#5a6b85" stroke-width="1""##,
                    &format!("{} keep-in box", m.id),
                );
            }
        }
        for h in &station.hatches {
            self.rect(
                svg,
                &h.passage,
                r##"class="hatch" fill="#f7d774" stroke="#9a7b00" stroke-width="1.5""##,
                &format!("hatch {} - {}", h.modules[0], h.modules[1]),
            );
            let (x, y) = self.px(&h.centre_iss);
            let _ = writeln!(
                svg,
                r##"<path d="M{:.1},{y:.1} L{x:.1},{:.1} L{:.1},{y:.1} L{x:.1},{:.1} Z" fill="#9a7b00"/>"##,
                x - 3.0,
                y - 3.0,
                x + 3.0,
                y + 3.0
            );
        }
        let mut labels = Labels::default();
        for m in &station.modules {
            let (x, y) = self.px(&m.centroid_iss);
            let x0 = x - 3.1 * m.id.chars().count() as f64;
            let label_y = labels.place(&m.id, x0, y - 6.0, false);
            let _ = writeln!(
                svg,
                r##"<circle cx="{x:.1}" cy="{y:.1}" r="2" fill="#33415c"/><text x="{x0:.1}" y="{label_y:.1}" font-family="sans-serif" font-size="12" fill="#33415c">{}</text>"##,
                m.id
            );
        }
        let mut path = String::new();
        for (k, s) in samples.iter().enumerate() {
            let (x, y) = self.px(&s.position_iss);
            let _ = write!(path, "{}{x:.1},{y:.1} ", if k == 0 { "M" } else { "L" });
        }
        let _ = writeln!(
            svg,
            r##"<path d="{}" fill="none" stroke="#c0392b" stroke-width="2"/>"##,
            path.trim_end()
        );
        let (sx, sy) = self.px(&samples[0].position_iss);
        let end = &samples[samples.len() - 1];
        let (ex, ey) = self.px(&end.position_iss);
        let end_label = match end.time_s {
            Some(t) => format!("end {t:.1} s"),
            None => "end".to_string(),
        };
        let start_y = labels.place("start", sx - 8.0, sy + 4.0, true);
        let end_y = labels.place(&end_label, ex - 8.0, ey + 16.0, true);
        for e in events {
            let s = &samples[e.index];
            let (x, y) = self.px(&s.position_iss);
            let label = match s.time_s {
                Some(t) => format!("in_{} {t:.1} s", e.region),
                None => format!("in_{}", e.region),
            };
            let label_y = labels.place(&label, x + 6.0, y - 6.0, false);
            let _ = writeln!(
                svg,
                r##"<circle class="event" cx="{x:.1}" cy="{y:.1}" r="4" fill="#f39c12" stroke="#000000"><title>sensed: {}</title></circle><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" fill="#7a4a00">{label}</text>"##,
                e.region,
                x + 6.0,
                label_y
            );
        }
        let _ = writeln!(
            svg,
            r##"<circle class="start" cx="{sx:.1}" cy="{sy:.1}" r="6" fill="#27ae60" stroke="#000000"><title>start</title></circle><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" font-weight="bold" fill="#1e7b45" text-anchor="end">start</text>"##,
            sx - 8.0,
            start_y
        );
        let _ = writeln!(
            svg,
            r##"<rect class="end" x="{:.1}" y="{:.1}" width="10" height="10" fill="#2c3e50" stroke="#000000"><title>end</title></rect><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" font-weight="bold" fill="#2c3e50" text-anchor="end">{end_label}</text>"##,
            ex - 5.0,
            ey - 5.0,
            ex - 8.0,
            end_y
        );
        let _ = writeln!(svg, "</g>");
    }
}

/// Renders the station and the path in `trajectory_csv` as an SVG document with two views:
/// the top view (x right, y starboard down) and the side view (x right, z nadir down), both
/// at the same scale, with axes in metres, a scale bar, the keep-in boxes, the hatches (passage
/// boxes and centres), the module centroids, the path, start and end markers, and each region
/// event labelled with its time. Columns: `x_iss_m`, `y_iss_m`, `z_iss_m` (as written by
/// `PhysicalPlant::csv`); `time_s` and `region` are used when present (without `region`, an
/// event is a change of the nearest module).
pub fn plot_svg(station: &Station, trajectory_csv: &str) -> Result<String, PlotError> {
    let samples = samples(trajectory_csv)?;
    let events = region_events(station, &samples);
    // Extent: all boxes and points, padded to whole metres.
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for b in station.modules.iter().flat_map(|m| &m.keepin_boxes) {
        lo = lo.inf(&b.min_iss);
        hi = hi.sup(&b.max_iss);
    }
    for s in &samples {
        lo = lo.inf(&s.position_iss);
        hi = hi.sup(&s.position_iss);
    }
    let (lo, hi) = (lo.map(|v| v.floor() - 0.5), hi.map(|v| v.ceil() + 0.5));
    let top = View {
        title: "top view (looking along +z, nadir): x right, y (starboard) down",
        right: 0,
        down: 1,
        lo,
        hi,
        top_px: 0.0,
    };
    let side = View {
        title: "side view (looking along -y, to port): x right, z (nadir) down",
        right: 0,
        down: 2,
        lo,
        hi,
        top_px: top.outer_height_px(),
    };
    let w = LEFT_PX + top.width_px() + RIGHT_PX;
    let h = top.outer_height_px() + side.outer_height_px();
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    let _ = writeln!(
        svg,
        "<title>ISS top and side views, keep-in boxes, hatches and robot path (metres, ISS frame)</title>"
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    top.draw(&mut svg, station, &samples, &events);
    side.draw(&mut svg, station, &samples, &events);
    svg.push_str("</svg>\n");
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_problem() {
        let s = Station::default_iss().unwrap();
        assert!(matches!(plot_svg(&s, ""), Err(PlotError::Empty)));
        assert!(matches!(
            plot_svg(&s, "time_s,x_iss_m\n0,1"),
            Err(PlotError::MissingColumn(_))
        ));
        let e = plot_svg(&s, "x_iss_m,y_iss_m,z_iss_m\n1,2,nope\n").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        assert!(matches!(
            plot_svg(&s, "x_iss_m,y_iss_m,z_iss_m\n"),
            Err(PlotError::Empty)
        ));
    }
}
