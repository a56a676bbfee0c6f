//! The frame plan: which passes a frame runs, and for which styles, from the settings and
//! each style's levels of detail alone. Pure (no GPU), so it is unit-tested here; the frame
//! recorder (`frame.rs`) follows it pass by pass.

use crate::settings::{RenderSettings, ShadowMode, StrandRasterizer};

/// What one hair style needs this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StylePlan {
    /// Copies drawn as strands (level < 1) and raymarched (level > 0).
    pub raster_instances: u32,
    pub volume_instances: u32,
    /// Its strands go into the shadow map (ADSM).
    pub shadow_map: bool,
    /// Its volume is rebuilt: raymarched copies, or strands that read volume shadows or AO.
    pub voxelize: bool,
    /// Its light-transmittance volume is rebuilt (volume shadows through the cache).
    pub transmittance: bool,
}

/// The shadow model of a style's raymarched copies when `raster` copies of it are drawn as
/// strands: the strands' own wherever the frame draws its shadow map anyway, so that the
/// hybrid's blend changes the representation and not the self-shadowing; without rasterized
/// copies, ADSM would cost a shadow map of every strand, which the volume path exists to avoid,
/// so they take volume shadows.
pub fn raymarch_shadows(settings: &RenderSettings, raster: u32) -> ShadowMode {
    match settings.shadows {
        ShadowMode::Adsm if raster == 0 => ShadowMode::Volume,
        model => model,
    }
}

/// Every pass of a frame, in order, and what each style needs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FramePlan {
    pub styles: Vec<StylePlan>,
    pub animate: bool,
    /// The shadow map is drawn (ADSM strands, or meshes with any shadows).
    pub shadow_map: bool,
    pub meshes: bool,
    /// The linked list is cleared and resolved (sorted strands, or raymarched surfaces).
    pub linked_list: bool,
    /// Nothing to sort: one raymarched copy and no strands, blended straight into the colour
    /// target (no linked list).
    pub direct_raymarch: bool,
    pub strands: bool,
    /// Occlusion culling may run before the strands (render/occlusion.rs): the compute
    /// rasterizer draws them and a style with rasterized copies has its volume (the frame
    /// then runs it where that hair is dense enough to hide anything).
    pub occlusion: bool,
    pub raymarch: bool,
    pub readback: bool,
}

impl FramePlan {
    /// `instances`: per style, (rasterized copies, raymarched copies) this frame.
    pub fn new(settings: &RenderSettings, instances: &[(u32, u32)], has_meshes: bool, readback: bool) -> FramePlan {
        let strand_volume = settings.shadows == ShadowMode::Volume || settings.ambient_occlusion;
        let styles: Vec<StylePlan> = instances
            .iter()
            .map(|&(raster, volume)| {
                let voxelize = volume > 0 || (raster > 0 && strand_volume);
                let volume_shadows = (raster > 0 && settings.shadows == ShadowMode::Volume)
                    || (volume > 0 && raymarch_shadows(settings, raster) == ShadowMode::Volume);
                StylePlan {
                    raster_instances: raster,
                    volume_instances: volume,
                    shadow_map: raster > 0 && settings.shadows == ShadowMode::Adsm,
                    voxelize,
                    // The cache holds both the light's transmittance and the AO.
                    transmittance: voxelize && (volume_shadows || settings.ambient_occlusion) && settings.transmittance_cache,
                }
            })
            .collect();
        let strands = styles.iter().any(|s| s.raster_instances > 0);
        let raymarch = styles.iter().any(|s| s.volume_instances > 0);
        let direct_raymarch = !strands && styles.iter().map(|s| s.volume_instances).sum::<u32>() == 1;
        let compute_strands = settings.antialiasing && settings.transparency && settings.strand_rasterizer == StrandRasterizer::Compute;
        let occlusion = settings.occlusion_culling && compute_strands && styles.iter().any(|s| s.raster_instances > 0 && s.voxelize);
        FramePlan {
            animate: settings.animate,
            shadow_map: settings.shadows != ShadowMode::None && (styles.iter().any(|s| s.shadow_map) || has_meshes),
            meshes: has_meshes,
            linked_list: (raymarch && !direct_raymarch) || (strands && settings.transparency),
            direct_raymarch,
            strands,
            occlusion,
            raymarch,
            readback,
            styles,
        }
    }

    pub fn voxelize(&self) -> bool {
        self.styles.iter().any(|s| s.voxelize)
    }

    pub fn transmittance(&self) -> bool {
        self.styles.iter().any(|s| s.transmittance)
    }

    /// The passes in the order the frame records them (their profiler names).
    pub fn passes(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        let mut add = |on: bool, name| {
            if on {
                out.push(name);
            }
        };
        add(self.animate, "animate");
        add(self.shadow_map, "shadow_map");
        add(self.voxelize(), "voxelize");
        add(self.transmittance(), "transmittance");
        add(true, "clear");
        add(self.linked_list, "ppll_clear");
        add(self.meshes, "meshes");
        add(self.strands, "strands");
        add(self.raymarch, "raymarch");
        add(self.linked_list, "ppll_resolve");
        add(true, "composite");
        add(self.readback, "readback");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(edits: &[&str]) -> RenderSettings {
        let mut s = RenderSettings::default();
        for e in edits {
            s.apply(e).unwrap();
        }
        s
    }

    #[test]
    fn default_raster_frame() {
        let plan = FramePlan::new(&settings(&[]), &[(1, 0)], false, false);
        assert_eq!(plan.passes(), ["shadow_map", "voxelize", "transmittance", "clear", "ppll_clear", "strands", "ppll_resolve", "composite"]);
        // ADSM shadows: AO alone needs the density volume and the cache it lives in.
        assert!(plan.styles[0].voxelize && plan.styles[0].transmittance);
        let no_ao = FramePlan::new(&settings(&["ambient_occlusion=off"]), &[(1, 0)], false, false);
        assert!(!no_ao.styles[0].voxelize && !no_ao.styles[0].transmittance);
    }

    #[test]
    fn occlusion_culling_needs_the_compute_rasterizer_and_a_volume() {
        assert!(FramePlan::new(&settings(&[]), &[(1, 0)], false, false).occlusion);
        for off in ["occlusion_culling=off", "strand_rasterizer=lines", "antialiasing=off", "transparency=off", "ambient_occlusion=off"] {
            assert!(!FramePlan::new(&settings(&[off]), &[(1, 0)], false, false).occlusion, "{off}");
        }
        // Volume shadows need the volume as AO does; raymarched copies alone draw no strands.
        assert!(FramePlan::new(&settings(&["ambient_occlusion=off", "shadows=volume"]), &[(1, 0)], false, false).occlusion);
        assert!(!FramePlan::new(&settings(&["renderer=raymarch"]), &[(0, 1)], false, false).occlusion);
    }

    #[test]
    fn opaque_strands_without_effects_need_three_passes() {
        let s = settings(&["transparency=off", "shadows=none", "ambient_occlusion=off"]);
        let plan = FramePlan::new(&s, &[(1, 0)], false, true);
        assert_eq!(plan.passes(), ["clear", "strands", "composite", "readback"]);
    }

    #[test]
    fn raymarch_needs_no_shadow_map_but_its_volume_shadows() {
        let s = settings(&["renderer=raymarch"]);
        let plan = FramePlan::new(&s, &[(0, 1)], false, false);
        // One copy and no strands: nothing to sort, so no linked list.
        assert_eq!(plan.passes(), ["voxelize", "transmittance", "clear", "raymarch", "composite"]);
        assert!(plan.direct_raymarch);
        assert_eq!(raymarch_shadows(&s, 0), ShadowMode::Volume);
        // Two copies (or two styles) overlap in an order only the list can sort.
        for copies in [&[(0, 2)][..], &[(0, 1), (0, 1)]] {
            let plan = FramePlan::new(&s, copies, false, false);
            assert!(!plan.direct_raymarch && plan.linked_list, "{copies:?}");
            assert_eq!(plan.passes(), ["voxelize", "transmittance", "clear", "ppll_clear", "raymarch", "ppll_resolve", "composite"]);
        }
        let uncached = FramePlan::new(&settings(&["renderer=raymarch", "transmittance_cache=off"]), &[(0, 1)], false, false);
        assert!(!uncached.transmittance());
        let unshadowed = FramePlan::new(&settings(&["renderer=raymarch", "shadows=none", "ambient_occlusion=off"]), &[(0, 1)], false, false);
        assert!(!unshadowed.transmittance() && !unshadowed.shadow_map);
    }

    #[test]
    fn meshes_keep_the_shadow_map_whatever_the_strands_use() {
        let s = settings(&["shadows=volume"]);
        let plan = FramePlan::new(&s, &[(1, 0)], true, false);
        assert!(plan.shadow_map && !plan.styles[0].shadow_map && plan.meshes);
        assert!(plan.styles[0].transmittance);
        assert!(!FramePlan::new(&settings(&["shadows=none"]), &[(1, 0)], true, false).shadow_map);
    }

    #[test]
    fn hybrid_styles_each_get_their_own_paths() {
        let s = settings(&["renderer=hybrid", "ambient_occlusion=off"]);
        // A near style (strands only), a far one (volume only), one in between (both).
        let plan = FramePlan::new(&s, &[(1, 0), (0, 1), (1, 1)], false, false);
        assert!(plan.strands && plan.raymarch && plan.linked_list);
        assert_eq!(plan.styles.iter().map(|p| p.voxelize).collect::<Vec<_>>(), [false, true, true]);
        assert_eq!(plan.styles.iter().map(|p| p.shadow_map).collect::<Vec<_>>(), [true, false, true]);
        // Where strands and volume blend, both take ADSM; the volume alone takes its own.
        assert_eq!(raymarch_shadows(&s, 1), ShadowMode::Adsm);
        assert_eq!(raymarch_shadows(&s, 0), ShadowMode::Volume);
        assert_eq!(raymarch_shadows(&settings(&["shadows=none"]), 1), ShadowMode::None);
        // Opaque strands still sort the raymarched surfaces through the list.
        let s = settings(&["renderer=hybrid", "transparency=off"]);
        assert!(FramePlan::new(&s, &[(1, 1)], false, false).linked_list);
        assert!(!FramePlan::new(&s, &[(1, 0)], false, false).linked_list);
    }

    #[test]
    fn animation_runs_first() {
        let plan = FramePlan::new(&settings(&["animate=on"]), &[(1, 0)], false, false);
        assert_eq!(plan.passes()[0], "animate");
    }
}
