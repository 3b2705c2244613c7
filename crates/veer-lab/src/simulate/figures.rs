//! A run's pictures (plotters, SVG): the flown path with the obstacles' true trails and
//! their outlines where they came closest, and the true clearance over time.

use std::path::Path;

use plotters::prelude::*;

use super::report::Run;
use super::truth::Xy;

fn draw_err<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing: {e:?}")
}

/// Writes the flown-path map and the clearance plot of `run` (mission `mission`, safety
/// distance `safety`) to the files `paths.0` and `paths.1`.
pub fn write(
    paths: (&Path, &Path),
    name: &str,
    run: &Run,
    mission: &[Xy],
    safety: f64,
) -> Result<(), String> {
    flown(paths.0, name, run, mission)?;
    clearance(paths.1, name, run, safety)
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(230, 120, 20),
    RGBColor(120, 60, 180),
    RGBColor(20, 150, 150),
    RGBColor(200, 40, 120),
    RGBColor(110, 110, 20),
    RGBColor(60, 60, 60),
];

fn flown(path: &Path, name: &str, run: &Run, mission: &[Xy]) -> Result<(), String> {
    let end = run.summary.end_time_s;
    let trails: Vec<Vec<Xy>> = run
        .truths
        .iter()
        .map(|(_, t)| {
            (0..=200)
                .map(|k| t.state(end * f64::from(k) / 200.0).0)
                .collect()
        })
        .collect();
    // Each obstacle's outline where it came closest to the vehicle.
    let closest: Vec<Vec<Xy>> = run
        .clearance
        .iter()
        .zip(&run.truths)
        .map(|((_, c), (_, truth))| {
            let t = c
                .iter()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0.0, |p| p.0);
            truth.polygon(t)
        })
        .collect();
    let flown: Vec<Xy> = run.flown.iter().map(|p| p.1).collect();
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for p in flown.iter().chain(mission).chain(closest.iter().flatten()) {
        xs.push(p.0);
        ys.push(p.1);
    }
    let ((x0, x1), (y0, y1)) = (lo_hi(&xs), lo_hi(&ys));
    let (w, h) = (1000u32, 760u32);
    // Equal scales on both axes.
    let aspect = f64::from(h - 100) / f64::from(w - 80);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let span_x = (x1 - x0).max(1.0) * 1.1;
    let span_y = (y1 - y0).max(1.0) * 1.1;
    let (hx, hy) = if span_y / span_x > aspect {
        (span_y / aspect / 2.0, span_y / 2.0)
    } else {
        (span_x / 2.0, span_x * aspect / 2.0)
    };
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{name}: flown path against the true motion"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d((cx - hx)..(cx + hx), (cy - hy)..(cy + hy))
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(draw_err)?;
    for (k, ((id, _), (trail, outline))) in run
        .truths
        .iter()
        .zip(trails.iter().zip(&closest))
        .enumerate()
    {
        let colour = COLOURS[k % COLOURS.len()];
        let mut ring = outline.clone();
        if let Some(first) = outline.first() {
            ring.push(*first);
        }
        chart
            .draw_series(std::iter::once(Polygon::new(
                ring.clone(),
                colour.mix(0.25),
            )))
            .map_err(draw_err)?;
        chart
            .draw_series(LineSeries::new(trail.clone(), colour.stroke_width(1)))
            .map_err(draw_err)?
            .label(format!("{id}: true trail, outline at closest approach"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    }
    chart
        .draw_series(LineSeries::new(mission.to_vec(), BLUE.stroke_width(1)))
        .map_err(draw_err)?
        .label("mission")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    chart
        .draw_series(LineSeries::new(flown, RED.stroke_width(2)))
        .map_err(draw_err)?
        .label("flown")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    legend(&mut chart)?;
    root.present().map_err(draw_err)
}

type Chart<'a> = ChartContext<
    'a,
    SVGBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn legend(chart: &mut Chart<'_>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)
}

fn lo_hi(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo <= hi { (lo, hi) } else { (0.0, 1.0) }
}

fn clearance(path: &Path, name: &str, run: &Run, safety: f64) -> Result<(), String> {
    let end = run.summary.end_time_s.max(1.0);
    // Clip far clearances so that the close ones stay readable.
    let cap = (safety * 10.0).max(50.0);
    let root = SVGBackend::new(path, (1000, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{name}: true clearance over time (capped at {cap:.0} m)"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..end, 0.0..cap)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("clearance (m)")
        .draw()
        .map_err(draw_err)?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, safety), (end, safety)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_err)?
        .label("safety distance")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    for (k, (id, series)) in run.clearance.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                series.iter().map(|&(t, d)| (t, d.min(cap))),
                colour.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label(id.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    }
    legend(&mut chart)?;
    root.present().map_err(draw_err)
}
