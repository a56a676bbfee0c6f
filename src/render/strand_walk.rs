//! Which strand each invocation of the compute rasterizer walks (shaders/strands/rasterize.comp).
//! The lanes of a SIMD group walk their strands' pixels in lockstep, so a group runs as long as
//! its longest strand: with the strands in the level of detail's order (shuffled, so neighbours
//! are unrelated) half the lanes' steps were idle far away (1,280x720: the ponytail at 8 radii
//! 0.53 of the lanes busy, the bear 0.62, the ponytail at 2 radii 0.57). Within each block of
//! `STRAND_WALK_BLOCK` strands of that order (one workgroup's) the lanes take them shortest
//! first, so each SIMD group holds strands of about one length: 0.74, 0.71 and 0.74. The drawn
//! strands stay the same prefix of the order; only which lane walks which changes, and the
//! resolve's result does not depend on the order fragments arrive in.

use crate::hair::PreparedHair;
use crate::shader_interface::STRAND_WALK_BLOCK;
use glam::Vec3;

/// Per strand `i` of the order: where its segments end in the index list (in segments), and
/// the strand that invocation slot `i` walks (a strand of the same block).
pub fn walk_table(hair: &PreparedHair) -> Vec<[u32; 2]> {
    let mut first_point = 0usize;
    let lengths: Vec<f32> = hair
        .strand_ends
        .iter()
        .map(|end| {
            let points = &hair.positions[first_point..end[0] as usize];
            first_point = end[0] as usize;
            let at = |p: &[f32; 4]| Vec3::new(p[0], p[1], p[2]);
            points.windows(2).map(|w| (at(&w[1]) - at(&w[0])).length()).sum()
        })
        .collect();
    let mut lanes: Vec<u32> = (0..hair.strand_ends.len() as u32).collect();
    for block in lanes.chunks_mut(STRAND_WALK_BLOCK as usize) {
        // Stable: strands of equal length keep their order.
        block.sort_by(|&a, &b| lengths[a as usize].total_cmp(&lengths[b as usize]));
    }
    hair.strand_ends.iter().zip(&lanes).map(|(end, &lane)| [end[1] / 2, lane]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hair::HairStyle;

    /// Strand `i` of `n` straight along x, `1 + (i * 37) % 11` units long in 2 segments.
    fn strands(n: usize) -> PreparedHair {
        let mut style = HairStyle::plain("lengths", Vec::new(), Vec::new());
        for i in 0..n {
            let length = 1.0 + ((i * 37) % 11) as f32;
            let y = i as f32;
            style.points.extend([Vec3::new(0.0, y, 0.0), Vec3::new(0.5 * length, y, 0.0), Vec3::new(length, y, 0.0)]);
            style.strand_segments.push(2);
        }
        crate::hair::prepare::prepare(&style)
    }

    #[test]
    fn each_block_walks_its_own_strands_shortest_first() {
        let block = STRAND_WALK_BLOCK as usize;
        // Two whole blocks and a part one.
        let n = 2 * block + 5;
        let hair = strands(n);
        let table = walk_table(&hair);
        assert_eq!(table.len(), n);
        // The segment ends stay per strand of the order (2 segments each).
        for (i, entry) in table.iter().enumerate() {
            assert_eq!(entry[0], 2 * (i as u32 + 1));
        }
        let length = |s: u32| 1.0 + ((s as usize * 37) % 11) as f32;
        for (b, chunk) in table.chunks(block).enumerate() {
            let mut walked: Vec<u32> = chunk.iter().map(|e| e[1]).collect();
            // Non-decreasing lengths: lanes side by side walk strands of about one length.
            assert!(walked.windows(2).all(|w| length(w[0]) <= length(w[1])), "block {b}: {walked:?}");
            // Every strand of the block once, and none of another block.
            walked.sort_unstable();
            let own: Vec<u32> = (b * block..(b * block + chunk.len())).map(|s| s as u32).collect();
            assert_eq!(walked, own, "block {b}");
        }
    }
}
