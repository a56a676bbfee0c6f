//! One frame: each style's uniforms and instance lists are written, the frame plan decides
//! which passes run (`plan.rs`), and the passes are recorded in order; then the frame's
//! counters are read back into its report.

use super::camera::Camera;
use super::graph::{self, FrameRecorder, Submission};
use super::lod;
use super::plan::{raymarch_shadows, FramePlan};
use super::renderer::{line_width_for, strand_pixels, Renderer};
use super::raymarch_scale;
use super::segment_lod;
use super::report::{FrameOutput, LodStats, PpllStats, VolumeStats};
use super::strands::StrandDraw;
use super::shadow_map::{ShadowKey, ShadowStyleKey};
use super::strand_lod::{self, StrandLod};
use super::style::VolumeKey;
use super::uniforms::{self, shadow_mode_value, FrameUniforms};
use super::draw::tile_rect;
use super::vertex_light::{LightCache, VertexLightDraw, VertexLightKey};
use super::{clear, readback};
use crate::settings::{RenderSettings, StrandRasterizer};
use crate::shader_interface::frame_counter;
use anyhow::Result;

impl Renderer {
    pub(super) fn render_once(&mut self, settings: &RenderSettings, camera: &Camera, submission: Submission, readback: bool) -> Result<FrameOutput> {
        let ctx = self.ctx.clone();
        let background = settings.background.map(uniforms::srgb_to_linear);
        // Each style and copy picks its level, which decides which paths run for it:
        // nothing is drawn twice for nothing.
        let mut lists = Vec::with_capacity(self.slots.len());
        let mut line_widths = Vec::with_capacity(self.slots.len());
        let mut written = Vec::with_capacity(self.slots.len());
        let mut strand_lods = Vec::with_capacity(self.slots.len());
        // Per style: what its level draws (the nearest rasterized copy's, the line pipeline's).
        let mut drawn_counts = Vec::with_capacity(self.slots.len());
        let mut shadow_lods = Vec::with_capacity(self.slots.len());
        let mut shadow_line_widths = Vec::with_capacity(self.slots.len());
        let mut volume_lods = Vec::with_capacity(self.slots.len());
        // Per style: strands the compute rasterizer draws over its rasterized copies, and how
        // many copies.
        let mut copy_drawn = Vec::with_capacity(self.slots.len());
        // Per style: the share of the whole set's optical depth its first rasterized copy's
        // strands keep, for occlusion culling (render/occlusion.rs).
        let mut occluder_shares = Vec::with_capacity(self.slots.len());
        // Per style: segments per chord of its nearest rasterized copy (segment_lod.rs).
        let mut segments_per_chord = Vec::with_capacity(self.slots.len());
        // Per style: each rasterized copy's strands and segments per chord (what its slot of the
        // vertex light cache holds: vertex_light.rs).
        let mut copy_draws = Vec::with_capacity(self.slots.len());
        let compute_strands = settings.antialiasing && settings.transparency && settings.strand_rasterizer == StrandRasterizer::Compute;
        for slot in &mut self.slots {
            slot.scene.pool_capacity = self.pool.capacity as u32;
            let width = slot.width.unwrap_or(settings.strand_width);
            let mut frame_uniforms = FrameUniforms::new(camera, settings, &slot.hints, &slot.scene, self.width, self.height, width);
            let list = lod::instance_lists(settings, camera.eye, slot.hair_center, slot.hair_radius, camera.fov_y, &self.offsets);
            // Strand level of detail from the nearest rasterized copy (the one that needs
            // the most strands).
            let nearest = lod::nearest(camera.eye, list.entries[..list.raster as usize].iter().map(|e| slot.hair_center + glam::Vec3::new(e[0], e[1], e[2])));
            let level = match nearest {
                Some(center) => strand_lod::choose(settings, &slot.scene.crossings, camera, self.height, center, width, slot.scene.base_thickness),
                None => StrandLod::ALL,
            };
            let view = nearest.unwrap_or(slot.hair_center) - camera.eye;
            let light = glam::Vec3::from(settings.light_direction);
            let volume_level = strand_lod::choose_for_volume(settings, &slot.scene.crossings, nearest.map(|_| &level), slot.volume.grid.voxel, view, light);
            frame_uniforms.voxel_scale[3] = volume_level.target;
            volume_lods.push(volume_level);
            // The shadow map's own subset, chosen for its texels.
            // The strands' width in the map: their world width where the hair is (in pixel mode
            // a pixel's there, as the ADSM density in uniforms.rs takes it).
            let strand_world = super::renderer::strand_world_width(settings, camera, self.height, slot.scene.center, width, slot.scene.base_thickness);
            let line_texels = super::shadow_map::line_width(&ctx, settings, strand_world, slot.scene.radius);
            shadow_line_widths.push(line_texels);
            let texel = 2.0 * slot.scene.radius * super::camera::LIGHT_BOX_MARGIN / settings.shadow_map_size as f32;
            let own_shadow_level = strand_lod::choose_for_shadow_map(settings, &slot.scene.crossings, light, line_texels * texel);
            // At least the strands the camera draws: a drawn strand the map lacks finds no
            // first occluder at itself and is lit as if the strands nearer the light were
            // a gap deeper.
            let shadow_level = match nearest {
                Some(_) => StrandLod { target: own_shadow_level.target.max(level.target), ..own_shadow_level },
                None => own_shadow_level,
            };
            frame_uniforms.lod = [settings.hair_alpha, level.target, strand_lod::shadow_map_gap(&shadow_level, frame_uniforms.shadow[1]), line_texels];
            shadow_lods.push(shadow_level);
            // The compute rasterizer gives each rasterized copy its own level (the line
            // pipeline's one instanced draw takes the nearest copy's for all): strands drawn
            // (exact in an f32 below 2^24), the hair alpha and the target ratio.
            let copies = self.offsets.len();
            let mut copy_lods = Vec::with_capacity(list.raster as usize);
            let mut drawn = 0u64;
            let mut drawn_by_copy = Vec::with_capacity(list.raster as usize);
            // Only the compute rasterizer reads them.
            let rasterized = if compute_strands { list.raster as usize } else { 0 };
            for e in &list.entries[..rasterized] {
                let center = slot.hair_center + glam::Vec3::new(e[0], e[1], e[2]);
                let own = strand_lod::choose(settings, &slot.scene.crossings, camera, self.height, center, width, slot.scene.base_thickness);
                if copy_lods.is_empty() {
                    // Cross-fading into the volume, a copy's strands stop (1 − level) of their light.
                    let fade = if settings.lod_dither { 1.0 } else { 1.0 - e[3] };
                    occluder_shares.push(super::occlusion::drawn_share(&own, settings.hair_alpha) * fade);
                }
                let strands = slot.geometry.lod_counts(settings.strand_ratio, own.target).strands;
                drawn += strands as u64;
                let nearest_point = lod::nearest_point(camera.eye, center, slot.hair_radius);
                let per_chord = segment_lod::choose(settings.strand_lod && settings.segment_lod, &slot.scene.segment_shape, camera, self.height, nearest_point);
                drawn_by_copy.push((strands, per_chord));
                copy_lods.push(own.copy_uniforms(strands, settings.hair_alpha, per_chord));
            }
            let at = super::style::COPY_LODS_AT * copies * 16;
            slot.instances.mapped_mut()?[at..at + copy_lods.len() * 16].copy_from_slice(bytemuck::cast_slice(&copy_lods));
            if rasterized == 0 {
                occluder_shares.push(0.0);
            }
            copy_drawn.push((drawn, list.raster));
            // The first rasterized copy's chords; 1 (every segment) where no copy is rasterized.
            segments_per_chord.push(drawn_by_copy.first().map_or(1, |&(_, k)| k));
            copy_draws.push(drawn_by_copy);
            drawn_counts.push(slot.geometry.lod_counts(settings.strand_ratio, level.target));
            strand_lods.push(level);
            // The raymarched copies' shadow model (the transmittance pass marches towards the
            // light only where volume shadows are read, on strands or raymarched copies).
            frame_uniforms.raymarch[3] = shadow_mode_value(raymarch_shadows(settings, list.raster)) as f32;
            slot.uniforms.mapped_mut()?[..std::mem::size_of::<FrameUniforms>()].copy_from_slice(bytemuck::bytes_of(&frame_uniforms));
            written.push(frame_uniforms);
            let widest = strand_pixels(settings, slot.width, slot.scene.base_thickness, (slot.hair_center, slot.hair_radius), camera, self.height, true);
            line_widths.push(line_width_for(&ctx, settings, widest));
            lists.push(list);
        }
        self.targets.counters.mapped_mut()?.fill(0);
        let instances: Vec<(u32, u32)> = lists.iter().map(|l| (l.raster, l.volume)).collect();
        let plan = FramePlan::new(settings, &instances, self.meshes.is_some(), readback);
        let mesh_instances = (&self.mesh_instances, self.offsets.len() as u32);
        // Each raymarched copy's rays: coarse where a voxel of it covers enough pixels. The
        // copies marched coarse become one range of the instance list, written here.
        let mut raymarch_ranges = Vec::with_capacity(self.slots.len());
        let mut coarse_copies = Vec::with_capacity(self.slots.len());
        // The largest voxel on screen over the raymarched copies (the nearest copy's).
        let mut voxel_pixels: Option<f32> = None;
        let frame_view = raymarch_scale::FrameView { camera, width: self.width, height: self.height, meshes: plan.meshes, direct: plan.direct_raymarch };
        for (slot, list) in self.slots.iter_mut().zip(&mut lists) {
            let rays = raymarch_scale::plan_style(settings, &frame_view, list, slot.hair_center, slot.volume.grid);
            voxel_pixels = match (voxel_pixels, rays.voxel_pixels) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            };
            coarse_copies.push(rays.coarse);
            raymarch_ranges.push(rays.ranges);
            let n = list.entries.len();
            slot.instances.mapped_mut()?[..n * 16].copy_from_slice(bytemuck::cast_slice(&list.entries));
        }
        let ranges = raymarch_ranges.iter().flatten();
        // The direct raymarch's one copy decides whether the composite upsamples a coarse target.
        let pixel_scale = ranges.clone().map(|r| r.scale).max().unwrap_or(1);
        let coarse_count: u32 = ranges.filter(|r| r.scale > 1).map(|r| r.count).sum();
        // The volume is voxelized only when what it is built from changed, and its lighting
        // recomputed only when the volume or the uniforms it reads did: a static frame runs
        // neither pass.
        let mut volume_keys = Vec::with_capacity(self.slots.len());
        let mut revoxelize = Vec::with_capacity(self.slots.len());
        let mut relight = Vec::with_capacity(self.slots.len());
        let mut volume_counts = Vec::with_capacity(self.slots.len());
        for (((slot, style), uniforms), level) in self.slots.iter().zip(&plan.styles).zip(&written).zip(&volume_lods) {
            let counts = match level.target >= strand_lod::ALL_STRANDS {
                true => slot.geometry.counts(settings.strand_ratio),
                false => slot.geometry.lod_counts(settings.strand_ratio, level.target),
            };
            volume_counts.push(counts);
            let key = VolumeKey { grid: slot.volume.grid, segments: counts.segments(), voxelization: settings.voxelization };
            let voxelize = style.voxelize && slot.volume_stale(&key, plan.animate);
            revoxelize.push(voxelize);
            relight.push(style.transmittance && slot.lighting_stale(uniforms, voxelize));
            volume_keys.push(key);
        }

        // The k-buffer: fewer fragments where the list holds only strands the level of detail
        // thinned, the style that keeps the largest share (its nearest copy's) deciding.
        // (With strands any raymarched copy is linked: only a frame without strands marches directly.)
        let strands_only = plan.strands && !plan.raymarch;
        let kept = self.slots.iter().zip(&plan.styles).zip(&drawn_counts).filter(|((_, s), _)| s.raster_instances > 0).map(|((slot, _), counts)| {
            counts.strands as f32 / slot.geometry.counts(settings.strand_ratio).strands.max(1) as f32
        });
        let kept = kept.reduce(f32::max);
        self.resolve.use_k(&ctx, super::resolve::k_for(settings.k_buffer, kept.filter(|_| strands_only)))?;
        let mut frame = FrameRecorder::new(&ctx, &mut self.submitter, &mut self.profiler, &mut self.states, submission);
        if plan.animate {
            frame.begin_pass("animate")?;
            for slot in &self.slots {
                if let Some(animate) = &slot.animate {
                    animate.add(&mut frame, &slot.geometry, &slot.uniforms)?;
                }
            }
            frame.end_pass()?;
        }
        // The shadow map is drawn only when what it is drawn from changed.
        let shadow_key = ShadowKey {
            map: self.shadow_map.map.raw,
            mesh_light_view_proj: written[0].light_view_proj,
            styles: self.slots.iter().zip(&plan.styles).zip(&shadow_lods).zip(&lists).zip(&written).zip(&shadow_line_widths)
                .filter(|(((((_, style), _), _), _), _)| style.shadow_map)
                .map(|(((((slot, _), level), list), uniforms), &line_width)| ShadowStyleKey {
                    light_view_proj: uniforms.light_view_proj,
                    offsets: ShadowStyleKey::drawn_offsets(&list.entries, list.each_copy_once()),
                    indices: slot.geometry.lod_counts(settings.strand_ratio, level.target).indices,
                    line_width,
                })
                .collect(),
        };
        let draw_shadow_map = plan.shadow_map && (plan.animate || self.shadow_drawn.as_ref() != Some(&shadow_key));
        if draw_shadow_map {
            // Until this frame has run, the map holds nothing a key describes.
            self.shadow_drawn = None;
            frame.begin_pass("shadow_map")?;
            let mut first = true;
            let drawing = self.slots.iter().zip(&plan.styles).zip(&lists).filter(|((_, style), _)| style.shadow_map);
            for (((slot, _), list), key) in drawing.zip(&shadow_key.styles) {
                slot.shadow.add(&mut frame, &self.shadow_map, &slot.geometry, &slot.uniforms, (&slot.instances, list.each_copy_once()), key.indices, key.line_width, first)?;
                first = false;
            }
            if let Some(m) = &self.meshes {
                m.add_shadow(&mut frame, &self.shadow_map, &self.slots[0].uniforms, mesh_instances, first)?;
            }
            frame.end_pass()?;
        }
        // Each style's rasterized copies read their vertices' light back from their slots of the
        // cache where nothing that light reads changed since it was stored (vertex_light.rs):
        // moving hair and light marched per vertex (which reads the camera) are lit every
        // frame, and the line pipeline lights its own.
        let light_draws: Vec<Vec<VertexLightDraw>> = self.slots.iter().zip(&plan.styles).zip(&written).zip(&lists).zip(&copy_draws).zip(&drawn_counts)
            .map(|(((((_, style), uniforms), list), drawn), counts)| {
                let cached = compute_strands && plan.strands && !plan.animate && settings.transmittance_cache && style.raster_instances > 0;
                let copies = if cached { drawn.len() } else { 0 };
                (0..copies)
                    .map(|k| {
                        let (e, (strands, segments_per_chord)) = (list.entries[k], drawn[k]);
                        VertexLightDraw { key: VertexLightKey::new(uniforms, [e[0], e[1], e[2]]), strands: strands.min(counts.strands), segments_per_chord }
                    })
                    .collect()
            })
            .collect();
        let light_caches: Vec<Vec<LightCache>> = self.slots.iter().zip(&light_draws).enumerate()
            .map(|(i, (slot, draws))| slot.vertex_light.plan(draws, draw_shadow_map || revoxelize[i] || relight[i]))
            .collect();
        // Each copy's mode, where the compute rasterizer reads it (the copies not planned light
        // theirs).
        for ((slot, modes), drawn) in self.slots.iter_mut().zip(&light_caches).zip(&copy_draws) {
            let at = super::style::COPY_LIGHTS_AT * self.offsets.len() * 16;
            let entries: Vec<[f32; 4]> = (0..drawn.len())
                .map(|k| [modes.get(k).copied().unwrap_or(LightCache::Off).shader_value() as f32, 0.0, 0.0, 0.0])
                .collect();
            slot.instances.mapped_mut()?[at..at + entries.len() * 16].copy_from_slice(bytemuck::cast_slice(&entries));
        }
        // What each slot held, set again once this frame has run; until then, nothing a key
        // describes.
        let mut light_held: Vec<Vec<Option<VertexLightDraw>>> = self.slots.iter_mut().map(|slot| slot.vertex_light.forget()).collect();
        if revoxelize.iter().any(|&v| v) {
            frame.begin_pass("voxelize")?;
            for ((slot, &voxelize), &counts) in self.slots.iter().zip(&revoxelize).zip(&volume_counts) {
                if voxelize {
                    slot.voxelize.add(&mut frame, &slot.geometry, counts, &slot.uniforms, &slot.volume, settings.voxelization)?;
                }
            }
            frame.end_pass()?;
        }
        if relight.iter().any(|&v| v) {
            frame.begin_pass("transmittance")?;
            for (slot, &relight) in self.slots.iter().zip(&relight) {
                if relight {
                    slot.transmittance.add(&mut frame, &slot.uniforms, &slot.volume)?;
                }
            }
            frame.end_pass()?;
        }
        clear::add(&mut frame, &self.targets, plan.meshes)?;
        if plan.linked_list {
            self.pool.add_clear(&mut frame)?;
        }
        if let Some(m) = &self.meshes {
            m.add(&mut frame, &self.targets, &self.slots[0].uniforms, mesh_instances, &self.shadow_map)?;
        }
        // Occlusion culling's depth, from the first style with rasterized copies and a volume,
        // where that hair is dense enough to hide what lies behind it and its voxels small
        // enough on screen.
        let occluder = plan
            .occlusion
            .then(|| plan.styles.iter().position(|s| s.raster_instances > 0 && s.voxelize))
            .flatten()
            .filter(|&i| super::occlusion::worth_culling(strand_lods[i].layers, settings.hair_alpha, occluder_shares[i]))
            .and_then(|i| {
                let slot = &self.slots[i];
                let e = lists[i].entries[0];
                let center = slot.hair_center + glam::Vec3::new(e[0], e[1], e[2]);
                let nearest_point = lod::nearest_point(camera.eye, center, slot.hair_radius);
                let voxel_pixels = raymarch_scale::voxel_pixels(camera, self.height, slot.volume.grid.voxel, nearest_point);
                super::occlusion::rings(voxel_pixels).map(|rings| (i, rings))
            });
        // Where the linked list can hold fragments and the hair colour target can be written.
        let hair_rect = hair_rect(&self.slots, settings, camera, &lists, self.width, self.height);
        // The map is marched again only when what it is marched from changed (or the hair moves).
        let mut occlusion_marched = None;
        if let Some((i, rings)) = occluder {
            let slot = &self.slots[i];
            let culling = super::occlusion::Culling { view_proj: written[i].view_proj, share: occluder_shares[i], rings, hair: hair_rect };
            let key = super::occlusion::OcclusionKey::new(i, &written[i], lists[i].entries[0], &culling);
            if plan.animate || revoxelize[i] || self.occlusion_drawn.as_ref() != Some(&key) {
                // Until this frame has run, the map holds nothing a key describes.
                self.occlusion_drawn = None;
                slot.occlusion.add(&mut frame, &self.targets, &slot.uniforms, &slot.instances, &slot.volume, &culling)?;
                occlusion_marched = Some(key);
            }
        }
        // With the linked list in screen tiles (its fragments beyond the largest pool), each
        // tile draws, raymarches and resolves its own rows with the pool to itself.
        let tiles = if plan.linked_list { self.pool.tiles } else { 1 };
        for tile_index in 0..tiles {
            let tile = tile_rect(tile_index, tiles, self.width, self.height);
            if tile_index > 0 {
                self.pool.add_counter_reset(&mut frame)?;
            }
            if plan.strands {
                frame.begin_pass("strands")?;
                for ((((slot, style), &line_width), counts), light_cache) in self.slots.iter().zip(&plan.styles).zip(&line_widths).zip(&drawn_counts).zip(&light_caches) {
                    if style.raster_instances == 0 {
                        continue;
                    }
                    let draw = StrandDraw {
                        geometry: &slot.geometry,
                        uniforms: &slot.uniforms,
                        instances: (&slot.instances, style.raster_instances),
                        shadow: &self.shadow_map,
                        volume: &slot.volume,
                        transparent: settings.transparency,
                        compute: compute_strands,
                        copy_lods_at: (super::style::COPY_LODS_AT * self.offsets.len()) as u32,
                        copy_lights_at: (super::style::COPY_LIGHTS_AT * self.offsets.len()) as u32,
                        depth_test: plan.meshes,
                        occlusion: occluder.is_some(),
                        one_per_column: settings.strand_lod && settings.column_lod,
                        vertex_light: (&slot.vertex_light, light_cache.as_slice()),
                        line_width,
                        indices: counts.indices,
                        strands: counts.strands,
                        tile,
                    };
                    slot.strands.add(&mut frame, &self.targets, &self.pool, &draw)?;
                }
                frame.end_pass()?;
            }
            if plan.raymarch {
                frame.begin_pass("raymarch")?;
                for (((slot, style), ranges), coarse) in self.slots.iter().zip(&plan.styles).zip(&raymarch_ranges).zip(&coarse_copies) {
                    if style.volume_instances > 0 {
                        let instances = (&slot.instances, &ranges[..], &coarse[..]);
                        slot.raymarch.add(&mut frame, &self.targets, &slot.uniforms, instances, &self.pool, &self.shadow_map, &slot.volume, tile, plan.direct_raymarch)?;
                    }
                }
                frame.end_pass()?;
            }
            if plan.linked_list {
                let resolved = super::screen_rect::within(tile, hair_rect);
                self.resolve.add(&mut frame, &self.targets, &self.slots[0].uniforms, &self.pool, resolved)?;
            }
        }
        let upsampled = plan.raymarch && plan.direct_raymarch && pixel_scale > 1;
        self.composite.add(&mut frame, &self.targets, background, plan.meshes, upsampled, pixel_scale, hair_rect)?;
        if plan.readback {
            readback::add(&mut frame, &self.targets)?;
        } else {
            frame.barrier(&[graph::buffer(&self.targets.counters, graph::Use::HostRead)])?;
        }
        let (passes, frame_ms) = frame.finish()?;
        // Recorded as built only once the frame that built them has run.
        if draw_shadow_map {
            // Moving hair's map is of this frame's positions only.
            self.shadow_drawn = (!plan.animate).then_some(shadow_key);
        }
        if let Some(key) = occlusion_marched {
            self.occlusion_drawn = (!plan.animate).then_some(key);
        }
        for (i, slot) in self.slots.iter_mut().enumerate() {
            if revoxelize[i] {
                slot.volume_built = Some(volume_keys[i]);
            }
            if relight[i] {
                slot.lighting_built = Some(super::style::lighting_inputs(&written[i]));
            }
            slot.vertex_light.set_filled(&light_draws[i], &light_caches[i], std::mem::take(&mut light_held[i]));
        }

        let counters: &[u32] = bytemuck::cast_slice(&self.targets.counters.mapped()?[..4 * frame_counter::SLOTS as usize]);
        let count = |slot: u32| counters[slot as usize] as u64;
        let volume = plan.voxelize().then(|| {
            // The figures of the first style that used its volume.
            let first = plan.styles.iter().position(|s| s.voxelize).unwrap_or(0);
            let grid = self.slots[first].volume.grid;
            let (rays, samples) = (count(frame_counter::RAYMARCH_RAYS), count(frame_counter::RAYMARCH_SAMPLES));
            let bytes = self.slots.iter().zip(&plan.styles).filter(|(_, p)| p.voxelize).flat_map(|(s, _)| s.volume.memory()).map(|(_, b)| b).sum();
            VolumeStats {
                resolution: grid.dims.to_array(),
                voxel_size: grid.voxel,
                bytes,
                rays,
                samples_per_ray: if rays > 0 { samples as f64 / rays as f64 } else { 0.0 },
                plain_samples_per_ray: grid.raymarch_step(0).1,
                rebuilt: revoxelize.iter().any(|&v| v),
                relit: relight.iter().any(|&v| v),
                strand_ratio: volume_counts[first].strands as f32 / self.slots[first].geometry.strands.max(1) as f32,
                raymarch_scale: if plan.raymarch { pixel_scale } else { 0 },
                coarse_copies: coarse_count,
                voxel_pixels: voxel_pixels.unwrap_or(0.0),
            }
        });
        let ppll = plan.linked_list.then(|| {
            let nodes = count(frame_counter::NODES);
            PpllStats {
                fragments: count(frame_counter::FRAGMENTS),
                nodes,
                capacity: self.pool.capacity,
                dropped: nodes.saturating_sub(self.pool.capacity),
                grows: self.pool.grows,
                shrinks: self.pool.shrinks,
                tiles,
                k_buffer: self.resolve.k(),
            }
        });
        let pixels = if plan.readback {
            let bytes = self.width as usize * self.height as usize * 4;
            Some(self.targets.readback.mapped()?[..bytes].to_vec())
        } else {
            None
        };
        let mut lod = LodStats::default();
        for (((slot, level), counts), &(copies_drawn, copies)) in self.slots.iter().zip(&strand_lods).zip(&drawn_counts).zip(&copy_drawn) {
            let all = slot.geometry.counts(1.0).strands.max(1) as f32;
            // The mean share over the rasterized copies where each has its own level.
            let drawn = if compute_strands && copies > 0 {
                copies_drawn as f32 / copies as f32
            } else {
                counts.strands as f32
            };
            lod.strand_ratios.push(drawn / all);
            lod.strand_layers.push(level.layers);
        }
        lod.segments_per_chord = segments_per_chord;
        lod.vertex_light = light_caches.iter().map(|modes| modes.first().copied().unwrap_or(LightCache::Off)).collect();
        lod.copy_vertex_light = light_caches;
        for list in lists {
            lod.raster_instances += list.raster;
            lod.volume_instances += list.volume;
            lod.style_levels.push(list.levels.clone());
            lod.levels.extend(list.levels);
        }
        Ok(FrameOutput { passes, frame_ms, hair_pixels: count(frame_counter::HAIR_PIXELS), ppll, volume, lod, pixels })
    }
}

/// Where this frame's linked list can hold fragments and its strands and raymarch can draw
/// (`screen_rect.rs`): every copy's volume grid, grown by the widest strand in world widths,
/// projected and widened by the widest line's half width and its anti-aliasing band in pixels.
fn hair_rect(slots: &[super::style::StyleSlot], settings: &RenderSettings, camera: &Camera, lists: &[lod::InstanceLists], width: u32, height: u32) -> Option<ash::vk::Rect2D> {
    let world = settings.width_mode == crate::settings::WidthMode::World;
    let pixels = slots.iter().map(|slot| slot.width.unwrap_or(settings.strand_width)).fold(settings.strand_width, f32::max);
    // Every drawn copy's box, visited in place (no list built per frame).
    let boxes = slots.iter().zip(lists).flat_map(|(slot, list)| {
        let grid = slot.volume.grid;
        let grow = if world { glam::Vec3::splat(slot.scene.base_thickness * settings.thickness_scale) } else { glam::Vec3::ZERO };
        let (min, max) = (grid.origin - grow, grid.origin + grid.dims.as_vec3() * grid.voxel + grow);
        list.entries[..(list.raster + list.volume) as usize].iter().map(move |entry| {
            let offset = glam::Vec3::new(entry[0], entry[1], entry[2]);
            (min + offset, max + offset)
        })
    });
    super::screen_rect::covering(camera, boxes, 0.5 * pixels.ceil() + 2.0, width, height)
}

