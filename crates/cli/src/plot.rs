//! Heat maps of I_av over a plane (the thesis's Figs. 45–48, its Matlab `plot_index`), as SVG,
//! and generic grid heat maps for workspace maps and placements.

use optimiser::layout::grid::{ExclusionBox, PlaneMap};
use optimiser::layout::Optimum;
use plotters::prelude::*;

/// What to draw on one map.
pub(crate) struct MapPicture<'a> {
    /// The plane's map.
    pub map: &'a PlaneMap,
    /// `velocity` or `force` (which index of each cell to colour by).
    pub index: &'a str,
    /// Title line.
    pub title: String,
    /// Exclusion zones (outlined).
    pub exclusions: &'a [ExclusionBox],
    /// Grid optimum.
    pub grid_optimum: Option<Optimum>,
    /// Refined optimum.
    pub refined_optimum: Option<Optimum>,
}

/// Renders the heat map to an SVG string.
pub(crate) fn heat_map_svg(p: &MapPicture<'_>) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 520)).into_drawing_area();
        draw(&root, p).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    p: &MapPicture<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(760);
    let m = p.map;
    let step_x = if m.xs.len() > 1 {
        m.xs[1] - m.xs[0]
    } else {
        0.1
    };
    let step_y = if m.ys.len() > 1 {
        m.ys[1] - m.ys[0]
    } else {
        0.1
    };
    let (x0, x1) = (m.xs[0] - step_x / 2.0, m.xs[m.xs.len() - 1] + step_x / 2.0);
    let (y0, y1) = (m.ys[0] - step_y / 2.0, m.ys[m.ys.len() - 1] + step_y / 2.0);
    let x_lo = x0.min(-0.1);
    let y_lo = y0.min(-0.1);
    let mut chart = ChartBuilder::on(&main)
        .caption(&p.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(x_lo..x1, y_lo..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m), patient's right →")
        .y_desc("y (m), forward")
        .label_style(("sans-serif", 14))
        .draw()?;
    let value = |c: &optimiser::layout::grid::Cell| {
        if p.index == "force" {
            c.scores.force
        } else {
            c.scores.velocity
        }
    };
    chart.draw_series(m.cells.iter().map(|c| {
        let (x, y) = (c.base[0], c.base[1]);
        let colour = if c.excluded {
            RGBColor(200, 200, 200)
        } else {
            colour_map(value(c))
        };
        Rectangle::new(
            [
                (x - step_x / 2.0, y - step_y / 2.0),
                (x + step_x / 2.0, y + step_y / 2.0),
            ],
            colour.filled(),
        )
    }))?;
    // Cells where the collision check scored some closed pose 0: struck through.
    let struck: Vec<_> = m
        .cells
        .iter()
        .filter(|c| c.clearance.is_some_and(|f| f.infeasible_poses > 0))
        .collect();
    if !struck.is_empty() {
        chart
            .draw_series(struck.iter().map(|c| {
                let (x, y) = (c.base[0], c.base[1]);
                PathElement::new(
                    vec![
                        (x - step_x / 2.0, y - step_y / 2.0),
                        (x + step_x / 2.0, y + step_y / 2.0),
                    ],
                    BLACK.stroke_width(1),
                )
            }))?
            .label("some poses inside the clearance margin (scored 0)")
            .legend(|(x, y)| PathElement::new(vec![(x, y + 5), (x + 14, y - 5)], BLACK));
    }
    for e in p.exclusions {
        let clip = |v: f64, lo: f64, hi: f64| v.clamp(lo, hi);
        let (ex0, ex1) = (clip(e.x.0, x_lo, x1), clip(e.x.1, x_lo, x1));
        let (ey0, ey1) = (clip(e.y.0, y_lo, y1), clip(e.y.1, y_lo, y1));
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(ex0, ey0), (ex1, ey1)],
                BLACK.stroke_width(2),
            )))?
            .label("exclusion zone")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], BLACK.stroke_width(2)));
    }
    chart
        .draw_series(std::iter::once(Circle::new((0.0, 0.0), 7, RED.filled())))?
        .label("patient's shoulder (origin)")
        .legend(|(x, y)| Circle::new((x + 7, y), 5, RED.filled()));
    if let Some(g) = p.grid_optimum {
        chart
            .draw_series(std::iter::once(Cross::new(
                (g.base[0], g.base[1]),
                8,
                BLACK.stroke_width(3),
            )))?
            .label(format!(
                "grid optimum {:.4} at ({:.2}, {:.2})",
                g.value, g.base[0], g.base[1]
            ))
            .legend(|(x, y)| Cross::new((x + 7, y), 5, BLACK.stroke_width(3)));
    }
    if let Some(r) = p.refined_optimum {
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (r.base[0], r.base[1]),
                9,
                MAGENTA.filled(),
            )))?
            .label(format!(
                "refined optimum {:.4} at ({:.3}, {:.3}, z {:.3})",
                r.value, r.base[0], r.base[1], r.base[2]
            ))
            .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, MAGENTA.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    // Colour bar 0…1.
    let mut cb = ChartBuilder::on(&bar)
        .caption("I_av", ("sans-serif", 16))
        .margin_top(10)
        .margin_bottom(52)
        .margin_right(40)
        .y_label_area_size(0)
        .right_y_label_area_size(40)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_style(("sans-serif", 14))
        .draw()?;
    cb.draw_series((0..100).map(|i| {
        let v = i as f64 / 100.0;
        Rectangle::new([(0.0, v), (1.0, v + 0.01)], colour_map(v + 0.005).filled())
    }))?;
    Ok(())
}

/// A perceptually ordered dark-blue → teal → yellow map for values in [0, 1] (viridis-like).
fn colour_map(v: f64) -> RGBColor {
    const STOPS: [(f64, (u8, u8, u8)); 5] = [
        (0.0, (68, 1, 84)),
        (0.25, (59, 82, 139)),
        (0.5, (33, 145, 140)),
        (0.75, (94, 201, 98)),
        (1.0, (253, 231, 37)),
    ];
    let v = v.clamp(0.0, 1.0);
    for w in STOPS.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if v <= b {
            let t = (v - a) / (b - a);
            let mix = |p: u8, q: u8| (p as f64 + t * (q as f64 - p as f64)).round() as u8;
            return RGBColor(mix(ca.0, cb.0), mix(ca.1, cb.1), mix(ca.2, cb.2));
        }
    }
    RGBColor(253, 231, 37)
}

/// A generic heat map of values on a regular grid (x-outer order; `None` = unreachable, grey),
/// with optional polylines drawn over it.
pub(crate) struct GridPicture<'a> {
    /// Title line.
    pub title: String,
    /// Grid x values.
    pub xs: &'a [f64],
    /// Grid y values.
    pub ys: &'a [f64],
    /// `xs.len()·ys.len()` values, index `ix·ys.len() + iy`.
    pub values: &'a [Option<f64>],
    /// Axis labels.
    pub x_label: &'a str,
    /// Axis labels.
    pub y_label: &'a str,
    /// Colour-bar caption.
    pub value_label: &'a str,
    /// Polylines `(points, legend)`, drawn over the map (the axes grow to include them).
    pub lines: Vec<(Vec<(f64, f64)>, String)>,
    /// Markers `(point, legend)`.
    pub markers: Vec<((f64, f64), String)>,
}

/// Renders a [`GridPicture`] to SVG; colours span the values' range.
pub(crate) fn grid_heat_map_svg(p: &GridPicture<'_>) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 620)).into_drawing_area();
        draw_grid(&root, p).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    p: &GridPicture<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(760);
    let sx = if p.xs.len() > 1 {
        p.xs[1] - p.xs[0]
    } else {
        0.05
    };
    let sy = if p.ys.len() > 1 {
        p.ys[1] - p.ys[0]
    } else {
        0.05
    };
    let (mut x0, mut x1) = (p.xs[0] - sx / 2.0, p.xs[p.xs.len() - 1] + sx / 2.0);
    let (mut y0, mut y1) = (p.ys[0] - sy / 2.0, p.ys[p.ys.len() - 1] + sy / 2.0);
    for &(x, y) in p.lines.iter().flat_map(|(pts, _)| pts.iter()) {
        x0 = x0.min(x - sx);
        x1 = x1.max(x + sx);
        y0 = y0.min(y - sy);
        y1 = y1.max(y + sy);
    }
    let vmax = p
        .values
        .iter()
        .flatten()
        .copied()
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let mut chart = ChartBuilder::on(&main)
        .caption(&p.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(p.x_label)
        .y_desc(p.y_label)
        .label_style(("sans-serif", 14))
        .draw()?;
    chart.draw_series(p.values.iter().enumerate().map(|(i, v)| {
        let (ix, iy) = (i / p.ys.len(), i % p.ys.len());
        let (x, y) = (p.xs[ix], p.ys[iy]);
        let c = v.map_or(RGBColor(215, 215, 215), |v| colour_map(v / vmax));
        Rectangle::new(
            [(x - sx / 2.0, y - sy / 2.0), (x + sx / 2.0, y + sy / 2.0)],
            c.filled(),
        )
    }))?;
    for (k, (pts, label)) in p.lines.iter().enumerate() {
        let colour = if k == 0 { RED } else { WHITE };
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(3)))?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(3))
            });
    }
    for (pt, label) in &p.markers {
        chart
            .draw_series(std::iter::once(Cross::new(*pt, 8, BLACK.stroke_width(3))))?
            .label(label.clone())
            .legend(|(x, y)| Cross::new((x + 7, y), 5, BLACK.stroke_width(3)));
    }
    if !p.lines.is_empty() || !p.markers.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    let mut cb = ChartBuilder::on(&bar)
        .caption(p.value_label, ("sans-serif", 14))
        .margin_top(10)
        .margin_bottom(52)
        .margin_right(40)
        .y_label_area_size(0)
        .right_y_label_area_size(44)
        .build_cartesian_2d(0.0..1.0, 0.0..vmax)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_style(("sans-serif", 13))
        .draw()?;
    cb.draw_series((0..100).map(|i| {
        let v = i as f64 / 100.0;
        Rectangle::new(
            [(0.0, v * vmax), (1.0, (v + 0.01) * vmax)],
            colour_map(v + 0.005).filled(),
        )
    }))?;
    Ok(())
}

/// Joint torques along a placed trajectory: one curve per joint against the sample, the best
/// placement solid and the worst feasible one dashed (CAD&A 2023's validation figure).
pub(crate) struct TorquePicture {
    /// Title line.
    pub title: String,
    /// Joint names, for the legend.
    pub joints: Vec<String>,
    /// Per sample, the torque of each joint (N m), along the best placement.
    pub best: Vec<Vec<f64>>,
    /// The same along the worst feasible placement.
    pub worst: Vec<Vec<f64>>,
}

/// Renders [`TorquePicture`] to an SVG string.
pub(crate) fn torques_svg(p: &TorquePicture) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 520)).into_drawing_area();
        draw_torques(&root, p).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

fn draw_torques<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    p: &TorquePicture,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let samples = p.best.len().max(p.worst.len()).max(2);
    let all = p.best.iter().chain(&p.worst).flatten();
    let (lo, hi) = all.fold((0.0f64, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let pad = ((hi - lo) * 0.05).max(1e-3);
    let mut chart = ChartBuilder::on(root)
        .caption(&p.title, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..(samples - 1) as f64, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("sample")
        .y_desc("joint torque (N m)")
        .draw()?;
    for (i, name) in p.joints.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let line = |rows: &Vec<Vec<f64>>| -> Vec<(f64, f64)> {
            rows.iter()
                .enumerate()
                .map(|(k, t)| (k as f64, t[i]))
                .collect()
        };
        chart
            .draw_series(LineSeries::new(line(&p.best), colour.stroke_width(2)))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour));
        chart.draw_series(DashedLineSeries::new(
            line(&p.worst),
            4,
            3,
            colour.stroke_width(1),
        ))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
