//! Station drawings without Foxglove: the robot, the patient, the furniture, the cloud and the
//! ellipsoids at one pose, in top (x–y) and side (y–z) view, as SVG.
//!
//! Every solid is drawn as the convex hull of its outline's projection: balls and capsules
//! from circles around their centres in the view plane (exact: a capsule's shadow is a stadium),
//! boxes from their corners, cylinders from their end circles, meshes from their points, an
//! ellipsoid from points on its surface.

use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::{Pose, Vector3};
use manipulability::Ellipsoid;
use plotters::prelude::*;

/// A 2-D outline (view coordinates, m).
type Outline = Vec<(f64, f64)>;

/// A colour, red, green, blue.
type Rgb = (u8, u8, u8);

/// A view: the two world axes drawn as the horizontal and the vertical.
#[derive(Clone, Copy)]
struct View {
    name: &'static str,
    u: usize,
    v: usize,
    labels: (&'static str, &'static str),
}

const TOP: View = View {
    name: "top view",
    u: 0,
    v: 1,
    labels: ("x (m), patient's right →", "y (m), forward"),
};
const SIDE: View = View {
    name: "side view",
    u: 1,
    v: 2,
    labels: ("y (m), forward", "z (m), up"),
};

/// What to draw.
pub(crate) struct StationDrawing {
    /// Title line.
    pub title: String,
    /// Solids in the world frame, with a colour (r, g, b) and an opacity.
    pub solids: Vec<(Solid, (u8, u8, u8), f64)>,
    /// The cloud's targets (world), the current one first.
    pub targets: Vec<Vector3>,
    /// Ellipsoids to outline.
    pub ellipsoids: Vec<EllipsoidMark>,
}

/// An ellipsoid to outline.
pub(crate) struct EllipsoidMark {
    /// Its centre (world).
    pub centre: Vector3,
    /// Its axes and semi-axes.
    pub ellipsoid: Ellipsoid,
    /// Drawn length per unit semi-axis (m).
    pub scale: f64,
    /// Outline colour.
    pub colour: (u8, u8, u8),
}

/// Points whose projection's convex hull is the solid's shadow in a view with axes `u`, `v`.
fn outline(solid: &Solid, u: &Vector3, v: &Vector3) -> Vec<Vector3> {
    let p = &solid.pose;
    let world = |q: &Point3| (p * q).coords;
    let circle = |c: Vector3, r: f64, a: &Vector3, b: &Vector3| -> Vec<Vector3> {
        (0..24)
            .map(|k| {
                let t = f64::from(k) * std::f64::consts::TAU / 24.0;
                c + r * (t.cos() * a + t.sin() * b)
            })
            .collect()
    };
    match &solid.shape {
        Shape::Sphere { radius } => circle(world(&Point3::origin()), *radius, u, v),
        Shape::Capsule { a, b, radius } => {
            let mut pts = circle(world(a), *radius, u, v);
            pts.extend(circle(world(b), *radius, u, v));
            pts
        }
        Shape::Cuboid { size } => {
            let h = size / 2.0;
            (0..8)
                .map(|k| {
                    let s = |bit: u8, v: f64| if k & bit == 0 { -v } else { v };
                    world(&Point3::new(s(1, h.x), s(2, h.y), s(4, h.z)))
                })
                .collect()
        }
        Shape::Cylinder { radius, length } => {
            let (ax, ay) = (p.rotation * Vector3::x(), p.rotation * Vector3::y());
            let mut pts = circle(
                world(&Point3::new(0.0, 0.0, -length / 2.0)),
                *radius,
                &ax,
                &ay,
            );
            pts.extend(circle(
                world(&Point3::new(0.0, 0.0, length / 2.0)),
                *radius,
                &ax,
                &ay,
            ));
            pts
        }
        Shape::ConvexHull { points } => points.iter().map(world).collect(),
    }
}

/// Points on an ellipsoid's surface.
fn ellipsoid_points(c: &Vector3, e: &Ellipsoid, scale: f64) -> Vec<Vector3> {
    let mut pts = Vec::new();
    for i in 0..12 {
        let th = f64::from(i) * std::f64::consts::PI / 11.0;
        for j in 0..24 {
            let ph = f64::from(j) * std::f64::consts::TAU / 24.0;
            let d = [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
            let mut p = *c;
            for ((axis, semi), dk) in e.axes.iter().zip(&e.semi_axes).zip(d) {
                p += axis * (semi * scale * dk);
            }
            pts.push(p);
        }
    }
    pts
}

/// The convex hull of 2-D points, counter-clockwise (Andrew's monotone chain).
fn hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    h
}

fn project(pts: &[Vector3], view: View) -> Vec<(f64, f64)> {
    pts.iter().map(|p| (p[view.u], p[view.v])).collect()
}

/// The drawing as SVG.
pub(crate) fn station_svg(d: &StationDrawing) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(&d.title, ("sans-serif", 18))
            .map_err(|e| e.to_string())?;
        let (left, right) = root.split_horizontally(600);
        for (area, view) in [(left, TOP), (right, SIDE)] {
            panel(&area, d, view).map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    d: &StationDrawing,
    view: View,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut axes = [Vector3::zeros(), Vector3::zeros()];
    axes[0][view.u] = 1.0;
    axes[1][view.v] = 1.0;
    let shapes: Vec<(Outline, Rgb, f64)> = d
        .solids
        .iter()
        .map(|(s, c, a)| (hull(project(&outline(s, &axes[0], &axes[1]), view)), *c, *a))
        .collect();
    let ells: Vec<(Outline, Rgb)> = d
        .ellipsoids
        .iter()
        .map(|m| {
            let pts = ellipsoid_points(&m.centre, &m.ellipsoid, m.scale);
            (hull(project(&pts, view)), m.colour)
        })
        .collect();
    // Equal scales on both axes: the data's bounds, widened to the panel's aspect.
    let all = shapes
        .iter()
        .flat_map(|s| s.0.iter().copied())
        .chain(d.targets.iter().map(|t| (t[view.u], t[view.v])));
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for (x, y) in all {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    if !(lo.0.is_finite() && lo.1.is_finite()) {
        lo = (-1.0, -1.0);
        hi = (1.0, 1.0);
    }
    let (w, h) = area.dim_in_pixel();
    let aspect = f64::from(w.saturating_sub(70).max(1)) / f64::from(h.saturating_sub(60).max(1));
    let (mut dx, mut dy) = ((hi.0 - lo.0).max(0.1) * 1.1, (hi.1 - lo.1).max(0.1) * 1.1);
    if dx / dy < aspect {
        dx = dy * aspect;
    } else {
        dy = dx / aspect;
    }
    let (cx, cy) = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let mut chart = ChartBuilder::on(area)
        .caption(view.name, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(cx - dx / 2.0..cx + dx / 2.0, cy - dy / 2.0..cy + dy / 2.0)?;
    chart
        .configure_mesh()
        .x_desc(view.labels.0)
        .y_desc(view.labels.1)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (poly, (r, g, b), a) in &shapes {
        let c = RGBColor(*r, *g, *b);
        chart.draw_series(std::iter::once(Polygon::new(
            poly.clone(),
            c.mix(*a).filled(),
        )))?;
        let mut ring = poly.clone();
        ring.extend(poly.first().copied());
        chart.draw_series(std::iter::once(PathElement::new(ring, c.mix(0.9))))?;
    }
    for (poly, (r, g, b)) in &ells {
        let mut ring = poly.clone();
        ring.extend(poly.first().copied());
        chart.draw_series(std::iter::once(PathElement::new(
            ring,
            RGBColor(*r, *g, *b).stroke_width(2),
        )))?;
    }
    for (k, t) in d.targets.iter().enumerate() {
        let c = if k == 0 {
            RGBColor(20, 80, 255)
        } else {
            RGBColor(110, 110, 200)
        };
        chart.draw_series(std::iter::once(Circle::new(
            (t[view.u], t[view.v]),
            if k == 0 { 5 } else { 3 },
            c.filled(),
        )))?;
    }
    Ok(())
}

/// A solid placed in the world by its frame's pose.
pub(crate) fn in_world(frame: &Pose, s: &Solid) -> Solid {
    Solid {
        pose: frame * s.pose,
        ..s.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_and_its_centre_is_the_square() {
        let h = hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.5),
        ]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(0.5, 0.5)));
    }
}
