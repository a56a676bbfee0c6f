//! The scene the reference traces: every strand segment of every style (and copy) as a ribbon
//! of the width its mode gives, every mesh triangle, one BVH over both, and what shading needs
//! at a hit (per-point colour, tangent, fade; per-triangle normals and albedo).

use super::bvh::Bvh;
use super::ribbon::{Ribbon, Triangle};
use super::width::{screen_factor, world_width};
use crate::render::camera::Camera;
use crate::render::SceneContent;
use crate::settings::{RenderSettings, WidthMode};
use anyhow::{bail, Result};
use glam::Vec3;

/// Marks a triangle in [`Prim::id`].
pub(crate) const TRIANGLE: u32 = 1 << 31;

/// Primitives a scene may hold (every copy counted): beyond this the BVH and the primitive
/// arrays would need more than about 10 GiB.
pub const MAX_PRIMITIVES: u64 = 100_000_000;

/// One primitive in leaf order: a ribbon with its base opacity at both ends, or a triangle.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(crate) struct Prim {
    pub ribbon: Ribbon,
    /// Colour alpha (× the tip fade in pixel mode) at each end; `hair_alpha` multiplies it at
    /// render time.
    pub a0: f32,
    pub a1: f32,
    /// Unique per primitive and copy: the seed of its coins, and what a secondary ray skips.
    /// `TRIANGLE` is set for triangles.
    pub id: u32,
    /// Index into `segments` (a ribbon, the copy's own segment) or `triangles`.
    pub attr: u32,
}

/// A segment's points (global indices into the per-point arrays) and style.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Segment {
    pub v0: u32,
    pub v1: u32,
    pub style: u32,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct MeshTriangle {
    pub tri: Triangle,
    pub normals: [Vec3; 3],
    pub albedo: Vec3,
}

/// The settings that shape the geometry: a scene built with other values of these must be
/// rebuilt (the others may change between renders).
#[derive(Clone, Debug, PartialEq)]
struct GeometryKey {
    width_mode: WidthMode,
    thickness_scale: f32,
    strand_width: f32,
    instances: u32,
    strand_ratio: f32,
}

impl GeometryKey {
    fn of(settings: &RenderSettings) -> GeometryKey {
        GeometryKey {
            width_mode: settings.width_mode,
            thickness_scale: settings.thickness_scale,
            strand_width: settings.strand_width,
            instances: settings.instances,
            strand_ratio: settings.strand_ratio,
        }
    }
}

/// Everything the reference traces for one camera and image size. Build it with
/// [`ReferenceScene::new`]; render it with [`super::render`] or an [`super::Accumulator`].
pub struct ReferenceScene {
    pub(crate) prims: Vec<Prim>,
    pub(crate) bvh: Bvh,
    /// Per point (every style's points one after the other): linear rgb and alpha as the file
    /// gives them, unit tangent.
    pub(crate) point_color: Vec<[f32; 4]>,
    pub(crate) point_tangent: Vec<Vec3>,
    pub(crate) segments: Vec<Segment>,
    /// Per style: the Kajiya-Kay exponent's file value (a setting may override it).
    pub(crate) style_exponent: Vec<Option<f32>>,
    pub(crate) triangles: Vec<MeshTriangle>,
    pub(crate) camera: Camera,
    pub width: u32,
    pub height: u32,
    /// Half the diagonal of everything's bounds (sets the ray offsets).
    pub(crate) scale: f32,
    key: GeometryKey,
}

impl ReferenceScene {
    /// Builds the ribbons (widths per `width_mode`, for this camera and view height in pixel
    /// mode), the triangles and the BVH. `instances` > 1 copies every style and mesh on the
    /// GPU's grid (`render::lod::instance_offsets`), all drawn as strands.
    pub fn new(content: &SceneContent, settings: &RenderSettings, camera: &Camera, width: u32, height: u32) -> Result<ReferenceScene> {
        use rayon::prelude::*;
        if width == 0 || height == 0 {
            bail!("the reference image must be at least 1x1, got {width}x{height}");
        }
        if content.styles.is_empty() && content.meshes.is_empty() {
            bail!("the scene has nothing to draw (no hair style and no mesh)");
        }
        let refs = content.refs();
        let (_, scene_radius) = crate::render::content::scene_sphere(&refs, &content.meshes);
        let offsets = crate::render::lod::instance_offsets(settings.instances, scene_radius);
        let local_segments: u64 = content.styles.iter().map(|s| s.hair.segments as u64).sum();
        let local_triangles: u64 = content.meshes.iter().map(|m| m.triangles() as u64).sum();
        let total = (local_segments + local_triangles) * offsets.len() as u64;
        if total > MAX_PRIMITIVES {
            bail!(
                "the reference would trace {total} primitives ({local_segments} segments and {local_triangles} triangles × {} copies), more than its limit of {MAX_PRIMITIVES}",
                offsets.len()
            );
        }

        let forward = (camera.target - camera.eye).normalize();
        let mut point_color = Vec::new();
        let mut point_tangent = Vec::new();
        let mut point_fade = Vec::new();
        let mut point_position = Vec::new();
        let mut segments = Vec::with_capacity(local_segments as usize);
        let mut style_exponent = Vec::new();
        let mut style_width = Vec::new();
        for (k, style) in content.styles.iter().enumerate() {
            let hair = &style.hair;
            let base = point_color.len() as u32;
            let largest = hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
            let largest = if largest > 0.0 { largest } else { 1.0 };
            for (p, (&c, t)) in hair.positions.iter().zip(hair.colors.iter().zip(&hair.tangents)) {
                let rgba = [c & 0xff, (c >> 8) & 0xff, (c >> 16) & 0xff, c >> 24].map(|b| b as f32 / 255.0);
                let rgb = crate::shading::srgb_to_linear3(Vec3::new(rgba[0], rgba[1], rgba[2]));
                point_color.push([rgb.x, rgb.y, rgb.z, rgba[3]]);
                point_tangent.push(Vec3::new(t[0], t[1], t[2]));
                point_fade.push((p[3] / largest).min(1.0));
                point_position.push(*p);
            }
            // `strand_ratio`: the GPU's prefix of the (shuffled) strands.
            let (_, _, drawn) = crate::hair::prepare::strand_prefix(&hair.strand_ends, settings.strand_ratio);
            for pair in hair.indices[..drawn as usize].chunks_exact(2) {
                segments.push(Segment { v0: base + pair[0], v1: base + pair[1], style: k as u32 });
            }
            style_exponent.push(style.hints.specular_exponent);
            style_width.push(style.width);
        }
        let mut triangles = Vec::with_capacity(local_triangles as usize);

        // Every copy of every segment, then every copy of every triangle.
        let world_per_pixel = |depth: f32, pixels: Option<f32>| world_width(settings, pixels, 0.0, depth, camera.fov_y, height);
        let mut prims: Vec<Prim> = Vec::with_capacity(total as usize);
        for (copy, offset) in offsets.iter().enumerate() {
            let first_id = copy as u32 * segments.len() as u32;
            let batch: Vec<Prim> = segments
                .par_iter()
                .enumerate()
                .map(|(i, seg)| {
                    let (q0, q1) = (point_position[seg.v0 as usize], point_position[seg.v1 as usize]);
                    let p0 = Vec3::new(q0[0], q0[1], q0[2]) + *offset;
                    let p1 = Vec3::new(q1[0], q1[1], q1[2]) + *offset;
                    let e = p1 - p0;
                    let (w0, w1) = match settings.width_mode {
                        WidthMode::Pixels => {
                            let pixels = style_width[seg.style as usize];
                            let factor = screen_factor(camera.eye, forward, p0, e);
                            let depth = |p: Vec3| (p - camera.eye).dot(forward);
                            (world_per_pixel(depth(p0), pixels) * factor, world_per_pixel(depth(p1), pixels) * factor)
                        }
                        WidthMode::World => (world_width(settings, None, q0[3], 0.0, camera.fov_y, height), world_width(settings, None, q1[3], 0.0, camera.fov_y, height)),
                    };
                    let alpha = |v: u32| {
                        let fade = if settings.width_mode == WidthMode::Pixels { point_fade[v as usize] } else { 1.0 };
                        point_color[v as usize][3] * fade
                    };
                    Prim {
                        ribbon: Ribbon { p0, hw0: 0.5 * w0, e, hw1: 0.5 * w1 },
                        a0: alpha(seg.v0),
                        a1: alpha(seg.v1),
                        id: first_id + i as u32,
                        attr: i as u32,
                    }
                })
                .collect();
            prims.extend(batch);
        }
        let mut tri_id = 0u32;
        for offset in &offsets {
            for mesh in &content.meshes {
                for t in mesh.indices.chunks_exact(3) {
                    let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize] + *offset);
                    let normals = [t[0], t[1], t[2]].map(|i| mesh.normals[i as usize]);
                    let attr = triangles.len() as u32;
                    triangles.push(MeshTriangle { tri: Triangle::new(a, b, c), normals, albedo: mesh.albedo });
                    prims.push(Prim { ribbon: Ribbon::default(), a0: 1.0, a1: 1.0, id: TRIANGLE | tri_id, attr });
                    tri_id += 1;
                }
            }
        }

        let bounds: Vec<(Vec3, Vec3)> = prims
            .par_iter()
            .map(|p| if p.id & TRIANGLE != 0 { triangles[p.attr as usize].tri.bounds() } else { p.ribbon.bounds() })
            .collect();
        let bvh = Bvh::build(&bounds);
        let prims: Vec<Prim> = bvh.order.par_iter().map(|&i| prims[i as usize]).collect();
        let (lo, hi) = bounds.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), b| (lo.min(b.0), hi.max(b.1)));
        let scale = ((hi - lo).length() * 0.5).max(1e-6);
        Ok(ReferenceScene {
            prims,
            bvh,
            point_color,
            point_tangent,
            segments,
            style_exponent,
            triangles,
            camera: *camera,
            width,
            height,
            scale,
            key: GeometryKey::of(settings),
        })
    }

    /// Can this scene be rendered with `settings`? Only the settings that shape the geometry
    /// matter (`width_mode`, `thickness_scale`, `strand_width`, `instances`).
    pub fn matches(&self, settings: &RenderSettings) -> bool {
        self.key == GeometryKey::of(settings)
    }

    /// Primitives traced (ribbons and triangles, every copy).
    pub fn primitives(&self) -> usize {
        self.prims.len()
    }

    /// BVH nodes.
    pub fn nodes(&self) -> usize {
        self.bvh.node_count()
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }
}
