//! Built-in styles, generated deterministically so the renderer has hair without files.
//!
//! All three grow from a sphere of radius 10 at the origin (a head, or a furry ball):
//! +Y is up and the face looks along +Z. Strands leave the surface along its normal, bend
//! under gravity step by step, and are pushed back onto a shell just outside the sphere
//! whenever a step would enter it, so they drape over the head instead of through it.
//! Head hair is also combed: on the upper head it lies on that shell, swept back and down,
//! before hanging freely below the equator.

use super::rng::Rng;
use super::{HairStyle, ShadingHints};
use glam::Vec3;

/// The names `generate` accepts; the first is the default.
pub const NAMES: &[&str] = &["straight", "curly", "fur"];

/// Radius of the head (or ball) every style grows from.
pub const HEAD_RADIUS: f32 = 10.0;

const DOWN: Vec3 = Vec3::NEG_Y;

/// The named built-in style, or `None` for an unknown name.
pub fn generate(name: &str) -> Option<HairStyle> {
    match name {
        "straight" => Some(straight()),
        "curly" => Some(curly()),
        "fur" => Some(fur()),
        _ => None,
    }
}

/// Long straight hair: 50,000 strands of 13 points, 25-30 units long.
fn straight() -> HairStyle {
    const STRANDS: usize = 50_000;
    const POINTS: usize = 13;
    let mut rng = Rng::new(0x5717_A16E);
    let mut style = empty(
        "straight",
        STRANDS,
        POINTS,
        Vec3::new(0.36, 0.22, 0.12),
        0.042,
    );
    for _ in 0..STRANDS {
        let normal = scalp_normal(&mut rng);
        let length = 27.5 * rng.range(0.9, 1.1);
        let shell = HEAD_RADIUS * rng.range(1.005, 1.04);
        let grow = Growth {
            gravity: 0.38,
            jitter: 0.025,
            segment: length / (POINTS - 1) as f32,
            shell,
            combed: true,
        };
        grow.strand(&mut rng, normal, POINTS, &mut style.points);
        style.strand_segments.push(POINTS as u32 - 1);
    }
    style
}

/// Curly hair: 20,000 strands of 40 points, helices around a falling centre line.
fn curly() -> HairStyle {
    const STRANDS: usize = 20_000;
    const POINTS: usize = 40;
    /// Points per full turn of a curl.
    const POINTS_PER_TURN: f32 = 9.0;
    let mut rng = Rng::new(0xC0_12_17);
    let mut style = empty("curly", STRANDS, POINTS, Vec3::new(0.30, 0.15, 0.08), 0.042);
    let mut centre = Vec::with_capacity(POINTS);
    for _ in 0..STRANDS {
        let normal = scalp_normal(&mut rng);
        let length = 16.0 * rng.range(0.9, 1.1);
        let shell = HEAD_RADIUS * rng.range(1.01, 1.05);
        let grow = Growth {
            gravity: 0.22,
            jitter: 0.03,
            segment: length / (POINTS - 1) as f32,
            shell,
            combed: true,
        };
        centre.clear();
        grow.strand(&mut rng, normal, POINTS, &mut centre);
        let curl_radius = rng.range(0.45, 0.75);
        let phase = rng.range(0.0, std::f32::consts::TAU);
        let spin = if rng.next_f32() < 0.5 { 1.0 } else { -1.0 };
        add_helix(
            &centre,
            curl_radius,
            phase,
            spin * std::f32::consts::TAU / POINTS_PER_TURN,
            shell,
            &mut style.points,
        );
        style.strand_segments.push(POINTS as u32 - 1);
    }
    style
}

/// Short dense fur: 200,000 strands of 5 points, about 1.5 units long, over the whole ball.
fn fur() -> HairStyle {
    const STRANDS: usize = 200_000;
    const POINTS: usize = 5;
    let mut rng = Rng::new(0xF0_2F_02);
    let mut style = empty("fur", STRANDS, POINTS, Vec3::new(0.62, 0.50, 0.37), 0.03);
    for _ in 0..STRANDS {
        let normal = uniform_sphere(&mut rng);
        let length = 1.5 * rng.range(0.9, 1.1);
        let shell = HEAD_RADIUS * 1.002;
        let grow = Growth {
            gravity: 0.12,
            jitter: 0.06,
            segment: length / (POINTS - 1) as f32,
            shell,
            combed: false,
        };
        grow.strand(&mut rng, normal, POINTS, &mut style.points);
        style.strand_segments.push(POINTS as u32 - 1);
    }
    style
}

fn empty(name: &str, strands: usize, points: usize, color: Vec3, thickness: f32) -> HairStyle {
    HairStyle {
        name: format!("builtin:{name}"),
        strand_segments: Vec::with_capacity(strands),
        points: Vec::with_capacity(strands * points),
        thickness: None,
        transparency: None,
        colors: None,
        default_thickness: thickness,
        default_transparency: 0.0,
        default_color: color,
        info: format!("vkhr built-in style \"{name}\""),
        shading: ShadingHints::default(),
    }
}

/// How a strand grows from its root.
struct Growth {
    /// How strongly each free step turns the direction towards -Y.
    gravity: f32,
    /// Random turn per step, for a natural look.
    jitter: f32,
    /// Length of each segment.
    segment: f32,
    /// Radius strands must stay outside of.
    shell: f32,
    /// Whether the hair is combed: on the upper head it then lies on the shell, following
    /// `scalp_flow`, until it passes below the head's equator and hangs freely.
    combed: bool,
}

impl Growth {
    /// Appends `points` points of a strand rooted at `normal · HEAD_RADIUS`.
    fn strand(&self, rng: &mut Rng, normal: Vec3, points: usize, out: &mut Vec<Vec3>) {
        let mut p = normal * HEAD_RADIUS;
        // Leave the scalp along the normal; combed hair leans into its flow right away, as
        // a first segment (a tenth of the strand) straight out would look like a spike.
        let mut direction = if self.combed {
            (normal * 0.35 + scalp_flow(normal)).normalize()
        } else {
            normal
        };
        let mut on_scalp = self.combed && normal.y > 0.0;
        out.push(p);
        for _ in 1..points {
            let wobble = Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let next = if on_scalp {
                direction =
                    (scalp_flow(p.normalize_or(normal)) + wobble * self.jitter).normalize_or(DOWN);
                let next = (p + direction * self.segment).normalize_or(normal) * self.shell;
                on_scalp = next.y > 0.0;
                next
            } else {
                direction =
                    (direction + DOWN * self.gravity + wobble * self.jitter).normalize_or(DOWN);
                push_outside(p + direction * self.segment, self.shell)
            };
            // Follow the actual step, so a strand sliding over the head keeps sliding.
            direction = (next - p).normalize_or(direction);
            p = next;
            out.push(p);
        }
    }
}

/// The direction combed hair takes along the scalp at unit position `n`: down and back,
/// turning back more strongly at the front so hair from the hairline is swept over the top
/// and the face stays clear.
fn scalp_flow(n: Vec3) -> Vec3 {
    let comb = Vec3::new(0.0, -1.0, -(0.4 + 1.6 * n.z.max(0.0)));
    (comb - n * n.dot(comb)).normalize_or(Vec3::NEG_Z)
}

/// Moves `p` onto the sphere of radius `shell` if it is inside it.
fn push_outside(p: Vec3, shell: f32) -> Vec3 {
    let r = p.length();
    if r < shell {
        p.normalize_or(Vec3::Y) * shell
    } else {
        p
    }
}

/// Appends a helix winding around the polyline `centre`: the curl radius grows from 0 at
/// the root over the first few points so the strand still starts on the scalp.
fn add_helix(centre: &[Vec3], radius: f32, phase: f32, step: f32, shell: f32, out: &mut Vec<Vec3>) {
    // A parallel-transported frame: it turns with the centre line without the sudden flips
    // a per-point "any orthogonal vector" would give, which would kink the curl.
    let tangent = |k: usize| {
        let (a, b) = (
            centre[k.saturating_sub(1)],
            centre[(k + 1).min(centre.len() - 1)],
        );
        (b - a).normalize_or(DOWN)
    };
    let mut u = tangent(0).any_orthonormal_vector();
    for (k, &c) in centre.iter().enumerate() {
        let t = tangent(k);
        u = (u - t * u.dot(t)).normalize_or(t.any_orthonormal_vector());
        let v = t.cross(u);
        let ramp = (k as f32 / 4.0).min(1.0);
        let angle = phase + step * k as f32;
        let offset = (u * angle.cos() + v * angle.sin()) * radius * ramp;
        out.push(if k == 0 {
            c
        } else {
            push_outside(c + offset, shell)
        });
    }
}

/// A root direction on the scalp: the upper head, minus the face and forehead (front, +Z)
/// and minus the neck, reaching lower at the back for the nape.
fn scalp_normal(rng: &mut Rng) -> Vec3 {
    loop {
        let n = uniform_sphere(rng);
        let face = n.z > 0.3 && n.y < 0.5;
        let lowest = if n.z < -0.2 { -0.5 } else { -0.1 };
        if !face && n.y > lowest {
            return n;
        }
    }
}

/// Uniform on the unit sphere (Archimedes: uniform height, uniform angle).
fn uniform_sphere(rng: &mut Rng) -> Vec3 {
    let y = rng.range(-1.0, 1.0);
    let angle = rng.range(0.0, std::f32::consts::TAU);
    let ring = (1.0 - y * y).max(0.0).sqrt();
    Vec3::new(ring * angle.cos(), y, ring * angle.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_outside(style: &HairStyle, min_radius: f32) {
        let offsets = style.strand_offsets();
        for w in offsets.windows(2) {
            let root = style.points[w[0]];
            assert!(
                (root.length() - HEAD_RADIUS).abs() < 1e-3,
                "root {root} off the sphere"
            );
            for p in &style.points[w[0] + 1..w[1]] {
                assert!(p.length() >= min_radius - 1e-3, "{p} inside the head");
            }
        }
    }

    #[test]
    fn straight_hair() {
        let s = generate("straight").unwrap();
        assert!(s.strands() >= 50_000);
        assert_eq!(s.points.len(), s.strands() * 13);
        assert!(crate::hair::validate(&s).is_ok());
        assert_eq!(s.name, "builtin:straight");
        check_outside(&s, HEAD_RADIUS);
        // No roots on the face: front (+Z) and low.
        let offsets = s.strand_offsets();
        for &o in &offsets[..offsets.len() - 1] {
            let n = s.points[o] / HEAD_RADIUS;
            assert!(!(n.z > 0.3 && n.y < 0.5), "root on the face at {n}");
        }
        // Lengths 25-30 (± the push-outs shortening a few).
        for w in offsets.windows(2).take(1000) {
            let len: f32 = s.points[w[0]..w[1]]
                .windows(2)
                .map(|p| p[0].distance(p[1]))
                .sum();
            assert!((20.0..=30.3).contains(&len), "length {len}");
        }
        // The hair hangs: most tips are well below the roots.
        let below = offsets
            .windows(2)
            .filter(|w| s.points[w[1] - 1].y < s.points[w[0]].y - 10.0)
            .count();
        assert!(below > s.strands() * 9 / 10, "{below}");
    }

    #[test]
    fn curly_hair() {
        let s = generate("curly").unwrap();
        assert!(s.strands() >= 20_000);
        assert_eq!(s.points.len(), s.strands() * 40);
        assert!(crate::hair::validate(&s).is_ok());
        check_outside(&s, HEAD_RADIUS);
    }

    #[test]
    fn fur() {
        let s = generate("fur").unwrap();
        assert!(s.strands() >= 200_000);
        assert_eq!(s.points.len(), s.strands() * 5);
        assert!(crate::hair::validate(&s).is_ok());
        check_outside(&s, HEAD_RADIUS);
        let max = s.points.iter().map(|p| p.length()).fold(0.0, f32::max);
        assert!(max < HEAD_RADIUS + 1.7, "{max}");
    }

    #[test]
    fn deterministic_and_named() {
        assert_eq!(generate("straight"), generate("straight"));
        assert!(generate("bald").is_none());
        for name in NAMES {
            assert_eq!(generate(name).unwrap().name, format!("builtin:{name}"));
        }
    }
}
