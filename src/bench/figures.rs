//! The charts of `vkhr bench`: the paper's time against screen coverage per renderer, time
//! against strands and against raymarch steps, and for each scene and distance every method's
//! error against its time with the Pareto front marked.

use super::chart::{Axis, Chart, Point, Series};
use super::report::Result;

/// The points no other point beats on both axes (lower x and lower y), in x order.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted: Vec<(f64, f64)> = points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
}

fn series_by<'a>(rows: impl Iterator<Item = &'a Result>, name: impl Fn(&Result) -> String, point: impl Fn(&Result) -> Point) -> Vec<Series> {
    let mut out: Vec<Series> = Vec::new();
    for r in rows {
        let n = name(r);
        let p = point(r);
        match out.iter_mut().find(|s| s.name == n) {
            Some(s) => s.points.push(p),
            None => out.push(Series { name: n, points: vec![p], line: true }),
        }
    }
    for s in &mut out {
        s.points.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    out
}

/// (file stem, caption, chart) of every chart the rows support.
pub fn charts(rows: &[Result], scenes: &[String], device: &str) -> Vec<(String, String, Chart)> {
    let mut out = Vec::new();
    for scene in scenes {
        let of = |family: &'static str| rows.iter().filter(move |r| r.scene == *scene && r.family == family);
        if of("distance").next().is_some() {
            let series = series_by(of("distance"), |r| r.renderer.clone(), |r| Point { x: 100.0 * r.coverage(), y: r.frame_ms, label: None });
            out.push((
                format!("time-vs-coverage-{scene}"),
                format!("{scene}: GPU frame time against screen coverage"),
                Chart {
                    title: format!("{scene}: frame time vs screen coverage ({device})"),
                    x: Axis { label: "hair pixels (% of the view)".into(), log: true },
                    y: Axis { label: "GPU frame time (ms)".into(), log: true },
                    series,
                    front: None,
                },
            ));
        }
        if of("strands").next().is_some() {
            let series = series_by(of("strands"), |r| r.renderer.clone(), |r| Point { x: r.strands as f64, y: r.frame_ms, label: None });
            out.push((
                format!("time-vs-strands-{scene}"),
                format!("{scene}: GPU frame time against strands drawn"),
                Chart {
                    title: format!("{scene}: frame time vs strands ({device})"),
                    x: Axis { label: "strands drawn".into(), log: false },
                    y: Axis { label: "GPU frame time (ms)".into(), log: false },
                    series,
                    front: None,
                },
            ));
        }
        if of("steps").next().is_some() {
            let series = series_by(of("steps"), |r| format!("{} radii", r.distance_radii), |r| Point { x: r.x, y: r.frame_ms, label: None });
            out.push((
                format!("time-vs-steps-{scene}"),
                format!("{scene}: raymarch frame time against steps"),
                Chart {
                    title: format!("{scene}: frame time vs raymarch steps ({device})"),
                    x: Axis { label: "raymarch steps".into(), log: true },
                    y: Axis { label: "GPU frame time (ms)".into(), log: false },
                    series,
                    front: None,
                },
            ));
        }
        let mut distances: Vec<f32> = rows.iter().filter(|r| r.scene == *scene && r.flip.is_some()).map(|r| r.distance_radii).collect();
        distances.sort_by(f32::total_cmp);
        distances.dedup();
        for d in distances {
            let here: Vec<&Result> = rows.iter().filter(|r| r.scene == *scene && r.distance_radii == d && r.flip.is_some()).collect();
            if here.len() < 2 {
                continue;
            }
            let series = series_by(
                here.iter().copied(),
                |r| if r.family == "distance" { "defaults".into() } else { r.family.clone() },
                |r| Point { x: r.frame_ms, y: r.flip.unwrap_or(0.0) as f64, label: Some(if r.family == "distance" { r.renderer.clone() } else { r.value.clone() }) },
            );
            let front: Vec<(f64, f64)> = pareto_front(&here.iter().map(|r| (r.frame_ms, r.flip.unwrap_or(0.0) as f64)).collect::<Vec<_>>());
            out.push((
                // No dot in a stem: the file's extension is added after it (1.5 -> 1_5).
                format!("error-vs-time-{scene}-{}", d.to_string().replace('.', "_")),
                format!("{scene} at {d} radii: FLIP against the reference and GPU time of every method"),
                Chart {
                    title: format!("{scene}, {d} radii: error vs time ({device})"),
                    x: Axis { label: "GPU frame time (ms)".into(), log: true },
                    y: Axis { label: "mean FLIP against the reference".into(), log: false },
                    series: series.into_iter().map(|s| Series { line: false, ..s }).collect(),
                    front: Some(Series { name: "Pareto front".into(), points: front.into_iter().map(|(x, y)| Point { x, y, label: None }).collect(), line: true }),
                },
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_what_nothing_beats() {
        let points = [(10.0, 0.5), (5.0, 0.9), (20.0, 0.1), (12.0, 0.6), (20.0, 0.2), (7.0, 0.9)];
        assert_eq!(pareto_front(&points), vec![(5.0, 0.9), (10.0, 0.5), (20.0, 0.1)]);
        assert!(pareto_front(&[]).is_empty());
    }
}
