//! Deterministic random numbers: integer hashes for seeds and coins, and an Owen-scrambled
//! Sobol (0,2)-sequence for the 2D dimensions that benefit from stratification (the position
//! in the pixel, the AO direction).
//!
//! Nothing here keeps state between pixels or threads: every number is a pure function of
//! (pixel, stream, sample index, dimension), so the image does not depend on the thread count
//! or on the order in which pixels are computed.

use glam::Vec3;

/// A 32-bit integer hash with good avalanche (Wellons' "lowbias32").
#[inline]
pub fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Hash of two words (order matters).
#[inline]
pub fn hash2(a: u32, b: u32) -> u32 {
    hash32(a ^ hash32(b).wrapping_add(0x9e37_79b9))
}

/// A uniform number in [0, 1) from the top 24 bits of `x`.
#[inline]
pub fn unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Laine and Karras' hash-based approximation of an Owen scramble of a bit-reversed value
/// (Burley, "Practical Hash-based Owen Scrambling", JCGT 2020).
#[inline]
fn laine_karras_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// A nested uniform (Owen) scramble of the 32-bit fraction `x`.
#[inline]
fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras_permutation(x.reverse_bits(), seed).reverse_bits()
}

/// The second Sobol dimension as a 32-bit fraction (the first is the bit-reversed index).
#[inline]
fn sobol_second(index: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut result = 0;
    let mut i = index;
    while i != 0 {
        if i & 1 != 0 {
            result ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    result
}

/// Point `index` of a shuffled, Owen-scrambled 2D Sobol sequence in [0, 1)²: every aligned
/// block of 2^k points is stratified in every elementary interval of area 2^-k (a (0, k, 2)-net),
/// whatever `seed`; different seeds give independent scrambles.
pub fn sobol_2d(index: u32, seed: u32) -> (f32, f32) {
    let shuffled = owen_scramble(index, hash2(seed, 0x5eed_0001));
    let x = owen_scramble(shuffled.reverse_bits(), hash2(seed, 0x5eed_0002));
    let y = owen_scramble(sobol_second(shuffled), hash2(seed, 0x5eed_0003));
    (unit(x), unit(y))
}

/// A direction uniform on the unit sphere from two uniform numbers.
pub fn uniform_sphere(u: f32, v: f32) -> Vec3 {
    let z = 1.0 - 2.0 * u;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * v;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// A direction about `normal` (unit) with density cos θ / π, from two uniform numbers.
pub fn cosine_hemisphere(normal: Vec3, u: f32, v: f32) -> Vec3 {
    let r = u.sqrt();
    let phi = std::f32::consts::TAU * v;
    let (a, b) = normal.any_orthonormal_pair();
    let z = (1.0 - u).max(0.0).sqrt();
    (a * (r * phi.cos()) + b * (r * phi.sin()) + normal * z).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobol_blocks_are_stratified() {
        // 256 points: each of the 16 x 16 cells holds exactly one, and so do the 256 x 1 and
        // 1 x 256 strips (a (0, 8, 2)-net), for any seed and for the second block too.
        for seed in [1u32, 77, 0xdead_beef] {
            for block in 0..2u32 {
                let mut cells = vec![0u32; 256];
                let mut columns = vec![0u32; 256];
                let mut rows = vec![0u32; 256];
                for i in 0..256u32 {
                    let (x, y) = sobol_2d(block * 256 + i, seed);
                    assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
                    cells[(y * 16.0) as usize * 16 + (x * 16.0) as usize] += 1;
                    columns[(x * 256.0) as usize] += 1;
                    rows[(y * 256.0) as usize] += 1;
                }
                assert!(cells.iter().all(|&c| c == 1), "seed {seed} block {block}: {cells:?}");
                assert!(columns.iter().all(|&c| c == 1));
                assert!(rows.iter().all(|&c| c == 1));
            }
        }
        // Different seeds scramble differently.
        assert_ne!(sobol_2d(3, 1), sobol_2d(3, 2));
    }

    #[test]
    fn hashes_are_roughly_uniform() {
        let mut bins = [0u32; 16];
        for i in 0..16_000u32 {
            bins[(unit(hash2(i, 42)) * 16.0) as usize] += 1;
        }
        assert!(bins.iter().all(|&b| (850..1150).contains(&b)), "{bins:?}");
    }

    #[test]
    fn direction_samplers_have_the_right_moments() {
        let n = Vec3::new(0.3, -0.5, 0.8).normalize();
        let (mut sphere_mean, mut cos_mean) = (Vec3::ZERO, 0.0f64);
        let count = 4096;
        for i in 0..count {
            let (u, v) = sobol_2d(i, 9);
            let s = uniform_sphere(u, v);
            assert!((s.length() - 1.0).abs() < 1e-5);
            sphere_mean += s;
            let c = cosine_hemisphere(n, u, v);
            assert!(c.dot(n) >= -1e-6);
            cos_mean += c.dot(n) as f64;
        }
        // Uniform on the sphere: mean 0. Cosine-weighted: E[cos θ] = 2/3.
        assert!((sphere_mean / count as f32).length() < 0.01);
        assert!((cos_mean / count as f64 - 2.0 / 3.0).abs() < 0.01);
    }
}
