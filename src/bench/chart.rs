//! Charts for the benchmarks, drawn with plotters as SVG and PNG: series of points (each
//! optionally labelled) joined by lines, linear or logarithmic axes, and an optional front
//! (the Pareto front of a speed-against-error chart) drawn over them.

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub label: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<Point>,
    /// Join the points with a line (a sweep), or only mark them.
    pub line: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub label: String,
    pub log: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    /// Points of a front to draw over the series (e.g. the Pareto front), in x order.
    pub front: Option<Series>,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(209, 73, 91),
    RGBColor(46, 134, 171),
    RGBColor(59, 139, 90),
    RGBColor(229, 159, 43),
    RGBColor(108, 79, 156),
    RGBColor(90, 90, 90),
    RGBColor(196, 96, 170),
    RGBColor(30, 170, 160),
];

/// (min, max) of the values, widened a little, positive for a log axis.
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        // Whole decades: plotters labels a logarithmic axis at powers of ten only, so a range
        // inside one decade would have no labels at all.
        (10f64.powf((lo / 1.3).log10().floor()), 10f64.powf((hi * 1.3).log10().ceil()))
    } else {
        let pad = ((hi - lo) * 0.08).max(hi.abs() * 0.05).max(1e-9);
        ((lo - pad).min(0.0f64.max(lo - pad)), hi + pad)
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, chart: &Chart) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let fail = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the chart {:?}: {e:?}", chart.title);
    root.fill(&WHITE).map_err(fail)?;
    let all = || chart.series.iter().chain(chart.front.iter()).flat_map(|s| s.points.iter());
    let (x0, x1) = range(all().map(|p| p.x), chart.x.log);
    let (y0, y1) = range(all().map(|p| p.y), chart.y.log);
    let mut builder = ChartBuilder::on(&root);
    builder.caption(&chart.title, ("sans-serif", 18)).margin(14).x_label_area_size(42).y_label_area_size(64);
    macro_rules! body {
        ($ctx:expr) => {{
            let mut ctx = $ctx;
            ctx.configure_mesh().x_desc(&chart.x.label).y_desc(&chart.y.label).light_line_style(WHITE.mix(0.0)).draw().map_err(fail)?;
            for (i, series) in chart.series.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                let points: Vec<(f64, f64)> = series.points.iter().map(|p| (p.x, p.y)).collect();
                if series.line && points.len() > 1 {
                    ctx.draw_series(LineSeries::new(points.clone(), color.stroke_width(2))).map_err(fail)?;
                }
                ctx.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                    .map_err(fail)?
                    .label(series.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 4, color.filled()));
                for p in series.points.iter().filter(|p| p.label.is_some()) {
                    let text = p.label.clone().unwrap_or_default();
                    ctx.draw_series(std::iter::once(Text::new(text, (p.x, p.y), ("sans-serif", 12).into_font().color(&color))))
                        .map_err(fail)?;
                }
            }
            if let Some(front) = &chart.front {
                let points: Vec<(f64, f64)> = front.points.iter().map(|p| (p.x, p.y)).collect();
                ctx.draw_series(LineSeries::new(points.clone(), BLACK.stroke_width(1)))
                    .map_err(fail)?
                    .label(front.name.as_str())
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK));
                ctx.draw_series(points.iter().map(|&p| Circle::new(p, 6, BLACK.stroke_width(1)))).map_err(fail)?;
            }
            ctx.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(fail)?;
        }};
    }
    match (chart.x.log, chart.y.log) {
        (false, false) => body!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(fail)?),
        (true, false) => body!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(fail)?),
        (false, true) => body!(builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(fail)?),
        (true, true) => body!(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(fail)?),
    }
    root.present().map_err(fail)?;
    Ok(())
}

/// The chart as SVG text.
pub fn svg(chart: &Chart, size: (u32, u32)) -> Result<String> {
    let mut text = String::new();
    draw(SVGBackend::with_string(&mut text, size).into_drawing_area(), chart)?;
    Ok(text)
}

/// Write `stem.svg` and `stem.png` (size in pixels).
pub fn write(chart: &Chart, stem: &Path, size: (u32, u32)) -> Result<()> {
    std::fs::write(stem.with_extension("svg"), svg(chart, size)?).map_err(|e| anyhow!("{}: {e}", stem.with_extension("svg").display()))?;
    let png = stem.with_extension("png");
    draw(BitMapBackend::new(&png, size).into_drawing_area(), chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        let p = |x, y, l: &str| Point { x, y, label: Some(l.into()) };
        Chart {
            title: "t".into(),
            x: Axis { label: "GPU ms".into(), log: true },
            y: Axis { label: "FLIP".into(), log: false },
            series: vec![
                Series { name: "k_buffer".into(), points: vec![p(10.0, 0.3, "1"), p(20.0, 0.1, "16")], line: true },
                Series { name: "steps".into(), points: vec![p(5.0, 0.5, "64")], line: true },
            ],
            front: Some(Series { name: "Pareto front".into(), points: vec![p(5.0, 0.5, ""), p(20.0, 0.1, "")], line: true }),
        }
    }

    #[test]
    fn the_svg_has_a_mark_per_point_and_the_legend() {
        let text = svg(&chart(), (640, 400)).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..40]);
        // Three series points, two front rings, a legend mark per series (the front's is a line).
        assert_eq!(text.matches("<circle").count(), 3 + 2 + 2, "{text}");
        for label in ["k_buffer", "steps", "Pareto front", "GPU ms", "FLIP"] {
            assert!(text.contains(label), "{label} missing");
        }
    }

    #[test]
    fn png_and_svg_are_written() {
        let dir = std::env::temp_dir().join(format!("vkhr-chart-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stem = dir.join("chart");
        write(&chart(), &stem, (640, 400)).unwrap();
        let png = image::open(stem.with_extension("png")).unwrap().to_rgb8();
        assert_eq!(png.dimensions(), (640, 400));
        // Not blank: the series colours are drawn.
        assert!(png.pixels().any(|p| p.0 == [209, 73, 91]));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
