//! One settings table for everything: the CLI's `--set KEY=VALUE`, scene files, the panel and
//! the stats all use the same names, and each setting's bounds live beside it in the table.
//!
//! * [`SettingsDraft`] holds every setting as a plain field. A draft may break the rules between
//!   settings (`lod_near < lod_far`) while it is being put together, e.g. from a scene and then
//!   the command line; `SettingsDraft::set` still checks each value against its own bounds.
//! * [`RenderSettings`] is a draft that passed every check. It reads like the draft (`Deref`),
//!   but its fields cannot be written: edits go through [`RenderSettings::set`] (text) or
//!   [`RenderSettings::edit`] (typed), which check the field and the whole before committing.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Which renderer draws the hair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RendererKind {
    Raster,
    Raymarch,
    Hybrid,
    /// The CPU path tracer (`crate::reference`), the ground truth the others are measured by.
    Reference,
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

/// `SettingValue` for an enum written as one word per variant: parsed case-insensitively
/// (with `-` read as `_`), shown as that word, and refused with the list of words.
macro_rules! text_setting {
    ($ty:ident { $($variant:ident => $text:literal),+ $(,)? }) => {
        impl SettingValue for $ty {
            fn parse_setting(text: &str) -> Result<Self, String> {
                match text.to_ascii_lowercase().replace('-', "_").as_str() {
                    $($text => Ok($ty::$variant),)+
                    _ => Err(format!("expected {}, got {text:?}", one_of(&[$($text),+]))),
                }
            }
            fn show_setting(&self) -> String {
                match self {
                    $($ty::$variant => $text,)+
                }
                .into()
            }
            fn kind() -> &'static str {
                concat!($($text, "|"),+).trim_end_matches('|')
            }
        }
    };
}

/// "a", "a or b", "a, b or c".
fn one_of(words: &[&str]) -> String {
    match words.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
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

text_setting!(LodMode { Distance => "distance", Coverage => "coverage" });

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

text_setting!(ShadingMode { KajiyaKay => "kajiya_kay", Occlusion => "occlusion", Shadows => "shadows", Ao => "ao" });

/// How strands are voxelized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Voxelization {
    /// Every voxel a segment crosses (no gaps, whatever the segment length).
    Segments,
    /// The voxel of each vertex (the paper's method; long segments leave gaps).
    Vertices,
}

text_setting!(Voxelization { Segments => "segments", Vertices => "vertices" });

/// How wide a strand is: a fixed width on screen, or its own thickness in world units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WidthMode {
    /// `strand_width` pixels (or the style's own width) at any distance; the tip fade scales
    /// the opacity.
    Pixels,
    /// The per-point thickness (world units, the full diameter) × `thickness_scale`; a faded
    /// tip tapers to nothing.
    World,
}

text_setting!(WidthMode { Pixels => "pixels", World => "world" });

/// Which rasterizer draws transparent, anti-aliased strands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StrandRasterizer {
    /// The line pipeline: every segment a wide line, every fragment a fragment-shader invocation.
    Lines,
    /// A compute pass: each segment walks the pixels of its anti-aliased band.
    Compute,
}

text_setting!(StrandRasterizer { Lines => "lines", Compute => "compute" });

/// How the raymarcher shades a voxel's strands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VolumeShading {
    /// Kajiya-Kay along the three axes of the strands' direction moments, by their weights.
    Lobes,
    /// Kajiya-Kay along the main axis only.
    Axis,
}

text_setting!(VolumeShading { Lobes => "lobes", Axis => "axis" });

/// How many rays the raymarcher casts per raymarched copy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RaymarchResolution {
    /// Coarse where a voxel of the volume covers at least two pixels across at the copy's
    /// centre (render/raymarch_scale.rs), else one ray per pixel.
    Auto,
    /// One ray per pixel.
    Full,
    /// One ray per 2x2 pixels, upsampled bilinearly.
    Coarse,
}

text_setting!(RaymarchResolution { Auto => "auto", Full => "full", Coarse => "coarse" });

/// A value that can be set from text (`--set key=value`) and shown back.
pub trait SettingValue: Sized {
    fn parse_setting(text: &str) -> Result<Self, String>;
    fn show_setting(&self) -> String;
    /// A short description of the accepted text, for `--help`.
    fn kind() -> &'static str;
    /// Checks the value against its setting's bounds: `Err` says what it must be, and what it is
    /// ("must lie between 0 and 256, got 300"). Types without bounds accept every value.
    fn check(&self, _bounds: &Bounds) -> Result<(), String> {
        Ok(())
    }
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
    fn check(&self, bounds: &Bounds) -> Result<(), String> {
        if bounds.admits_f32(*self) {
            Ok(())
        } else {
            Err(format!("must {}, got {}", bounds.rule(), self.show_setting()))
        }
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
    fn check(&self, bounds: &Bounds) -> Result<(), String> {
        if bounds.admits(*self as f64) {
            Ok(())
        } else {
            Err(format!("must {}, got {self}", bounds.rule()))
        }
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
    fn check(&self, bounds: &Bounds) -> Result<(), String> {
        if !self.iter().all(|&v| bounds.admits_f32(v)) {
            return Err(format!("each component must {}, got {}", bounds.rule(), self.show_setting()));
        }
        if bounds.nonzero && self.iter().all(|&v| v == 0.0) {
            return Err(format!("must not be the zero vector, got {}", self.show_setting()));
        }
        Ok(())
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
    fn check(&self, bounds: &Bounds) -> Result<(), String> {
        match self {
            Some(v) if !v.iter().all(|&c| bounds.admits_f32(c)) => {
                Err(format!("must be auto or have each component {}, got {}", bounds.rule(), v.show_setting()))
            }
            _ => Ok(()),
        }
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
    fn check(&self, bounds: &Bounds) -> Result<(), String> {
        match self {
            Some(v) if !bounds.admits_f32(*v) => Err(format!("must be auto or {}, got {}", bounds.rule(), v.show_setting())),
            _ => Ok(()),
        }
    }
}

impl SettingValue for RendererKind {
    fn parse_setting(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "raster" => Ok(RendererKind::Raster),
            "raymarch" => Ok(RendererKind::Raymarch),
            "hybrid" => Ok(RendererKind::Hybrid),
            "reference" => Ok(RendererKind::Reference),
            _ => Err(format!("expected raster, raymarch, hybrid or reference, got {text:?}")),
        }
    }
    fn show_setting(&self) -> String {
        match self {
            RendererKind::Raster => "raster",
            RendererKind::Raymarch => "raymarch",
            RendererKind::Hybrid => "hybrid",
            RendererKind::Reference => "reference",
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
/// The values a numeric setting accepts: `min..=max` with the refinements below. Each setting's
/// bounds sit beside it in the table (`render_settings!`); its check and its message come from
/// them, so the message always names the setting's own range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: f64,
    pub max: f64,
    /// `min` itself is refused: the value must be greater.
    pub exclusive_min: bool,
    /// Whole odd numbers only.
    pub odd: bool,
    /// 0 is accepted besides the range (it means automatic).
    pub zero_is_auto: bool,
    /// Vectors: the zero vector is refused (it has no direction).
    pub nonzero: bool,
}

impl Bounds {
    /// `min..=max`.
    pub const fn between(min: f64, max: f64) -> Bounds {
        Bounds { min, max, exclusive_min: false, odd: false, zero_is_auto: false, nonzero: false }
    }

    /// Greater than `min`, at most `max`.
    pub const fn above(min: f64, max: f64) -> Bounds {
        Bounds { exclusive_min: true, ..Bounds::between(min, max) }
    }

    /// Only odd values of the range.
    pub const fn odd(self) -> Bounds {
        Bounds { odd: true, ..self }
    }

    /// 0 (automatic) or the range.
    pub const fn or_zero(self) -> Bounds {
        Bounds { zero_is_auto: true, ..self }
    }

    /// Refuse the zero vector too.
    pub const fn nonzero(self) -> Bounds {
        Bounds { nonzero: true, ..self }
    }

    /// Is `value` accepted? NaN never is.
    pub fn admits(&self, value: f64) -> bool {
        if self.zero_is_auto && value == 0.0 {
            return true;
        }
        let low = if self.exclusive_min { value > self.min } else { value >= self.min };
        low && value <= self.max && (!self.odd || value.rem_euclid(2.0) == 1.0)
    }

    /// `admits` for an `f32` setting, with the bounds rounded to `f32` as the value was.
    pub fn admits_f32(&self, value: f32) -> bool {
        Bounds { min: self.min as f32 as f64, max: self.max as f32 as f64, ..*self }.admits(value as f64)
    }

    /// What a value must do, to follow "must": "lie between 0 and 256".
    pub fn rule(&self) -> String {
        let range = if self.exclusive_min {
            format!("be greater than {} and at most {}", self.min, self.max)
        } else {
            format!("lie between {} and {}", self.min, self.max)
        };
        match (self.zero_is_auto, self.odd) {
            (true, _) => format!("be 0 (automatic) or {range}"),
            (false, true) => format!("be odd and {range}"),
            (false, false) => range,
        }
    }

    /// The range in short, for `--help` and the README: `[0, 256]`, `(0, 64]`, `odd [1, 15]`,
    /// `0 or [4, 1024]`, `≠ 0, [-1000000, 1000000]`.
    pub fn short(&self) -> String {
        let open = if self.exclusive_min { '(' } else { '[' };
        let range = format!("{open}{}, {}]", self.min, self.max);
        let prefix = match (self.zero_is_auto, self.odd, self.nonzero) {
            (true, ..) => "0 or ",
            (_, true, _) => "odd ",
            (.., true) => "≠ 0, ",
            _ => "",
        };
        format!("{prefix}{range}")
    }
}

/// One row of the settings table.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingInfo {
    pub name: &'static str,
    /// The accepted text: `number`, `on|off`, `x,y,z`, ...
    pub kind: &'static str,
    /// Numeric settings: the values accepted.
    pub bounds: Option<Bounds>,
    pub default: String,
    pub help: String,
}

impl SettingInfo {
    /// The accepted text with its range: `number [0, 256]`.
    pub fn values(&self) -> String {
        match &self.bounds {
            Some(b) => format!("{} {}", self.kind, b.short()),
            None => self.kind.to_string(),
        }
    }
}

/// A value's check against the bounds its table entry gives (if any), as a `SettingError`.
fn check_value<T: SettingValue>(key: &str, value: &T, bounds: Option<Bounds>) -> Result<(), SettingError> {
    match bounds {
        Some(b) => value.check(&b).map_err(|problem| SettingError::new(key, problem)),
        None => Ok(()),
    }
}

macro_rules! optional {
    () => {
        None
    };
    ($e:expr) => {
        Some($e)
    };
}

/// Declares the settings once: field, type, default, bounds (after `=>`, for numbers) and help.
/// Generates `SettingsDraft`, its `Default`, the table printed by `--help`, and `set`/`get`/
/// `check_field`/`copy_from`/`differences` by name.
macro_rules! render_settings {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty = $default:expr $(=> $bounds:expr)? ),* $(,)?) => {
        /// Every render setting as a plain field. A draft may be out of bounds or break the rules
        /// between settings; [`SettingsDraft::validate`] turns it into [`RenderSettings`].
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct SettingsDraft {
            $( $(#[doc = $doc])* pub $name: $ty, )*
        }

        impl Default for SettingsDraft {
            fn default() -> Self {
                SettingsDraft { $( $name: $default, )* }
            }
        }

        impl SettingsDraft {
            /// Every setting: name, accepted text, bounds, default and help.
            pub fn table() -> Vec<SettingInfo> {
                let defaults = SettingsDraft::default();
                vec![ $( SettingInfo {
                    name: stringify!($name),
                    kind: <$ty as SettingValue>::kind(),
                    bounds: optional!($($bounds)?),
                    default: defaults.$name.show_setting(),
                    help: [$($doc),*].join(" ").split_whitespace().collect::<Vec<_>>().join(" "),
                }, )* ]
            }

            pub fn names() -> Vec<&'static str> {
                vec![ $( stringify!($name), )* ]
            }

            /// Set one setting by name from text, checked against its own bounds (not against
            /// the other settings: see `check_whole`). On error nothing changes.
            pub fn set(&mut self, key: &str, text: &str) -> Result<(), SettingError> {
                match key {
                    $( stringify!($name) => {
                        let value = <$ty as SettingValue>::parse_setting(text)
                            .map_err(|problem| SettingError::new(key, problem))?;
                        check_value(key, &value, optional!($($bounds)?))?;
                        self.$name = value;
                        Ok(())
                    } )*
                    _ => Err(SettingError::unknown(key)),
                }
            }

            /// Read one setting by name as text.
            pub fn get(&self, key: &str) -> Option<String> {
                match key {
                    $( stringify!($name) => Some(self.$name.show_setting()), )*
                    _ => None,
                }
            }

            /// Check one setting against its own bounds.
            pub fn check_field(&self, key: &str) -> Result<(), SettingError> {
                match key {
                    $( stringify!($name) => check_value(key, &self.$name, optional!($($bounds)?)), )*
                    _ => Err(SettingError::unknown(key)),
                }
            }

            /// Copy one setting's value from `other` (typed, no text); false for an unknown name.
            pub fn copy_from(&mut self, key: &str, other: &SettingsDraft) -> bool {
                match key {
                    $( stringify!($name) => { self.$name = other.$name.clone(); true } )*
                    _ => false,
                }
            }

            /// Names of the settings whose values differ from `other`'s, in table order.
            pub fn differences(&self, other: &SettingsDraft) -> Vec<&'static str> {
                let mut names = Vec::new();
                $( if self.$name != other.$name { names.push(stringify!($name)); } )*
                names
            }
        }
    };
}

render_settings! {
    /// Which renderer draws the hair: strands, the volume, or both by level of detail.
    renderer: RendererKind = RendererKind::Raster,
    /// Hybrid: below this distance (bounding radii) the hair is pure strands. Up to 8 radii
    /// the strands (with their level of detail) are faster than the blend, which runs both
    /// paths, and at least as accurate (README "Measured: FLIP against the reference").
    lod_near: f32 = 8.0 => Bounds::between(0.0, 1000.0),
    /// Hybrid: beyond this distance (bounding radii) the hair is pure volume (greater than lod_near).
    lod_far: f32 = 16.0 => Bounds::above(0.0, 1000.0),
    /// Hybrid: what the level follows (distance, or size on screen).
    lod_mode: LodMode = LodMode::Distance,
    /// Hybrid: switch per pixel with an ordered dither instead of cross-fading.
    lod_dither: bool = false,
    /// Copies of the style on a grid (a crowd); each picks its own level of detail.
    instances: u32 = 1 => Bounds::between(1.0, 4096.0),
    /// Background colour (sRGB).
    background: [f32; 3] = [0.08, 0.08, 0.09] => Bounds::between(0.0, 1.0),
    /// Hair colour (sRGB); auto takes it from the file or the built-in style.
    hair_color: Option<[f32; 3]> = None => Bounds::between(0.0, 1.0),
    /// Kajiya-Kay specular exponent; auto takes the file's (TressFX Ex1) or 80.
    specular_exponent: Option<f32> = None => Bounds::between(0.0, 10_000.0),
    /// Direction towards the light (world space, normalised when used).
    light_direction: [f32; 3] = [1.0, 2.0, 1.0] => Bounds::between(-1e6, 1e6).nonzero(),
    /// Light intensity (linear RGB) scaling the specular term.
    light_intensity: [f32; 3] = [0.43, 0.38, 0.28] => Bounds::between(0.0, 1000.0),
    /// Strand width on screen, in pixels.
    strand_width: f32 = 1.0 => Bounds::between(0.1, 64.0),
    /// Strand width: strand_width pixels on screen, or the strands' own thickness in world units
    /// (× thickness_scale).
    width_mode: WidthMode = WidthMode::Pixels,
    /// World width mode: the per-point thickness is multiplied by this.
    thickness_scale: f32 = 1.0 => Bounds::above(0.0, 1000.0),
    /// Line-coverage anti-aliasing: coverage from the pixel's distance to the strand's centre.
    antialiasing: bool = true,
    /// Sorted transparency through a per-pixel linked list; off draws opaque depth-tested lines.
    transparency: bool = true,
    /// Transparent anti-aliased strands: the line pipeline, or a compute pass in which each
    /// segment walks its own pixels (the same image, much faster on a CPU driver).
    strand_rasterizer: StrandRasterizer = StrandRasterizer::Compute,
    /// Compute rasterizer: skip the strands that the hair in front of them hides (where the
    /// hair volume's optical depth makes them invisible), before they are lit or shaded.
    occlusion_culling: bool = true,
    /// Opacity of one strand (multiplied by coverage and the tip fade).
    hair_alpha: f32 = 0.5 => Bounds::between(0.0, 1.0),
    /// Fraction of each style's strands drawn (and voxelized): the first of the load-time
    /// order (shuffled, then sorted so that dense parts thin first), the same every frame.
    strand_ratio: f32 = 1.0 => Bounds::above(0.0, 1.0),
    /// Strand level of detail: draw only the strands a pixel can show (about lod_layers
    /// layers per covered pixel wherever the hair is, dense parts thinned more than sparse
    /// ones), the kept ones more opaque so the hair stops as much light.
    strand_lod: bool = true,
    /// With strand_lod, far copies drawn through the compute rasterizer draw up to 4
    /// consecutive segments of a strand as one chord, within a quarter pixel of them
    /// (segment_lod::TOLERANCE_PIXELS).
    segment_lod: bool = true,
    /// With strand_lod, the compute rasterizer draws a strand no wider than a pixel as one
    /// fragment per column of its band, at the pixel nearest its centre line, wherever that
    /// fragment can stop the light its anti-aliased footprint's would; off keeps every
    /// footprint.
    column_lod: bool = true,
    // 32, not 16: at 16 the few opaque strands left made the hair's FLIP against the
    // reference 0.02 to 0.06 worse than every strand's (README "Measured: strand level of
    // detail").
    /// Strand level of detail: the strand layers per covered pixel it keeps (fewer: faster,
    /// the hair coarser).
    lod_layers: f32 = 32.0 => Bounds::between(1.0, 1000.0),
    /// Fragments per pixel kept and sorted exactly; the rest are merged order-independently.
    /// With strand_lod, the share of them the kept strands are (at least 8: resolve::MIN_LOD_K).
    k_buffer: u32 = 16 => Bounds::between(1.0, crate::shader_interface::MAX_K_BUFFER as f64),
    /// Initial linked-list pool in fragments; 0 estimates it from the projected strands.
    ppll_nodes: u32 = 0 => Bounds::between(0.0, 100_000_000.0),
    /// What the shading shows: Kajiya-Kay, or white under shadows and/or ambient occlusion.
    shading: ShadingMode = ShadingMode::KajiyaKay,
    /// Self-shadowing technique.
    shadows: ShadowMode = ShadowMode::Adsm,
    /// Shadow map resolution (square), in texels.
    shadow_map_size: u32 = 1024 => Bounds::between(16.0, 8192.0),
    /// ADSM occluding strands per bounding radius of depth behind the first one; auto derives
    /// it from the strands (length per volume × width × their angle to the light).
    shadow_density: Option<f32> = None => Bounds::between(0.0, 1000.0),
    /// ADSM Gaussian filter width in taps (odd).
    shadow_kernel: u32 = 3 => Bounds::between(1.0, 15.0).odd(),
    /// ADSM texels between filter taps.
    shadow_stride: f32 = 4.0 => Bounds::above(0.0, 64.0),
    /// How strands are voxelized into the density and tangent-moment volumes.
    voxelization: Voxelization = Voxelization::Segments,
    /// Voxels along the volume's longest side; 0 picks it from the hair's size on screen.
    volume_resolution: u32 = 0 => Bounds::between(4.0, 1024.0).or_zero(),
    /// Raymarch samples across the volume's diagonal; 0 takes one per voxel.
    raymarch_steps: u32 = 0 => Bounds::between(0.0, 16384.0),
    /// Rays of each raymarched copy: one per pixel (full), one per 2x2 pixels upsampled
    /// (coarse), or coarse where a voxel of the copy covers at least two pixels (auto).
    raymarch_resolution: RaymarchResolution = RaymarchResolution::Auto,
    /// Raymarch shading: Kajiya-Kay averaged over the voxel's strand directions (lobes: the
    /// three axes of their second moments), or along their main axis alone.
    volume_shading: VolumeShading = VolumeShading::Lobes,
    /// Ambient occlusion from the volume (raster and raymarch): the light that reaches a point
    /// through the strands within ao_radius.
    ambient_occlusion: bool = true,
    /// AO: how far the occlusion reaches, in bounding radii of the style.
    ao_radius: f32 = 0.05 => Bounds::above(0.0, 10.0),
    /// Raymarch: skip empty space with the coarse occupancy grid.
    empty_space_skipping: bool = true,
    /// Volume shadows and AO: once per cell of the volume per frame instead of per shaded point.
    transmittance_cache: bool = true,
    /// Raymarch: stop once less than 1/512 of the light gets through.
    early_termination: bool = true,
    /// Sway the strands in a compute pass every frame (exercises per-frame voxelization).
    animate: bool = false,
    /// Sway amplitude at the tips, in bounding radii.
    animation_amplitude: f32 = 0.08 => Bounds::between(0.0, 1.0),
    /// Camera orbit about the up (Y) axis in degrees: 0 sits on +Z (the face of the built-in
    /// styles), 180 behind; the default is a three-quarter view from behind.
    camera_yaw: f32 = 150.0 => Bounds::between(-360.0, 360.0),
    /// Camera elevation in degrees, positive looks down on the hair.
    camera_pitch: f32 = 10.0 => Bounds::between(-89.0, 89.0),
    /// Vertical field of view, in degrees.
    fov: f32 = 45.0 => Bounds::between(1.0, 179.0),
    /// Reference path tracer: samples per pixel.
    reference_samples: u32 = 256 => Bounds::between(1.0, 65536.0),
}

/// The range of `--camera-distance` and a scene's `camera.distance`, in bounding radii: the
/// camera may sit inside the hair, but not at its centre, nor so far that it vanishes.
pub const CAMERA_DISTANCE: Bounds = Bounds::between(0.001, 100_000.0);

/// A camera distance (radii) within `CAMERA_DISTANCE`, or what it must be and what it is.
pub fn check_camera_distance(d: f32) -> Result<(), String> {
    if CAMERA_DISTANCE.admits_f32(d) {
        Ok(())
    } else {
        Err(format!("must {} radii, got {}", CAMERA_DISTANCE.rule(), d.show_setting()))
    }
}

/// A setting that could not be applied: names the key and the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    pub key: String,
    pub problem: String,
}

impl SettingError {
    pub fn new(key: &str, problem: impl Into<String>) -> SettingError {
        SettingError { key: key.to_string(), problem: problem.into() }
    }

    fn unknown(key: &str) -> SettingError {
        SettingError::new(key, format!("unknown setting (known: {})", SettingsDraft::names().join(", ")))
    }
}

impl fmt::Display for SettingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "setting {}: {}", self.key, self.problem)
    }
}

impl std::error::Error for SettingError {}

/// `KEY=VALUE` split at the first `=`, trimmed.
fn split_assignment(assignment: &str) -> Result<(&str, &str), SettingError> {
    match assignment.split_once('=') {
        Some((key, value)) => Ok((key.trim(), value.trim())),
        None => Err(SettingError::new(assignment, "expected KEY=VALUE")),
    }
}

impl SettingsDraft {
    /// Apply `KEY=VALUE` (the field's own bounds are checked).
    pub fn apply(&mut self, assignment: &str) -> Result<(), SettingError> {
        let (key, value) = split_assignment(assignment)?;
        self.set(key, value)
    }

    /// Every setting against its own bounds.
    pub fn check_fields(&self) -> Result<(), SettingError> {
        Self::names().into_iter().try_for_each(|name| self.check_field(name))
    }

    /// The rules between settings, checked once on the final settings as a whole (so that the
    /// order in which the settings were given does not matter).
    pub fn check_whole(&self) -> Result<(), SettingError> {
        // NaN compares as unordered: refused too.
        if self.lod_near.partial_cmp(&self.lod_far) != Some(std::cmp::Ordering::Less) {
            return Err(SettingError::new(
                "lod_near",
                format!("must be less than lod_far ({}), got {}", self.lod_far, self.lod_near),
            ));
        }
        Ok(())
    }

    /// Every check, field by field and as a whole: the settings the renderer may take.
    pub fn validate(self) -> Result<RenderSettings, SettingError> {
        self.check_fields()?;
        self.check_whole()?;
        Ok(RenderSettings(self))
    }
}

/// Settings that passed every check (`SettingsDraft::validate`). They read like the draft
/// (`settings.fov`); changes go through `set` or `edit`, which keep them valid. Serde reads
/// and writes the draft's fields, and refuses what `validate` refuses.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SettingsDraft", into = "SettingsDraft")]
pub struct RenderSettings(SettingsDraft);

impl std::ops::Deref for RenderSettings {
    type Target = SettingsDraft;
    fn deref(&self) -> &SettingsDraft {
        &self.0
    }
}

impl TryFrom<SettingsDraft> for RenderSettings {
    type Error = SettingError;
    fn try_from(draft: SettingsDraft) -> Result<Self, SettingError> {
        draft.validate()
    }
}

impl From<RenderSettings> for SettingsDraft {
    fn from(settings: RenderSettings) -> SettingsDraft {
        settings.0
    }
}

impl RenderSettings {
    /// Every setting: name, accepted text, bounds, default and help.
    pub fn table() -> Vec<SettingInfo> {
        SettingsDraft::table()
    }

    pub fn names() -> Vec<&'static str> {
        SettingsDraft::names()
    }

    /// A copy of the fields, to build other settings from.
    pub fn draft(&self) -> SettingsDraft {
        self.0.clone()
    }

    /// Set one setting by name from text; the result must pass every check, else nothing changes.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), SettingError> {
        let mut next = self.0.clone();
        next.set(key, value)?;
        next.check_whole()?;
        self.0 = next;
        Ok(())
    }

    /// Apply `KEY=VALUE`.
    pub fn apply(&mut self, assignment: &str) -> Result<(), SettingError> {
        let (key, value) = split_assignment(assignment)?;
        self.set(key, value)
    }

    /// Typed edit: `settings.edit(|d| d.lod_near = 3.0)`. The edited copy must pass every check
    /// (each field and the whole), else nothing changes.
    pub fn edit(&mut self, change: impl FnOnce(&mut SettingsDraft)) -> Result<(), SettingError> {
        let mut next = self.0.clone();
        change(&mut next);
        self.0 = next.validate()?.0;
        Ok(())
    }

    /// Defaults, then each `KEY=VALUE`, checked as a whole at the end (in any order).
    pub fn from_assignments<'a>(assignments: impl IntoIterator<Item = &'a str>) -> Result<RenderSettings, SettingError> {
        let mut draft = SettingsDraft::default();
        for assignment in assignments {
            draft.apply(assignment)?;
        }
        draft.validate()
    }

    /// The settings table as help text.
    pub fn help_text() -> String {
        let mut out = String::from("Settings (--set KEY=VALUE; the same names in scene files and the panel):\n");
        for info in Self::table() {
            out.push_str(&format!("  {:<22} {:<34} default {:<16} {}\n", info.name, info.values(), info.default, info.help));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn word_settings_parse_show_and_refuse_with_their_words() {
        assert_eq!(ShadingMode::parse_setting("Kajiya-Kay"), Ok(ShadingMode::KajiyaKay));
        assert_eq!(RaymarchResolution::parse_setting("COARSE"), Ok(RaymarchResolution::Coarse));
        for mode in [RaymarchResolution::Auto, RaymarchResolution::Full, RaymarchResolution::Coarse] {
            assert_eq!(RaymarchResolution::parse_setting(&mode.show_setting()), Ok(mode));
        }
        assert_eq!(RaymarchResolution::parse_setting("half"), Err("expected auto, full or coarse, got \"half\"".to_string()));
        assert_eq!(LodMode::parse_setting("x"), Err("expected distance or coverage, got \"x\"".to_string()));
        assert_eq!(ShadingMode::parse_setting("x"), Err("expected kajiya_kay, occlusion, shadows or ao, got \"x\"".to_string()));
        assert_eq!(ShadingMode::kind(), "kajiya_kay|occlusion|shadows|ao");
        assert_eq!(Voxelization::kind(), "segments|vertices");
        assert_eq!(one_of(&["a"]), "a");
    }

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
    fn the_defaults_pass_every_check() {
        SettingsDraft::default().validate().unwrap();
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

    /// The messages the issue quoted, each naming its own setting and range.
    #[test]
    fn each_message_names_its_own_setting_and_range() {
        let message = |assignment: &str| RenderSettings::default().apply(assignment).unwrap_err().to_string();
        assert_eq!(message("shadow_kernel=300"), "setting shadow_kernel: must be odd and lie between 1 and 15, got 300");
        assert_eq!(message("animation_amplitude=2"), "setting animation_amplitude: must lie between 0 and 1, got 2");
        assert_eq!(message("ao_radius=1e6"), "setting ao_radius: must be greater than 0 and at most 10, got 1000000");
        assert_eq!(message("shadow_kernel=4"), "setting shadow_kernel: must be odd and lie between 1 and 15, got 4");
        assert_eq!(message("volume_resolution=2"), "setting volume_resolution: must be 0 (automatic) or lie between 4 and 1024, got 2");
        assert_eq!(message("light_direction=0,0,0"), "setting light_direction: must not be the zero vector, got 0,0,0");
        assert_eq!(message("specular_exponent=-1"), "setting specular_exponent: must be auto or lie between 0 and 10000, got -1");
    }

    /// A value of a setting of this `kind` as `--set` text and as JSON (vectors repeat it in
    /// the first component; the others take `fill`, which is in range).
    fn value_of(kind: &str, value: f64, fill: f64) -> (String, serde_json::Value) {
        let json = |v: f64| if kind == "integer" { serde_json::json!(v as u64) } else { serde_json::json!(v) };
        if kind.contains(',') {
            (format!("{value},{fill},{fill}"), serde_json::json!([json(value), json(fill), json(fill)]))
        } else {
            (format!("{value}"), json(value))
        }
    }

    /// Walks the table: every numeric setting has bounds; for each bound, a value just outside
    /// is refused (as text and as a typed edit) with a message naming the setting and its
    /// bounds, and the bound itself (or, for an exclusive minimum, a value just above) passes.
    #[test]
    fn every_bound_of_every_setting_is_enforced_with_its_own_message() {
        let mut walked = 0;
        for info in RenderSettings::table() {
            let numeric = ["number", "integer", "x,y,z", "r,g,b"].iter().any(|k| info.kind.contains(k));
            let Some(b) = info.bounds else {
                assert!(!numeric, "{} is numeric but has no bounds", info.name);
                continue;
            };
            let integer = info.kind == "integer";
            let inside = if b.exclusive_min { b.max } else { b.min };
            let mut refused = |value: f64, what: &str| {
                let (text, json) = value_of(info.kind, value, inside);
                let mut draft = SettingsDraft::default();
                let error = draft.set(info.name, &text).expect_err(&format!("{}={text} accepted ({what})", info.name));
                let message = error.to_string();
                assert!(message.starts_with(&format!("setting {}: ", info.name)), "{message:?} does not name {}", info.name);
                assert!(message.contains("must"), "{message:?} does not say what it must be");
                for bound in [b.min, b.max] {
                    assert!(message.contains(&format!("{bound}")), "{message:?} ({what}) lacks the bound {bound}");
                }
                assert_eq!(draft, SettingsDraft::default(), "a refused value changed the draft");
                assert_eq!(RenderSettings::default().set(info.name, &text), Err(error.clone()));
                // The typed path: the same value put into a draft's field, then edited in.
                let raw: SettingsDraft = serde_json::from_value(serde_json::json!({ info.name: json })).unwrap();
                let mut settings = RenderSettings::default();
                assert_eq!(settings.edit(|d| assert!(d.copy_from(info.name, &raw))), Err(error), "{what}");
                assert_eq!(settings, RenderSettings::default());
                walked += 1;
            };
            let accepted = |value: f64| {
                let (text, _) = value_of(info.kind, value, inside);
                SettingsDraft::default().set(info.name, &text).unwrap_or_else(|e| panic!("{}={text} refused: {e}", info.name));
            };
            if b.exclusive_min {
                refused(b.min, "the exclusive minimum");
                accepted(if integer { b.min + 1.0 } else { b.min + (b.max - b.min) * 1e-3 });
            } else {
                accepted(b.min);
                let below = b.min - 1.0;
                // An unsigned setting with minimum 0 has nothing below it but parse errors.
                if (!integer || below >= 0.0) && !(b.zero_is_auto && below == 0.0) {
                    refused(below, "below the minimum");
                }
            }
            accepted(b.max);
            refused(b.max + 1.0, "above the maximum");
            if b.odd {
                refused(b.min + 1.0, "an even value");
            }
            if b.zero_is_auto {
                accepted(0.0);
                refused(b.min - 1.0, "between 0 and the minimum");
            }
            if b.nonzero {
                let error = SettingsDraft::default().set(info.name, "0,0,0").unwrap_err().to_string();
                assert!(error.starts_with(&format!("setting {}:", info.name)) && error.contains("zero vector"), "{error}");
            }
        }
        assert!(walked > 40, "only {walked} out-of-range values tried");
    }

    #[test]
    fn typed_edits_are_checked_and_leave_the_settings_alone_on_error() {
        let mut s = RenderSettings::default();
        s.edit(|d| d.lod_near = 3.0).unwrap();
        assert_eq!(s.lod_near, 3.0);
        let before = s.clone();
        let e = s.edit(|d| d.hair_alpha = 3.0).unwrap_err();
        assert_eq!(e.to_string(), "setting hair_alpha: must lie between 0 and 1, got 3");
        let e = s.edit(|d| d.fov = f32::NAN).unwrap_err();
        assert_eq!(e.key, "fov");
        // Whole rule: lod_near must stay below lod_far.
        let e = s.edit(|d| d.lod_near = 17.0).unwrap_err();
        assert!(e.to_string().contains("lod_far"), "{e}");
        assert_eq!(s, before);
        // Both at once pass.
        s.edit(|d| {
            d.lod_near = 10.0;
            d.lod_far = 20.0;
        })
        .unwrap();
        assert_eq!((s.lod_near, s.lod_far), (10.0, 20.0));
    }

    #[test]
    fn the_order_of_assignments_does_not_matter() {
        let forward = RenderSettings::from_assignments(["lod_near=10", "lod_far=20"]).unwrap();
        let reverse = RenderSettings::from_assignments(["lod_far=20", "lod_near=10"]).unwrap();
        assert_eq!(forward, reverse);
        assert_eq!((forward.lod_near, forward.lod_far), (10.0, 20.0));
        // The whole rule still holds at the end.
        let e = RenderSettings::from_assignments(["lod_near=10", "lod_far=5"]).unwrap_err();
        assert_eq!(e.to_string(), "setting lod_near: must be less than lod_far (5), got 10");
    }

    #[test]
    fn ron_round_trip() {
        let mut s = RenderSettings::default();
        s.apply("hair_color=0.2,0.3,0.4").unwrap();
        let text = ron::to_string(&s).unwrap();
        let back: RenderSettings = ron::from_str(&text).unwrap();
        assert_eq!(back, s);
        // Serde refuses what the checks refuse, with their message.
        let e = ron::from_str::<RenderSettings>("(hair_alpha: 3.0)").unwrap_err();
        assert!(e.to_string().contains("setting hair_alpha: must lie between 0 and 1"), "{e}");
        assert!(ron::from_str::<RenderSettings>("(lod_near: 17.0)").is_err());
        // A draft takes anything of the right type.
        let draft: SettingsDraft = ron::from_str("(lod_near: 17.0)").unwrap();
        assert_eq!(draft.lod_near, 17.0);
    }

    #[test]
    fn json_names_are_the_settings_names() {
        let value = serde_json::to_value(RenderSettings::default()).unwrap();
        let keys: Vec<&str> = value.as_object().unwrap().keys().map(String::as_str).collect();
        let mut names = RenderSettings::names();
        names.sort_unstable();
        let mut keys = keys;
        keys.sort_unstable();
        assert_eq!(keys, names);
    }
}
