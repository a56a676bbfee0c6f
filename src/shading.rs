//! Shading formulas shared by the CPU code (the reference path tracer, tests) and written the
//! same way as the shaders, so that both sides evaluate one definition.
//!
//! * [`kajiya_kay`] is the twin of `shaders/common/kajiya_kay.glsl`, term for term.
//! * [`lambert`] is the mesh colour of `shaders/meshes/mesh.frag`.
//! * [`apply_shading_mode`] is the `shading` switch of `shaders/common/frame.glsl`.
//! * [`srgb_to_linear`] / [`linear_to_srgb`] are the transfer functions of
//!   `shaders/common/color.glsl` and `shaders/composite/composite.comp`.

use crate::settings::ShadingMode;
use glam::Vec3;

/// The mesh pass's ambient floor (`AMBIENT` in `mesh.frag`): light that reaches every point.
pub const MESH_AMBIENT: f32 = 0.18;

/// Kajiya-Kay as `kajiya_kay.glsl` evaluates it:
///
/// diffuse = `color` · sin(T, L); specular = `intensity` · max(cos(T,L)·cos(T,V) + sin(T,L)·sin(T,V), 0)^`exponent`
///
/// with the same conventions: `tangent` and `to_light` are used as given (the shader normalises
/// the tangent and the light direction before the call; this function does not renormalise
/// either), and `from_eye` points **from the eye to the shaded point** (not towards the eye),
/// which puts the highlight on the mirror cone of L about the strand.
pub fn kajiya_kay(color: Vec3, intensity: Vec3, exponent: f32, tangent: Vec3, to_light: Vec3, from_eye: Vec3) -> Vec3 {
    let cos_tl = tangent.dot(to_light);
    let cos_tv = tangent.dot(from_eye);
    let sin_tl = (1.0 - cos_tl * cos_tl).max(0.0).sqrt();
    let sin_tv = (1.0 - cos_tv * cos_tv).max(0.0).sqrt();
    let diffuse = color * sin_tl;
    let cone = (cos_tl * cos_tv + sin_tl * sin_tv).max(0.0);
    let specular = intensity * cone.powf(exponent);
    diffuse + specular
}

/// A mesh point as `mesh.frag` colours it in the Kajiya-Kay mode: albedo × (ambient +
/// (1 − ambient) × max(n·l, 0) × shadow). `normal` is the two-sided unit normal, `to_light`
/// the unit direction towards the light.
pub fn lambert(albedo: Vec3, normal: Vec3, to_light: Vec3, shadow: f32) -> Vec3 {
    let cosine = normal.dot(to_light).max(0.0);
    albedo * (MESH_AMBIENT + (1.0 - MESH_AMBIENT) * cosine * shadow)
}

/// What a shaded point shows under the `shading` setting (`apply_shading_mode` in
/// `frame.glsl`): Kajiya-Kay × shadow × AO, or white × (shadow × AO | shadow | AO).
pub fn apply_shading_mode(mode: ShadingMode, kajiya_kay_color: Vec3, shadow: f32, ao: f32) -> Vec3 {
    match mode {
        ShadingMode::KajiyaKay => kajiya_kay_color * shadow * ao,
        ShadingMode::Occlusion => Vec3::splat(shadow * ao),
        ShadingMode::Shadows => Vec3::splat(shadow),
        ShadingMode::Ao => Vec3::splat(ao),
    }
}

/// sRGB (0..1) to linear light, as `color.glsl` does it.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Linear light to sRGB (0..1, clamped first), as the composite pass does it.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// [`srgb_to_linear`] per channel.
pub fn srgb_to_linear3(c: Vec3) -> Vec3 {
    c.map(srgb_to_linear)
}

/// Linear light to an 8-bit sRGB value: what the composite pass stores in an `rgba8` image
/// (round to nearest).
pub fn linear_to_srgb8(c: f32) -> u8 {
    (linear_to_srgb(c) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kajiya_kay_terms() {
        // T ⟂ L: full diffuse; V on the mirror cone (V = L here, both ⟂ T): cone term 1.
        let t = Vec3::X;
        let l = Vec3::Y;
        let c = kajiya_kay(Vec3::new(0.5, 0.25, 0.125), Vec3::splat(0.1), 80.0, t, l, l);
        assert!((c - Vec3::new(0.6, 0.35, 0.225)).length() < 1e-6, "{c}");
        // L along T: no diffuse; V ⟂ T: cone = cos·cos + sin·sin = 0 → no specular.
        let c = kajiya_kay(Vec3::ONE, Vec3::ONE, 2.0, t, t, Vec3::Y);
        assert!(c.length() < 1e-6, "{c}");
        // from_eye's sign matters: the cone term uses V as given (from the eye).
        let l = Vec3::new(1.0, 1.0, 0.0).normalize();
        let toward = kajiya_kay(Vec3::ZERO, Vec3::ONE, 1.0, t, l, l);
        let away = kajiya_kay(Vec3::ZERO, Vec3::ONE, 1.0, t, l, -l);
        assert!((toward.x - 1.0).abs() < 1e-6 && away.x.abs() < 1e-6, "{toward} {away}");
    }

    #[test]
    fn lambert_and_modes() {
        let a = Vec3::new(0.5, 0.5, 0.5);
        assert!((lambert(a, Vec3::Y, Vec3::Y, 1.0) - a).length() < 1e-6);
        assert!((lambert(a, Vec3::Y, -Vec3::Y, 1.0) - a * MESH_AMBIENT).length() < 1e-6);
        assert!((lambert(a, Vec3::Y, Vec3::Y, 0.0) - a * MESH_AMBIENT).length() < 1e-6);
        let k = Vec3::new(0.2, 0.4, 0.8);
        assert_eq!(apply_shading_mode(ShadingMode::KajiyaKay, k, 0.5, 0.5), k * 0.25);
        assert_eq!(apply_shading_mode(ShadingMode::Occlusion, k, 0.5, 0.5), Vec3::splat(0.25));
        assert_eq!(apply_shading_mode(ShadingMode::Shadows, k, 0.5, 0.25), Vec3::splat(0.5));
        assert_eq!(apply_shading_mode(ShadingMode::Ao, k, 0.5, 0.25), Vec3::splat(0.25));
    }

    #[test]
    fn transfer_functions_round_trip() {
        for i in 0..=255u32 {
            let s = i as f32 / 255.0;
            assert_eq!(linear_to_srgb8(srgb_to_linear(s)), i as u8);
        }
        // Out-of-range input clamps (1.055 - 0.055 is 1 within one ulp).
        assert!((linear_to_srgb(2.0) - 1.0).abs() < 1e-6);
        assert_eq!(linear_to_srgb(-1.0), 0.0);
    }
}
