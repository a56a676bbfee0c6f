//! Between the scene panel and the viewer's state: the camera as the panel shows it (absolute
//! coordinates), the styles' header facts, and applying the panel's edits to the orbit, the
//! settings and (placed again) the content.

use super::hierarchy::{CameraView, SceneEdits, StyleFacts};
use super::orbit::Orbit;
use super::{build, Viewer};
use crate::render::SceneContent;
use crate::scene::{CameraDesc, Light};
use crate::settings::RenderSettings;
use anyhow::Result;
use glam::{DVec3, Vec3};

/// The orbit a content starts with: framing it, looking at its look-at point if it has one.
pub fn orbit_for(content: &SceneContent, settings: &RenderSettings, distance: Option<f32>, aspect: f32) -> Orbit {
    let (center, radius) = content.framing_sphere(settings);
    let mut orbit = Orbit::new(center, radius, distance, settings, aspect);
    if let Some(target) = content.look_at {
        orbit.pan = target - center;
    }
    orbit
}

fn absolute(content: &SceneContent, p: Vec3) -> [f32; 3] {
    (content.origin + p.as_dvec3()).as_vec3().to_array()
}

fn relative(content: &SceneContent, p: [f32; 3]) -> Vec3 {
    (Vec3::from(p).as_dvec3() - content.origin).as_vec3()
}

pub fn camera_view(orbit: &Orbit, content: &SceneContent, settings: &RenderSettings) -> CameraView {
    CameraView {
        fov: settings.fov,
        position: absolute(content, orbit.eye(settings.fov)),
        look_at: absolute(content, orbit.center + orbit.pan),
        distance: orbit.radii,
    }
}

/// The camera as a scene file saves it.
pub fn camera_desc(orbit: &Orbit, content: &SceneContent, settings: &RenderSettings) -> CameraDesc {
    let target = content.origin + (orbit.center + orbit.pan).as_dvec3();
    CameraDesc {
        yaw: Some(orbit.yaw),
        pitch: Some(orbit.pitch),
        fov: Some(settings.fov),
        distance: Some(orbit.radii),
        look_at: Some(target.to_array()),
    }
}

pub fn facts(content: &SceneContent) -> Vec<StyleFacts> {
    content
        .styles
        .iter()
        .map(|s| StyleFacts {
            strands: s.hair.strands,
            vertices: s.hair.positions.len(),
            segments: s.hair.segments,
            bytes: s.hair.gpu_bytes(),
        })
        .collect()
}

/// The panel's camera edits into the orbit (and the yaw, pitch and field of view settings).
pub fn apply_camera(orbit: &mut Orbit, settings: &mut RenderSettings, content: &SceneContent, before: &CameraView, now: &CameraView, edits: &SceneEdits) {
    if edits.fov {
        if let Err(e) = settings.edit(|d| d.fov = now.fov) {
            log::warn!("camera fov: {e}");
        }
    }
    if !edits.camera {
        return;
    }
    if now.look_at != before.look_at {
        orbit.pan = relative(content, now.look_at) - orbit.center;
    }
    if now.position != before.position {
        orbit.set_eye(relative(content, now.position));
    } else if now.distance != before.distance {
        orbit.radii = now.distance.clamp(super::orbit::MIN_RADII, super::orbit::MAX_RADII);
    }
    let (yaw, pitch) = (orbit.yaw, orbit.pitch);
    // The orbit keeps yaw in [0, 360) and pitch within ±89: always valid.
    if let Err(e) = settings.edit(|d| (d.camera_yaw, d.camera_pitch) = (yaw, pitch)) {
        log::warn!("camera: {e}");
    }
}

/// The centre of the drawn styles' bounds (scene coordinates): where a point light is seen
/// from (the loader takes every point's bounds; a style's `strand_ratio` may leave a few out).
fn styles_centre(content: &SceneContent) -> DVec3 {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for s in &content.styles {
        lo = lo.min(s.hair.bounds_min);
        hi = hi.max(s.hair.bounds_max);
    }
    if lo.x > hi.x {
        return content.origin;
    }
    content.origin + ((lo + hi) * 0.5).as_dvec3()
}

/// The scene's first light into the settings, as the scene loader shades it.
pub fn apply_light(scene: &crate::scene_edit::EditableScene, content: &SceneContent, settings: &mut RenderSettings) {
    let Some(light) = scene.file.lights.first() else { return };
    let (direction, intensity) = match light {
        Light::Directional { direction, intensity } => (*direction, *intensity),
        Light::Point { position, intensity } => ((DVec3::from(*position) - styles_centre(content)).as_vec3().to_array(), *intensity),
    };
    if let Err(e) = settings.edit(|d| (d.light_direction, d.light_intensity) = (direction, intensity)) {
        log::warn!("light: {e}");
    }
}

impl Viewer {
    /// Place the edited scene again and build a renderer for it; the camera stays where it is
    /// in the scene's coordinates. A placement the scene's checks refuse, or a renderer the
    /// device cannot build for it, is shown in the panel, and the description goes back to
    /// the last one that placed (the old renderer and camera stay).
    pub(super) fn replace_content(&mut self) -> Result<()> {
        let loaded = match self.scene.loaded() {
            Ok(loaded) => loaded,
            Err(e) => {
                self.scene.file = self.last_good.clone();
                self.show_message(e.to_string());
                return Ok(());
            }
        };
        let content = loaded.prepare();
        let Some(live) = self.live.as_mut() else { return Ok(()) };
        let view = camera_view(&live.orbit, &self.content, &self.settings);
        let (center, radius) = content.framing_sphere(&self.settings);
        let mut orbit = live.orbit;
        orbit.center = center;
        orbit.radius = radius;
        orbit.pan = relative(&content, view.look_at) - center;
        orbit.set_eye(relative(&content, view.position));
        let aspect = live.renderer.width as f32 / live.renderer.height as f32;
        let camera = orbit.camera(&self.settings, aspect);
        let (width, height) = (live.renderer.width, live.renderer.height);
        // Built beside the old renderer, which stays if this one cannot be built.
        let renderer = match build(&live.ctx, &content, &self.settings, &camera, width, height) {
            Ok(renderer) => renderer,
            Err(e) => {
                self.scene.file = self.last_good.clone();
                self.show_message(format!("{e:#}"));
                return Ok(());
            }
        };
        live.orbit = orbit;
        drop(std::mem::replace(&mut live.renderer, renderer));
        live.built_animation = (self.settings.animate, self.settings.animation_amplitude);
        live.stats.message = None;
        self.content = content;
        self.last_good = self.scene.file.clone();
        log::info!("scene panel: content placed again");
        Ok(())
    }
}
