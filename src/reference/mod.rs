//! The ground truth: a CPU path tracer of exactly the scene the GPU renders (the strands as the
//! rasterizer draws them, the meshes, one directional light), exact where the GPU approximates
//! (sorting beyond the k-buffer, line coverage, shadow maps, volume AO).
//!
//! ```no_run
//! # fn main() -> anyhow::Result<()> {
//! use vkhr::reference::{render, ReferenceOptions, ReferenceScene};
//! let input = vkhr::input::load_input("builtin:straight")?;
//! let content = input.prepare();
//! let settings = vkhr::settings::RenderSettings::default();
//! let (center, radius) = content.framing_sphere(&settings);
//! let camera = vkhr::render::camera::Camera::framing(center, radius, None, &settings, 640.0 / 360.0);
//! let scene = ReferenceScene::new(&content, &settings, &camera, 640, 360)?;
//! let image = render(&scene, &settings, &ReferenceOptions::new(&settings, 0.05))?;
//! println!("{} spp, noise FLIP {}", image.samples, image.noise_flip);
//! # Ok(()) }
//! ```
//!
//! # What it draws
//!
//! * **Strands are camera-facing ribbons** (pbrt's "ribbon"/"flat" curves, Embree's flat linear
//!   curves): each segment is a flat band through its centre line that turns to face the ray;
//!   a ray hits it where it passes the centre line closer than half the width there
//!   ([`ribbon::Ribbon::intersect`]). Its ends are cut square, so a straight strand's joints
//!   are covered once. The width follows `width_mode` ([`world_width`]):
//!   - `pixels` (the GPU's behaviour): `strand_width` (or the style's width) pixels at the
//!     point's depth, `pixels × 2·depth·tan(fov/2) / height`, times the [`screen_factor`] cos φ
//!     that makes the ribbon's projection exactly that many pixels *across the projected line*
//!     (what the GPU's coverage measures) anywhere in the view; the tip fade (thickness ÷ the
//!     style's largest, interpolated along the segment) scales the opacity.
//!   - `world`: the point's thickness (a `.hair` thickness is the full diameter; TressFX has
//!     none and gets `hair::DEFAULT_THICKNESS`, 0 at the tip) × `thickness_scale`, interpolated
//!     along the segment, so a faded tip tapers to nothing; no fade in the opacity.
//! * **Opacity** α = colour alpha × `hair_alpha` (× fade in pixel mode; `hair_alpha` reads 1
//!   with `transparency=off`), see [`strand_alpha`]. Line coverage is not in α: the pixel's
//!   area is sampled instead (a box filter), so coverage is exact.
//! * **Stochastic transparency**: a ray meeting a strand stops there with probability α and
//!   goes on through it otherwise, so every layer and its order are exact in expectation (the
//!   GPU sorts exactly only `k_buffer` layers). Each strand draws one coin per ray (a hash of
//!   the ray's seed and the strand's id), so the nearest *accepted* strand is found in a single
//!   closest-hit traversal; a strand whose coin exceeds its largest α is skipped unseen.
//! * **Shading** at the stop, as `strand_shading.glsl` and `mesh.frag`: Kajiya-Kay from
//!   [`crate::shading::kajiya_kay`] (linear base colour interpolated along the segment, or
//!   `hair_color`; the tangent interpolated and normalised; `from_eye` from the eye to the
//!   centre-line point), then the `shading` mode (Kajiya-Kay × shadow × AO, white × shadow ×
//!   AO, white × shadow, white × AO). Meshes are opaque, two-sided Lambert with the 0.18
//!   ambient floor, `albedo × (0.18 + 0.82 · max(n·l, 0) · shadow)`; in the debug modes they
//!   show what the GPU shows (white × shadow, or white), and like the GPU's they take no AO
//!   unless [`ReferenceOptions::mesh_ao`] is set. The pixel is the mean of its samples: hair over
//!   the meshes or over the `background` (sRGB → linear), then encoded to 8-bit sRGB as the
//!   composite pass does.
//! * **Shadows** (only when `shadows` ≠ none and the mode shows them): one ray per shading
//!   event towards the light, through the same stochastic strands and the meshes: a triangle
//!   stops it, each strand it meets stops it with probability α; the shadow is 1 if it gets
//!   through, else 0. This any-hit estimator of the transmittance ∏(1 − α) is unbiased and
//!   costs one traversal that ends at the first stop (tracking ∏(1 − α) analytically would
//!   have lower variance per ray but must find every strand up to the light through the
//!   densest part of the hair; across the 256 samples of a pixel the binary estimate averages
//!   out). The GPU looks up a mesh's shadow only where n·l > 0; so does this.
//! * **Ambient occlusion** (`ambient_occlusion` on and the mode shows it): one ray per shading
//!   event of length R ([`ReferenceOptions::ao_radius`], world units: the caller converts the
//!   GPU's `ao_radius` voxels). Strand points (no normal) send it uniformly over the sphere
//!   (the GPU's AO is isotropic); mesh points, cosine-weighted about the normal. AO is the
//!   expected fraction of the ray's transmittance that escapes within R: a ray that leaves R
//!   counts 1, a triangle within R 0, each strand within R lets it through with 1 − α;
//!   estimated like the shadow, by one stochastic ray.
//! * Secondary rays start on the centre line and skip the segment they leave from and its
//!   neighbours in the same strand (which touch it at the joints).
//! * **Instances**: `instances` > 1 copies every style and mesh on the GPU's grid
//!   (`render::lod::instance_offsets`); every copy is drawn as strands (the reference is the
//!   raster path's ground truth; `renderer` and the level of detail are ignored).
//!
//! # Sampling
//!
//! Samples alternate between two independent streams, so the image is also two half images:
//! sample k of a pixel is sample k / 2 of stream k mod 2. Each stream places its samples in
//! the pixel by a shuffled, Owen-scrambled Sobol (0,2)-sequence seeded per pixel and stream
//! (stratified for any power-of-two prefix); the AO direction uses a second such sequence;
//! coins use integer hashes. Every number is a pure function of (pixel, stream, index), so the
//! bytes are the same whatever the thread count or the number of [`Accumulator::add`] calls.
//! **Noise**: [`ReferenceImage::noise_flip`] is the mean FLIP between the two half images.
//! The full image is their mean, so its per-pixel error against the converged image has
//! about half the standard deviation of their difference: FLIP(full, truth) ≈ noise_flip / 2
//! where FLIP grows linearly with small errors.
//!
//! # Speed
//!
//! A binary BVH over ribbons (each box padded by the ribbon's half width at its ends; in
//! pixel mode the widths are exact for the scene's camera, which the scene is built for) and
//! triangles, binned SAH, closest-first traversal; rayon over image rows. Measured against
//! the crates (ponytail, 369,975 ribbons, 640x360 primary rays, one thread, same hits on
//! every ray): this BVH 6.8 M rays/s; obvhs 0.4 Bvh2 0.80x, CwBvh 0.61x; bvh 0.13 0.05x (its
//! iterators never shrink t_max). With world widths obvhs reaches 0.87-0.96x. Rays/s of the
//! whole tracer: `cargo bench --bench reference`.

pub mod bvh;
mod camera;
pub mod headless;
pub mod ribbon;
pub mod sampling;
mod scene;
mod shade;
mod width;

pub use scene::{ReferenceScene, MAX_PRIMITIVES};
pub use width::{screen_factor, strand_alpha, world_width};

use crate::settings::RenderSettings;
use anyhow::{bail, Result};
use glam::Vec3;
use std::sync::Arc;
use std::time::Instant;

/// How a render reports its progress.
#[derive(Clone, Default)]
pub enum Progress {
    /// Nothing.
    Hidden,
    /// An `indicatif` bar on stderr when stderr is a terminal; nothing otherwise.
    #[default]
    Terminal,
    /// Called with (rows done, rows to do) from the worker threads as rows finish.
    Callback(Arc<dyn Fn(u64, u64) + Send + Sync>),
}

/// What a render is asked for besides the scene and the settings.
#[derive(Clone)]
pub struct ReferenceOptions {
    /// Samples per pixel (`reference_samples` by default).
    pub samples: u32,
    /// AO ray length R in world units.
    pub ao_radius: f32,
    /// Worker threads; None: rayon's default pool.
    pub threads: Option<usize>,
    pub progress: Progress,
    /// Give meshes AO too (cosine-weighted about the normal). Off by default: the GPU's mesh
    /// pass has no AO term.
    pub mesh_ao: bool,
}

impl ReferenceOptions {
    /// `reference_samples` samples, AO radius `ao_radius` (world units), the default pool, a
    /// progress bar on a terminal.
    pub fn new(settings: &RenderSettings, ao_radius: f32) -> ReferenceOptions {
        ReferenceOptions { samples: settings.reference_samples, ao_radius, threads: None, progress: Progress::Terminal, mesh_ao: false }
    }
}

/// A rendered reference image.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, top row first: rgb = the hair (premultiplied) over the meshes or the
    /// background, linear light; a = the fraction of samples that stopped on a strand.
    pub linear: Vec<[f32; 4]>,
    /// `linear` as the GPU's output: rgb encoded to 8-bit sRGB, alpha 255.
    pub srgb: Vec<u8>,
    /// Pixels where at least one sample stopped on a strand.
    pub hair_mask: Vec<bool>,
    /// The two independent half images (streams 0 and 1), like `linear`.
    pub halves: [Vec<[f32; 4]>; 2],
    /// Mean FLIP between the two half images (`metrics::mean_flip`); NaN below 2 samples.
    pub noise_flip: f32,
    /// Samples per pixel.
    pub samples: u32,
    /// Rays traced: camera, shadow and AO.
    pub rays: u64,
    /// Wall-clock seconds spent sampling (BVH build excluded).
    pub seconds: f64,
}

impl ReferenceImage {
    /// A half image as 8-bit sRGB RGBA.
    pub fn half_srgb(&self, half: usize) -> Vec<u8> {
        to_srgb(&self.halves[half])
    }
}

fn to_srgb(linear: &[[f32; 4]]) -> Vec<u8> {
    use crate::shading::linear_to_srgb8;
    linear.iter().flat_map(|p| [linear_to_srgb8(p[0]), linear_to_srgb8(p[1]), linear_to_srgb8(p[2]), 255]).collect()
}

/// Renders `options.samples` samples per pixel of `scene` with `settings` (which must shape
/// the geometry as the scene's did: [`ReferenceScene::matches`]).
pub fn render(scene: &ReferenceScene, settings: &RenderSettings, options: &ReferenceOptions) -> Result<ReferenceImage> {
    let mut accumulator = Accumulator::new(scene);
    accumulator.add(scene, settings, options, options.samples)?;
    Ok(accumulator.image())
}

/// Progressive rendering (the viewer's): each [`add`](Accumulator::add) takes more samples per
/// pixel; [`image`](Accumulator::image) is the mean so far. The result after adds of n1, n2, …
/// samples has the same bytes as one render of n1 + n2 + … samples.
pub struct Accumulator {
    width: u32,
    height: u32,
    /// Per stream and pixel: rgb sums, strand stops.
    sums: [Vec<[f64; 4]>; 2],
    samples: u32,
    rays: u64,
    seconds: f64,
}

impl Accumulator {
    /// An empty accumulator for images of `scene`'s size.
    pub fn new(scene: &ReferenceScene) -> Accumulator {
        let n = scene.width as usize * scene.height as usize;
        Accumulator { width: scene.width, height: scene.height, sums: [vec![[0.0; 4]; n], vec![[0.0; 4]; n]], samples: 0, rays: 0, seconds: 0.0 }
    }

    /// Back to no samples (after a change of settings or camera).
    pub fn reset(&mut self) {
        for stream in &mut self.sums {
            stream.fill([0.0; 4]);
        }
        self.samples = 0;
        self.rays = 0;
        self.seconds = 0.0;
    }

    /// Samples per pixel so far.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Takes `n` more samples per pixel.
    pub fn add(&mut self, scene: &ReferenceScene, settings: &RenderSettings, options: &ReferenceOptions, n: u32) -> Result<()> {
        use rayon::prelude::*;
        if (scene.width, scene.height) != (self.width, self.height) {
            bail!("the accumulator holds {}x{} pixels, the scene is {}x{}", self.width, self.height, scene.width, scene.height);
        }
        if !scene.matches(settings) {
            bail!("the reference scene was built with other geometry settings (width_mode, thickness_scale, strand_width, instances): rebuild it");
        }
        let Some(end) = self.samples.checked_add(n) else {
            bail!("more than {} samples per pixel", u32::MAX);
        };
        if n == 0 {
            return Ok(());
        }
        let start_time = Instant::now();
        let integrator = shade::Integrator::new(scene, settings, options.ao_radius, options.mesh_ao);
        let width = self.width as usize;
        let rows = self.height as u64;
        let bar = match &options.progress {
            Progress::Terminal if std::io::IsTerminal::is_terminal(&std::io::stderr()) => {
                let bar = indicatif::ProgressBar::new(rows);
                bar.set_style(
                    indicatif::ProgressStyle::with_template("reference {bar:40} {pos}/{len} rows, {elapsed} (eta {eta})")
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                Some(bar)
            }
            _ => None,
        };
        let done = std::sync::atomic::AtomicU64::new(0);
        let start = self.samples;
        let [a, b] = &mut self.sums;
        let mut work = || -> u64 {
            a.par_chunks_mut(width)
                .zip(b.par_chunks_mut(width))
                .enumerate()
                .map(|(y, (row_a, row_b))| {
                    let mut rays = 0u64;
                    for x in 0..width {
                        for k in start..end {
                            let s = integrator.sample(x as u32, y as u32, k & 1, k >> 1);
                            let sum = if k & 1 == 0 { &mut row_a[x] } else { &mut row_b[x] };
                            sum[0] += s.rgb.x as f64;
                            sum[1] += s.rgb.y as f64;
                            sum[2] += s.rgb.z as f64;
                            sum[3] += s.hair as u32 as f64;
                            rays += s.rays as u64;
                        }
                    }
                    let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    if let Some(bar) = &bar {
                        bar.set_position(finished);
                    }
                    if let Progress::Callback(f) = &options.progress {
                        f(finished, rows);
                    }
                    rays
                })
                .sum()
        };
        let rays = match options.threads {
            Some(threads) => rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?.install(work),
            None => work(),
        };
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        self.samples = end;
        self.rays += rays;
        self.seconds += start_time.elapsed().as_secs_f64();
        Ok(())
    }

    /// The mean so far as 8-bit sRGB RGBA (without the half images and the noise, which
    /// [`image`](Accumulator::image) computes): what the viewer shows each frame.
    pub fn srgb(&self) -> Vec<u8> {
        let n = self.samples.max(1) as f64;
        let mean: Vec<[f32; 4]> =
            self.sums[0].iter().zip(&self.sums[1]).map(|(a, b)| [0, 1, 2, 3].map(|c| ((a[c] + b[c]) / n) as f32)).collect();
        to_srgb(&mean)
    }

    /// The image so far: the mean of every sample, the two half images, the noise.
    pub fn image(&self) -> ReferenceImage {
        let counts = [self.samples.div_ceil(2), self.samples / 2];
        let mean = |sum: &[f64; 4], n: u32| -> [f32; 4] {
            if n == 0 {
                return [0.0; 4];
            }
            sum.map(|v| (v / n as f64) as f32)
        };
        let halves = [0, 1].map(|k| self.sums[k].iter().map(|s| mean(s, counts[k])).collect::<Vec<_>>());
        let linear: Vec<[f32; 4]> = self.sums[0]
            .iter()
            .zip(&self.sums[1])
            .map(|(a, b)| mean(&[a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]], self.samples))
            .collect();
        let hair_mask = self.sums[0].iter().zip(&self.sums[1]).map(|(a, b)| a[3] + b[3] > 0.0).collect();
        let noise_flip = if counts[1] > 0 {
            crate::metrics::mean_flip(&to_srgb(&halves[0]), &to_srgb(&halves[1]), self.width, self.height)
        } else {
            f32::NAN
        };
        ReferenceImage {
            width: self.width,
            height: self.height,
            srgb: to_srgb(&linear),
            linear,
            hair_mask,
            halves,
            noise_flip,
            samples: self.samples,
            rays: self.rays,
            seconds: self.seconds,
        }
    }
}

/// The mean linear rgb of `image` over the pixels where `mask` is true (all when None).
pub fn mean_linear(linear: &[[f32; 4]], mask: Option<&[bool]>) -> Vec3 {
    let mut sum = glam::DVec3::ZERO;
    let mut count = 0usize;
    for (i, p) in linear.iter().enumerate() {
        if mask.is_none_or(|m| m[i]) {
            sum += glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            count += 1;
        }
    }
    if count == 0 { Vec3::ZERO } else { (sum / count as f64).as_vec3() }
}

/// The world length of the GPU's AO reach, for [`ReferenceOptions::ao_radius`]: `ao_radius`
/// bounding radii of the first style's hair (what `sample_volume.glsl` averages over). 0 for a
/// scene without hair.
pub fn gpu_ao_radius(content: &crate::render::SceneContent, settings: &RenderSettings) -> f32 {
    content.refs().into_iter().next().map_or(0.0, |style| settings.ao_radius * style.hair.radius)
}
