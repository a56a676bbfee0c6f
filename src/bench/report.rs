//! `vkhr bench`'s results: one row per scenario, written as CSV with the reference program's
//! columns first (REFERENCE.md §1: screenshot, description, renderer, scene, size, distance,
//! pixels, strands, samples, GPU, memory, per-pass milliseconds under its pass names), then
//! vkhr's own (family, value, distance in radii, coverage, FLIP over the frame and inside the
//! hair, the reference's noise and samples, every pass and every resource).

use std::fmt::Write as _;

#[derive(Clone, Debug)]
pub struct Result {
    /// Index of the scenario (the screenshot's file name).
    pub index: usize,
    pub family: String,
    pub description: String,
    pub renderer: String,
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub distance_radii: f32,
    /// Camera distance in the hair's own units (the reference program's "Distance").
    pub distance_world: f32,
    pub value: String,
    pub x: f64,
    pub hair_pixels: u64,
    pub strands: u64,
    /// Raymarch samples per ray (the reference program's "Samples").
    pub samples_per_ray: f64,
    pub device: String,
    pub memory: Vec<(&'static str, u64)>,
    pub passes: Vec<(&'static str, f64)>,
    pub frame_ms: f64,
    pub ppll_fragments: u64,
    /// Mean FLIP against the reference over the frame and inside the hair; None when the
    /// scenario is not compared.
    pub flip: Option<f32>,
    pub flip_hair: Option<f32>,
    pub reference_noise: Option<f32>,
    pub reference_samples: Option<u32>,
}

impl Result {
    pub fn coverage(&self) -> f64 {
        self.hair_pixels as f64 / (self.width as f64 * self.height as f64)
    }

    pub fn pass_ms(&self, name: &str) -> f64 {
        self.passes.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, ms)| *ms)
    }

    fn memory_of(&self, prefixes: &[&str]) -> u64 {
        self.memory.iter().filter(|(n, _)| prefixes.iter().any(|p| n.starts_with(p))).map(|(_, b)| b).sum()
    }
}

/// The reference program's pass names and which of vkhr's passes each covers.
const REFERENCE_PASSES: &[(&str, &[&str])] = &[
    ("Bake Shadow Maps", &["shadow_map"]),
    ("Voxelize Strands", &["voxelize", "transmittance"]),
    ("Clear PPLL Nodes", &["ppll_clear"]),
    ("Draw Mesh Models", &["meshes"]),
    ("Draw Hair Styles", &["strands"]),
    ("Raymarch Strands", &["raymarch"]),
    ("Resolve the PPLL", &["ppll_resolve"]),
];

/// A CSV field: as is, or double-quoted (inner quotes doubled) where it holds a comma, a
/// quote or a line break.
pub(super) fn quote(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Every pass and resource name in `rows`, in first-seen order.
fn names<'a>(rows: &'a [Result], of: impl Fn(&'a Result) -> Vec<&'static str>) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for row in rows {
        for name in of(row) {
            if !out.contains(&name) {
                out.push(name);
            }
        }
    }
    out
}

pub fn csv(rows: &[Result]) -> String {
    let passes = names(rows, |r| r.passes.iter().map(|(n, _)| *n).collect());
    let resources = names(rows, |r| r.memory.iter().map(|(n, _)| *n).collect());
    let mut out = String::from(
        "Screenshot,Description,Renderer,Scene,Width,Height,Distance,Pixels,Strands,Samples,GPU,Total Memory Use,PPLL,Geometry,Volume,Total Frame Time",
    );
    for (name, _) in REFERENCE_PASSES {
        let _ = write!(out, ",{name}");
    }
    out.push_str(",Family,Value,Distance (radii),Coverage,FLIP,FLIP (hair),Reference Noise,Reference Samples,PPLL Fragments");
    for p in &passes {
        let _ = write!(out, ",{p} (ms)");
    }
    for m in &resources {
        let _ = write!(out, ",{m} (bytes)");
    }
    out.push('\n');
    let opt = |v: Option<f32>| v.map_or(String::new(), |v| format!("{v:.5}"));
    for r in rows {
        let total: u64 = r.memory.iter().map(|(_, b)| b).sum();
        let _ = write!(
            out,
            "{}.png,{},{},{},{},{},{},{},{},{:.1},{},{},{},{},{},{:.3}",
            r.index,
            quote(&r.description),
            r.renderer,
            quote(&r.scene),
            r.width,
            r.height,
            r.distance_world.round() as i64,
            r.hair_pixels,
            r.strands,
            r.samples_per_ray,
            quote(&r.device),
            total,
            r.memory_of(&["ppll"]),
            r.memory_of(&["hair_"]),
            r.memory_of(&["voxel_", "density_", "moments_", "occupancy", "volume_bricks", "transmittance", "ao_volume"]),
            r.frame_ms
        );
        for (_, ours) in REFERENCE_PASSES {
            let ms: f64 = ours.iter().map(|p| r.pass_ms(p)).sum();
            let _ = write!(out, ",{ms:.3}");
        }
        let _ = write!(
            out,
            ",{},{},{},{:.5},{},{},{},{},{}",
            r.family,
            quote(&r.value),
            r.distance_radii,
            r.coverage(),
            opt(r.flip),
            opt(r.flip_hair),
            opt(r.reference_noise),
            r.reference_samples.map_or(String::new(), |s| s.to_string()),
            r.ppll_fragments
        );
        for p in &passes {
            let _ = write!(out, ",{:.3}", r.pass_ms(p));
        }
        for m in &resources {
            let bytes = r.memory.iter().find(|(n, _)| n == m).map_or(0, |(_, b)| *b);
            let _ = write!(out, ",{bytes}");
        }
        out.push('\n');
    }
    out
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The table of FLIP against the reference per method (each renderer at its defaults) and
/// distance, for one scene: (header row, rows).
pub fn flip_table(rows: &[Result], scene: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let defaults: Vec<&Result> = rows.iter().filter(|r| r.scene == scene && r.family == "distance" && r.flip.is_some()).collect();
    let mut distances: Vec<f32> = defaults.iter().map(|r| r.distance_radii).collect();
    distances.sort_by(f32::total_cmp);
    distances.dedup();
    let mut header = vec!["method".to_string()];
    header.extend(distances.iter().map(|d| format!("{d} radii")));
    let mut table = Vec::new();
    for renderer in ["raster", "raymarch", "hybrid"] {
        let mut line = vec![renderer.to_string()];
        for d in &distances {
            let cell = defaults
                .iter()
                .find(|r| r.renderer == renderer && r.distance_radii == *d)
                .map_or("–".to_string(), |r| format!("{:.3} ({:.3})", r.flip.unwrap_or(0.0), r.flip_hair.unwrap_or(0.0)));
            line.push(cell);
        }
        table.push(line);
    }
    (header, table)
}

/// The index page: every chart, the FLIP tables, a link to the CSV.
pub fn index_html(title: &str, rows: &[Result], scenes: &[String], charts: &[(String, String)]) -> String {
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{t}</title>\n\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1100px}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:4px 8px;text-align:right}}img{{max-width:100%;border:1px solid #ddd}}</style>\n\
         </head><body>\n<h1>{t}</h1>\n<p><a href=\"results.csv\">results.csv</a>: one row per scenario \
         ({n} scenarios).</p>\n",
        t = escape(title),
        n = rows.len()
    );
    html.push_str("<h2>FLIP against the reference (frame, inside the hair)</h2>\n");
    for scene in scenes {
        let (header, table) = flip_table(rows, scene);
        if table.iter().all(|l| l[1..].iter().all(|c| c == "–")) {
            continue;
        }
        let _ = write!(html, "<h3>{}</h3>\n<table><tr>", escape(scene));
        for h in header {
            let _ = write!(html, "<th>{}</th>", escape(&h));
        }
        html.push_str("</tr>\n");
        for line in table {
            html.push_str("<tr>");
            for cell in line {
                let _ = write!(html, "<td>{}</td>", escape(&cell));
            }
            html.push_str("</tr>\n");
        }
        html.push_str("</table>\n");
    }
    html.push_str("<h2>Charts</h2>\n");
    for (stem, caption) in charts {
        let _ = writeln!(html, "<h3>{}</h3>\n<p><a href=\"{stem}.svg\"><img src=\"{stem}.png\" alt=\"{}\"></a></p>", escape(caption), escape(caption));
    }
    html.push_str("</body></html>\n");
    html
}
