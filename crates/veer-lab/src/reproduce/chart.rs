//! The plotting both kinds of figure share: line charts, their bounds, convergence curves.

use std::path::Path;

use plotters::prelude::*;
use veer_core::model::PlanResponse;
use veer_core::planning::UNSAFE_OFFSET;

pub(super) type Fallible<T> = Result<T, String>;

/// A chart point (x, y).
pub(super) type Xy = (f64, f64);

/// A named data series with its colour.
pub(super) type Series<'a> = (&'a str, &'a [Xy], RGBColor);

pub(super) fn draw_err<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing failed: {e:?}")
}

pub(super) fn bounds(series: &[&[(f64, f64)]]) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for (x, y) in s.iter() {
            if x.is_finite() && y.is_finite() {
                xr = (xr.0.min(*x), xr.1.max(*x));
                yr = (yr.0.min(*y), yr.1.max(*y));
            }
        }
    }
    let pad = |r: (f64, f64)| {
        // No finite point at all (an infeasible plan's curve has no safe generation): a
        // unit range rather than NaN bounds, which plotters refuses with a panic.
        let r = if r.0 <= r.1 { r } else { (0.0, 1.0) };
        let span = (r.1 - r.0).abs().max(1e-9);
        (r.0 - 0.05 * span, r.1 + 0.05 * span)
    };
    (pad(xr), pad(yr))
}

pub(super) fn line_chart(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    series: &[Series<'_>],
) -> Fallible<()> {
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let all: Vec<&[(f64, f64)]> = series.iter().map(|s| s.1).collect();
    let (xr, yr) = bounds(&all);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .draw()
        .map_err(draw_err)?;
    for (name, data, color) in series {
        let color = *color;
        chart
            .draw_series(LineSeries::new(data.iter().copied(), color.stroke_width(2)))
            .map_err(draw_err)?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// Best and mean cost per generation of each window (the article's "error curve").
/// Generations whose best individual is still unsafe (its cost carries the collision
/// offset) are left out, and the mean, which includes unsafe individuals, is drawn only
/// where it fits the best curve's scale.
pub(super) fn convergence_figure(path: &Path, name: &str, resp: &PlanResponse) -> Fallible<()> {
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let best: Vec<Vec<(f64, f64)>> = resp
        .windows
        .iter()
        .map(|w| {
            w.convergence
                .iter()
                .filter(|c| c.best < UNSAFE_OFFSET)
                .map(|c| (f64::from(c.generation), c.best))
                .collect()
        })
        .collect();
    let all: Vec<&[(f64, f64)]> = best.iter().map(Vec::as_slice).collect();
    let ((x0, x1), (y0, y1)) = bounds(&all);
    let y1 = y1.max(y0 + 1e-6) + 0.5 * (y1 - y0).max(1e-3);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{name}: GA convergence (paper preset; safe generations)"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("generation")
        .y_desc("cost (s)")
        .draw()
        .map_err(draw_err)?;
    for (i, w) in resp.windows.iter().enumerate() {
        let mean: Vec<(f64, f64)> = w
            .convergence
            .iter()
            .filter(|c| c.mean <= y1)
            .map(|c| (f64::from(c.generation), c.mean))
            .collect();
        chart
            .draw_series(
                mean.iter()
                    .map(|p| Circle::new(*p, 1, RGBColor(150, 150, 250).filled())),
            )
            .map_err(draw_err)?
            .label(format!("window {i}: population mean"))
            .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(150, 150, 250).filled()));
        chart
            .draw_series(LineSeries::new(
                best[i].iter().copied(),
                RED.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label(format!(
                "window {i}: best (converged at {})",
                w.converged_at
            ))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_of_nothing_finite_are_a_unit_range_not_nan() {
        let ((x0, x1), (y0, y1)) = bounds(&[&[], &[(f64::NAN, 1.0), (2.0, f64::INFINITY)]]);
        assert!(x0 < x1 && y0 < y1);
        assert!([x0, x1, y0, y1].iter().all(|v| v.is_finite()));
        // With points, 5 % padding on each side.
        let ((x0, x1), _) = bounds(&[&[(0.0, 0.0), (10.0, 1.0)]]);
        assert!((x0 + 0.5).abs() < 1e-12 && (x1 - 10.5).abs() < 1e-12);
    }
}
