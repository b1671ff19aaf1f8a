//! STL, ASCII and binary, through the `stl_io` crate.
//!
//! Which one a file is is decided here, not by `stl_io` (which calls any
//! file starting with `solid ` ASCII, as many binary exporters also write
//! into their 80-byte header): a file of exactly `84 + 50 n` bytes, `n` the
//! little-endian count at byte 80, is binary; otherwise a file starting
//! with `solid` is ASCII; anything else is a binary file whose count does
//! not match its size, refused at once (so a header promising 2^32
//! triangles allocates nothing). `stl_io` gives no line numbers; for an
//! ASCII error [`locate`] names the first line that breaks the grammar.

use lumen_light::Material;
use lumen_math::budget::Budget;
use lumen_math::{Color, Mesh, Vec3};

use crate::LoadOptions;
use crate::error::{Problem, Result};
use crate::scene::{Part, VERTEX_BYTES};

/// Whether `bytes` is a binary STL, and its triangle count.
fn binary_count(bytes: &[u8]) -> Option<u64> {
    let c: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u64::from(u32::from_le_bytes(c)))
}

/// Parses an STL file (one object). Facet normals are not kept: vertices
/// are shared by position and normals computed with the crease angle
/// ([`LoadOptions::crease_angle_deg`]), which gives the facet normal at
/// every hard edge and smooth normals elsewhere.
pub(crate) fn parse(
    bytes: &[u8],
    opts: &LoadOptions,
    budget: &Budget,
) -> Result<(Vec<Part>, String)> {
    let exact = binary_count(bytes).filter(|&n| 84 + 50 * n == bytes.len() as u64);
    let ascii = exact.is_none() && bytes.trim_ascii_start().starts_with(b"solid");
    let triangles = if ascii {
        // Each facet takes at least 7 lines of some 10 bytes.
        bytes.len() as u64 / 64
    } else {
        let Some(n) = binary_count(bytes) else {
            return Err(Problem::byte(
                bytes.len() as u64,
                "not an STL file: too short for a binary header (84 bytes) and not ASCII \
                 (no \"solid\")",
            ));
        };
        if exact.is_none() {
            return Err(Problem::byte(
                80,
                format!(
                    "the binary header promises {n} triangles ({} bytes) but the file has {} bytes",
                    84 + 50 * n,
                    bytes.len()
                ),
            ));
        }
        n
    };
    if triangles > opts.max_triangles as u64 {
        return Err(Problem::new(format!(
            "{triangles} triangles is more than the limit of {}",
            opts.max_triangles
        )));
    }
    // stl_io's indexed mesh (a hash map of positions) and lumen's mesh.
    budget.charge_items(
        format!("the STL's {triangles} triangles"),
        triangles,
        3 * (12 + 8 + 32 + VERTEX_BYTES),
    )?;
    let mut cursor;
    let owned;
    let input: &[u8] = if !ascii && bytes.starts_with(b"solid") {
        // Hide the header's "solid" from stl_io's ASCII probe.
        owned = [b"binary", &bytes[6..]].concat();
        &owned
    } else {
        bytes
    };
    cursor = std::io::Cursor::new(input);
    let fail = |e: std::io::Error| {
        if ascii {
            let text = String::from_utf8_lossy(bytes);
            match locate(&text) {
                Some((line, why)) => Problem::line(line, format!("{e}: {why}")),
                None => Problem::new(e.to_string()),
            }
        } else {
            Problem::new(e.to_string())
        }
    };
    let indexed = stl_io::create_stl_reader(&mut cursor)
        .map_err(fail)?
        .as_indexed_triangles()
        .map_err(fail)?;
    let positions: Vec<Vec3> = indexed
        .vertices
        .iter()
        .map(|v| Vec3::new(v[0], v[1], v[2]))
        .collect();
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(Problem::new(format!("vertex {i} is not finite")));
    }
    let mut indices = Vec::with_capacity(indexed.faces.len() * 3);
    for f in &indexed.faces {
        indices.extend(f.vertices.iter().map(|&i| i as u32));
    }
    let mesh = Mesh::new(positions, indices);
    let variant = if ascii { "STL ASCII" } else { "STL binary" };
    Ok((
        vec![Part::new("stl", mesh, Material::matte(Color::splat(0.8)))],
        variant.to_owned(),
    ))
}

/// The first line of an ASCII STL that breaks its grammar (`solid`, then
/// `facet normal x y z`, `outer loop`, three `vertex x y z`, `endloop`,
/// `endfacet`, and `endsolid`), with what was expected.
pub(crate) fn locate(text: &str) -> Option<(usize, String)> {
    let mut expect = 0usize; // 0 facet/endsolid, 1 outer loop, 2-4 vertex, 5 endloop, 6 endfacet
    let mut started = false;
    let mut last = 0;
    for (i, line) in text.lines().enumerate() {
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.is_empty() {
            continue;
        }
        last = i + 1;
        if !started {
            if t[0] != "solid" {
                return Some((i + 1, "expected \"solid\"".into()));
            }
            started = true;
            continue;
        }
        let nums = |s: &[&str]| {
            s.len() == 3 && s.iter().all(|v| v.parse::<f32>().is_ok_and(f32::is_finite))
        };
        let ok = match expect {
            0 if t[0] == "endsolid" => return None,
            0 => t.len() == 5 && t[0] == "facet" && t[1] == "normal" && nums(&t[2..]),
            1 => t == ["outer", "loop"],
            2..=4 => t[0] == "vertex" && nums(&t[1..]),
            5 => t == ["endloop"],
            _ => t == ["endfacet"],
        };
        if !ok {
            let want = match expect {
                0 => "\"facet normal x y z\" or \"endsolid\"",
                1 => "\"outer loop\"",
                2..=4 => "\"vertex x y z\" with finite numbers",
                5 => "\"endloop\"",
                _ => "\"endfacet\"",
            };
            return Some((i + 1, format!("expected {want}")));
        }
        expect = (expect + 1) % 7;
    }
    Some((last.max(1), "the file ends before \"endsolid\"".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_ascii_errors() {
        let good = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0\nendloop\nendfacet\nendsolid x\n";
        assert_eq!(locate(good), None);
        let bad = good.replace("vertex 1 0 0", "vertex 1 nan 0");
        assert_eq!(locate(&bad).unwrap().0, 5);
        assert_eq!(locate("solid x\n").unwrap().0, 1);
    }
}
