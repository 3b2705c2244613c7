//! The maps: a scenario's obstacles, paths and windows in metres, and the geographic
//! answers in degrees, clipped to the view.

use std::path::Path;

use plotters::prelude::*;
use veer_core::engine;
use veer_core::model::{PlanRequest, PlanResponse, PredictRequest};
use veer_core::validate::Limits;

use super::chart::{Fallible, Xy, bounds, draw_err};

/// The global path, each obstacle (static outline, or a moving one's predicted track with
/// its polygon at a few times), and the spliced path.
pub(super) fn map_figure(
    path: &Path,
    name: &str,
    req: &PlanRequest,
    resp: &PlanResponse,
    meta: &serde_json::Value,
) -> Fallible<()> {
    let global: Vec<(f64, f64)> = req.global_path.iter().map(|p| (p.x, p.y)).collect();
    let planned: Vec<(f64, f64)> = resp.path.iter().map(|p| (p.x, p.y)).collect();
    let article: Vec<(f64, f64)> = meta["paper_path"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|p| Some((p["x"].as_f64()?, p["y"].as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    let mut outlines: Vec<(Vec<(f64, f64)>, f64)> = Vec::new();
    let mut tracks: Vec<Vec<(f64, f64)>> = Vec::new();
    for (o, result) in req.obstacles.iter().zip(&resp.obstacles) {
        if o.track.is_empty() {
            outlines.push((o.polygon.iter().map(|p| (p.x, p.y)).collect(), 1.0));
            continue;
        }
        let track: Vec<(f64, f64)> = result.predicted.iter().map(|p| (p.x, p.y)).collect();
        // The obstacle where it is predicted to be when the UAV reaches each of the
        // detour's waypoints, so that the picture shows why the detour is safe.
        let times: Vec<f64> = resp
            .path
            .iter()
            .filter(|p| p.source == veer_core::model::SourceMsg::Local)
            .map(|p| p.t)
            .collect();
        let request = PredictRequest {
            obstacles: vec![o.clone()],
            tracking: req.tracking,
            times: times.clone(),
        };
        let predicted = engine::predict(&request, &Limits::default(), engine::Control::none())
            .map_err(|e| e.to_string())?;
        let n = times.len().max(1);
        for (k, p) in predicted
            .obstacles
            .iter()
            .flat_map(|o| o.predicted.iter())
            .enumerate()
        {
            let shade = 0.35 + 0.65 * k as f64 / n as f64;
            outlines.push((
                o.polygon.iter().map(|v| (v.x + p.x, v.y + p.y)).collect(),
                shade,
            ));
        }
        tracks.push(track);
    }
    let mut everything: Vec<&[(f64, f64)]> = vec![&global, &planned];
    everything.extend(outlines.iter().map(|o| o.0.as_slice()));
    let full = bounds(&everything);
    // The right panel zooms on the replanned stretch: the windows' entry and exit points
    // and the planned points between them.
    let window_points: Vec<(f64, f64)> = resp
        .windows
        .iter()
        .flat_map(|w| [(w.entry.x, w.entry.y), (w.exit.x, w.exit.y)])
        .chain(
            resp.path
                .iter()
                .filter(|p| p.source == veer_core::model::SourceMsg::Local)
                .map(|p| (p.x, p.y)),
        )
        .collect();
    let zoom = if window_points.is_empty() {
        full
    } else {
        bounds(&[&window_points])
    };
    let (w, h) = (1500u32, 620u32);
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root
        .titled(
            &format!("{name}: global path, obstacles and planned path (paper preset)"),
            ("sans-serif", 22),
        )
        .map_err(draw_err)?;
    let (left, right) = root.split_horizontally(w * 11 / 20);
    let layers = MapLayers {
        global: &global,
        planned: &planned,
        article: &article,
        outlines: &outlines,
        tracks: &tracks,
    };
    draw_map(&left, "whole route", full, &layers, true)?;
    draw_map(&right, "replanned stretch", zoom, &layers, false)?;
    root.present().map_err(draw_err)
}

pub(super) struct MapLayers<'a> {
    global: &'a [(f64, f64)],
    planned: &'a [(f64, f64)],
    article: &'a [(f64, f64)],
    outlines: &'a [(Vec<(f64, f64)>, f64)],
    tracks: &'a [Vec<(f64, f64)>],
}

/// Draws the map layers into `area` over the box `b`, with equal scales on both axes so
/// that the detour's shape is not distorted.
pub(super) fn draw_map(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    b: ((f64, f64), (f64, f64)),
    layers: &MapLayers<'_>,
    legend: bool,
) -> Fallible<()> {
    let ((x0, x1), (y0, y1)) = b;
    let (pw, ph) = area.dim_in_pixel();
    let aspect = f64::from(ph.saturating_sub(80)) / f64::from(pw.saturating_sub(80)).max(1.0);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (half_x, half_y) = if (y1 - y0) / (x1 - x0) > aspect {
        ((y1 - y0) / aspect / 2.0, (y1 - y0) / 2.0)
    } else {
        ((x1 - x0) / 2.0, (x1 - x0) * aspect / 2.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d((cx - half_x)..(cx + half_x), (cy - half_y)..(cy + half_y))
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(draw_err)?;
    // plotters pins points outside the plotting box to its border, so everything is
    // clipped to the box first (the zoomed panel would otherwise grow lines along its edges).
    let view = ((cx - half_x, cx + half_x), (cy - half_y, cy + half_y));
    let lines = |pts: &[(f64, f64)]| clip_polyline(pts, view);
    for (outline, shade) in layers.outlines {
        let fill = clip_polygon(outline, view);
        if fill.len() >= 3 {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    fill,
                    RGBColor(120, 120, 120).mix(0.25 * shade),
                )))
                .map_err(draw_err)?;
        }
        let mut closed = outline.clone();
        if let Some(first) = outline.first() {
            closed.push(*first);
        }
        for piece in lines(&closed) {
            chart
                .draw_series(LineSeries::new(
                    piece,
                    RGBColor(60, 60, 60).mix(*shade).stroke_width(1),
                ))
                .map_err(draw_err)?;
        }
    }
    let grey = RGBColor(90, 90, 90);
    let track_pieces: Vec<Vec<(f64, f64)>> = layers.tracks.iter().flat_map(|t| lines(t)).collect();
    let article_pieces = lines(layers.article);
    let path_layers: [(&str, Vec<Vec<Xy>>, ShapeStyle); 4] = [
        (
            "predicted track; obstacle when the UAV is at each detour waypoint",
            track_pieces,
            grey.stroke_width(1),
        ),
        ("global path", lines(layers.global), BLUE.stroke_width(2)),
        ("article's path", article_pieces, GREEN.stroke_width(1)),
        (
            "veer's planned path",
            lines(layers.planned),
            RED.stroke_width(2),
        ),
    ];
    for (label, pieces, style) in path_layers {
        for (k, piece) in pieces.into_iter().enumerate() {
            let series = chart
                .draw_series(LineSeries::new(piece, style))
                .map_err(draw_err)?;
            if k == 0 {
                series
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
    }
    let inside =
        |p: &&(f64, f64)| p.0 >= view.0.0 && p.0 <= view.0.1 && p.1 >= view.1.0 && p.1 <= view.1.1;
    chart
        .draw_series(
            layers
                .planned
                .iter()
                .filter(inside)
                .map(|p| Circle::new(*p, 3, RED.filled())),
        )
        .map_err(draw_err)?;
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Outlines or lines of one kind, each with whether it was planned against.
pub(super) type Shapes = [(Vec<Xy>, bool)];

/// A map in longitude and latitude of a geographic answer's GeoJSON: 1° of longitude is
/// drawn cos(latitude) as wide as 1° of latitude, so shapes keep their proportions.
pub(super) fn geo_map_figure(
    path: &Path,
    name: &str,
    fc: &geojson::FeatureCollection,
) -> Fallible<()> {
    let kind = |f: &geojson::Feature| {
        f.property("kind")
            .and_then(serde_json::Value::as_str)
            .unwrap_or_default()
            .to_string()
    };
    let coordinates = |f: &geojson::Feature| -> Vec<Xy> {
        let Some(g) = &f.geometry else {
            return Vec::new();
        };
        let xy = |p: &geojson::Position| {
            let s = p.as_slice();
            (s[0], s[1])
        };
        match &g.value {
            geojson::GeometryValue::LineString { coordinates } => {
                coordinates.iter().map(xy).collect()
            }
            geojson::GeometryValue::Polygon { coordinates } => coordinates
                .first()
                .map(|r| r.iter().map(xy).collect())
                .unwrap_or_default(),
            geojson::GeometryValue::Point { coordinates } => vec![xy(coordinates)],
            _ => Vec::new(),
        }
    };
    let layer = |k: &str| -> Vec<(Vec<Xy>, bool)> {
        fc.features
            .iter()
            .filter(|f| kind(f) == k)
            .map(|f| {
                let threat = f
                    .property("threat")
                    .and_then(serde_json::Value::as_bool)
                    .unwrap_or(true);
                (coordinates(f), threat)
            })
            .collect()
    };
    let obstacles = layer("obstacle");
    let predicted = layer("obstacle_predicted");
    let global = layer("global_path");
    let planned = layer("path");
    let initial = layer("initial_detour");
    let mut everything: Vec<&[Xy]> = Vec::new();
    for l in [&global, &planned, &predicted] {
        everything.extend(l.iter().map(|(c, _)| c.as_slice()));
    }
    // Fences' walls and far areas would shrink the mission to a dot: frame the paths.
    let ((x0, x1), (y0, y1)) = bounds(&everything);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let squeeze = cy.to_radians().cos();
    let (w, h) = (1100u32, 860u32);
    let aspect = f64::from(h - 110) / f64::from(w - 90);
    let (half_x, half_y) = if (y1 - y0) / ((x1 - x0) * squeeze) > aspect {
        ((y1 - y0) / aspect / squeeze / 2.0, (y1 - y0) / 2.0)
    } else {
        ((x1 - x0) / 2.0, (x1 - x0) * squeeze * aspect / 2.0)
    };
    let view = ((cx - half_x, cx + half_x), (cy - half_y, cy + half_y));
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{name}: the answer's GeoJSON (WGS84)"),
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(view.0.0..view.0.1, view.1.0..view.1.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("longitude (°E)")
        .y_desc("latitude (°N)")
        .x_label_formatter(&|x| format!("{x:.4}"))
        .y_label_formatter(&|y| format!("{y:.4}"))
        .draw()
        .map_err(draw_err)?;
    for (outline, threat) in &obstacles {
        let fill = clip_polygon(outline, view);
        if fill.len() >= 3 {
            let alpha = if *threat { 0.35 } else { 0.1 };
            chart
                .draw_series(std::iter::once(Polygon::new(
                    fill,
                    RGBColor(110, 110, 110).mix(alpha),
                )))
                .map_err(draw_err)?;
        }
    }
    let orange = RGBColor(230, 120, 20);
    let layers: [(&str, &Shapes, ShapeStyle); 5] = [
        (
            "obstacle (light: cleared by altitude)",
            &obstacles,
            RGBColor(60, 60, 60).stroke_width(1),
        ),
        (
            "mover at the UAV's closest approach",
            &predicted,
            orange.stroke_width(2),
        ),
        ("operator's initial detour", &initial, GREEN.stroke_width(1)),
        ("global path", &global, BLUE.stroke_width(2)),
        ("veer's path", &planned, RED.stroke_width(2)),
    ];
    for (label, shapes, style) in layers {
        let mut first = true;
        for (points, _) in shapes {
            for piece in clip_polyline(points, view) {
                let series = chart
                    .draw_series(LineSeries::new(piece, style))
                    .map_err(draw_err)?;
                if first {
                    series
                        .label(label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                    first = false;
                }
            }
        }
    }
    let inside = |p: &&Xy| p.0 >= view.0.0 && p.0 <= view.0.1 && p.1 >= view.1.0 && p.1 <= view.1.1;
    chart
        .draw_series(
            planned
                .iter()
                .flat_map(|(c, _)| c.iter())
                .filter(inside)
                .map(|p| Circle::new(*p, 3, RED.filled())),
        )
        .map_err(draw_err)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

pub(super) type Box2 = ((f64, f64), (f64, f64));

/// The parts of a polyline inside the box (Liang–Barsky on each segment).
pub(super) fn clip_polyline(points: &[(f64, f64)], b: Box2) -> Vec<Vec<(f64, f64)>> {
    let ((x0, x1), (y0, y1)) = b;
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let (p, q) = (w[0], w[1]);
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        let mut visible = true;
        for (num, den) in [
            (p.0 - x0, -dx),
            (x1 - p.0, dx),
            (p.1 - y0, -dy),
            (y1 - p.1, dy),
        ] {
            if den == 0.0 {
                if num < 0.0 {
                    visible = false;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        if !visible || t0 > t1 {
            if current.len() >= 2 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let a = (p.0 + t0 * dx, p.1 + t0 * dy);
        let c = (p.0 + t1 * dx, p.1 + t1 * dy);
        if current.last() != Some(&a) {
            if current.len() >= 2 {
                pieces.push(std::mem::take(&mut current));
            }
            current = vec![a];
        }
        current.push(c);
        if t1 < 1.0 {
            pieces.push(std::mem::take(&mut current));
        }
    }
    if current.len() >= 2 {
        pieces.push(current);
    }
    pieces
}

/// A polygon clipped to the box (Sutherland–Hodgman).
pub(super) fn clip_polygon(points: &[(f64, f64)], b: Box2) -> Vec<(f64, f64)> {
    let ((x0, x1), (y0, y1)) = b;
    let edges: [(usize, f64, bool); 4] =
        [(0, x0, true), (0, x1, false), (1, y0, true), (1, y1, false)];
    let mut poly = points.to_vec();
    for (axis, limit, keep_above) in edges {
        let coord = |p: &(f64, f64)| if axis == 0 { p.0 } else { p.1 };
        let inside = |p: &(f64, f64)| {
            if keep_above {
                coord(p) >= limit
            } else {
                coord(p) <= limit
            }
        };
        let mut out = Vec::with_capacity(poly.len() + 2);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            if inside(&p) {
                out.push(p);
            }
            if inside(&p) != inside(&q) {
                let t = (limit - coord(&p)) / (coord(&q) - coord(&p));
                out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
            }
        }
        poly = out;
        if poly.is_empty() {
            break;
        }
    }
    poly
}
