//! A binary bounding volume hierarchy over boxes: binned-SAH build (rayon across subtrees),
//! depth-first layout, and a closest-first traversal that hands the primitives of each leaf it
//! reaches to the caller.
//!
//! Layout: the left child of node `i` is `i + 1`, the right child `i + offset` (an offset, so
//! subtrees built in parallel need no fix-up when they are joined); a leaf names a range of
//! `order`, the primitive indices in leaf order (the caller stores its primitives in that order).

use glam::Vec3;

/// Primitives per leaf at most (fewer when the SAH says so).
const MAX_LEAF: usize = 4;
/// SAH bins per axis.
const BINS: usize = 16;
/// Subtrees with more primitives than this are built on another rayon task.
const PARALLEL_MIN: usize = 8192;
/// Cost of a traversal step relative to a primitive test.
const TRAVERSAL_COST: f32 = 1.0;

#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct Node {
    lo: [f32; 3],
    /// Leaf: first index into `order`. Interior: offset of the right child from this node.
    link: u32,
    hi: [f32; 3],
    /// Leaf: primitive count (> 0). Interior: 0.
    count: u32,
}

#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Primitive indices (into the slice given to `build`) in leaf order.
    pub order: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb { lo: Vec3::splat(f32::INFINITY), hi: Vec3::splat(f32::NEG_INFINITY) };

    fn grow(&mut self, other: &Aabb) {
        self.lo = self.lo.min(other.lo);
        self.hi = self.hi.max(other.hi);
    }

    fn grow_point(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// What `build` reads for each primitive.
struct Input<'a> {
    boxes: &'a [Aabb],
    centroids: &'a [Vec3],
}

impl Bvh {
    /// Builds a hierarchy over the boxes (lo, hi); empty input gives an empty hierarchy that
    /// every ray misses.
    pub fn build(bounds: &[(Vec3, Vec3)]) -> Bvh {
        use rayon::prelude::*;
        if bounds.is_empty() {
            return Bvh::default();
        }
        let boxes: Vec<Aabb> = bounds.par_iter().map(|&(lo, hi)| Aabb { lo, hi }).collect();
        let centroids: Vec<Vec3> = boxes.par_iter().map(|b| (b.lo + b.hi) * 0.5).collect();
        let mut order: Vec<u32> = (0..bounds.len() as u32).collect();
        let input = Input { boxes: &boxes, centroids: &centroids };
        let nodes = build_node(&input, &mut order, 0);
        Bvh { nodes, order }
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Visits the leaves the ray `origin + t · dir` reaches for t in [0, `t_max`), nearer
    /// child first. `leaf(first, count, t_max)` tests the primitives at `order[first..first +
    /// count]` (by the caller's own index, its slot in leaf order), may lower `t_max` (a
    /// closest hit: farther boxes are then skipped), and returns true to stop at once (an
    /// any-hit query).
    #[inline]
    pub fn traverse<F: FnMut(usize, usize, &mut f32) -> bool>(&self, origin: Vec3, dir: Vec3, mut t_max: f32, mut leaf: F) {
        if self.nodes.is_empty() {
            return;
        }
        let inv = dir.recip();
        let ray = RayBox { origin, inv };
        let mut stack = [0u32; 64];
        let mut top = 0usize;
        let mut node = 0usize;
        if ray.enter(&self.nodes[0], t_max).is_none() {
            return;
        }
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                if leaf(n.link as usize, n.count as usize, &mut t_max) {
                    return;
                }
            } else {
                let left = node + 1;
                let right = node + n.link as usize;
                let tl = ray.enter(&self.nodes[left], t_max);
                let tr = ray.enter(&self.nodes[right], t_max);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (left, right) } else { (right, left) };
                        stack[top] = far as u32;
                        top += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = left;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = right;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping boxes that a closer hit has put out of reach.
            loop {
                if top == 0 {
                    return;
                }
                top -= 1;
                let candidate = stack[top] as usize;
                if ray.enter(&self.nodes[candidate], t_max).is_some() {
                    node = candidate;
                    break;
                }
            }
        }
    }
}

struct RayBox {
    origin: Vec3,
    inv: Vec3,
}

impl RayBox {
    /// The entry distance into the node's box, if the ray meets it before `t_max`.
    #[inline(always)]
    fn enter(&self, n: &Node, t_max: f32) -> Option<f32> {
        let t0 = (Vec3::from(n.lo) - self.origin) * self.inv;
        let t1 = (Vec3::from(n.hi) - self.origin) * self.inv;
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(t_max);
        if near <= far { Some(near) } else { None }
    }
}

fn bounds_of(input: &Input, order: &[u32]) -> (Aabb, Aabb) {
    let mut b = Aabb::EMPTY;
    let mut c = Aabb::EMPTY;
    for &i in order {
        b.grow(&input.boxes[i as usize]);
        c.grow_point(input.centroids[i as usize]);
    }
    (b, c)
}

fn leaf(b: &Aabb, first: usize, count: usize) -> Node {
    Node { lo: b.lo.to_array(), link: first as u32, hi: b.hi.to_array(), count: count as u32 }
}

/// Builds the subtree over `order` (which it reorders), whose first element sits at `first`
/// in the final order; returns its nodes, root first.
fn build_node(input: &Input, order: &mut [u32], first: usize) -> Vec<Node> {
    let n = order.len();
    let (b, c) = bounds_of(input, order);
    if n <= 1 {
        return vec![leaf(&b, first, n)];
    }
    let extent = c.hi - c.lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z { 0 } else if extent.y >= extent.z { 1 } else { 2 };
    let split = if extent[axis] <= 0.0 {
        // Every centroid in one place: halve the list (or stop when it is small).
        if n <= MAX_LEAF {
            return vec![leaf(&b, first, n)];
        }
        n / 2
    } else {
        match sah_split(input, order, &b, &c, axis) {
            Some(mid) => mid,
            None if n <= MAX_LEAF => return vec![leaf(&b, first, n)],
            None => {
                // The SAH prefers a leaf but the leaf would be too big: split at the median.
                order.select_nth_unstable_by(n / 2, |&x, &y| input.centroids[x as usize][axis].total_cmp(&input.centroids[y as usize][axis]));
                n / 2
            }
        }
    };
    let (left_order, right_order) = order.split_at_mut(split);
    let (left, right) = if n > PARALLEL_MIN {
        rayon::join(|| build_node(input, left_order, first), || build_node(input, right_order, first + split))
    } else {
        (build_node(input, left_order, first), build_node(input, right_order, first + split))
    };
    let mut nodes = Vec::with_capacity(1 + left.len() + right.len());
    nodes.push(Node { lo: b.lo.to_array(), link: (1 + left.len()) as u32, hi: b.hi.to_array(), count: 0 });
    nodes.extend(left);
    nodes.extend(right);
    nodes
}

/// The best binned-SAH split along `axis`: partitions `order` and returns the left count, or
/// None when a leaf is cheaper.
fn sah_split(input: &Input, order: &mut [u32], b: &Aabb, c: &Aabb, axis: usize) -> Option<usize> {
    let n = order.len();
    let lo = c.lo[axis];
    let scale = BINS as f32 / (c.hi[axis] - lo);
    let bin_of = |i: u32| (((input.centroids[i as usize][axis] - lo) * scale) as usize).min(BINS - 1);
    let mut bins = [(Aabb::EMPTY, 0usize); BINS];
    for &i in order.iter() {
        let bin = &mut bins[bin_of(i)];
        bin.0.grow(&input.boxes[i as usize]);
        bin.1 += 1;
    }
    // Sweep from the right, then from the left, for the cost of each of the BINS - 1 planes.
    let mut right_area = [0.0f32; BINS];
    let mut acc = Aabb::EMPTY;
    let mut count = 0;
    let mut right_count = [0usize; BINS];
    for k in (1..BINS).rev() {
        acc.grow(&bins[k].0);
        count += bins[k].1;
        right_area[k] = acc.area();
        right_count[k] = count;
    }
    let mut best = (f32::INFINITY, 0usize);
    let mut acc = Aabb::EMPTY;
    let mut count = 0;
    for k in 0..BINS - 1 {
        acc.grow(&bins[k].0);
        count += bins[k].1;
        if count == 0 || right_count[k + 1] == 0 {
            continue;
        }
        let cost = acc.area() * count as f32 + right_area[k + 1] * right_count[k + 1] as f32;
        if cost < best.0 {
            best = (cost, k);
        }
    }
    let area = b.area().max(f32::MIN_POSITIVE);
    let split_cost = TRAVERSAL_COST + best.0 / area;
    if !best.0.is_finite() || (n <= MAX_LEAF && split_cost >= n as f32) {
        return None;
    }
    // Partition in place: bins 0..=best.1 go left.
    let mut left = 0;
    for i in 0..n {
        if bin_of(order[i]) <= best.1 {
            order.swap(i, left);
            left += 1;
        }
    }
    if left == 0 || left == n { None } else { Some(left) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every box the ray meets is reported (against brute force), and leaves partition the input.
    #[test]
    fn traversal_finds_every_box_a_ray_meets() {
        let mut boxes = Vec::new();
        let mut h = 1u32;
        let mut next = || {
            h = crate::reference::sampling::hash32(h);
            crate::reference::sampling::unit(h)
        };
        for _ in 0..5000 {
            let p = Vec3::new(next(), next(), next()) * 10.0;
            let s = Vec3::new(next(), next(), next()) * 0.3;
            boxes.push((p, p + s));
        }
        let bvh = Bvh::build(&boxes);
        let mut seen = bvh.order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..5000).collect::<Vec<u32>>());
        for r in 0..200 {
            let origin = Vec3::new(-1.0, next() * 10.0, next() * 10.0);
            let dir = Vec3::new(1.0, next() - 0.5, next() - 0.5).normalize();
            let _ = r;
            let mut found = Vec::new();
            bvh.traverse(origin, dir, f32::INFINITY, |first, count, _| {
                found.extend(bvh.order[first..first + count].iter().copied());
                false
            });
            let rb = RayBox { origin, inv: dir.recip() };
            for (i, &(lo, hi)) in boxes.iter().enumerate() {
                let n = Node { lo: lo.to_array(), link: 0, hi: hi.to_array(), count: 1 };
                if rb.enter(&n, f32::INFINITY).is_some() {
                    assert!(found.contains(&(i as u32)), "box {i} missed");
                }
            }
        }
    }
}
