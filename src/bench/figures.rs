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
        if of("strand_lod").next().is_some() {
            out.extend(strand_lod_charts(rows, scene, device));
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

/// The strand level of detail across the distance sweep, off and on (each budget a series):
/// GPU time, FLIP inside the hair against the reference, and the share of strands drawn.
fn strand_lod_charts(rows: &[Result], scene: &str, device: &str) -> Vec<(String, String, Chart)> {
    let of = || rows.iter().filter(move |r| r.scene == scene && r.family == "strand_lod");
    let full = |r: &Result| {
        // The strands the full set draws: the "off" row at the same distance.
        of().find(|o| o.value == "off" && o.distance_radii == r.distance_radii).map_or(r.strands, |o| o.strands).max(1)
    };
    let name = |r: &Result| format!("strand_lod {}", r.value);
    let distance = Axis { label: "camera distance (bounding radii)".into(), log: true };
    let chart = |title: &str, y: Axis, point: &dyn Fn(&Result) -> f64| Chart {
        title: format!("{scene}: {title} ({device})"),
        x: distance.clone(),
        y,
        series: series_by(of(), name, |r| Point { x: r.distance_radii as f64, y: point(r), label: None }),
        front: None,
    };
    vec![
        (
            format!("strand-lod-time-{scene}"),
            format!("{scene}: GPU frame time against distance, strand LOD off and on"),
            chart("frame time vs distance, strand LOD", Axis { label: "GPU frame time (ms)".into(), log: true }, &|r| r.frame_ms),
        ),
        (
            format!("strand-lod-flip-{scene}"),
            format!("{scene}: FLIP inside the hair against distance, strand LOD off and on"),
            chart("FLIP inside the hair vs distance, strand LOD", Axis { label: "mean FLIP inside the hair".into(), log: false }, &|r| {
                r.flip_hair.unwrap_or(0.0) as f64
            }),
        ),
        (
            format!("strand-lod-ratio-{scene}"),
            format!("{scene}: share of the strands drawn against distance, strand LOD off and on"),
            chart("strands drawn vs distance, strand LOD", Axis { label: "strands drawn (share of all)".into(), log: true }, &|r| {
                r.strands as f64 / full(r) as f64
            }),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lod_row(value: &str, distance: f32, strands: u64, frame_ms: f64, flip_hair: f32) -> Result {
        Result {
            index: 0,
            family: "strand_lod".into(),
            description: String::new(),
            renderer: "raster".into(),
            scene: "straight".into(),
            width: 1280,
            height: 720,
            distance_radii: distance,
            distance_world: distance,
            value: value.into(),
            x: 0.0,
            hair_pixels: 1000,
            strands,
            samples_per_ray: 0.0,
            device: "test".into(),
            memory: Vec::new(),
            passes: Vec::new(),
            frame_ms,
            ppll_fragments: 0,
            flip: Some(0.01),
            flip_hair: Some(flip_hair),
            reference_noise: None,
            reference_samples: None,
        }
    }

    #[test]
    fn the_strand_lod_charts_show_time_error_and_share_drawn_per_distance() {
        let rows = [
            lod_row("off", 2.0, 50_000, 4000.0, 0.03),
            lod_row("on", 2.0, 10_000, 900.0, 0.04),
            lod_row("off", 8.0, 50_000, 2000.0, 0.05),
            lod_row("on", 8.0, 2_500, 200.0, 0.06),
        ];
        let charts = charts(&rows, &["straight".to_string()], "test");
        let find = |stem: &str| charts.iter().find(|(s, _, _)| s == stem).map(|(_, _, c)| c.clone()).unwrap_or_else(|| panic!("no {stem}"));
        let ratio = find("strand-lod-ratio-straight");
        let names: Vec<&str> = ratio.series.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["strand_lod off", "strand_lod on"]);
        let on: Vec<(f64, f64)> = ratio.series[1].points.iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(on, [(2.0, 0.2), (8.0, 0.05)]);
        assert!(ratio.series[0].points.iter().all(|p| p.y == 1.0));
        let time = find("strand-lod-time-straight");
        assert_eq!(time.series[1].points.iter().map(|p| p.y).collect::<Vec<_>>(), [900.0, 200.0]);
        let flip = find("strand-lod-flip-straight");
        assert!((flip.series[0].points[1].y - 0.05).abs() < 1e-6);
    }

    #[test]
    fn the_front_keeps_what_nothing_beats() {
        let points = [(10.0, 0.5), (5.0, 0.9), (20.0, 0.1), (12.0, 0.6), (20.0, 0.2), (7.0, 0.9)];
        assert_eq!(pareto_front(&points), vec![(5.0, 0.9), (10.0, 0.5), (20.0, 0.1)]);
        assert!(pareto_front(&[]).is_empty());
    }
}
