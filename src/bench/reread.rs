//! Reading `results.csv` back (`vkhr bench --charts-only`): the columns the charts and the
//! index need, so an earlier run's charts can be redrawn without rendering again. Per-pass
//! times and per-resource bytes are not read back.

use super::report::Result as Row;
use anyhow::{bail, Context as _, Result};

/// Splits one CSV line into fields (double-quoted fields may hold commas and `""`).
pub(super) fn fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    out.push(field);
    out
}

/// The rows of a `results.csv` written by [`super::report::csv`].
pub fn rows(text: &str) -> Result<Vec<Row>> {
    let mut lines = text.lines();
    let header = fields(lines.next().context("results.csv is empty")?);
    let column = |name: &str| header.iter().position(|h| h == name).with_context(|| format!("results.csv has no column {name:?}"));
    let [shot, description, renderer, scene, width, height, distance, pixels, strands, samples, device, frame_ms, family, value, radii, flip, flip_hair, noise, spp, fragments] = [
        "Screenshot", "Description", "Renderer", "Scene", "Width", "Height", "Distance", "Pixels", "Strands", "Samples", "GPU",
        "Total Frame Time", "Family", "Value", "Distance (radii)", "FLIP", "FLIP (hair)", "Reference Noise", "Reference Samples",
        "PPLL Fragments",
    ]
    .map(column);
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let f = fields(line);
        if f.len() != header.len() {
            bail!("results.csv line {}: {} fields under {} columns", n + 2, f.len(), header.len());
        }
        let get = |i: &Result<usize>| -> Result<&str> { Ok(f[*i.as_ref().map_err(|e| anyhow::anyhow!("{e}"))?].as_str()) };
        let num = |i: &Result<usize>| -> Result<f64> { get(i)?.parse::<f64>().with_context(|| format!("results.csv line {}: not a number", n + 2)) };
        let opt = |i: &Result<usize>| -> Result<Option<f64>> { Ok(get(i)?.parse::<f64>().ok()) };
        let value_text = get(&value)?.to_string();
        let x = value_text.parse::<f64>().unwrap_or(if value_text == "on" { 1.0 } else { 0.0 });
        rows.push(Row {
            index: get(&shot)?.trim_end_matches(".png").parse().unwrap_or(n),
            family: get(&family)?.to_string(),
            description: get(&description)?.to_string(),
            renderer: get(&renderer)?.to_string(),
            scene: get(&scene)?.to_string(),
            width: num(&width)? as u32,
            height: num(&height)? as u32,
            distance_radii: num(&radii)? as f32,
            distance_world: num(&distance)? as f32,
            value: value_text,
            x,
            hair_pixels: num(&pixels)? as u64,
            strands: num(&strands)? as u64,
            samples_per_ray: num(&samples)?,
            device: get(&device)?.to_string(),
            memory: Vec::new(),
            passes: Vec::new(),
            frame_ms: num(&frame_ms)?,
            ppll_fragments: num(&fragments)? as u64,
            flip: opt(&flip)?.map(|v| v as f32),
            flip_hair: opt(&flip_hair)?.map(|v| v as f32),
            reference_noise: opt(&noise)?.map(|v| v as f32),
            reference_samples: opt(&spp)?.map(|v| v as u32),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_keep_their_commas() {
        assert_eq!(fields(r#"a,"b, c","d ""e""",,f"#), ["a", "b, c", "d \"e\"", "", "f"]);
    }
}
