//! Ray-primitive intersections: the camera-facing ribbon a strand segment is, and two-sided
//! triangles. Pure geometry on `glam` vectors.

use glam::Vec3;

/// A strand segment as a ribbon: the centre line `p0 → p0 + e`, with half widths `hw0`, `hw1`
/// at its ends (linear in between).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Ribbon {
    pub p0: Vec3,
    pub hw0: f32,
    pub e: Vec3,
    pub hw1: f32,
}

/// Where a ray meets a ribbon: the ray parameter and the segment parameter (0 at `p0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RibbonHit {
    pub t: f32,
    pub s: f32,
}

impl Ribbon {
    /// The ray `origin + t · dir` (`dir` unit length) against the ribbon, for t in
    /// (`t_min`, `t_max`).
    ///
    /// The ribbon faces the ray (pbrt's "flat" curves, Embree's flat linear curves): the ray
    /// hits it where it passes the centre line closer than the half width there. The closest
    /// approach of the two lines gives both parameters; the segment parameter must lie in
    /// [0, 1), so the ends are cut square to the centre line and a joint between two segments
    /// of a straight strand belongs to exactly one of them. A ray parallel to the segment
    /// (seeing it end-on, no area) misses.
    #[inline]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<RibbonHit> {
        let w = origin - self.p0;
        let b = dir.dot(self.e);
        let c = self.e.dot(self.e);
        let denom = c - b * b;
        if denom <= c * 1e-7 {
            return None;
        }
        let dw = dir.dot(w);
        let ew = self.e.dot(w);
        let s = (ew - b * dw) / denom;
        if !(0.0..1.0).contains(&s) {
            return None;
        }
        let t = (b * ew - c * dw) / denom;
        if t <= t_min || t >= t_max {
            return None;
        }
        let gap = w + dir * t - self.e * s;
        let hw = self.hw0 + (self.hw1 - self.hw0) * s;
        if gap.length_squared() <= hw * hw {
            Some(RibbonHit { t, s })
        } else {
            None
        }
    }

    /// The box around every point of the ribbon: the ends' boxes grown by their half widths
    /// (a ribbon facing any ray lies within the swept disc of radius `hw(s)`).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let p1 = self.p0 + self.e;
        let lo = (self.p0 - Vec3::splat(self.hw0)).min(p1 - Vec3::splat(self.hw1));
        let hi = (self.p0 + Vec3::splat(self.hw0)).max(p1 + Vec3::splat(self.hw1));
        (lo, hi)
    }
}

/// A triangle `v0, v0 + e1, v0 + e2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub v0: Vec3,
    pub e1: Vec3,
    pub e2: Vec3,
}

impl Triangle {
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Triangle {
        Triangle { v0: a, e1: b - a, e2: c - a }
    }

    /// Two-sided Möller-Trumbore: (t, barycentric u, v) for t in (`t_min`, `t_max`).
    #[inline]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        let p = dir.cross(self.e2);
        let det = self.e1.dot(p);
        if det.abs() < 1e-20 {
            return None;
        }
        let inv = 1.0 / det;
        let s = origin - self.v0;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(self.e1);
        let v = dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.e2.dot(q) * inv;
        if t <= t_min || t >= t_max {
            return None;
        }
        Some((t, u, v))
    }

    /// The geometric normal (v1 − v0) × (v2 − v0), not normalised: it faces the side from
    /// which the triangle is counter-clockwise, the GPU's front face.
    pub fn geometric_normal(&self) -> Vec3 {
        self.e1.cross(self.e2)
    }

    pub fn bounds(&self) -> (Vec3, Vec3) {
        let (b, c) = (self.v0 + self.e1, self.v0 + self.e2);
        (self.v0.min(b).min(c), self.v0.max(b).max(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_past_a_ribbon_hits_within_the_half_width() {
        // A vertical segment at z = -5 from y = -1 to 1, half width 0.1.
        let r = Ribbon { p0: Vec3::new(0.0, -1.0, -5.0), hw0: 0.1, e: Vec3::new(0.0, 2.0, 0.0), hw1: 0.1 };
        let d = |x: f32, y: f32| Vec3::new(x, y, -5.0).normalize();
        let hit = r.intersect(Vec3::ZERO, d(0.0, 0.5), 0.0, f32::INFINITY).unwrap();
        assert!((hit.s - 0.75).abs() < 1e-5 && (hit.t - d(0.0, 0.5).dot(Vec3::new(0.0, 0.5, -5.0))).abs() < 1e-4);
        // The closest-approach distance is the ray's distance from the line: x = 0.099·(5/5).
        assert!(r.intersect(Vec3::ZERO, d(0.099, 0.0), 0.0, f32::INFINITY).is_some());
        assert!(r.intersect(Vec3::ZERO, d(0.101, 0.0), 0.0, f32::INFINITY).is_none());
        // Square ends: past y = 1 nothing, whatever the width.
        assert!(r.intersect(Vec3::ZERO, d(0.0, 1.01), 0.0, f32::INFINITY).is_none());
        // The t range is respected.
        assert!(r.intersect(Vec3::ZERO, d(0.0, 0.0), 0.0, 4.0).is_none());
        assert!(r.intersect(Vec3::ZERO, d(0.0, 0.0), 5.5, f32::INFINITY).is_none());
        // End-on: no area.
        assert!(r.intersect(Vec3::new(0.0, -3.0, -5.0), Vec3::Y, 0.0, f32::INFINITY).is_none());
        // A tapering ribbon is narrower towards its thin end.
        let taper = Ribbon { hw1: 0.0, ..r };
        assert!(taper.intersect(Vec3::ZERO, d(0.04, -0.5), 0.0, f32::INFINITY).is_some());
        assert!(taper.intersect(Vec3::ZERO, d(0.04, 0.5), 0.0, f32::INFINITY).is_none());
        let (lo, hi) = r.bounds();
        assert_eq!((lo, hi), (Vec3::new(-0.1, -1.1, -5.1), Vec3::new(0.1, 1.1, -4.9)));
    }

    #[test]
    fn triangles_are_two_sided() {
        let t = Triangle::new(Vec3::new(-1.0, -1.0, -3.0), Vec3::new(1.0, -1.0, -3.0), Vec3::new(0.0, 1.0, -3.0));
        let (hit_t, _, _) = t.intersect(Vec3::ZERO, -Vec3::Z, 0.0, f32::INFINITY).unwrap();
        assert!((hit_t - 3.0).abs() < 1e-6);
        assert!(t.intersect(Vec3::new(0.0, 0.0, -6.0), Vec3::Z, 0.0, f32::INFINITY).is_some());
        assert!(t.intersect(Vec3::new(2.0, 0.0, 0.0), -Vec3::Z, 0.0, f32::INFINITY).is_none());
        // Counter-clockwise seen from +z: the normal faces +z.
        assert!(t.geometric_normal().z > 0.0);
    }
}
