//! What the renderer draws: hair styles (prepared strands, shading hints, widths) and meshes,
//! and the bounding spheres that frame them.

use super::lod;
use crate::hair::{PreparedHair, ShadingHints};
use crate::settings::RenderSettings;

/// One hair style as the renderer takes it: its prepared strands, the shading terms its file
/// carries (a scene's material exponent among them) and its own strand width, if any.
#[derive(Clone, Copy)]
pub struct StyleRef<'a> {
    pub hair: &'a PreparedHair,
    pub hints: &'a ShadingHints,
    /// Pixels; None: `strand_width`.
    pub width: Option<f32>,
}

/// Everything a scene draws, owned (the viewer keeps it to rebuild renderers).
#[derive(Clone, Debug, Default)]
pub struct SceneContent {
    pub styles: Vec<PreparedStyle>,
    pub meshes: Vec<crate::mesh::Mesh>,
    /// Where the content's origin lies in the scene's (absolute) coordinates.
    pub origin: glam::DVec3,
    /// The point the camera looks at, relative to the content; None: the framing centre.
    pub look_at: Option<glam::Vec3>,
}

#[derive(Clone, Debug)]
pub struct PreparedStyle {
    pub hair: PreparedHair,
    pub hints: ShadingHints,
    pub width: Option<f32>,
}

impl SceneContent {
    pub fn single(hair: PreparedHair, hints: ShadingHints) -> SceneContent {
        SceneContent { styles: vec![PreparedStyle { hair, hints, width: None }], meshes: Vec::new(), ..Default::default() }
    }

    pub fn refs(&self) -> Vec<StyleRef<'_>> {
        self.styles.iter().map(|s| StyleRef { hair: &s.hair, hints: &s.hints, width: s.width }).collect()
    }

    pub fn strands(&self) -> usize {
        self.styles.iter().map(|s| s.hair.strands).sum()
    }

    pub fn segments(&self) -> usize {
        self.styles.iter().map(|s| s.hair.segments).sum()
    }

    /// The camera the headless program renders from: the framing sphere from `distance_radii`
    /// (None: the default), looking at the scene's look-at point if it has one.
    pub fn camera(&self, settings: &RenderSettings, distance_radii: Option<f32>, aspect: f32) -> super::camera::Camera {
        let (center, radius) = self.framing_sphere(settings);
        super::camera::Camera::framing_towards(center, radius, self.look_at.unwrap_or(center), distance_radii, settings, aspect)
    }

    /// The sphere a camera should frame (every style, mesh and copy).
    pub fn framing_sphere(&self, settings: &RenderSettings) -> (glam::Vec3, f32) {
        scene_framing(&self.refs(), &self.meshes, settings)
    }
}

/// The bounding sphere of one copy of the scene: every style and mesh (centre, radius).
pub fn scene_sphere(styles: &[StyleRef], meshes: &[crate::mesh::Mesh]) -> (glam::Vec3, f32) {
    let mut lo = glam::Vec3::splat(f32::MAX);
    let mut hi = glam::Vec3::splat(f32::MIN);
    for s in styles {
        lo = lo.min(s.hair.center - glam::Vec3::splat(s.hair.radius));
        hi = hi.max(s.hair.center + glam::Vec3::splat(s.hair.radius));
    }
    for m in meshes {
        let (a, b) = m.bounds();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    let center = (lo + hi) * 0.5;
    let mut radius = styles.iter().map(|s| (s.hair.center - center).length() + s.hair.radius).fold(1e-6f32, f32::max);
    for m in meshes {
        radius = m.positions.iter().map(|p| (*p - center).length()).fold(radius, f32::max);
    }
    (center, radius)
}

pub fn scene_framing(styles: &[StyleRef], meshes: &[crate::mesh::Mesh], settings: &RenderSettings) -> (glam::Vec3, f32) {
    let (center, radius) = scene_sphere(styles, meshes);
    lod::crowd_sphere(center, radius, &lod::instance_offsets(settings.instances, radius))
}

/// The sphere a camera should frame for `hair` drawn with these settings (its copies too).
pub fn framing_sphere(hair: &PreparedHair, settings: &RenderSettings) -> (glam::Vec3, f32) {
    let hints = ShadingHints::default();
    scene_framing(&[StyleRef { hair, hints: &hints, width: None }], &[], settings)
}
