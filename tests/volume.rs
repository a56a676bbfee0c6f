//! The volume path on lavapipe: GPU voxelization against a CPU reference, gaps, the
//! raymarcher's optimizations against the plain march, raymarch vs raster far away, ambient
//! occlusion, and per-frame voxelization of animated hair.

mod common;

use common::*;
use glam::Vec3;
use std::sync::Arc;
use vkhr::hair::{self, prepare::prepare, HairStyle};
use vkhr::render::camera::Camera;
use vkhr::render::volume::{cpu_voxel_lengths, VolumeGrid, OCCUPANCY_CELL};
use vkhr::shader_interface::{AO_FIXED_MOMENTS_REACH, LENGTH_FIXED_ONE};
use vkhr::render::{Renderer, Submission};
use vkhr::settings::{RenderSettings, Voxelization};

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{e}"));
    }
    s
}

/// Frames of `style` with the given settings, each with its image and (if asked) the
/// voxel counts of that frame; validation checked at the end.
struct Frame {
    pixels: Vec<u8>,
    counts: Option<Vec<u32>>,
    occupancy: Option<Vec<u32>>,
    moments: Option<Vec<[f32; 6]>>,
    grid: VolumeGrid,
    output: vkhr::render::FrameOutput,
}

fn frames(style: &HairStyle, list: &[RenderSettings], w: u32, h: u32, distance: Option<f32>, counts: bool) -> Vec<Frame> {
    let ctx = context();
    let validation = ctx.validation.clone();
    let prepared = prepare(style);
    let mut out = Vec::new();
    {
        let aspect = w as f32 / h as f32;
        let camera0 = Camera::framing(prepared.center, prepared.radius, distance, &list[0], aspect);
        let mut renderer = Renderer::new(Arc::clone(&ctx), &prepared, &style.shading, &list[0], &camera0, w, h).unwrap();
        renderer.read_voxel_counts(counts).unwrap();
        for s in list {
            let camera = Camera::framing(prepared.center, prepared.radius, distance, s, aspect);
            let output = renderer.render(s, &camera, Submission::PerPass, true).unwrap();
            out.push(Frame {
                pixels: output.pixels.clone().unwrap(),
                counts: renderer.voxel_counts().unwrap(),
                occupancy: renderer.voxel_occupancy().unwrap(),
                moments: renderer.voxel_moments().unwrap(),
                grid: renderer.volume_grid(),
                output,
            });
        }
    }
    drop(ctx);
    assert_no_validation_errors(&validation);
    out
}

/// A few hundred random short strands in a small box (deterministic).
fn random_strands(count: usize, points: usize, seed: u64) -> HairStyle {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 40) as f32) / (1u64 << 24) as f32
    };
    let mut segs = Vec::new();
    for _ in 0..count {
        let start = Vec3::new(next(), next(), next()) * 4.0;
        let mut p = start;
        let mut line = vec![p];
        for _ in 1..points {
            p += (Vec3::new(next(), next(), next()) - 0.5) * 0.9;
            line.push(p);
        }
        segs.push(line);
    }
    let mut style = segments_style(&[]);
    for line in segs {
        style.strand_segments.push(line.len() as u32 - 1);
        style.points.extend(line);
    }
    style.colors = None;
    style
}

#[test]
fn gpu_voxelization_equals_the_cpu_reference_in_both_modes() {
    let style = random_strands(300, 6, 7);
    let prepared = prepare(&style);
    for mode in [Voxelization::Segments, Voxelization::Vertices] {
        let name = vkhr::settings::SettingValue::show_setting(&mode);
        let s = settings(&["renderer=raymarch", "volume_resolution=24", &format!("voxelization={name}")]);
        let f = frames(&style, &[s], 96, 64, None, true).pop().unwrap();
        let gpu = f.counts.unwrap();
        let cpu = cpu_voxel_lengths(&f.grid, &prepared.positions, &prepared.colors, &prepared.indices, mode);
        assert_eq!(gpu.len(), cpu.len());
        // Both hold every strand's whole length (times its weight: opaque strands, the tip
        // fade), whichever voxels it went to.
        let base = prepared.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let expected: f64 = prepared
            .indices
            .chunks_exact(2)
            .map(|pair| {
                let (a, b) = (prepared.positions[pair[0] as usize], prepared.positions[pair[1] as usize]);
                let length = Vec3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2]).length() as f64 / f.grid.voxel as f64;
                length * 0.5 * ((a[3] / base).min(1.0) + (b[3] / base).min(1.0)) as f64
            })
            .sum::<f64>()
            * LENGTH_FIXED_ONE as f64;
        for (what, lengths) in [("gpu", &gpu), ("cpu", &cpu)] {
            let total: f64 = lengths.iter().map(|&c| c as f64).sum();
            assert!((total - expected).abs() < 1e-3 * expected, "{name} {what}: {total} units of length, {expected:.0} expected");
        }
        // The same voxels, the same lengths up to the float rounding of each visit's length.
        let mut worst = 0i64;
        for (g, c) in gpu.iter().zip(&cpu) {
            assert_eq!(*g == 0, *c == 0, "{name}: a voxel only one of them reached");
            worst = worst.max((*g as i64 - *c as i64).abs());
        }
        assert!(worst <= 8, "{name}: a voxel differs from the CPU reference by {worst} units (of {LENGTH_FIXED_ONE} per voxel)");
        assert!(expected > 300.0 * LENGTH_FIXED_ONE as f64, "{name}: too little hair ({expected:.0}) to mean anything");
    }
}

/// The occupancy the build should leave: a cell is occupied where a voxel one step (±1 on
/// every axis) from a non-empty voxel lies, so skipping empty cells never skips a sample that
/// trilinear filtering sees as non-zero. Over the occupancy image's extent (x fastest).
fn cpu_occupancy(grid: &VolumeGrid, lengths: &[u32]) -> (Vec<u32>, [usize; 3]) {
    let d = [grid.dims.x as i64, grid.dims.y as i64, grid.dims.z as i64];
    let cell = OCCUPANCY_CELL as i64;
    let cells = d.map(|n| (n + cell - 1) / cell);
    let extent = [cells[0] as usize, cells[1] as usize, cells[2].max(2) as usize];
    let mut occupied = vec![0u32; extent[0] * extent[1] * extent[2]];
    for z in 0..d[2] {
        for y in 0..d[1] {
            for x in 0..d[0] {
                if lengths[((z * d[1] + y) * d[0] + x) as usize] == 0 {
                    continue;
                }
                for corner in 0..8 {
                    let v = [x, y, z];
                    // Truncating division: one step below voxel 0 stays in cell 0.
                    let c: Vec<usize> = (0..3).map(|a| ((v[a] + ((corner >> a) & 1) * 2 - 1) / cell).clamp(0, cells[a] - 1) as usize).collect();
                    occupied[(c[2] * extent[1] + c[1]) * extent[0] + c[0]] = 1;
                }
            }
        }
    }
    (occupied, extent)
}

/// `count` random strands voxelized at `resolution`: the GPU's occupancy must equal the CPU
/// dilation of its lengths. Returns the CPU occupancy and which of its cells hold hair
/// themselves (not only by dilation).
fn occupancy_matches_the_cpu(count: usize, seed: u64, resolution: u32) -> (Vec<u32>, Vec<bool>) {
    let style = random_strands(count, 4, seed);
    let s = settings(&["renderer=raymarch", &format!("volume_resolution={resolution}")]);
    let f = frames(&style, &[s], 96, 64, None, true).pop().unwrap();
    let lengths = f.counts.unwrap();
    let gpu = f.occupancy.unwrap();
    let (cpu, extent) = cpu_occupancy(&f.grid, &lengths);
    assert_eq!(gpu.len(), cpu.len());
    let mismatched: Vec<usize> = (0..cpu.len()).filter(|&i| (gpu[i] != 0) != (cpu[i] != 0)).collect();
    assert!(mismatched.is_empty(), "{} cells of {extent:?} differ from the CPU dilation: {:?}", mismatched.len(), &mismatched[..mismatched.len().min(16)]);
    let cell = OCCUPANCY_CELL as usize;
    let d = [f.grid.dims.x as usize, f.grid.dims.y as usize, f.grid.dims.z as usize];
    let mut own = vec![false; cpu.len()];
    for (i, &l) in lengths.iter().enumerate() {
        if l > 0 {
            let (x, y, z) = (i % d[0], (i / d[0]) % d[1], i / (d[0] * d[1]));
            own[((z / cell) * extent[1] + y / cell) * extent[0] + x / cell] = true;
        }
    }
    (cpu, own)
}

#[test]
fn the_occupancy_covers_one_voxel_around_the_hair_and_no_more() {
    // A dozen short strands at 64 voxels: most cells empty, some occupied only because hair
    // ends a voxel from their face.
    let (cpu, own) = occupancy_matches_the_cpu(12, 3, 64);
    // The case must mean something: occupied and empty cells, and cells occupied by dilation
    // alone (no voxel of theirs holds hair).
    let occupied = cpu.iter().filter(|&&c| c != 0).count();
    let dilated = (0..cpu.len()).filter(|&i| cpu[i] != 0 && !own[i]).count();
    assert!(occupied > 8 && occupied < cpu.len() / 2 && dilated > 0, "{occupied} occupied, {dilated} by dilation alone, of {}", cpu.len());
}

#[test]
fn the_occupancy_is_exact_where_each_build_workgroup_takes_many_bricks() {
    // More touched bricks than the build dispatches workgroups (BUILD_GROUPS): each workgroup
    // walks several, reusing its shared neighbour mask, and every brick must still be dilated
    // exactly as the CPU does (a missing barrier between two bricks lost most of the marks).
    let (_, own) = occupancy_matches_the_cpu(3000, 5, 160);
    let touched = own.iter().filter(|&&o| o).count();
    let groups = vkhr::shader_interface::BUILD_GROUPS as usize;
    assert!(touched > 2 * groups, "{touched} touched bricks: the case needs more than {}", 2 * groups);
}

/// Parallel strands along `direction`: a 6 × 6 bundle, 8 segments each.
fn parallel_strands(direction: Vec3) -> HairStyle {
    let d = direction.normalize();
    let (u, v) = d.any_orthonormal_pair();
    let mut style = segments_style(&[]);
    for i in 0..36 {
        let start = (u * (i % 6) as f32 + v * (i / 6) as f32) * 0.3;
        style.strand_segments.push(8);
        style.points.extend((0..9).map(|k| start + d * (0.5 * k as f32)));
    }
    style.colors = None;
    style
}

#[test]
fn the_tangent_moments_of_parallel_strands_are_their_direction_squared() {
    // Where every strand runs along d, the normalised second moment t tᵀ is d dᵀ in every
    // cell that holds hair (zz included, which the build takes from the trace), and isotropic
    // where a cell holds none.
    for direction in [Vec3::X, Vec3::Z, Vec3::ONE, Vec3::new(1.0, -2.0, 0.5)] {
        let d = direction.normalize();
        let expected = [d.x * d.x, d.y * d.y, d.z * d.z, d.x * d.y, d.x * d.z, d.y * d.z];
        let s = settings(&["renderer=raymarch", "volume_resolution=32"]);
        let f = frames(&parallel_strands(direction), &[s], 64, 64, None, true).pop().unwrap();
        let (lengths, moments) = (f.counts.unwrap(), f.moments.unwrap());
        let dims = [f.grid.dims.x as usize, f.grid.dims.y as usize, f.grid.dims.z as usize];
        let half = [dims[0].div_ceil(2), dims[1].div_ceil(2), dims[2].div_ceil(2).max(2)];
        assert_eq!(moments.len(), half[0] * half[1] * half[2]);
        let mut cell_units = vec![0u64; moments.len()];
        for (i, &l) in lengths.iter().enumerate() {
            let (x, y, z) = (i % dims[0], (i / dims[0]) % dims[1], i / (dims[0] * dims[1]));
            cell_units[((z / 2) * half[1] + y / 2) * half[0] + x / 2] += l as u64;
        }
        let (mut hair, mut worst) = (0, 0.0f32);
        for (m, &units) in moments.iter().zip(&cell_units) {
            if units == 0 {
                let isotropic = [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0, 0.0, 0.0];
                assert!(m.iter().zip(&isotropic).all(|(a, b)| (a - b).abs() < 1e-3), "{d}: an empty cell holds {m:?}");
            } else if units >= LENGTH_FIXED_ONE as u64 / 4 {
                // A quarter voxel of hair or more: rounding is below 1/1000 of it.
                hair += 1;
                worst = m.iter().zip(&expected).map(|(a, b)| (a - b).abs()).fold(worst, f32::max);
            }
        }
        assert!(hair > 20, "{d}: only {hair} cells hold hair");
        assert!(worst < 0.01, "{d}: a cell's moments differ from d dᵀ = {expected:?} by {worst}");
    }
}

#[test]
fn long_segments_leave_no_gaps_with_segments_and_gaps_with_vertices() {
    // Ten long straight strands of two points each: each spans many voxels.
    let lines: Vec<_> = (0..10)
        .map(|i| {
            let a = Vec3::new(0.0, i as f32 * 0.37, (i % 3) as f32);
            let b = a + Vec3::new(8.0, 1.3, 2.0 - (i % 4) as f32);
            (a, b, Vec3::splat(0.5))
        })
        .collect();
    let style = segments_style(&lines);
    let mut empty = Vec::new();
    for mode in ["segments", "vertices"] {
        let s = settings(&["renderer=raymarch", "volume_resolution=32", &format!("voxelization={mode}")]);
        let f = frames(&style, &[s], 64, 48, None, true).pop().unwrap();
        let counts = f.counts.unwrap();
        let g = f.grid;
        let mut gaps = 0;
        for &(a, b, _) in &lines {
            // Points every tenth of a voxel along the strand.
            let n = ((b - a).length() / g.voxel * 10.0) as usize;
            for k in 0..=n {
                let p = a.lerp(b, k as f32 / n as f32);
                // Points within 1/32 voxel of a face may be binned on either side of it (the
                // GPU walks the segment in floating point): only clear-cut samples count.
                let local = (p - g.origin) / g.voxel;
                if (0..3).any(|i| (local[i] - local[i].round()).abs() < 1.0 / 32.0) {
                    continue;
                }
                let v = g.to_fixed(p).map(|c| (c >> 6) as u32);
                let i = ((v[2] * g.dims.y + v[1]) * g.dims.x + v[0]) as usize;
                if counts[i] == 0 {
                    gaps += 1;
                }
            }
        }
        empty.push(gaps);
    }
    assert_eq!(empty[0], 0, "segment voxelization left {} empty samples along strands", empty[0]);
    assert!(empty[1] > 100, "vertex voxelization left only {} gaps", empty[1]);
}

fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

#[test]
fn raymarch_optimizations_stay_within_bounds_of_the_plain_march() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    let base = ["renderer=raymarch", "shadows=volume"];
    let with = |extra: &[&str]| settings(&[&base[..], extra].concat());
    let list = [
        with(&[]),
        with(&["empty_space_skipping=off"]),
        with(&["early_termination=off"]),
        with(&["transmittance_cache=off"]),
        with(&["empty_space_skipping=off", "early_termination=off", "transmittance_cache=off"]),
    ];
    let f = frames(&style, &list, 160, 90, None, false);
    let plain = &f[4];
    // Skipping keeps the samples on the same lattice: the same image.
    assert_eq!(max_diff(&f[1].pixels, &f[0].pixels), 0, "empty-space skipping changed the image");
    // Stopping where less than 1/512 of the light gets through leaves out at most that much.
    assert!(max_diff(&f[2].pixels, &f[0].pixels) <= 1, "early termination changed the image by more than one step");
    // The transmittance volume is a trilinear cache of the per-pixel march at one value per
    // 2³ (or 4³) voxels: it blurs shadow edges over a few voxels (the Beer-Lambert strands'
    // shadows are sharp). Bound (measured 0.48, 16, 70): mean error under 0.6 of an 8-bit step,
    // 99% of the channels within 16 steps, none beyond 80.
    let e = mae(&f[0].pixels, &plain.pixels);
    let m = max_diff(&f[0].pixels, &plain.pixels);
    let mut diffs: Vec<u8> = f[0].pixels.iter().zip(&plain.pixels).map(|(a, b)| a.abs_diff(*b)).collect();
    diffs.sort_unstable();
    let p99 = diffs[diffs.len() * 99 / 100];
    eprintln!("transmittance cache vs per-pixel march: MAE {e:.3}, p99 {p99}, max {m}");
    assert!(e < 0.6 && p99 <= 16 && m <= 80, "optimized vs plain: MAE {e:.3}, p99 {p99}, max {m}");
    // And they do less work: fewer samples per ray than the plain march.
    let fast = f[0].output.volume.unwrap();
    let slow = plain.output.volume.unwrap();
    assert!(fast.samples_per_ray * 2.0 < slow.samples_per_ray, "{fast:?} vs {slow:?}");
}

#[test]
fn far_away_the_raymarched_hair_agrees_with_the_rasterized_hair() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    let common = ["shadows=volume", "ambient_occlusion=off", "hair_color=0.6,0.45,0.3"];
    let raster = settings(&common);
    let march = settings(&[&common[..], &["renderer=raymarch"]].concat());
    let f = frames(&style, &[raster.clone(), march], 320, 180, Some(8.0), false);
    let bg = background_u8(&raster);
    let (mut sum, mut both, mut only_one) = (0.0, 0usize, 0usize);
    for (a, b) in f[0].pixels.chunks_exact(4).zip(f[1].pixels.chunks_exact(4)) {
        let (ha, hb) = (a[..3] != bg, b[..3] != bg);
        if ha && hb {
            both += 1;
            sum += (0..3).map(|c| (a[c] as f64 - b[c] as f64).abs()).sum::<f64>() / 3.0;
        } else if ha != hb {
            only_one += 1;
        }
    }
    assert!(both > 200, "the silhouettes hardly overlap ({both} pixels)");
    let mean = sum / both as f64;
    // Far away a pixel covers many strands: both methods show their average.
    assert!(mean < 20.0, "mean difference inside the silhouette {mean:.2} (8-bit)");
    assert!((only_one as f64) < 0.5 * both as f64, "silhouettes disagree: {only_one} vs {both}");
}

/// A broom: roots packed in a small disc (dense), tips fanned out eight times wider (sparse).
fn broom(strands: usize) -> HairStyle {
    let mut style = segments_style(&[]);
    for i in 0..strands {
        // A sunflower spiral fills the disc evenly and deterministically.
        let r = (i as f32 / strands as f32).sqrt() * 0.5;
        let a = i as f32 * 2.399_963;
        let root = Vec3::new(r * a.cos(), 0.0, r * a.sin());
        let tip = Vec3::new(root.x * 8.0, -6.0, root.z * 8.0);
        style.strand_segments.push(6);
        style.points.extend((0..7).map(|k| root.lerp(tip, k as f32 / 6.0)));
    }
    style.colors = None;
    style
}

#[test]
fn ambient_occlusion_darkens_the_dense_interior_more_than_the_sparse_surface() {
    let style = broom(3000);
    let base = ["shading=ao", "transparency=off", "antialiasing=off", "camera_yaw=0", "camera_pitch=0", "shadows=none"];
    let on = settings(&base);
    let off = settings(&[&base[..], &["ambient_occlusion=off"]].concat());
    let (w, h) = (200, 240);
    let f = frames(&style, &[on.clone(), off], w, h, None, false);
    let prepared = prepare(&style);
    let cam = Camera::framing(prepared.center, prepared.radius, None, &on, w as f32 / h as f32);
    let bg = background_u8(&on);
    // Mean brightness of hair pixels in the rows where the strands are at height y0..y1.
    let band = |pixels: &[u8], y0: f32, y1: f32| {
        let top = cam.project(Vec3::new(0.0, y1, 0.0), w, h).unwrap().y.max(0.0) as u32;
        let bottom = (cam.project(Vec3::new(0.0, y0, 0.0), w, h).unwrap().y as u32).min(h - 1);
        let (mut sum, mut n) = (0.0, 0);
        for y in top..=bottom {
            for x in 0..w {
                let p = &pixels[((y * w + x) * 4) as usize..][..3];
                if p != bg {
                    sum += p[1] as f64;
                    n += 1;
                }
            }
        }
        assert!(n > 20, "band {y0}..{y1} has {n} hair pixels");
        sum / n as f64
    };
    let (dense_on, sparse_on) = (band(&f[0].pixels, -1.0, -0.1), band(&f[0].pixels, -5.9, -5.0));
    let (dense_off, sparse_off) = (band(&f[1].pixels, -1.0, -0.1), band(&f[1].pixels, -5.9, -5.0));
    assert!(dense_on < sparse_on - 20.0, "with AO: dense {dense_on:.1}, sparse {sparse_on:.1}");
    assert!((dense_off - sparse_off).abs() < 2.0, "without AO: dense {dense_off:.1}, sparse {sparse_off:.1}");
}

#[test]
fn animated_frames_differ_in_volume_and_image() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    let animated = settings(&["animate=on", "renderer=raymarch"]);
    let list: Vec<_> = std::iter::repeat_n(animated, 10).collect();
    let f = frames(&style, &list, 160, 90, None, true);
    assert_ne!(f[0].counts, f[9].counts, "the volume did not follow the animation");
    assert!(mae(&f[0].pixels, &f[9].pixels) > 0.05, "the image did not change");
    // Still hair stays still.
    let still = settings(&["renderer=raymarch"]);
    let g = frames(&style, &[still.clone(), still], 160, 90, None, true);
    assert_eq!(g[0].counts, g[1].counts);
    assert!(g[0].pixels == g[1].pixels);
}

/// The volume's box reaches past the camera's far plane (its corners lie outside the hair's
/// bounding sphere, which sets the far plane): no pixel may lose its ray there.
#[test]
fn the_raymarched_box_keeps_its_pixels_past_the_far_plane() {
    // A ball of short strands seen along the box's diagonal: the box's far corner, √3 radii
    // from the centre, projects onto the middle of the ball.
    let mut seed = 12345u32;
    let mut unit = || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    };
    let mut segments = Vec::new();
    while segments.len() < 4000 {
        let a = Vec3::new(unit(), unit(), unit());
        if a.length() > 0.95 {
            continue;
        }
        let b = a + Vec3::new(unit(), unit(), unit()) * 0.05;
        segments.push((a, b, Vec3::new(0.6, 0.45, 0.3)));
    }
    let style = segments_style(&segments);
    // The strands' anti-aliased footprints (`column_lod=off`), which cover the middle.
    let common = ["shadows=none", "ambient_occlusion=off", "camera_yaw=45", "camera_pitch=35.26", "volume_resolution=32", "column_lod=off"];
    let raster = settings(&common);
    let march = settings(&[&common[..], &["renderer=raymarch"]].concat());
    let f = frames(&style, &[raster.clone(), march], 160, 160, Some(3.0), false);
    let bg = background_u8(&raster);
    // The ball spans about 64 pixels of radius; every pixel within 30 of the centre looks
    // through it.
    let middle = |p: &[u8]| {
        let (mut inside, mut empty) = (0, 0);
        for (i, c) in p.chunks_exact(4).enumerate() {
            let (x, y) = ((i % 160) as f32 - 79.5, (i / 160) as f32 - 79.5);
            if x * x + y * y < 30.0 * 30.0 {
                inside += 1;
                empty += (c[..3] == bg) as u32;
            }
        }
        (inside, empty)
    };
    let (inside, raster_empty) = middle(&f[0].pixels);
    let (_, march_empty) = middle(&f[1].pixels);
    eprintln!("{inside} pixels in the middle: empty in raster {raster_empty}, in raymarch {march_empty}");
    assert!(raster_empty * 4 < inside, "the strands hardly cover the middle ({raster_empty} of {inside} empty)");
    // Where the strands cover most pixels the volume covers every one; a back face clipped
    // at the far plane left a hole here.
    assert_eq!(march_empty, 0, "raymarch leaves {march_empty} of {inside} pixels empty in the middle");
}

/// Moving hair is voxelized every frame from the strand level of detail's subset, each kept
/// strand weighted by its inverse kept share: the volume keeps its density. Still hair is
/// built from every strand, once.
#[test]
fn moving_hair_is_voxelized_from_a_weighted_subset_that_keeps_its_density() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    // A coarse grid: a voxel holds hundreds of strands, so a share of them is enough.
    let base = ["animate=on", "renderer=raymarch", "volume_resolution=12"];
    let run = |extra: &str| {
        let s = settings(&[&base[..], &[extra]].concat());
        let ctx = context();
        let prepared = drawn(&style);
        let camera = Camera::framing(prepared.center, prepared.radius, None, &s, 16.0 / 9.0);
        let mut renderer = Renderer::new(Arc::clone(&ctx), &prepared, &style.shading, &s, &camera, 160, 90).unwrap();
        renderer.read_voxel_counts(true).unwrap();
        let output = renderer.render(&s, &camera, Submission::PerPass, false).unwrap();
        let counts = renderer.voxel_counts().unwrap().unwrap();
        drop(renderer);
        assert_no_validation_errors(&ctx.validation);
        (output.volume.unwrap(), counts)
    };
    let (lod, lod_counts) = run("strand_lod=on");
    let (all, all_counts) = run("strand_lod=off");
    let (still, _) = run("animate=off");
    eprintln!("voxelized: LOD {:.3} of the strands, off {:.3}, still {:.3}", lod.strand_ratio, all.strand_ratio, still.strand_ratio);
    assert!(lod.rebuilt && lod.strand_ratio < 0.5, "{lod:?}");
    assert_eq!(all.strand_ratio, 1.0);
    assert_eq!(still.strand_ratio, 1.0);
    let total = |c: &[u32]| c.iter().map(|&v| v as f64).sum::<f64>();
    let (t_lod, t_all) = (total(&lod_counts), total(&all_counts));
    assert!((t_lod / t_all - 1.0).abs() < 0.03, "the subset's length {t_lod} against every strand's {t_all}");
    // Voxel by voxel where the hair is dense (over a quarter of the densest voxel).
    let densest = *all_counts.iter().max().unwrap() as f64;
    let dense: Vec<(f64, f64)> = lod_counts.iter().zip(&all_counts).map(|(&a, &b)| (a as f64, b as f64)).filter(|&(_, b)| b > 0.25 * densest).collect();
    let deviation = dense.iter().map(|(a, b)| (a - b).abs() / b).sum::<f64>() / dense.len() as f64;
    eprintln!("{} dense voxels, mean relative deviation {deviation:.3}, total {:.4}", dense.len(), t_lod / t_all);
    assert!(deviation < 0.15, "the subset's voxels deviate by {deviation} on average");
}

#[test]
fn the_coarse_raymarch_casts_a_ray_per_four_pixels_and_keeps_the_image() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    // 64 voxels over the hair's 2 radii, 1.5 radii away in a view 180 pixels tall: a voxel
    // covers about 4.5 pixels at the centre.
    let base = ["renderer=raymarch", "volume_resolution=64"];
    let with = |value: &str| settings(&[&base[..], &[value]].concat());
    let list = [with("raymarch_resolution=full"), with("raymarch_resolution=coarse"), with("raymarch_resolution=auto")];
    let (w, h) = (320, 180);
    let f = frames(&style, &list, w, h, Some(1.5), false);
    let volume = |i: usize| f[i].output.volume.unwrap();
    let (full, coarse, auto) = (volume(0), volume(1), volume(2));
    assert_eq!((full.raymarch_scale, coarse.raymarch_scale, auto.raymarch_scale), (1, 2, 2), "{full:?} {coarse:?} {auto:?}");
    assert!(auto.voxel_pixels > 3.0 && auto.voxel_pixels < 6.0, "{auto:?}");
    // One ray per 2x2 pixels (the box's edges round a little either way).
    let ratio = full.rays as f64 / coarse.rays as f64;
    assert!((3.8..4.2).contains(&ratio), "{} rays at full resolution against {} coarse", full.rays, coarse.rays);
    // Auto and coarse are the same frame.
    assert_eq!(max_diff(&f[1].pixels, &f[2].pixels), 0);
    // The upsampled image keeps the silhouette and the look: the same hair pixels within 2%,
    // FLIP against one ray per pixel low inside the hair, the mean colour within an 8-bit step.
    let bg = background_u8(&list[0]);
    let hair = |p: &[u8]| p.chunks_exact(4).filter(|q| q[..3] != bg).count() as f64;
    let (hair_full, hair_coarse) = (hair(&f[0].pixels), hair(&f[1].pixels));
    assert!((hair_coarse / hair_full - 1.0).abs() < 0.02, "{hair_coarse} hair pixels coarse against {hair_full}");
    let mask: Vec<bool> = f[0].pixels.chunks_exact(4).zip(f[1].pixels.chunks_exact(4)).map(|(a, b)| a[..3] != bg || b[..3] != bg).collect();
    let flip = vkhr::metrics::mean_flip_masked(&f[0].pixels, &f[1].pixels, w, h, &mask);
    let mean = |p: &[u8]| p.iter().map(|&c| c as f64).sum::<f64>() / p.len() as f64;
    let shift = (mean(&f[1].pixels) - mean(&f[0].pixels)).abs();
    eprintln!("coarse against full: FLIP {flip:.4} inside the hair, mean shift {shift:.3}, hair pixels {hair_coarse} / {hair_full}");
    // Measured 0.0052; upsampling half a coarse texel off (a pixel) gave 0.0125.
    assert!(flip < 0.008 && shift < 1.0, "coarse against full: FLIP {flip:.4} inside the hair, mean shift {shift:.3}");
    // Far away a voxel is under two pixels: auto casts a ray per pixel.
    let far = frames(&style, &[settings(&["renderer=raymarch"])], w, h, Some(8.0), false);
    let far = far[0].output.volume.unwrap();
    assert!(far.raymarch_scale == 1 && far.voxel_pixels < 2.0, "{far:?}");
}

#[test]
fn copies_marched_coarse_into_the_linked_list_keep_the_image_with_a_quarter_of_the_rays() {
    // Into the linked list (several raymarched copies, or strands cross-fading into one) a
    // copy marched coarse is upsampled on its own and linked at each of its pixels: against
    // one ray per pixel it must keep the silhouette, the look and the sort with the strands.
    let (style, _) = hair::load("builtin:straight").unwrap();
    let (w, h) = (320, 180);
    // (name, settings, distance, copies marched coarse, FLIP bound: 1.3x what was measured,
    // 0.0133 and 0.0103; the link's upsampling half a coarse texel off gave 0.0245 and 0.0161).
    let cases: [(&str, &[&str], f32, u32, f32); 2] = [
        ("two raymarched copies", &["renderer=raymarch", "instances=2"], 4.0, 2, 0.0175),
        ("strands cross-fading into the volume", &["renderer=hybrid", "lod_near=1", "lod_far=3", "lod_dither=off"], 2.0, 1, 0.0135),
    ];
    for (name, base, distance, copies, bound) in cases {
        let base = [base, &["volume_resolution=64"][..]].concat();
        let with = |value: &str| settings(&[&base[..], &[value]].concat());
        let list = [with("raymarch_resolution=full"), with("raymarch_resolution=coarse")];
        let f = frames(&style, &list, w, h, Some(distance), false);
        let (full, coarse) = (f[0].output.volume.unwrap(), f[1].output.volume.unwrap());
        assert_eq!((full.coarse_copies, coarse.coarse_copies), (0, copies), "{name}: {full:?} {coarse:?}");
        assert!(f[1].output.ppll.is_some(), "{name}: the frame must sort its fragments");
        let ratio = full.rays as f64 / coarse.rays as f64;
        assert!((3.7..4.3).contains(&ratio), "{name}: {} rays per pixel against {} coarse", full.rays, coarse.rays);
        let bg = background_u8(&list[0]);
        let hair = |p: &[u8]| p.chunks_exact(4).filter(|q| q[..3] != bg).count() as f64;
        let (hair_full, hair_coarse) = (hair(&f[0].pixels), hair(&f[1].pixels));
        assert!(hair_full > 2000.0, "{name}: {hair_full} hair pixels");
        // The bilinear upsampling spreads a faint edge up to a pixel out, as the direct path's
        // does (a single copy here: 6,200 hair pixels coarse against 5,878).
        assert!((hair_coarse / hair_full - 1.0).abs() < 0.08, "{name}: {hair_coarse} hair pixels coarse against {hair_full}");
        let mask: Vec<bool> = f[0].pixels.chunks_exact(4).zip(f[1].pixels.chunks_exact(4)).map(|(a, b)| a[..3] != bg || b[..3] != bg).collect();
        let flip = vkhr::metrics::mean_flip_masked(&f[0].pixels, &f[1].pixels, w, h, &mask);
        let mean = |p: &[u8]| p.iter().map(|&c| c as f64).sum::<f64>() / p.len() as f64;
        let shift = (mean(&f[1].pixels) - mean(&f[0].pixels)).abs();
        eprintln!("{name}: coarse against full: FLIP {flip:.4} inside the hair, mean shift {shift:.3}, hair pixels {hair_coarse} / {hair_full}");
        assert!(flip < bound && shift < 1.0, "{name}: coarse against full: FLIP {flip:.4} inside the hair, mean shift {shift:.3}");
    }
}

#[test]
fn a_coarse_copy_in_a_tiled_linked_list_matches_one_pass() {
    // With the list in bands of rows (a pool smaller than the view needs), each band marches
    // the coarse texels its own pixels read and links only those: the frame is the same.
    // Every strand of the curls, cross-fading into the volume: enough fragments to outgrow a
    // third of the smallest pool.
    let (style, _) = hair::load("builtin:curly").unwrap();
    let prepared = prepare(&style);
    let s = settings(&["renderer=hybrid", "lod_near=1", "lod_far=3", "strand_lod=off", "volume_resolution=64", "raymarch_resolution=coarse"]);
    let (w, h) = (160, 120);
    let camera = Camera::framing(prepared.center, prepared.radius, Some(2.0), &s, w as f32 / h as f32);
    let frame = |cap: Option<u64>| {
        let ctx = context();
        ctx.shared.cap_pool_bytes(cap);
        let mut renderer = Renderer::new(Arc::clone(&ctx), &prepared, &style.shading, &s, &camera, w, h).unwrap();
        let out = renderer.render(&s, &camera, Submission::PerPass, true).unwrap();
        drop(renderer);
        assert_no_validation_errors(&ctx.validation);
        out
    };
    let whole = frame(None);
    let one = whole.ppll.unwrap();
    assert_eq!((one.tiles, whole.volume.unwrap().coarse_copies), (1, 1), "{whole:?}");
    let cap_nodes = (one.fragments / 3).max(1 << 16);
    assert!(cap_nodes * 2 < one.fragments, "the view is too small to need tiles: {one:?}");
    let tiled = frame(Some(cap_nodes * vkhr::render::ppll::NODE_BYTES));
    let t = tiled.ppll.unwrap();
    assert!(t.tiles >= 3 && t.dropped == 0, "{t:?}");
    assert!(tiled.pixels == whole.pixels, "the tiled frame differs from the one-pass frame");
}

#[test]
fn the_ambient_occlusion_from_the_directions_at_its_point_meets_the_march_that_reads_each_samples() {
    // Up to AO_FIXED_MOMENTS_REACH voxels the AO reads the strands' directions once, at the
    // shaded point; beyond it, at each sample. Either side of the switch the two must agree,
    // closely next to what AO does at all: with parallel strands (how much a ray's path meets
    // depends on its angle to them) and with curls (the directions change along the rays).
    let (curly, _) = hair::load("builtin:curly").unwrap();
    for (name, style) in [("parallel", broom(3000)), ("curly", curly)] {
        let prepared = prepare(&style);
        let base = ["shading=ao", "transparency=off", "antialiasing=off", "shadows=none", "volume_resolution=64"];
        let (w, h) = (200, 200);
        let grid = frames(&style, &[settings(&base)], w, h, None, false).pop().unwrap().grid;
        let switch = AO_FIXED_MOMENTS_REACH as f32;
        let radius = |voxels: f32| format!("ao_radius={}", voxels * grid.voxel / prepared.radius);
        let list: Vec<_> = [radius(switch * 0.995), radius(switch * 1.005), "ambient_occlusion=off".to_string()]
            .iter()
            .map(|a| settings(&[&base[..], &[a.as_str()]].concat()))
            .collect();
        let f = frames(&style, &list, w, h, None, false);
        assert_eq!(f[0].grid, grid);
        let bg = background_u8(&list[0]);
        let hair: Vec<usize> = (0..(w * h) as usize).filter(|&i| f[2].pixels[i * 4..][..3] != bg).collect();
        assert!(hair.len() > 2000, "{name}: {} hair pixels", hair.len());
        let mean_difference = |a: &[u8], b: &[u8]| {
            let channels = |i: usize| (0..3).map(|c| (a[i * 4 + c] as f64 - b[i * 4 + c] as f64).abs()).sum::<f64>() / 3.0;
            hair.iter().map(|&i| channels(i)).sum::<f64>() / hair.len() as f64
        };
        let effect = mean_difference(&f[0].pixels, &f[2].pixels);
        let switch_step = mean_difference(&f[0].pixels, &f[1].pixels);
        assert!(effect > 20.0, "{name}: AO changes the hair by {effect:.2} steps only");
        assert!(switch_step < 1.0, "{name}: across the switch the AO changes by {switch_step:.2} steps (AO itself: {effect:.2})");
    }
}
