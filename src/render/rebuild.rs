//! Resources that follow the settings between frames: the instance buffers (`instances`),
//! the shadow map (`shadow_map_size`) and each style's volume (its resolution). Each rebuild
//! waits for the device, makes the new resource first (a failure leaves the renderer as it
//! was), points the passes at it, then drops the old one.

use super::camera::Camera;
use super::lod;
use super::renderer::{mesh_instance_buffer, Renderer};
use super::shadow_map::ShadowMap;
use super::style::{self, needs_volume};
use super::volume::{VolumeGrid, VolumeResources};
use crate::settings::RenderSettings;
use anyhow::{bail, Result};

impl Renderer {
    /// Rebuild whatever the settings no longer match; checks limits first.
    pub(super) fn follow_settings(&mut self, settings: &RenderSettings, camera: &Camera) -> Result<()> {
        if settings.animate && self.slots.iter().any(|s| s.animate.is_none()) {
            bail!("animate was off when this renderer was made; make a new renderer to animate");
        }
        if settings.instances as usize != self.offsets.len() {
            self.rebuild_instances(settings.instances)?;
        }
        if settings.shadow_map_size != self.shadow_map.size() {
            super::limits::check_shadow_map(&self.ctx, settings.shadow_map_size)?;
            self.rebuild_shadow_map(settings.shadow_map_size)?;
        }
        if needs_volume(settings) {
            let mut wanted = Vec::new();
            for (i, slot) in self.slots.iter().enumerate() {
                let grid = style::grid_for(settings, camera, slot.volume_bounds, slot.hair_radius, self.height);
                // An automatic resolution changes with every zoom step; rebuilding the volumes
                // costs more than a frame, so keep them until the voxel size is off by 25% (or
                // the lighting cells change: `animate` toggled).
                let ratio = grid.voxel / slot.volume.grid.voxel;
                let same_cells = grid.lighting_cell == slot.volume.grid.lighting_cell;
                let close = settings.volume_resolution == 0 && (0.8..1.25).contains(&ratio) && same_cells;
                if grid != slot.volume.grid && !close {
                    super::limits::check_volume(&self.ctx, &grid)?;
                    wanted.push((i, grid));
                }
            }
            if !wanted.is_empty() {
                self.rebuild_volumes(&wanted)?;
            }
        }
        Ok(())
    }

    /// Every style's new volume is made before any is installed: all or nothing.
    fn rebuild_volumes(&mut self, wanted: &[(usize, VolumeGrid)]) -> Result<()> {
        self.ctx.wait_idle()?;
        let mut volumes = Vec::with_capacity(wanted.len());
        for &(index, grid) in wanted {
            let mut volume = VolumeResources::new(&self.ctx, grid)?;
            volume.keep_counts(&self.ctx, self.slots[index].volume.counts_readback.is_some())?;
            volumes.push((index, volume));
        }
        for (index, volume) in volumes {
            self.slots[index].replace_volume(&self.ctx, volume, &self.volume_samplers)?;
        }
        Ok(())
    }

    fn rebuild_shadow_map(&mut self, size: u32) -> Result<()> {
        self.ctx.wait_idle()?;
        let map = ShadowMap::new(&self.ctx, size)?;
        for slot in &self.slots {
            slot.strands.bind_shadow_map(&map)?;
            slot.raymarch.bind_shadow_map(&map)?;
        }
        if let Some(m) = &self.meshes {
            m.bind_shadow_map(&map)?;
        }
        self.shadow_map = map;
        self.shadow_drawn = None;
        Ok(())
    }

    fn rebuild_instances(&mut self, count: u32) -> Result<()> {
        self.ctx.wait_idle()?;
        let offsets = lod::instance_offsets(count, self.scene_radius);
        // Every new buffer before any is installed: a failure changes nothing.
        let mut buffers = Vec::with_capacity(self.slots.len());
        for _ in &self.slots {
            buffers.push(style::instance_buffer(&self.ctx, offsets.len())?);
        }
        let mesh_instances = mesh_instance_buffer(&self.ctx, &offsets)?;
        for (slot, buffer) in self.slots.iter_mut().zip(buffers) {
            slot.replace_instances(buffer)?;
        }
        if let Some(m) = &self.meshes {
            m.bind_instances(&mesh_instances)?;
        }
        self.mesh_instances = mesh_instances;
        self.offsets = offsets;
        self.shadow_drawn = None;
        self.update_crowd_sphere();
        Ok(())
    }
}
