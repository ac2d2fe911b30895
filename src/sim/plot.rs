//! SVG top view (ISS x-y plane, looking along +z: x to the right, y down) of the station's
//! keep-in boxes and a recorded trajectory, marking where the nearest-module proposition changed.

use std::fmt::Write as _;

use nalgebra::Vector3;

use super::station::Station;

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
const MARGIN_PX: f64 = 20.0;

/// Renders the station outline and the path in `trajectory_csv` (columns `x_iss_m`, `y_iss_m`,
/// `z_iss_m`, as written by `PhysicalPlant::csv`) as an SVG document.
pub fn plot_svg(station: &Station, trajectory_csv: &str) -> Result<String, PlotError> {
    let mut lines = trajectory_csv.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or(PlotError::Empty)?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| PlotError::MissingColumn(name.to_string()))
    };
    let (cx, cy, cz) = (col("x_iss_m")?, col("y_iss_m")?, col("z_iss_m")?);
    let mut points = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        let get = |c: usize| -> Result<f64, PlotError> {
            let bad = |reason: String| PlotError::BadRow {
                line: k + 2,
                reason,
            };
            let f = fields
                .get(c)
                .ok_or_else(|| bad(format!("missing field {}", c + 1)))?;
            let v: f64 = f
                .trim()
                .parse()
                .map_err(|_| bad(format!("{f:?} is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("{f:?} is not finite")))
            }
        };
        points.push(Vector3::new(get(cx)?, get(cy)?, get(cz)?));
    }
    if points.is_empty() {
        return Err(PlotError::Empty);
    }
    // Extent: all boxes and points.
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for b in station.modules.iter().flat_map(|m| &m.keepin_boxes) {
        lo = lo.inf(&b.min_iss);
        hi = hi.sup(&b.max_iss);
    }
    for p in &points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let sx = |x: f64| MARGIN_PX + (x - lo.x) * PX_PER_M;
    let sy = |y: f64| MARGIN_PX + (y - lo.y) * PX_PER_M;
    let (w, h) = (
        (hi.x - lo.x) * PX_PER_M + 2.0 * MARGIN_PX,
        (hi.y - lo.y) * PX_PER_M + 2.0 * MARGIN_PX,
    );
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    let _ = writeln!(
        svg,
        "<title>ISS top view (x right, y down), keep-in boxes and robot path</title>"
    );
    let _ = writeln!(
        svg,
        r##"<rect width="100%" height="100%" fill="#ffffff"/>"##
    );
    for m in &station.modules {
        let _ = writeln!(svg, r#"<g id="module-{}">"#, m.id);
        for b in &m.keepin_boxes {
            let _ = writeln!(
                svg,
                r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#e8eef7" stroke="#5a6b85" stroke-width="1"/>"##,
                sx(b.min_iss.x),
                sy(b.min_iss.y),
                (b.max_iss.x - b.min_iss.x) * PX_PER_M,
                (b.max_iss.y - b.min_iss.y) * PX_PER_M
            );
        }
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="12" fill="#33415c" text-anchor="middle">{}</text>"##,
            sx(m.centroid_iss.x),
            sy(m.centroid_iss.y) - 8.0,
            m.id
        );
        let _ = writeln!(svg, "</g>");
    }
    let mut path = String::new();
    for (k, p) in points.iter().enumerate() {
        let _ = write!(
            path,
            "{}{:.1},{:.1} ",
            if k == 0 { "M" } else { "L" },
            sx(p.x),
            sy(p.y)
        );
    }
    let _ = writeln!(
        svg,
        r##"<path d="{}" fill="none" stroke="#c0392b" stroke-width="2"/>"##,
        path.trim_end()
    );
    let mut last: Option<&str> = None;
    for p in &points {
        let near = station.nearest_module(p).map(|m| m.id.as_str());
        if near != last {
            if let Some(id) = near {
                let _ = writeln!(
                    svg,
                    r##"<circle cx="{:.1}" cy="{:.1}" r="5" fill="#f39c12" stroke="#000000"><title>nearest module: {id}</title></circle>"##,
                    sx(p.x),
                    sy(p.y)
                );
            }
            last = near;
        }
    }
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
