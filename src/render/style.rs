//! What the renderer keeps per hair style: its buffers, volume, uniforms and the passes'
//! bindings to them. Every style picks its own level of detail. Built field by field so that
//! a failure drops what was made before it.

use super::animate::AnimatePass;
use super::camera::Camera;
use super::content::StyleRef;
use super::geometry::HairGeometry;
use super::occlusion::OcclusionPass;
use super::ppll::PpllPool;
use super::raymarch::RaymarchPass;
use super::shadow_map::{ShadowMap, ShadowMapPass};
use super::strands::StrandPass;
use super::targets::Targets;
use super::vertex_light::VertexLightCache;
use super::uniforms::{self, FrameUniforms, SceneInfo};
use super::volume::{self, TransmittancePass, VolumeGrid, VolumeResources, VolumeSamplers, VoxelizePass};
use crate::gpu::{Buffer, GpuContext};
use crate::hair::ShadingHints;
use crate::settings::{RenderSettings, RendererKind, ShadowMode};
use anyhow::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;

pub struct StyleSlot {
    pub geometry: HairGeometry,
    /// The frame uniforms as this style sees them (its volume, width, colour, exponent).
    pub uniforms: Buffer,
    /// This frame's instance lists for this style, host-written each frame.
    pub instances: Buffer,
    pub shadow: ShadowMapPass,
    pub strands: StrandPass,
    /// Its rasterized copies' vertex light (a slot each), kept for static frames.
    pub vertex_light: VertexLightCache,
    pub volume: VolumeResources,
    pub voxelize: VoxelizePass,
    pub transmittance: TransmittancePass,
    pub occlusion: OcclusionPass,
    pub raymarch: RaymarchPass,
    pub animate: Option<AnimatePass>,
    /// The volume's bounds: the hair's, grown by the animation's reach.
    pub volume_bounds: (glam::Vec3, glam::Vec3),
    pub hair_center: glam::Vec3,
    pub hair_radius: f32,
    pub hints: ShadingHints,
    pub width: Option<f32>,
    pub scene: SceneInfo,
    /// What the volume was last voxelized from (`None`: never, or a new volume), and the
    /// frame uniforms its lighting (light transmittance, AO) was last computed with: a frame
    /// rebuilds either only when what it reads changed.
    pub volume_built: Option<VolumeKey>,
    pub lighting_built: Option<FrameUniforms>,
}

/// Everything the voxelization reads besides the hair's static buffers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeKey {
    pub grid: VolumeGrid,
    pub segments: u32,
    pub voxelization: crate::settings::Voxelization,
}

impl StyleSlot {
    /// Whether this frame must voxelize the style (`key`: what it would voxelize now).
    pub fn volume_stale(&self, key: &VolumeKey, animate: bool) -> bool {
        animate || self.volume_built.as_ref() != Some(key)
    }

    /// Whether this frame must recompute the lighting caches with `uniforms`.
    pub fn lighting_stale(&self, uniforms: &FrameUniforms, revoxelized: bool) -> bool {
        let now = lighting_inputs(uniforms);
        revoxelized || self.lighting_built.as_ref().is_none_or(|u| bytemuck::bytes_of(u) != bytemuck::bytes_of(&now))
    }
}

/// The uniforms as the lighting caches read them: without the clock (static hair; moving
/// hair is revoxelized anyway) and the linked-list pool's size, which they never read.
pub fn lighting_inputs(uniforms: &FrameUniforms) -> FrameUniforms {
    let mut u = *uniforms;
    u.animation[0] = 0.0;
    u.flags[3] = 0;
    u.pool[0] = 0;
    u
}

/// Whether a frame with these settings may read the volume.
pub fn needs_volume(settings: &RenderSettings) -> bool {
    !matches!(settings.renderer, RendererKind::Raster | RendererKind::Reference) || settings.shadows == ShadowMode::Volume || settings.ambient_occlusion
}

/// The volume grid for this view (see `volume::choose_resolution`).
pub fn grid_for(settings: &RenderSettings, camera: &Camera, bounds: (glam::Vec3, glam::Vec3), radius: f32, height: u32) -> VolumeGrid {
    if !needs_volume(settings) {
        // A placeholder: bound but never read.
        return VolumeGrid::around(bounds.0, bounds.1, 4, false);
    }
    let distance = (camera.eye - camera.target).length();
    let resolution = volume::choose_resolution(settings, radius, distance, camera.fov_y, height);
    VolumeGrid::around(bounds.0, bounds.1, resolution, settings.animate)
}

/// The bounds a style's volume covers: the hair, grown by the animation's reach.
pub fn volume_bounds(style: &StyleRef, settings: &RenderSettings) -> (glam::Vec3, glam::Vec3) {
    let hair = style.hair;
    let reach = if settings.animate { settings.animation_amplitude * hair.radius } else { 0.0 };
    (hair.bounds_min - glam::Vec3::splat(reach), hair.bounds_max + glam::Vec3::splat(reach))
}

/// Entries per copy in a style's instance buffer: a copy may be in both the rasterized and the
/// raymarched list, then each rasterized copy's strand level of detail
/// (`COPY_LODS_AT` × copies on) and its vertex light cache mode (`COPY_LIGHTS_AT` × copies on).
pub const INSTANCE_ENTRIES_PER_COPY: usize = 4;
/// Where the rasterized copies' own strand levels start, in copies (entries of 16 bytes).
pub const COPY_LODS_AT: usize = 2;
/// Where the rasterized copies' vertex light cache modes start (vertex_light.rs; x the mode's
/// `shader_value`).
pub const COPY_LIGHTS_AT: usize = 3;

pub fn instance_buffer(ctx: &GpuContext, count: usize) -> Result<Buffer> {
    let bytes = INSTANCE_ENTRIES_PER_COPY * count.max(1) * 16;
    Buffer::new(ctx, "instances", bytes as u64, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)
}

/// The linear mean of the style's (sRGB, packed) vertex colours.
fn mean_color(colors: &[u32]) -> glam::Vec3 {
    if colors.is_empty() {
        return glam::Vec3::splat(0.5);
    }
    // A sample is enough for a mean colour, and keeps this cheap on millions of vertices.
    let stride = (colors.len() / 4096).max(1);
    let (mut sum, mut n) = (glam::Vec3::ZERO, 0.0);
    for &c in colors.iter().step_by(stride) {
        let srgb = glam::Vec3::new((c & 0xff) as f32, ((c >> 8) & 0xff) as f32, ((c >> 16) & 0xff) as f32) / 255.0;
        sum += srgb.map(uniforms::srgb_to_linear);
        n += 1.0;
    }
    sum / n
}

/// What the passes of a style bind that the renderer shares between styles.
pub struct Shared<'a> {
    pub shadow_map: &'a ShadowMap,
    pub pool: &'a PpllPool,
    pub targets: &'a Targets,
    pub samplers: &'a VolumeSamplers,
    pub instances: usize,
}

impl StyleSlot {
    pub fn new(ctx: &GpuContext, style: &StyleRef, settings: &RenderSettings, camera: &Camera, height: u32, shared: &Shared) -> Result<StyleSlot> {
        let hair = style.hair;
        let geometry = HairGeometry::new(ctx, hair)?;
        let uniforms = Buffer::new(
            ctx,
            "frame uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let instances = instance_buffer(ctx, shared.instances)?;
        let shadow = ShadowMapPass::new(ctx, &geometry, &uniforms, &instances)?;
        let volume_bounds = volume_bounds(style, settings);
        let grid = grid_for(settings, camera, volume_bounds, hair.radius, height);
        let volume = VolumeResources::new(ctx, grid)?;
        let samplers = shared.samplers;
        let vertex_light = VertexLightCache::new(ctx, hair.positions.len(), shared.instances)?;
        let strands = StrandPass::new(ctx, &geometry, &uniforms, &instances, shared.shadow_map, shared.pool, &volume, samplers, shared.targets, &vertex_light)?;
        let voxelize = VoxelizePass::new(ctx, &geometry, &uniforms, &volume)?;
        let transmittance = TransmittancePass::new(ctx, &uniforms, &volume, samplers)?;
        let occlusion = OcclusionPass::new(ctx, &uniforms, &instances, &volume, samplers, shared.targets)?;
        let raymarch = RaymarchPass::new(ctx, &uniforms, shared.targets, &instances, shared.pool, shared.shadow_map, &volume, samplers)?;
        let animate = if settings.animate { Some(AnimatePass::new(ctx, hair, &geometry, &uniforms)?) } else { None };
        let base_thickness = hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let scene = SceneInfo {
            // The light's view: set to the whole crowd by the renderer.
            center: hair.center,
            radius: hair.radius,
            hair_radius: hair.radius,
            base_thickness: if base_thickness > 0.0 { base_thickness } else { 1.0 },
            pool_capacity: 0,
            volume: volume.grid,
            volume_color: mean_color(&hair.colors),
            time: 0.0,
            crossings: super::crossings::StrandCrossings::of(hair),
            segment_shape: super::segment_lod::SegmentShape::of(hair),
        };
        Ok(StyleSlot {
            geometry,
            uniforms,
            instances,
            shadow,
            strands,
            vertex_light,
            volume,
            voxelize,
            transmittance,
            occlusion,
            raymarch,
            animate,
            volume_bounds,
            hair_center: hair.center,
            hair_radius: hair.radius,
            hints: style.hints.clone(),
            width: style.width,
            scene,
            volume_built: None,
            lighting_built: None,
        })
    }

    /// Install a new volume (built by the caller, so a failure left the old one in place)
    /// and point every pass at it.
    pub fn replace_volume(&mut self, ctx: &GpuContext, volume: VolumeResources, samplers: &VolumeSamplers) -> Result<()> {
        self.voxelize.bind_volume(&volume)?;
        self.transmittance.bind_volume(ctx, &volume, samplers)?;
        self.strands.bind_volume(&volume, samplers)?;
        self.occlusion.bind_volume(ctx, &volume, samplers)?;
        self.raymarch.bind_volume(ctx, &volume, samplers)?;
        self.scene.volume = volume.grid;
        // The old volume drops here; the caller waited for the device.
        self.volume = volume;
        self.volume_built = None;
        self.lighting_built = None;
        Ok(())
    }

    /// Install a new instance buffer and point every pass at it.
    pub fn replace_instances(&mut self, instances: Buffer) -> Result<()> {
        self.strands.bind_instances(&instances)?;
        self.occlusion.bind_instances(&instances)?;
        self.shadow.bind_instances(&instances)?;
        self.raymarch.bind_instances(&instances)?;
        self.instances = instances;
        Ok(())
    }

    /// GPU memory of the style's volume and buffers (its geometry is `geometry.memory()`).
    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        let mut out = self.volume.memory();
        if let Some(a) = &self.animate {
            out.extend(a.memory());
        }
        out.extend([("frame_uniforms", self.uniforms.size), ("instances", self.instances.size), self.vertex_light.memory()]);
        out
    }
}
