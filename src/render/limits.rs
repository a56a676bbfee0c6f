//! Every limit known before the work starts: the resources a scene and its settings need are
//! sized here from the device's limits, and a request the device cannot hold is refused with
//! one line naming the setting, what it needs and the limit (exit code 2), before anything is
//! allocated or rendered.

use super::camera::Camera;
use super::content::StyleRef;
use super::ppll::{PpllPool, NODE_BYTES};
use super::renderer::{initial_nodes, style_grid};
use super::style::needs_volume;
use super::volume::resources::images_for;
use super::volume::VolumeGrid;
use crate::gpu::GpuContext;
use crate::settings::RenderSettings;

/// A request beyond what the device holds: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct LimitError(pub String);

fn refuse<T>(text: String) -> anyhow::Result<T> {
    Err(LimitError(text).into())
}

/// Bytes in a short human form (MB or GB, decimal).
pub fn show_bytes(bytes: u64) -> String {
    if bytes >= 1_000_000_000 {
        format!("{:.2} GB", bytes as f64 / 1e9)
    } else {
        format!("{:.1} MB", bytes as f64 / 1e6)
    }
}

/// What a renderer for this scene would allocate up front, per resource.
struct Budget<'a> {
    ctx: &'a GpuContext,
    total: u64,
}

impl Budget<'_> {
    /// One allocation of `bytes` for `what`, asked for by `why` (a setting or flag).
    fn allocation(&mut self, what: &str, bytes: u64, why: &str) -> anyhow::Result<()> {
        let limit = self.ctx.max_allocation_size;
        if bytes > limit {
            return refuse(format!(
                "{why}: the {what} would take {} in one allocation; {} allows at most {}",
                show_bytes(bytes),
                self.ctx.device_name,
                show_bytes(limit)
            ));
        }
        self.total += bytes;
        Ok(())
    }

    fn image_2d(&mut self, what: &str, width: u32, height: u32, texel_bytes: u64, why: &str) -> anyhow::Result<()> {
        let max = self.ctx.properties.limits.max_image_dimension2_d;
        if width > max || height > max {
            return refuse(format!("{why}: the {what} would be {width}x{height}; {} allows at most {max} per side", self.ctx.device_name));
        }
        self.allocation(what, width as u64 * height as u64 * texel_bytes, why)
    }
}

/// Check the volume a grid needs against the 3D image and allocation limits.
pub fn check_volume(ctx: &GpuContext, grid: &VolumeGrid) -> anyhow::Result<()> {
    let mut budget = Budget { ctx, total: 0 };
    volume_into(&mut budget, grid)
}

fn volume_into(budget: &mut Budget, grid: &VolumeGrid) -> anyhow::Result<()> {
    let max = budget.ctx.properties.limits.max_image_dimension3_d;
    let why = format!("setting volume_resolution (a {}x{}x{} grid)", grid.dims.x, grid.dims.y, grid.dims.z);
    for image in images_for(grid) {
        let e = image.extent;
        if e.max_element() > max {
            return refuse(format!(
                "{why}: the {} would be {}x{}x{}; {} allows at most {max} per side",
                image.name, e.x, e.y, e.z, budget.ctx.device_name
            ));
        }
        budget.allocation(image.name, image.bytes(), &why)?;
    }
    let bricks = super::volume::resources::brick_buffer_bytes(grid);
    let range = budget.ctx.properties.limits.max_storage_buffer_range as u64;
    if bricks > range {
        return refuse(format!("{why}: its brick list would take {}; {} binds at most {}", show_bytes(bricks), budget.ctx.device_name, show_bytes(range)));
    }
    budget.allocation("volume bricks", bricks, &why)
}

/// Check a shadow map of `size` texels per side.
pub fn check_shadow_map(ctx: &GpuContext, size: u32) -> anyhow::Result<()> {
    Budget { ctx, total: 0 }.image_2d("shadow map", size, size, 4, &format!("setting shadow_map_size={size}"))
}

/// The hair's points and indices against the texel-buffer reads' element limit (`texels`).
fn texel_buffers_fit(why: &str, points: u64, indices: u64, texels: u64, device: &str) -> anyhow::Result<()> {
    if points.max(indices) > texels {
        return refuse(format!("{why}: {points} points and {indices} indices; {device} reads at most {texels} texels per buffer"));
    }
    Ok(())
}

/// Check everything a renderer for this scene allocates before it draws its first frame;
/// `offsets` are the crowd's copies. Returns the first linked-list pool's size in nodes (the
/// renderer allocates the pool checked here).
pub fn check_scene(
    ctx: &GpuContext,
    styles: &[StyleRef],
    meshes: &[crate::mesh::Mesh],
    settings: &RenderSettings,
    camera: &Camera,
    (width, height): (u32, u32),
    offsets: &[glam::Vec3],
) -> anyhow::Result<u64> {
    if styles.is_empty() {
        return refuse("a scene needs at least one hair style".into());
    }
    let mut budget = Budget { ctx, total: 0 };
    let view = format!("--width {width} --height {height}");
    if width == 0 || height == 0 {
        return refuse(format!("{view}: a view needs at least one pixel"));
    }
    // Colour (RGBA16F), depth, output, the list heads, the readback copy; the mesh layer.
    for (what, texel) in [("colour target", 8), ("depth target", 4), ("output image", 4), ("linked-list heads", 4), ("readback buffer", 4)] {
        budget.image_2d(what, width, height, texel, &view)?;
    }
    if !meshes.is_empty() {
        budget.image_2d("mesh colour layer", width, height, 8, &view)?;
    }
    budget.image_2d("shadow map", settings.shadow_map_size, settings.shadow_map_size, 4, &format!("setting shadow_map_size={}", settings.shadow_map_size))?;

    // The shaders read the hair's points and indices as texel buffers (render/geometry.rs).
    let texels = ctx.properties.limits.max_texel_buffer_elements as u64;
    for (i, style) in styles.iter().enumerate() {
        let hair = style.hair;
        let why = format!("hair style {} ({} strands, {} points)", i + 1, hair.strands, hair.positions.len());
        let point_bytes = std::mem::size_of_val(hair.positions.as_slice()) as u64;
        if hair.indices.len() as u64 > u32::MAX as u64 {
            return refuse(format!("{why}: more segments than 32-bit indices address"));
        }
        texel_buffers_fit(&why, hair.positions.len() as u64, hair.indices.len() as u64, texels, &ctx.device_name)?;
        let (_, light_cache) = super::vertex_light::size_on(ctx, hair.positions.len(), offsets.len());
        for (what, bytes) in [("positions", point_bytes), ("tangents", point_bytes), ("colours", point_bytes / 4), ("indices", hair.indices.len() as u64 * 4), ("vertex light cache", light_cache)] {
            budget.allocation(what, bytes, &why)?;
        }
        if needs_volume(settings) {
            volume_into(&mut budget, &style_grid(style, settings, camera, height))?;
        }
    }

    // Beyond the largest pool the list is rendered in screen tiles: no refusal, only the pool.
    let nodes = initial_nodes(styles, settings, camera, width, height, offsets);
    budget.allocation("linked-list nodes", PpllPool::capacity_for(ctx, nodes) * NODE_BYTES, &view)?;

    let heap = ctx.device_local_heap;
    if heap > 0 && budget.total > heap {
        return refuse(format!(
            "{view} with these settings: the renderer needs {} of device memory; {} has {}",
            show_bytes(budget.total),
            ctx.device_name,
            show_bytes(heap)
        ));
    }
    Ok(nodes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texel_buffers_hold_up_to_the_limit_and_refuse_one_more() {
        assert!(texel_buffers_fit("hair style 1", 100, 99, 100, "gpu").is_ok());
        for (points, indices) in [(101, 50), (50, 101)] {
            let err = texel_buffers_fit("hair style 1", points, indices, 100, "gpu").unwrap_err();
            assert!(err.downcast_ref::<LimitError>().is_some(), "a limit refusal exits 2");
            assert_eq!(err.to_string(), format!("hair style 1: {points} points and {indices} indices; gpu reads at most 100 texels per buffer"));
        }
    }
}
