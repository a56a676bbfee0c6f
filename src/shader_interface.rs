//! Every number Rust and GLSL share, in one place: descriptor bindings, the frame block's
//! layout, fixed-point scales, enum values and limits. `build.rs` includes this file and
//! writes `glsl_header()` as the virtual include `"interface.glsl"` that every shader
//! includes (hot reload serves the same text), so the two sides cannot drift. Workgroup
//! sizes are not here: they are read back from each compute shader's SPIR-V.
//!
//! Depends on nothing but core, so that build.rs can compile it too.

/// Descriptor bindings. Every pass has one set of its own, and each resource has one number
/// wherever it is bound, so a shader include serves every pass that reads that resource.
pub mod binding {
    pub const FRAME: u32 = 0;
    pub const HAIR_POSITIONS: u32 = 1;
    pub const HAIR_TANGENTS: u32 = 2;
    pub const HAIR_COLORS: u32 = 3;
    pub const SHADOW_MAP: u32 = 4;
    pub const PPLL_HEADS: u32 = 5;
    pub const PPLL_COUNTER: u32 = 6;
    /// The node pool: an rgba32ui storage image, `PPLL_NODES_ROW_NODES` nodes per row.
    pub const PPLL_NODES: u32 = 7;
    pub const HAIR_INDICES: u32 = 15;
    pub const DENSITY: u32 = 16;
    /// Tangent second moments xx, yy, zz, xy (`MOMENTS_B`: xz, yz), at half resolution.
    pub const MOMENTS_A: u32 = 17;
    pub const TRANSMITTANCE: u32 = 18;
    pub const OCCUPANCY: u32 = 19;
    pub const SCENE_DEPTH: u32 = 20;
    pub const INSTANCES: u32 = 21;
    pub const VOXEL_LENGTH: u32 = 22;
    pub const VOXEL_MOMENTS: u32 = 23;
    pub const VOLUME_INFO: u32 = 24;
    pub const DENSITY_OUT: u32 = 25;
    pub const MOMENTS_A_OUT: u32 = 26;
    pub const OCCUPANCY_OUT: u32 = 27;
    pub const TRANSMITTANCE_OUT: u32 = 28;
    pub const REST_POSITIONS: u32 = 29;
    pub const STRAND_TABLE: u32 = 30;
    pub const HAIR_COLOR_TARGET: u32 = 31;
    pub const OUTPUT_IMAGE: u32 = 32;
    pub const COUNTERS: u32 = 33;
    pub const MESH_COLOR: u32 = 34;
    pub const MESH_POSITIONS: u32 = 35;
    pub const MESH_NORMALS: u32 = 36;
    pub const MESH_ALBEDO: u32 = 37;
    pub const MOMENTS_B: u32 = 38;
    pub const MOMENTS_B_OUT: u32 = 39;
    pub const AO_VOLUME: u32 = 40;
    pub const AO_OUT: u32 = 41;
    /// Per strand of the level of detail's order: the end of its segments in the index buffer
    /// (in segments), and the strand that invocation slot walks (render/strand_walk.rs).
    pub const STRAND_WALK: u32 = 42;
    /// The bricks (occupancy cells) the scatter touched: flags and a list (voxelize).
    pub const VOLUME_BRICKS: u32 = 43;
    /// The coarse raymarch's colour (one ray per `COARSE_SCALE`² pixels), for the composite.
    pub const COARSE_RAYMARCH: u32 = 44;
    /// Occlusion culling (render/occlusion.rs): the depth behind which the hair hides
    /// everything, one texel per `OCCLUSION_TILE`² pixels, as marched (`RAW`) and as the
    /// compute rasterizer reads it, the farthest of the four rays around each pixel (`DEPTH`).
    pub const OCCLUSION_RAW: u32 = 45;
    pub const OCCLUSION_DEPTH: u32 = 46;
    /// The coarse raymarch's depth (where half its light is stopped), beside its colour, for
    /// a copy marched coarse into the linked list (shaders/raymarch/coarse_link.comp).
    pub const COARSE_RAYMARCH_DEPTH: u32 = 47;
    /// Each strand point's shadow and AO for the first rasterized copy, one word per point
    /// (render/vertex_light.rs).
    pub const VERTEX_LIGHT: u32 = 48;

    /// (GLSL name, value) of every binding, for the header.
    pub const ALL: &[(&str, u32)] = &[
        ("FRAME", FRAME),
        ("HAIR_POSITIONS", HAIR_POSITIONS),
        ("HAIR_TANGENTS", HAIR_TANGENTS),
        ("HAIR_COLORS", HAIR_COLORS),
        ("SHADOW_MAP", SHADOW_MAP),
        ("PPLL_HEADS", PPLL_HEADS),
        ("PPLL_COUNTER", PPLL_COUNTER),
        ("PPLL_NODES", PPLL_NODES),
        ("HAIR_INDICES", HAIR_INDICES),
        ("DENSITY", DENSITY),
        ("MOMENTS_A", MOMENTS_A),
        ("TRANSMITTANCE", TRANSMITTANCE),
        ("OCCUPANCY", OCCUPANCY),
        ("SCENE_DEPTH", SCENE_DEPTH),
        ("INSTANCES", INSTANCES),
        ("VOXEL_LENGTH", VOXEL_LENGTH),
        ("VOXEL_MOMENTS", VOXEL_MOMENTS),
        ("VOLUME_INFO", VOLUME_INFO),
        ("DENSITY_OUT", DENSITY_OUT),
        ("MOMENTS_A_OUT", MOMENTS_A_OUT),
        ("OCCUPANCY_OUT", OCCUPANCY_OUT),
        ("TRANSMITTANCE_OUT", TRANSMITTANCE_OUT),
        ("REST_POSITIONS", REST_POSITIONS),
        ("STRAND_TABLE", STRAND_TABLE),
        ("HAIR_COLOR_TARGET", HAIR_COLOR_TARGET),
        ("OUTPUT_IMAGE", OUTPUT_IMAGE),
        ("COUNTERS", COUNTERS),
        ("MESH_COLOR", MESH_COLOR),
        ("MESH_POSITIONS", MESH_POSITIONS),
        ("MESH_NORMALS", MESH_NORMALS),
        ("MESH_ALBEDO", MESH_ALBEDO),
        ("MOMENTS_B", MOMENTS_B),
        ("MOMENTS_B_OUT", MOMENTS_B_OUT),
        ("AO_VOLUME", AO_VOLUME),
        ("AO_OUT", AO_OUT),
        ("STRAND_WALK", STRAND_WALK),
        ("VOLUME_BRICKS", VOLUME_BRICKS),
        ("COARSE_RAYMARCH", COARSE_RAYMARCH),
        ("OCCLUSION_RAW", OCCLUSION_RAW),
        ("OCCLUSION_DEPTH", OCCLUSION_DEPTH),
        ("COARSE_RAYMARCH_DEPTH", COARSE_RAYMARCH_DEPTH),
        ("VERTEX_LIGHT", VERTEX_LIGHT),
    ];
}

/// Words per linked-list node: next index, depth, packed colour and one unused, so that a
/// node is one rgba32ui texel of the pool image. On lavapipe an image load or store is one
/// gather or scatter for all lanes, where a storage buffer's is a loop over the lanes, each
/// with its own bounds check: the resolve took 1.9x and the compute rasterizer 1.25x as long
/// with 12-byte nodes in storage buffers (the default view).
pub const PPLL_NODE_WORDS: u32 = 4;
/// Node n lies at texel (n mod 2^shift, n / 2^shift) of the pool image. 4096 is the width
/// every Vulkan device supports; the rows are limited by `maxImageDimension2D`.
pub const PPLL_NODES_ROW_SHIFT: u32 = 12;
pub const PPLL_NODES_ROW_NODES: u32 = 1 << PPLL_NODES_ROW_SHIFT;
/// Largest k-buffer the resolve keeps (the `k_buffer` setting's upper bound; the resolve's
/// pipeline is specialized for the setting, so the shaders need no bound of their own).
pub const MAX_K_BUFFER: u32 = 64;
/// Specialization constant ids.
pub mod spec_constant {
    /// The resolve's k-buffer size (ppll/resolve.comp; one pipeline per `k_buffer`).
    pub const K_BUFFER: u32 = 0;
}
/// Voxel coordinates in fixed point: this many steps per voxel.
pub const VOXEL_FIXED_ONE: u32 = 64;
/// Strand length accumulated per voxel in fixed point: this many units per voxel of length
/// (times the segment's opacity weight in [0, 1]).
pub const LENGTH_FIXED_ONE: u32 = 4096;
/// Tangent second moments accumulated in fixed point: units per voxel of weighted length.
pub const MOMENT_FIXED_ONE: u32 = 4096;
/// Moment sums the scatter keeps per half-resolution cell: xx, yy, xy, xz, yz. The build
/// takes zz from the trace, the cell's length (the lengths image holds it already).
pub const MOMENT_SUMS: u32 = 5;
/// Consecutive segments each voxelize invocation walks. Its additions to the voxel (and the
/// half-resolution cell) it is in wait until its walk leaves it, so a strand's segments that
/// share a voxel cost one atomic add (and one set of moment adds), not one per segment. On
/// lavapipe (moving bear, 8 radii, clear + scatter) 1, 4, 8 and 32 took 82, 63, 48 and 46 ms;
/// on a GPU it leaves an eighth of the segments' threads (not measured there).
pub const SCATTER_SEGMENTS: u32 = 8;
/// Ambient-occlusion directions (and steps along each) per volume cell.
pub const AO_DIRECTIONS: u32 = 14;
pub const AO_STEPS: u32 = 4;
/// The AO radius (voxels) up to which the AO takes the strands' directions from the moments
/// at the shaded point (shaders/volume/sample_volume.glsl); beyond it, from each sample's.
pub const AO_FIXED_MOMENTS_REACH: u32 = 16;
/// Voxels per side of an occupancy cell (empty-space skipping), which is also the brick the
/// volume is built by: only bricks a strand touched are built.
pub const OCCUPANCY_CELL: u32 = 8;
// The build's workgroup is a brick of half-resolution cells.
const _: () = assert!(OCCUPANCY_CELL.is_multiple_of(2));
/// Most workgroups (one brick at a time each) the volume build dispatches.
pub const BUILD_GROUPS: u32 = 1024;

/// The strand level of detail never keeps fewer than 1 / this of a style's strands (a subset
/// that sparse is already opaque): `STRAND_LOD_MIN_RATIO`.
pub const STRAND_LOD_MIN_DIVISOR: u32 = 64;
pub const STRAND_LOD_MIN_RATIO: f32 = 1.0 / STRAND_LOD_MIN_DIVISOR as f32;

/// Most nodes the compute rasterizer reserves at a time per invocation (no more than the
/// segment's pixels left to walk; the lanes of a subgroup that need nodes reserve with one
/// atomic): one reservation per this many fragments, each invocation's
/// fragments contiguous in the pool (the resolve walks a pixel's neighbours' lists through the
/// same cache lines), and at most the last segment's culled pixels left unused when it ends.
pub const PPLL_CHUNK_NODES: u32 = 16;

/// The compute rasterizer's workgroup: the block of strands (in the level of detail's order)
/// within which its lanes take the strands shortest first (render/strand_walk.rs).
pub const STRAND_WALK_BLOCK: u32 = 64;

/// Pixels per side of an occlusion-culling texel: one view ray through the hair volume per
/// this many² pixels (render/occlusion.rs).
pub const OCCLUSION_TILE: u32 = 4;

/// Slots of the linked list's counter buffer.
pub mod ppll_counter {
    /// Nodes reserved (the pool must hold them all).
    pub const FRAGMENTS: u32 = 0;
    pub const RAYMARCH_RAYS: u32 = 1;
    pub const RAYMARCH_SAMPLES: u32 = 2;
    /// Reserved nodes the compute rasterizer left unused (the ends of its last chunks).
    pub const UNUSED: u32 = 3;
    pub const SLOTS: u32 = 4;
}

/// Slots of the host-visible frame counters: hair pixels (the composite), and the linked
/// list's counters copied there by the resolve.
pub mod frame_counter {
    pub const HAIR_PIXELS: u32 = 0;
    /// The nodes the largest tile reserved: what the pool must hold.
    pub const NODES: u32 = 1;
    pub const RAYMARCH_RAYS: u32 = 2;
    pub const RAYMARCH_SAMPLES: u32 = 3;
    /// The fragments written, over all tiles.
    pub const FRAGMENTS: u32 = 4;
    pub const SLOTS: u32 = 5;
}

/// `shadows` as the shaders see it.
pub mod shadow_mode {
    pub const NONE: u32 = 0;
    pub const ADSM: u32 = 1;
    pub const VOLUME: u32 = 2;
}

/// What one of the compute rasterizer's copies does with its slot of the vertex light cache
/// (render/vertex_light.rs): light its vertices as it draws them, light and store them, or
/// read them.
pub mod light_cache {
    pub const OFF: u32 = 0;
    pub const STORE: u32 = 1;
    pub const READ: u32 = 2;
}

/// `shading` as the shaders see it (the reference's "Reflection Model").
pub mod shading_mode {
    pub const KAJIYA_KAY: u32 = 0;
    /// White × shadow × AO.
    pub const OCCLUSION: u32 = 1;
    /// White × shadow.
    pub const SHADOWS: u32 = 2;
    /// White × AO.
    pub const AO: u32 = 3;
}

/// Declares the frame block once: the Rust struct (`FrameBlock`, std430 = repr(C) here since
/// every member is 16-byte aligned) and the GLSL block the header carries.
macro_rules! frame_block {
    ($( $(#[doc = $doc:literal])* $name:ident : $glsl:ident ),* $(,)?) => {
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct FrameBlock {
            $( $(#[doc = $doc])* pub $name: frame_block!(@rust $glsl), )*
        }

        /// (GLSL type, member name) of the frame block, in order.
        pub const FRAME_MEMBERS: &[(&str, &str)] = &[ $( (stringify!($glsl), stringify!($name)), )* ];
    };
    (@rust mat4) => { [f32; 16] };
    (@rust vec4) => { [f32; 4] };
    (@rust uvec4) => { [u32; 4] };
}

frame_block! {
    view_proj: mat4,
    /// World → light clip space (orthographic), depth 0..1.
    light_view_proj: mat4,
    /// xyz camera position.
    eye: vec4,
    /// xyz unit vector towards the light.
    light_direction: vec4,
    /// rgb specular intensity.
    light_intensity: vec4,
    /// rgb override colour (sRGB); w = 1 to use it instead of the file's.
    hair_tint: vec4,
    /// x specular exponent, y strand width (px), z hair alpha, w 1 / base thickness.
    shading: vec4,
    /// width, height, 1 / width, 1 / height.
    viewport: vec4,
    /// x map size, y occluders per unit of light depth, z kernel taps, w tap stride (texels).
    shadow: vec4,
    /// x antialiasing, y shadow mode, z unused (the k-buffer's size is the resolve's
    /// specialization constant, render/resolve.rs), w pool capacity.
    flags: uvec4,
    /// x unused, y hybrid switches by dither (1) or cross-fades (0).
    pool: uvec4,
    /// xyz min corner of the volume (world), w voxel size (world).
    volume_origin: vec4,
    /// xyz voxels, w occupancy cell size (voxels).
    volume_size: uvec4,
    /// x step (voxels), y max steps, z volume shading (0 mean axis, 1 tangent lobes), w the
    /// raymarched copies' shadow mode (render/plan.rs `raymarch_shadows`).
    raymarch: vec4,
    /// x radius (world), y enabled (1), zw unused.
    ao: vec4,
    /// x width mode (0 pixels, 1 world), y world width per pixel per unit of view depth
    /// (2 tan(fov / 2) / height), z world width of the style's thickest strand (world mode:
    /// its thickness × thickness_scale), w strand width in pixels.
    widths: vec4,
    /// xyz the camera's forward axis (view depth = dot(p - eye, forward)).
    view_forward: vec4,
    /// x skip empty space, y transmittance cache, z stop at the surface, w voxelize vertices (1) or segments (0).
    volume_flags: uvec4,
    /// rgb linear colour of the volume's surface.
    volume_color: vec4,
    /// x time (s), y sway amplitude (world), z enabled, w shading mode.
    animation: vec4,
    /// xyz VOXEL_FIXED_ONE / voxel size: world offset → fixed-point voxel units; w the strand
    /// level of detail's target ratio the volume is voxelized at (1e30: every strand; moving
    /// hair voxelizes the nearest copy's subset, render/strand_lod.rs: choose_for_volume).
    voxel_scale: vec4,
    /// Strand level of detail (render/strand_lod.rs) for the line pipeline's one draw: x the
    /// hair alpha, y the target ratio (kept layers over the mean layers; 1e30 when every
    /// strand is drawn), from which common/strand_lod.glsl raises each drawn strand's
    /// opacity by its density factor; z how much deeper (light depth) the shadow map's first
    /// strand lies than the whole set's would (ADSM counts from that much nearer); w the
    /// shadow map's line width in texels (render/shadow_map.rs: an occluder less than half of
    /// it in front of a point is counted only in part, as the point's own layer).
    lod: vec4,
}

/// The GLSL text of `interface.glsl`: every constant above as a `#define`, and the frame
/// block (a read-only storage buffer: see the comment in the text).
pub fn glsl_header() -> String {
    let mut out = String::from("// Generated from src/shader_interface.rs: do not edit.\n");
    out.push_str("#ifndef VKHR_INTERFACE_GLSL\n#define VKHR_INTERFACE_GLSL\n");
    for (name, value) in binding::ALL {
        out.push_str(&format!("#define BINDING_{name} {value}\n"));
    }
    let defines: &[(&str, u32)] = &[
        ("PPLL_NODE_WORDS", PPLL_NODE_WORDS),
        ("PPLL_NODES_ROW_SHIFT", PPLL_NODES_ROW_SHIFT),
        ("SPEC_K_BUFFER", spec_constant::K_BUFFER),
        ("VOXEL_FIXED_ONE", VOXEL_FIXED_ONE),
        ("OCCUPANCY_CELL", OCCUPANCY_CELL),
        ("LENGTH_FIXED_ONE", LENGTH_FIXED_ONE),
        ("MOMENT_FIXED_ONE", MOMENT_FIXED_ONE),
        ("MOMENT_SUMS", MOMENT_SUMS),
        ("SCATTER_SEGMENTS", SCATTER_SEGMENTS),
        ("AO_DIRECTIONS", AO_DIRECTIONS),
        ("AO_STEPS", AO_STEPS),
        ("AO_FIXED_MOMENTS_REACH", AO_FIXED_MOMENTS_REACH),
        ("STRAND_LOD_MIN_DIVISOR", STRAND_LOD_MIN_DIVISOR),
        ("PPLL_COUNTER_FRAGMENTS", ppll_counter::FRAGMENTS),
        ("PPLL_COUNTER_RAYMARCH_RAYS", ppll_counter::RAYMARCH_RAYS),
        ("PPLL_COUNTER_RAYMARCH_SAMPLES", ppll_counter::RAYMARCH_SAMPLES),
        ("PPLL_COUNTER_UNUSED", ppll_counter::UNUSED),
        ("PPLL_COUNTER_SLOTS", ppll_counter::SLOTS),
        ("PPLL_CHUNK_NODES", PPLL_CHUNK_NODES),
        ("OCCLUSION_TILE", OCCLUSION_TILE),
        ("STRAND_WALK_BLOCK", STRAND_WALK_BLOCK),
        ("FRAME_COUNTER_HAIR_PIXELS", frame_counter::HAIR_PIXELS),
        ("FRAME_COUNTER_NODES", frame_counter::NODES),
        ("FRAME_COUNTER_FRAGMENTS", frame_counter::FRAGMENTS),
        ("FRAME_COUNTER_RAYMARCH_RAYS", frame_counter::RAYMARCH_RAYS),
        ("FRAME_COUNTER_RAYMARCH_SAMPLES", frame_counter::RAYMARCH_SAMPLES),
        ("FRAME_COUNTER_SLOTS", frame_counter::SLOTS),
        ("SHADOWS_NONE", shadow_mode::NONE),
        ("SHADOWS_ADSM", shadow_mode::ADSM),
        ("SHADOWS_VOLUME", shadow_mode::VOLUME),
        ("LIGHT_CACHE_OFF", light_cache::OFF),
        ("LIGHT_CACHE_STORE", light_cache::STORE),
        ("LIGHT_CACHE_READ", light_cache::READ),
        ("SHADE_KAJIYA_KAY", shading_mode::KAJIYA_KAY),
        ("SHADE_OCCLUSION", shading_mode::OCCLUSION),
        ("SHADE_SHADOWS", shading_mode::SHADOWS),
        ("SHADE_AO", shading_mode::AO),
    ];
    for (name, value) in defines {
        out.push_str(&format!("#define {name} {value}\n"));
    }
    out.push_str("struct FrameData {\n");
    for (ty, name) in FRAME_MEMBERS {
        out.push_str(&format!("    {ty} {name};\n"));
    }
    out.push_str("};\n");
    out.push_str(
        "// A read-only storage buffer, not a uniform block: Mesa 22's lavapipe recompiles every\n\
         // shader whose control flow reads a uniform block each time its set is bound (\"uniform\n\
         // inlining\") and never frees the variants, which leaked about 1.4 MiB per frame.\n",
    );
    out.push_str("layout(set = 0, binding = BINDING_FRAME, std430) readonly buffer FrameBlock { FrameData frame_block; };\n");
    out.push_str(
        "// A shader that measured faster with it (the compute passes and the raymarcher, whose\n\
         // loops read the frame) defines FRAME_IN_PRIVATE_MEMORY and starts main() with\n\
         // LOAD_FRAME: the constants it reads are copied into private memory once per\n\
         // invocation. A compiler reloads a storage buffer inside loops that store to other\n\
         // buffers, and lavapipe loads each lane's value on its own: reading the block there took\n\
         // up to half of a loop's time. Other shaders read the block in place: the copy loads\n\
         // up front what a branch might read (the line pipeline's strands pass took 1.36x as long).\n\
         #ifdef FRAME_IN_PRIVATE_MEMORY\n\
         FrameData frame;\n\
         #define LOAD_FRAME frame = frame_block;\n\
         #else\n\
         #define frame frame_block\n\
         #endif\n",
    );
    out.push_str("#endif\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_block_is_as_large_as_its_glsl() {
        let glsl: usize = FRAME_MEMBERS.iter().map(|(ty, _)| if *ty == "mat4" { 64 } else { 16 }).sum();
        assert_eq!(std::mem::size_of::<FrameBlock>(), glsl);
    }

    #[test]
    fn bindings_are_unique() {
        let mut values: Vec<u32> = binding::ALL.iter().map(|(_, v)| *v).collect();
        values.sort();
        let n = values.len();
        values.dedup();
        assert_eq!(values.len(), n, "two resources share a binding number");
        assert!(values.iter().all(|v| *v < 64), "bindings past the 64 the descriptor sets track");
    }

    #[test]
    fn the_header_defines_every_number() {
        let header = glsl_header();
        for (name, value) in binding::ALL {
            assert!(header.contains(&format!("#define BINDING_{name} {value}\n")), "{name}");
        }
        assert!(header.contains(&format!("#define VOXEL_FIXED_ONE {VOXEL_FIXED_ONE}\n")));
        assert!(header.contains(&format!("#define SPEC_K_BUFFER {}\n", spec_constant::K_BUFFER)));
        for (ty, name) in FRAME_MEMBERS {
            assert!(header.contains(&format!("    {ty} {name};\n")), "{name}");
        }
        assert!(header.contains("#define LOAD_FRAME frame = frame_block;\n"));
        assert!(header.contains("#define frame frame_block\n"));
    }
}
