//! Which triangles of a draw pass the culling of Mesa's draw module as
//! well as llvmpipe's setup, so that a sliver whose two facing tests
//! disagree is kept or dropped as OpenGL drops it.
//!
//! llvmpipe's draw module (`draw_pt_vsplit.c`, `draw_split_tmp.h`) cuts an
//! indexed triangle list into segments of at most 1024 indices (the
//! segment size is `min(SEGMENT_SIZE = 1024, max_vertices >= 4096)`, and a
//! segment holds whole triangles: 1023 indices, 341 triangles; the
//! linear path cuts at 4096 vertices, 1365 triangles). It shades a
//! segment's vertices at once, and when any of them is outside a plane of
//! the view volume (`draw_pt_fetch_shade_pipeline_llvm.c`: the shader's
//! clip test) the whole segment goes through its pipeline: the clipper, then,
//! with culling on, the cull stage (`draw_pipe_cull.c`), which drops a
//! triangle by the `f32` determinant of its window positions
//! ([`crate::setup`]'s `emit_piece`), unclipped triangles included. A
//! segment with no such vertex goes to the setup directly, which culls by
//! the snapped area alone.

/// Triangles per segment of an indexed draw.
pub(crate) const INDEXED_SEGMENT: usize = 341;
/// Triangles per segment of a non-indexed draw.
pub(crate) const LINEAR_SEGMENT: usize = 1365;

/// Sets `out[k]` to whether segment `k` of the `count` triangles has a
/// vertex for which `outside(i)` (vertex `i` outside a plane of the view
/// volume); `indices` gives the triangles' vertices (three per triangle),
/// `None` for vertices `3t, 3t + 1, 3t + 2`. Vertex indices `>= nverts`
/// (skipped by the setup) are ignored.
pub(crate) fn clipped_segments(
    indices: Option<&[u32]>,
    count: usize,
    nverts: usize,
    outside: impl Fn(usize) -> bool,
    out: &mut Vec<bool>,
) {
    let per = segment_len(indices.is_some());
    out.clear();
    out.extend(
        (0..count.div_ceil(per)).map(|k| segment_clipped(indices, count, nverts, &outside, k)),
    );
}

/// Whether segment `k` (see [`clipped_segments`]) has a vertex for which
/// `outside(i)`.
#[inline]
pub(crate) fn segment_clipped(
    indices: Option<&[u32]>,
    count: usize,
    nverts: usize,
    outside: impl Fn(usize) -> bool,
    k: usize,
) -> bool {
    let per = segment_len(indices.is_some());
    let tris = (k * per).min(count)..((k + 1) * per).min(count);
    match indices {
        Some(ix) => ix[3 * tris.start..3 * tris.end]
            .iter()
            .any(|&i| (i as usize) < nverts && outside(i as usize)),
        None => (3 * tris.start..(3 * tris.end).min(nverts)).any(outside),
    }
}

/// The triangles per segment of an indexed (`true`) or linear draw.
#[inline(always)]
pub(crate) fn segment_len(indexed: bool) -> usize {
    if indexed {
        INDEXED_SEGMENT
    } else {
        LINEAR_SEGMENT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clipped_vertex_marks_its_segments_only() {
        // 700 triangles over 2100 vertices: segments [0, 341), [341, 682), [682, 700).
        let ix: Vec<u32> = (0..2100).collect();
        let mut out = Vec::new();
        clipped_segments(Some(&ix), 700, 2100, |i| i == 3 * 341 + 1, &mut out);
        assert_eq!(out, [false, true, false]);
        // A vertex shared by triangles of two segments marks both.
        let mut ix2 = ix.clone();
        ix2[0] = 3 * 341 + 1;
        clipped_segments(Some(&ix2), 700, 2100, |i| i == 3 * 341 + 1, &mut out);
        assert_eq!(out, [true, true, false]);
        // Out-of-range indices are ignored; the linear path's segments are longer.
        clipped_segments(Some(&[5000, 0, 1]), 1, 3, |i| i == 5000, &mut out);
        assert_eq!(out, [false]);
        clipped_segments(None, 1400, 4200, |i| i == 4199, &mut out);
        assert_eq!(out, [false, true]);
        clipped_segments(None, 0, 0, |_| true, &mut out);
        assert!(out.is_empty());
    }
}
