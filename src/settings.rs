//! One `RenderSettings` for everything: the CLI's `--set KEY=VALUE`, scene files and the
//! panel all read and write this struct, under the same names.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Which renderer draws the hair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RendererKind {
    Raster,
    Raymarch,
    Hybrid,
}

/// How strands are shadowed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadowMode {
    None,
    /// Approximate deep shadow maps (a shadow map and (1 - alpha)^occluders).
    Adsm,
    /// (1 - alpha)^strands through the density volume.
    Volume,
}

/// What the hybrid's level of detail follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LodMode {
    /// Camera distance in bounding radii.
    Distance,
    /// The hair's size on screen (as the distance at which it would cover as much of the
    /// view's height with a 45° field of view), whatever units, resolution or field of view.
    Coverage,
}

impl SettingValue for LodMode {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "distance" => Ok(LodMode::Distance),
            "coverage" => Ok(LodMode::Coverage),
            _ => Err(format!("expected distance or coverage, got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        match self {
            LodMode::Distance => "distance",
            LodMode::Coverage => "coverage",
        }
        .into()
    }
    fn kind() -> &'static str {
        "distance|coverage"
    }
}

/// What the shading shows (the reference's "Reflection Model" modes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadingMode {
    /// Kajiya-Kay × shadows × ambient occlusion.
    KajiyaKay,
    /// White × shadows × ambient occlusion.
    Occlusion,
    /// White × shadows.
    Shadows,
    /// White × ambient occlusion.
    Ao,
}

impl SettingValue for ShadingMode {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().replace('-', "_").as_str() {
            "kajiya_kay" => Ok(ShadingMode::KajiyaKay),
            "occlusion" => Ok(ShadingMode::Occlusion),
            "shadows" => Ok(ShadingMode::Shadows),
            "ao" => Ok(ShadingMode::Ao),
            _ => Err(format!("expected kajiya_kay, occlusion, shadows or ao, got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        match self {
            ShadingMode::KajiyaKay => "kajiya_kay",
            ShadingMode::Occlusion => "occlusion",
            ShadingMode::Shadows => "shadows",
            ShadingMode::Ao => "ao",
        }
        .into()
    }
    fn kind() -> &'static str {
        "kajiya_kay|occlusion|shadows|ao"
    }
}

/// How strands are voxelized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Voxelization {
    /// Every voxel a segment crosses (no gaps, whatever the segment length).
    Segments,
    /// The voxel of each vertex (the paper's method; long segments leave gaps).
    Vertices,
}

impl SettingValue for Voxelization {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "segments" => Ok(Voxelization::Segments),
            "vertices" => Ok(Voxelization::Vertices),
            _ => Err(format!("expected segments or vertices, got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        match self {
            Voxelization::Segments => "segments",
            Voxelization::Vertices => "vertices",
        }
        .into()
    }
    fn kind() -> &'static str {
        "segments|vertices"
    }
}

/// A value that can be set from text (`--set key=value`) and shown back.
pub trait SettingValue: Sized {
    fn parse_setting(text: &str) -> Result<Self, String>;
    fn show_setting(&self) -> String;
    /// A short description of the accepted text, for `--help`.
    fn kind() -> &'static str;
}

impl SettingValue for bool {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "true" | "on" | "yes" | "1" => Ok(true),
            "false" | "off" | "no" | "0" => Ok(false),
            _ => Err(format!("expected on/off (true/false), got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        if *self { "on".into() } else { "off".into() }
    }
    fn kind() -> &'static str {
        "on|off"
    }
}

impl SettingValue for f32 {
    fn parse_setting(text: &str) -> Result<Self, String> {
        let v: f32 = text.trim().parse().map_err(|_| format!("expected a number, got {text:?}"))?;
        if v.is_finite() { Ok(v) } else { Err(format!("expected a finite number, got {text:?}")) }
    }
    fn show_setting(&self) -> String {
        format!("{self}")
    }
    fn kind() -> &'static str {
        "number"
    }
}

impl SettingValue for u32 {
    fn parse_setting(text: &str) -> Result<Self, String> {
        text.trim().parse().map_err(|_| format!("expected a whole number ≥ 0, got {text:?}"))
    }
    fn show_setting(&self) -> String {
        format!("{self}")
    }
    fn kind() -> &'static str {
        "integer"
    }
}

impl SettingValue for [f32; 3] {
    fn parse_setting(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(',').collect();
        if parts.len() != 3 {
            return Err(format!("expected three numbers R,G,B or X,Y,Z, got {text:?}"));
        }
        let mut out = [0.0; 3];
        for (slot, part) in out.iter_mut().zip(parts) {
            *slot = f32::parse_setting(part)?;
        }
        Ok(out)
    }
    fn show_setting(&self) -> String {
        format!("{},{},{}", self[0], self[1], self[2])
    }
    fn kind() -> &'static str {
        "x,y,z"
    }
}

/// `auto` (take it from the hair file) or an explicit colour.
impl SettingValue for Option<[f32; 3]> {
    fn parse_setting(text: &str) -> Result<Self, String> {
        if text.eq_ignore_ascii_case("auto") { Ok(None) } else { <[f32; 3]>::parse_setting(text).map(Some) }
    }
    fn show_setting(&self) -> String {
        self.map_or_else(|| "auto".into(), |v| v.show_setting())
    }
    fn kind() -> &'static str {
        "auto|r,g,b"
    }
}

impl SettingValue for Option<f32> {
    fn parse_setting(text: &str) -> Result<Self, String> {
        if text.eq_ignore_ascii_case("auto") { Ok(None) } else { f32::parse_setting(text).map(Some) }
    }
    fn show_setting(&self) -> String {
        self.map_or_else(|| "auto".into(), |v| v.show_setting())
    }
    fn kind() -> &'static str {
        "auto|number"
    }
}

impl SettingValue for RendererKind {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "raster" => Ok(RendererKind::Raster),
            "raymarch" => Ok(RendererKind::Raymarch),
            "hybrid" => Ok(RendererKind::Hybrid),
            _ => Err(format!("expected raster, raymarch or hybrid, got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        match self {
            RendererKind::Raster => "raster",
            RendererKind::Raymarch => "raymarch",
            RendererKind::Hybrid => "hybrid",
        }
        .into()
    }
    fn kind() -> &'static str {
        "raster|raymarch|hybrid"
    }
}

impl SettingValue for ShadowMode {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "none" | "off" => Ok(ShadowMode::None),
            "adsm" => Ok(ShadowMode::Adsm),
            "volume" => Ok(ShadowMode::Volume),
            _ => Err(format!("expected none, adsm or volume, got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        match self {
            ShadowMode::None => "none",
            ShadowMode::Adsm => "adsm",
            ShadowMode::Volume => "volume",
        }
        .into()
    }
    fn kind() -> &'static str {
        "none|adsm|volume"
    }
}

/// Declares the settings once: field, type, default and help. Generates the struct, its
/// `Default`, `set`/`get` by name and the table printed by `--help`.
macro_rules! render_settings {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty = $default:expr ),* $(,)?) => {
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct RenderSettings {
            $( $(#[doc = $doc])* pub $name: $ty, )*
        }

        impl Default for RenderSettings {
            fn default() -> Self {
                RenderSettings { $( $name: $default, )* }
            }
        }

        impl RenderSettings {
            /// Every setting: (name, accepted values, default, help).
            pub fn table() -> Vec<(&'static str, &'static str, String, String)> {
                let defaults = RenderSettings::default();
                vec![ $( (stringify!($name), <$ty as SettingValue>::kind(),
                          defaults.$name.show_setting(),
                          [$($doc),*].join(" ").split_whitespace().collect::<Vec<_>>().join(" ")), )* ]
            }

            /// Set one setting by name from text.
            pub fn set(&mut self, key: &str, value: &str) -> Result<(), SettingError> {
                let mut next = self.clone();
                match key {
                    $( stringify!($name) => {
                        next.$name = <$ty as SettingValue>::parse_setting(value)
                            .map_err(|problem| SettingError { key: key.to_string(), problem })?;
                    } )*
                    _ => return Err(SettingError {
                        key: key.to_string(),
                        problem: format!("unknown setting (known: {})", Self::names().join(", ")),
                    }),
                }
                next.check()?;
                *self = next;
                Ok(())
            }

            /// Read one setting by name as text.
            pub fn get(&self, key: &str) -> Option<String> {
                match key {
                    $( stringify!($name) => Some(self.$name.show_setting()), )*
                    _ => None,
                }
            }

            pub fn names() -> Vec<&'static str> {
                vec![ $( stringify!($name), )* ]
            }
        }
    };
}

render_settings! {
    /// Which renderer draws the hair: strands, the volume, or both by level of detail.
    renderer: RendererKind = RendererKind::Raster,
    /// Hybrid: below this distance (bounding radii) the hair is pure strands.
    lod_near: f32 = 2.0,
    /// Hybrid: beyond this distance (bounding radii) the hair is pure volume.
    lod_far: f32 = 8.0,
    /// Hybrid: what the level follows (distance, or size on screen).
    lod_mode: LodMode = LodMode::Distance,
    /// Hybrid: switch per pixel with an ordered dither instead of cross-fading.
    lod_dither: bool = false,
    /// Copies of the style on a grid (a crowd); each picks its own level of detail.
    instances: u32 = 1,
    /// Background colour (sRGB).
    background: [f32; 3] = [0.08, 0.08, 0.09],
    /// Hair colour (sRGB); auto takes it from the file or the built-in style.
    hair_color: Option<[f32; 3]> = None,
    /// Kajiya-Kay specular exponent; auto takes the file's (TressFX Ex1) or 80.
    specular_exponent: Option<f32> = None,
    /// Direction towards the light (world space, normalised when used).
    light_direction: [f32; 3] = [1.0, 2.0, 1.0],
    /// Light intensity (linear RGB) scaling the specular term.
    light_intensity: [f32; 3] = [0.43, 0.38, 0.28],
    /// Strand width on screen, in pixels.
    strand_width: f32 = 1.0,
    /// Line-coverage anti-aliasing: coverage from the pixel's distance to the strand's centre.
    antialiasing: bool = true,
    /// Sorted transparency through a per-pixel linked list; off draws opaque depth-tested lines.
    transparency: bool = true,
    /// Opacity of one strand (multiplied by coverage and the tip fade).
    hair_alpha: f32 = 0.5,
    /// Fragments per pixel kept and sorted exactly; the rest are merged order-independently.
    k_buffer: u32 = 16,
    /// Initial linked-list pool in fragments; 0 estimates it from the projected strands.
    ppll_nodes: u32 = 0,
    /// What the shading shows: Kajiya-Kay, or white under shadows and/or ambient occlusion.
    shading: ShadingMode = ShadingMode::KajiyaKay,
    /// Self-shadowing technique.
    shadows: ShadowMode = ShadowMode::Adsm,
    /// Shadow map resolution (square), in texels.
    shadow_map_size: u32 = 1024,
    /// ADSM occluding strands per bounding radius of depth behind the first one.
    shadow_density: f32 = 2.0,
    /// ADSM Gaussian filter width in taps (odd).
    shadow_kernel: u32 = 3,
    /// ADSM texels between filter taps.
    shadow_stride: f32 = 4.0,
    /// How strands are voxelized into the density and tangent volumes, every frame.
    voxelization: Voxelization = Voxelization::Segments,
    /// Voxels along the volume's longest side; 0 picks it from the hair's size on screen.
    volume_resolution: u32 = 0,
    /// Raymarch samples across the volume's diagonal; 0 takes one per voxel.
    raymarch_steps: u32 = 0,
    /// Accumulated normalized density at which the raymarcher finds the hair's surface.
    isosurface: f32 = 0.115,
    /// Local ambient occlusion from the density volume (raster and raymarch).
    ambient_occlusion: bool = true,
    /// AO: half-edge of the sampling cube, in voxels.
    ao_radius: f32 = 2.5,
    /// AO: each tap's density is clamped to this.
    ao_clamp: f32 = 0.16,
    /// AO: exponent of (1 - mean clamped density).
    ao_exponent: f32 = 10.0,
    /// Volume shadows: strands per voxel of full (normalized) density.
    volume_shadow_density: f32 = 3.0,
    /// Raymarch: skip empty space with the coarse occupancy grid.
    empty_space_skipping: bool = true,
    /// Volume shadows: light transmittance once per voxel per frame instead of per pixel.
    transmittance_cache: bool = true,
    /// Raymarch: stop at the surface instead of marching through the whole volume.
    early_termination: bool = true,
    /// Sway the strands in a compute pass every frame (exercises per-frame voxelization).
    animate: bool = false,
    /// Sway amplitude at the tips, in bounding radii.
    animation_amplitude: f32 = 0.08,
    /// Camera orbit about the up (Y) axis in degrees: 0 sits on +Z (the face of the built-in
    /// styles), 180 behind; the default is a three-quarter view from behind.
    camera_yaw: f32 = 150.0,
    /// Camera elevation in degrees, positive looks down on the hair.
    camera_pitch: f32 = 10.0,
    /// Vertical field of view, in degrees.
    fov: f32 = 45.0,
}

/// A setting that could not be applied: names the key and the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    pub key: String,
    pub problem: String,
}

impl fmt::Display for SettingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "setting {}: {}", self.key, self.problem)
    }
}

impl std::error::Error for SettingError {}

impl RenderSettings {
    /// Apply `KEY=VALUE`.
    pub fn apply(&mut self, assignment: &str) -> Result<(), SettingError> {
        let Some((key, value)) = assignment.split_once('=') else {
            return Err(SettingError { key: assignment.to_string(), problem: "expected KEY=VALUE".into() });
        };
        self.set(key.trim(), value.trim())
    }

    /// Range checks that the types alone cannot express.
    fn check(&self) -> Result<(), SettingError> {
        let fail = |key: &str, problem: &str| Err(SettingError { key: key.into(), problem: problem.into() });
        if !(self.fov > 1.0 && self.fov < 179.0) {
            return fail("fov", "must lie between 1 and 179 degrees");
        }
        if !(self.strand_width >= 0.1 && self.strand_width <= 64.0) {
            return fail("strand_width", "must lie between 0.1 and 64 pixels");
        }
        if let Some(e) = self.specular_exponent {
            if !(0.0..=10_000.0).contains(&e) {
                return fail("specular_exponent", "must lie between 0 and 10000");
            }
        }
        if !(0.0..=1.0).contains(&self.hair_alpha) {
            return fail("hair_alpha", "must lie between 0 and 1");
        }
        if !(1..=64).contains(&self.k_buffer) {
            return fail("k_buffer", "must lie between 1 and 64");
        }
        if !(16..=8192).contains(&self.shadow_map_size) {
            return fail("shadow_map_size", "must lie between 16 and 8192");
        }
        if self.shadow_kernel % 2 == 0 || self.shadow_kernel > 15 {
            return fail("shadow_kernel", "must be odd and at most 15");
        }
        if !(self.shadow_density >= 0.0) {
            return fail("shadow_density", "must not be negative");
        }
        if !(self.shadow_stride > 0.0 && self.shadow_stride <= 64.0) {
            return fail("shadow_stride", "must lie in (0, 64]");
        }
        if !(self.lod_near >= 0.0 && self.lod_far > self.lod_near) {
            return fail("lod_far", "lod_near must be at least 0 and lod_far greater than lod_near");
        }
        if !(1..=4096).contains(&self.instances) {
            return fail("instances", "must lie between 1 and 4096");
        }
        if self.volume_resolution > 1024 || (self.volume_resolution != 0 && self.volume_resolution < 4) {
            return fail("volume_resolution", "must be 0 (automatic) or between 4 and 1024");
        }
        if self.raymarch_steps > 16384 {
            return fail("raymarch_steps", "must be at most 16384");
        }
        if !(self.isosurface > 0.0 && self.isosurface <= 1000.0) {
            return fail("isosurface", "must be positive");
        }
        if !(self.ao_radius > 0.0 && self.ao_radius <= 64.0) {
            return fail("ao_radius", "must lie in (0, 64] voxels");
        }
        if !(0.0..=1.0).contains(&self.ao_clamp) || !(0.0..=256.0).contains(&self.ao_exponent) {
            return fail("ao_clamp", "ao_clamp must lie in [0, 1] and ao_exponent in [0, 256]");
        }
        if !(self.volume_shadow_density >= 0.0) || !(0.0..=1.0).contains(&self.animation_amplitude) {
            return fail("volume_shadow_density", "densities and amplitudes must not be negative");
        }
        if glam::Vec3::from(self.light_direction).length() < 1e-6 {
            return fail("light_direction", "must not be the zero vector");
        }
        Ok(())
    }

    /// The settings table as help text.
    pub fn help_text() -> String {
        let mut out = String::from("Settings (--set KEY=VALUE; the same names in scene files and the panel):\n");
        for (name, kind, default, help) in Self::table() {
            out.push_str(&format!("  {name:<18} {kind:<24} default {default:<16} {help}\n"));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_and_get_round_trip_every_setting() {
        let defaults = RenderSettings::default();
        for name in RenderSettings::names() {
            let shown = defaults.get(name).unwrap();
            let mut s = RenderSettings::default();
            s.set(name, &shown).unwrap();
            assert_eq!(s, defaults, "{name} did not round-trip through text");
        }
    }

    #[test]
    fn bad_values_name_the_key() {
        let mut s = RenderSettings::default();
        let e = s.apply("fov=abc").unwrap_err();
        assert_eq!(e.key, "fov");
        assert!(s.apply("nonsense=1").unwrap_err().problem.contains("unknown setting"));
        assert!(s.apply("noequals").is_err());
        assert!(s.apply("fov=0").is_err());
        s.apply("background=1,0,0").unwrap();
        assert_eq!(s.background, [1.0, 0.0, 0.0]);
        s.apply("hair_color=auto").unwrap();
        assert_eq!(s.hair_color, None);
    }

    #[test]
    fn ron_round_trip() {
        let mut s = RenderSettings::default();
        s.apply("hair_color=0.2,0.3,0.4").unwrap();
        let text = ron::to_string(&s).unwrap();
        let back: RenderSettings = ron::from_str(&text).unwrap();
        assert_eq!(back, s);
    }
}
