//! Occlusion of 8 rays as one packet ([`any8`]): the frustum culls nodes,
//! and a leaf's triangles are tested only in the lanes whose own ray
//! enters its box (the single ray's box test, lane by lane), so a leaf that
//! only the frustum reaches costs no triangle test. A leaf that few lanes
//! enter is tested lane by lane (`one.rs`: 8 triangles per test, against
//! one 8-lane test per triangle). The answers are each ray's
//! [`Bvh::any_hit`], bit for bit (the parent module's doc).
#![allow(unsafe_code)]
#![allow(clippy::undocumented_unsafe_blocks)]

use std::arch::x86_64::*;

use super::lanes::{Frustum, Lanes, Packet, bcast_max, frustum, setup, widen_hi};
use super::one::{LaneRays, leaf_hit};
use super::{Stack, node_box, triangle};
use crate::Ray;
use crate::traverse::ROBUST;
use crate::wide::{BLOCK, Bvh, LEAF, WIDTH, leaf_blocks};

/// Per lane: whether that lane's ray enters slot `i` of `n` on
/// `[box_min, b_max]` (`b_max` per lane): the single ray's node test
/// (`Kernel::node`), operation for operation, in the lanes of the 8 rays.
/// A leaf that a lane does not enter holds no hit of that lane's ray
/// (its own traversal never tests it), so its triangles skip that lane.
#[inline(always)]
fn lanes_entering(
    n: &crate::wide::WideNode,
    i: usize,
    l: &Lanes,
    f: &Frustum,
    b_max: __m256,
) -> u32 {
    unsafe {
        let slab = |row: usize, a: usize| {
            _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(n.b[row][i]), l.o[a]), l.inv[a])
        };
        let t_near = _mm256_max_ps(
            _mm256_max_ps(
                _mm256_max_ps(slab(f.near[0], 0), slab(f.near[1], 1)),
                slab(f.near[2], 2),
            ),
            l.box_min,
        );
        let t_far = _mm256_min_ps(
            _mm256_mul_ps(
                _mm256_min_ps(
                    _mm256_min_ps(slab(f.far[0], 0), slab(f.far[1], 1)),
                    slab(f.far[2], 2),
                ),
                _mm256_set1_ps(ROBUST),
            ),
            b_max,
        );
        _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t_near, t_far)) as u32
    }
}

/// Whether a leaf of `blocks` blocks that the lanes in `active` enter is
/// cheaper to test lane by lane ([`leaf_hit`]: one 8-triangle test per
/// lane and pair of blocks) than triangle by triangle (one 8-lane test
/// per triangle, up to 4 per block): at most `MAX_LANES[blocks]` lanes
/// (measured on the shadow rays of `benches/vs-embree.sh`).
#[inline(always)]
fn one_by_one(active: u32, blocks: usize) -> bool {
    const MAX_LANES: [u32; 5] = [0, 1, 2, 0, 0];
    active.count_ones() <= MAX_LANES[blocks]
}

/// True per lane when the ray hits anything, or `None` when the rays do
/// not go as one packet ([`setup`]). A lane stops testing triangles at its
/// first hit, the packet when every lane has one.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn any8(bvh: &Bvh, rays: &[Ray; 8]) -> Option<u32> {
    let (p, t_max) = setup(rays, bvh.bounds())?;
    let f = &p.f;
    let parallel = (0..3)
        .all(|a| _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(f.inv_lo[a], f.inv_hi[a])) == 0xff);
    Some(if parallel {
        any8_in::<true>(bvh, p, t_max)
    } else {
        any8_in::<false>(bvh, p, t_max)
    })
}

/// [`any8`] of the packet `p` (lanes' `t_max`), `P`: the lanes' inverse
/// directions are equal ([`node_box`]; they stay so in every narrower
/// frustum).
#[target_feature(enable = "avx2,fma")]
fn any8_in<const P: bool>(bvh: &Bvh, p: Packet, t_max: __m256) -> u32 {
    let Packet { l, mut f, k } = p;
    let lane_max = widen_hi(&l, t_max);
    let b_max = bcast_max(lane_max);
    let one = LaneRays::new(&l, t_max);
    let mut done = 0u32;
    // The `done` lanes the frustum last left out.
    let mut narrowed = 0u32;
    let mut stack = Stack::new();
    let mut tn = [0.0f32; WIDTH];
    let mut code = 0u32;
    // Where `code` sits: `8 node + slot` of its parent (its box).
    let mut at = 0u32;
    loop {
        if code & LEAF == 0 {
            let n = &bvh.nodes[code as usize];
            let mask = node_box::<P>(n, &f, b_max, &mut tn);
            if mask != 0 {
                (code, at) = descend_any(code, n, mask, &tn, &mut stack);
                continue;
            }
        } else {
            // Only the lanes that enter the leaf's box test its triangles.
            let n = &bvh.nodes[(at >> 3) as usize];
            let skip = done | (!lanes_entering(n, (at & 7) as usize, &l, &f, lane_max) & 0xff);
            if skip != 0xff {
                let (first, count) = leaf_blocks(code);
                let blocks = &bvh.blocks[first..first + count];
                let active = !skip & 0xff;
                if one_by_one(active, count) {
                    let mut m = active;
                    while m != 0 {
                        let lane = m.trailing_zeros() as usize;
                        m &= m - 1;
                        if leaf_hit(blocks, &one, lane, k) {
                            done |= 1 << lane;
                        }
                    }
                    if done == 0xff {
                        return done;
                    }
                } else {
                    for b in blocks {
                        for lane in 0..BLOCK {
                            if b.id[lane] == u32::MAX {
                                break;
                            }
                            done |= triangle(b, lane, &l, k, t_max, skip | done).mask;
                            if done == 0xff {
                                return done;
                            }
                        }
                    }
                }
                // Lanes that found a hit need no more nodes: the frustum of
                // the others is narrower.
                if done != narrowed {
                    narrowed = done;
                    f = frustum(&l, f.near, f.far, !done & 0xff);
                }
            }
        }
        match stack.pop() {
            Some((c, a)) => (code, at) = (c, a.to_bits()),
            None => return done,
        }
    }
}

/// [`descend`] for [`any8`]: the nearest of the entered children of node
/// `me` (`n`, `mask`, entry bounds `tn`) is returned (an occluder near
/// the origin ends a lane soonest), the others pushed; each with `8 me +
/// slot` (in the entry key's bits), where its box is. Two children are
/// ordered by a select, not a branch (which mispredicts about half the
/// time); of three or more only the nearest is found (the first on ties,
/// by selects too), and the rest go in slot order (the lowest slot popped
/// first): most shadow rays hit nothing, and for them the order is
/// wasted work, while the nearest child still finds most occluders first.
#[inline(always)]
fn descend_any(
    me: u32,
    n: &crate::wide::WideNode,
    mut mask: u32,
    tn: &[f32; WIDTH],
    stack: &mut Stack,
) -> (u32, u32) {
    let first = mask.trailing_zeros();
    mask &= mask - 1;
    if mask == 0 {
        return (n.child[first as usize], 8 * me + first);
    }
    let second = mask.trailing_zeros();
    if mask & (mask - 1) == 0 {
        // Two: one comparison, without a branch.
        let first_nearer = tn[first as usize] < tn[second as usize];
        let (near, far) = if first_nearer {
            (first, second)
        } else {
            (second, first)
        };
        stack.push((n.child[far as usize], f32::from_bits(8 * me + far)));
        return (n.child[near as usize], 8 * me + near);
    }
    let all = mask | (1 << first);
    let (mut near, mut t) = (first, tn[first as usize]);
    let mut m = mask;
    while m != 0 {
        let i = m.trailing_zeros();
        m &= m - 1;
        let ti = tn[i as usize];
        let closer = ti < t;
        near = if closer { i } else { near };
        t = if closer { ti } else { t };
    }
    let mut rest = all & !(1 << near);
    while rest != 0 {
        let i = 31 - rest.leading_zeros();
        rest &= !(1 << i);
        stack.push((n.child[i as usize], f32::from_bits(8 * me + i)));
    }
    (n.child[near as usize], 8 * me + near)
}
