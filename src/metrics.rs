//! Image comparison: FLIP (Andersson et al. 2020, NVIDIA's ꟻLIP) and linear-light downsampling.
//!
//! FLIP comes from the `nv-flip` crate, which compiles NVIDIA's own C++ implementation (the
//! one the paper's authors maintain), so the numbers are the reference tool's. Every function
//! here takes **sRGB-encoded 8-bit RGBA** images, row-major, top row first; alpha is ignored
//! (FLIP compares colours as shown).
//!
//! Viewing condition: [`PIXELS_PER_DEGREE`] = 67, FLIP's default (a 0.7 m wide 3840-pixel
//! monitor seen from 0.7 m). FLIP's error map is 0 (identical) to 1 per pixel; the means below
//! average it.

/// Pixels per degree of visual angle used by every comparison here (FLIP's default).
pub const PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// FLIP's per-pixel error map (0..1, row-major) between two RGBA8 sRGB images.
///
/// # Panics
/// If a slice is not `width × height × 4` bytes long, or the image is empty.
pub fn flip_map(reference_srgb: &[u8], test_srgb: &[u8], width: u32, height: u32) -> Vec<f32> {
    let n = width as usize * height as usize;
    assert!(n > 0, "FLIP of an empty image");
    assert_eq!(reference_srgb.len(), n * 4, "the reference is not {width}x{height} RGBA8");
    assert_eq!(test_srgb.len(), n * 4, "the test image is not {width}x{height} RGBA8");
    let rgb = |rgba: &[u8]| -> Vec<u8> { rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let reference = nv_flip::FlipImageRgb8::with_data(width, height, &rgb(reference_srgb));
    let test = nv_flip::FlipImageRgb8::with_data(width, height, &rgb(test_srgb));
    nv_flip::flip(reference, test, PIXELS_PER_DEGREE).to_vec()
}

/// Mean FLIP error over the whole image (RGBA8 sRGB, `width × height`).
pub fn mean_flip(reference_srgb: &[u8], test_srgb: &[u8], width: u32, height: u32) -> f32 {
    let map = flip_map(reference_srgb, test_srgb, width, height);
    (map.iter().map(|&e| e as f64).sum::<f64>() / map.len() as f64) as f32
}

/// Mean FLIP error over the pixels where `mask` is true (e.g. "inside the hair"); the error
/// map itself is computed on the whole image (FLIP filters across neighbours). 0 when the mask
/// selects nothing.
///
/// # Panics
/// As [`flip_map`], or if `mask` is not `width × height` long.
pub fn mean_flip_masked(reference_srgb: &[u8], test_srgb: &[u8], width: u32, height: u32, mask: &[bool]) -> f32 {
    assert_eq!(mask.len(), width as usize * height as usize, "the mask is not {width}x{height}");
    let map = flip_map(reference_srgb, test_srgb, width, height);
    let (sum, count) = map.iter().zip(mask).filter(|(_, &m)| m).fold((0.0f64, 0usize), |(s, c), (&e, _)| (s + e as f64, c + 1));
    if count == 0 { 0.0 } else { (sum / count as f64) as f32 }
}

/// Box-downsample an RGBA8 sRGB image by `factor` in each direction, averaging in linear light
/// (decode sRGB, average `factor²` pixels, encode): the supersampled image a box filter over
/// each output pixel gives. Alpha is averaged as is. `width` and `height` must be multiples of
/// `factor`; the result is `width / factor × height / factor`.
///
/// # Panics
/// If `factor` is 0, the sizes are not multiples of it, or the slice is not `width × height × 4`.
pub fn downsample_linear(srgb: &[u8], width: u32, height: u32, factor: u32) -> Vec<u8> {
    use crate::shading::{linear_to_srgb8, srgb_to_linear};
    assert!(factor > 0 && width.is_multiple_of(factor) && height.is_multiple_of(factor), "{width}x{height} is not a multiple of {factor}");
    assert_eq!(srgb.len(), width as usize * height as usize * 4);
    let decode: Vec<f32> = (0..256).map(|i| srgb_to_linear(i as f32 / 255.0)).collect();
    let (w, h, f) = (width as usize, height as usize, factor as usize);
    let (ow, oh) = (w / f, h / f);
    let scale = 1.0 / (f * f) as f32;
    let mut out = Vec::with_capacity(ow * oh * 4);
    for oy in 0..oh {
        for ox in 0..ow {
            let mut sum = [0.0f32; 4];
            for y in oy * f..(oy + 1) * f {
                for x in ox * f..(ox + 1) * f {
                    let p = &srgb[(y * w + x) * 4..(y * w + x) * 4 + 4];
                    for c in 0..3 {
                        sum[c] += decode[p[c] as usize];
                    }
                    sum[3] += p[3] as f32;
                }
            }
            out.extend([linear_to_srgb8(sum[0] * scale), linear_to_srgb8(sum[1] * scale), linear_to_srgb8(sum[2] * scale)]);
            out.push((sum[3] * scale).round() as u8);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, rgb: [u8; 3]) -> Vec<u8> {
        (0..w * h).flat_map(|_| [rgb[0], rgb[1], rgb[2], 255]).collect()
    }

    #[test]
    fn identical_images_have_no_error_and_different_ones_do() {
        let a = solid(32, 24, [40, 80, 120]);
        assert_eq!(mean_flip(&a, &a, 32, 24), 0.0);
        let b = solid(32, 24, [200, 80, 120]);
        let e = mean_flip(&a, &b, 32, 24);
        assert!(e > 0.1 && e <= 1.0, "{e}");
        // Black against white is near FLIP's maximum.
        let e = mean_flip(&solid(16, 16, [0, 0, 0]), &solid(16, 16, [255, 255, 255]), 16, 16);
        assert!(e > 0.8, "{e}");
    }

    #[test]
    fn the_mask_selects_the_pixels_averaged() {
        // Left half differs, right half is equal: the masked mean over the left half exceeds
        // the whole mean, the right half's is smaller.
        let (w, h) = (64, 16);
        let a = solid(w, h, [128, 128, 128]);
        let mut b = a.clone();
        for y in 0..h {
            for x in 0..w / 2 {
                let i = ((y * w + x) * 4) as usize;
                b[i] = 255;
            }
        }
        let left: Vec<bool> = (0..w * h).map(|i| i % w < w / 2).collect();
        let right: Vec<bool> = left.iter().map(|m| !m).collect();
        let whole = mean_flip(&a, &b, w, h);
        let l = mean_flip_masked(&a, &b, w, h, &left);
        let r = mean_flip_masked(&a, &b, w, h, &right);
        assert!(l > whole && whole > r, "{l} {whole} {r}");
        assert_eq!(mean_flip_masked(&a, &b, w, h, &vec![false; (w * h) as usize]), 0.0);
    }

    #[test]
    fn downsampling_averages_in_linear_light() {
        // A 2x2 checker of black and white becomes linear 0.5, i.e. sRGB 188, not 128.
        let img = [0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255, 0, 0, 0, 255];
        let d = downsample_linear(&img, 2, 2, 2);
        assert_eq!(d, vec![188, 188, 188, 255]);
        // Factor 1 is the identity.
        let img: Vec<u8> = (0..4 * 6 * 4).map(|i| (i * 7 % 256) as u8).collect();
        let mut opaque = img.clone();
        opaque.chunks_exact_mut(4).for_each(|p| p[3] = 255);
        assert_eq!(downsample_linear(&opaque, 4, 6, 1), opaque);
    }
}
