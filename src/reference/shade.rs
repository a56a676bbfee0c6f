//! One sample of one pixel: the camera ray, stochastic transparency, and the shading event at
//! the surface it stops on (Kajiya-Kay or Lambert, a shadow ray, an AO ray).

use super::camera::CameraRays;
use super::sampling::{cosine_hemisphere, hash2, hash32, sobol_2d, uniform_sphere, unit};
use super::scene::{Prim, ReferenceScene, TRIANGLE};
use crate::settings::{RenderSettings, ShadingMode, ShadowMode};
use crate::shading::{apply_shading_mode, kajiya_kay, lambert, srgb_to_linear3};
use glam::Vec3;

/// What one sample saw: the colour (linear, the background where nothing stopped it) and
/// whether it stopped on a strand.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub rgb: Vec3,
    pub hair: bool,
    /// Rays traced for it (camera, shadow, AO).
    pub rays: u32,
}

/// The surface a camera ray stopped on.
enum Stop {
    Nothing,
    Strand { slot: usize, s: f32, t: f32 },
    Mesh { slot: usize, u: f32, v: f32, t: f32 },
}

/// Per render: the scene and everything the settings fix for every sample.
pub(crate) struct Integrator<'a> {
    scene: &'a ReferenceScene,
    rays: CameraRays,
    mode: ShadingMode,
    shadows: bool,
    ambient_occlusion: bool,
    mesh_ao: bool,
    ao_radius: f32,
    to_light: Vec3,
    intensity: Vec3,
    background: Vec3,
    tint: Option<Vec3>,
    hair_alpha: f32,
    exponents: Vec<f32>,
    /// Secondary rays start this far along (world units, relative to the scene's size).
    epsilon: f32,
}

/// A coin in [0, 1) for primitive `id` on the ray whose key is `key` (hash of its seed):
/// independent across primitives and rays, fixed for a primitive within a ray.
#[inline(always)]
fn coin(id: u32, key: u32) -> f32 {
    unit(hash32(id ^ key))
}

impl<'a> Integrator<'a> {
    pub fn new(scene: &'a ReferenceScene, settings: &RenderSettings, ao_radius: f32, mesh_ao: bool) -> Integrator<'a> {
        let mode = settings.shading;
        let uses_shadow = matches!(mode, ShadingMode::KajiyaKay | ShadingMode::Occlusion | ShadingMode::Shadows);
        let uses_ao = matches!(mode, ShadingMode::KajiyaKay | ShadingMode::Occlusion | ShadingMode::Ao);
        let exponents = scene
            .style_exponent
            .iter()
            .map(|&e| settings.specular_exponent.or(e).unwrap_or(crate::render::uniforms::DEFAULT_SPECULAR_EXPONENT))
            .collect();
        Integrator {
            scene,
            rays: CameraRays::new(&scene.camera, scene.width, scene.height),
            mode,
            shadows: uses_shadow && settings.shadows != ShadowMode::None,
            ambient_occlusion: uses_ao && settings.ambient_occlusion && ao_radius > 0.0,
            mesh_ao,
            ao_radius,
            to_light: Vec3::from(settings.light_direction).normalize_or(Vec3::Y),
            intensity: Vec3::from(settings.light_intensity),
            background: srgb_to_linear3(Vec3::from(settings.background)),
            tint: settings.hair_color.map(|c| srgb_to_linear3(Vec3::from(c))),
            hair_alpha: if settings.transparency { settings.hair_alpha } else { 1.0 },
            exponents,
            epsilon: scene.scale * 2e-6,
        }
    }

    /// Sample `index` of stream `stream` (0 or 1: the two independent half images) of pixel
    /// (`x`, `y`). A pure function of its arguments.
    pub fn sample(&self, x: u32, y: u32, stream: u32, index: u32) -> Sample {
        let pixel_seed = hash2(y * self.scene.width + x, 0x9e37_0000 ^ stream);
        let sample_seed = hash2(pixel_seed, index);
        let (u, v) = sobol_2d(index, pixel_seed);
        let (origin, dir, t_near, t_far) = self.rays.ray(x as f32 + u, y as f32 + v);
        let mut rays = 1;
        let stop = self.first_stop(origin, dir, t_near, t_far, hash32(hash2(sample_seed, 1)));
        let (rgb, hair) = match stop {
            Stop::Nothing => (self.background, false),
            Stop::Strand { slot, s, t } => {
                let prim = &self.scene.prims[slot];
                let point = prim.ribbon.p0 + prim.ribbon.e * s;
                let _ = t;
                let seg = self.scene.segments[prim.attr as usize];
                let (c0, c1) = (self.scene.point_color[seg.v0 as usize], self.scene.point_color[seg.v1 as usize]);
                let base = self.tint.unwrap_or_else(|| Vec3::new(c0[0], c0[1], c0[2]).lerp(Vec3::new(c1[0], c1[1], c1[2]), s));
                let (t0, t1) = (self.scene.point_tangent[seg.v0 as usize], self.scene.point_tangent[seg.v1 as usize]);
                let tangent = t0.lerp(t1, s).normalize_or(t0);
                let from_eye = (point - self.scene.camera.eye).normalize_or(dir);
                let exponent = self.exponents[seg.style as usize];
                let shaded = kajiya_kay(base, self.intensity, exponent, tangent, self.to_light, from_eye);
                let shadow = if self.shadows {
                    rays += 1;
                    self.visibility(point, self.to_light, f32::INFINITY, prim, hash32(hash2(sample_seed, 2)))
                } else {
                    1.0
                };
                let ao = if self.ambient_occlusion {
                    rays += 1;
                    let (a, b) = sobol_2d(index, hash2(pixel_seed, 3));
                    let direction = uniform_sphere(a, b);
                    self.visibility(point, direction, self.ao_radius, prim, hash32(hash2(sample_seed, 4)))
                } else {
                    1.0
                };
                (apply_shading_mode(self.mode, shaded, shadow, ao), true)
            }
            Stop::Mesh { slot, u, v, t } => {
                let prim = &self.scene.prims[slot];
                let tri = &self.scene.triangles[prim.attr as usize];
                let point = origin + dir * t;
                let [n0, n1, n2] = tri.normals;
                let geometric = tri.tri.geometric_normal().normalize_or(Vec3::Y);
                // Two-sided, as the GPU: the normal of a back face (seen from the eye) flips.
                let back = geometric.dot(dir) > 0.0;
                let mut normal = (n0 * (1.0 - u - v) + n1 * u + n2 * v).normalize_or(geometric);
                let side = if back { -geometric } else { geometric };
                if back {
                    normal = -normal;
                }
                let lit = normal.dot(self.to_light) > 0.0;
                let lifted = point + side * (self.epsilon * 4.0);
                // The GPU looks the shadow up only where the light reaches the front (n·l > 0).
                let shadow = if self.shadows && lit {
                    rays += 1;
                    self.visibility(lifted, self.to_light, f32::INFINITY, prim, hash32(hash2(sample_seed, 2)))
                } else {
                    1.0
                };
                let ao = if self.ambient_occlusion && self.mesh_ao {
                    rays += 1;
                    let (a, b) = sobol_2d(index, hash2(pixel_seed, 3));
                    let direction = cosine_hemisphere(normal, a, b);
                    self.visibility(lifted, direction, self.ao_radius, prim, hash32(hash2(sample_seed, 4)))
                } else {
                    1.0
                };
                let color = lambert(tri.albedo, normal, self.to_light, shadow);
                let rgb = match self.mode {
                    ShadingMode::KajiyaKay => color * ao,
                    mode => apply_shading_mode(mode, color, shadow, ao),
                };
                (rgb, false)
            }
        };
        Sample { rgb, hair, rays }
    }

    /// The first surface the camera ray stops on: a triangle always, a strand with
    /// probability α (a coin per strand, so the nearest accepted strand is found in one
    /// traversal, and the process equals "stop with probability α, else go on" strand by
    /// strand from the front).
    fn first_stop(&self, origin: Vec3, dir: Vec3, t_near: f32, t_far: f32, key: u32) -> Stop {
        let prims = &self.scene.prims;
        let hair_alpha = self.hair_alpha;
        let mut stop = Stop::Nothing;
        self.scene.bvh.traverse(origin, dir, t_far, |first, count, t_max| {
            for (slot, p) in prims[first..first + count].iter().enumerate() {
                let slot = first + slot;
                if p.id & TRIANGLE != 0 {
                    if let Some((t, u, v)) = self.scene.triangles[p.attr as usize].tri.intersect(origin, dir, t_near, *t_max) {
                        *t_max = t;
                        stop = Stop::Mesh { slot, u, v, t };
                    }
                    continue;
                }
                let c = coin(p.id, key);
                if c >= p.a0.max(p.a1) * hair_alpha {
                    continue; // this strand lets this ray through wherever it meets it
                }
                if let Some(hit) = p.ribbon.intersect(origin, dir, t_near, *t_max) {
                    if c < (p.a0 + (p.a1 - p.a0) * hit.s) * hair_alpha {
                        *t_max = hit.t;
                        stop = Stop::Strand { slot, s: hit.s, t: hit.t };
                    }
                }
            }
            false
        });
        stop
    }

    /// 1 if the ray from `origin` along `dir` (unit) reaches `t_max` past every triangle and
    /// past every strand's coin (each strand it meets stops it with probability α), else 0:
    /// an unbiased one-ray estimate of the transmittance ∏(1 − α), triangles giving 0. The
    /// primitive the ray leaves from and, for a strand, its neighbours in the strand (which
    /// touch it at the joints) are skipped.
    fn visibility(&self, origin: Vec3, dir: Vec3, t_max: f32, from: &Prim, key: u32) -> f32 {
        let prims = &self.scene.prims;
        let hair_alpha = self.hair_alpha;
        let t_min = self.epsilon;
        let mut blocked = false;
        self.scene.bvh.traverse(origin, dir, t_max, |first, count, t_max| {
            for p in &prims[first..first + count] {
                if p.id.wrapping_sub(from.id).wrapping_add(1) <= 2 && self.is_self_or_neighbour(p, from) {
                    continue;
                }
                if p.id & TRIANGLE != 0 {
                    if self.scene.triangles[p.attr as usize].tri.intersect(origin, dir, t_min, *t_max).is_some() {
                        blocked = true;
                        return true;
                    }
                    continue;
                }
                let c = coin(p.id, key);
                if c >= p.a0.max(p.a1) * hair_alpha {
                    continue;
                }
                if let Some(hit) = p.ribbon.intersect(origin, dir, t_min, *t_max) {
                    if c < (p.a0 + (p.a1 - p.a0) * hit.s) * hair_alpha {
                        blocked = true;
                        return true;
                    }
                }
            }
            false
        });
        if blocked { 0.0 } else { 1.0 }
    }

    /// `p` is `from` itself, or a segment of the same strand and copy sharing a point with it.
    fn is_self_or_neighbour(&self, p: &Prim, from: &Prim) -> bool {
        if p.id == from.id {
            return true;
        }
        if (p.id | from.id) & TRIANGLE != 0 {
            return false;
        }
        let (a, b) = (self.scene.segments[p.attr as usize], self.scene.segments[from.attr as usize]);
        a.v1 == b.v0 || a.v0 == b.v1
    }
}
