//! glTF mesh primitives to lumen meshes: topology conversion, attributes,
//! normals when missing.

use gltf::json;
use json::accessor::Type;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;
use lumen_math::{Color, Mat3, Mesh, NormalOptions, NormalWeighting, Vec2, Vec3};

use crate::Warning;
use crate::accessor::Reader;
use crate::error::{ErrorKind, data};

/// What a primitive needs from its material to be built.
#[derive(Clone, Copy, Debug)]
pub(crate) struct UvSpec {
    /// The `TEXCOORD_n` set the base colour texture uses.
    pub(crate) set: u32,
    /// `KHR_texture_transform`, applied to the UVs.
    pub(crate) transform: Option<Mat3>,
}

/// Triangle list indices from a strip: triangle `i` is
/// `(v_i, v_{i+1}, v_{i+2})` for even `i` and `(v_i, v_{i+2}, v_{i+1})` for
/// odd `i`, so every triangle keeps the strip's winding (glTF 2.0, 3.7.2.1).
#[must_use]
pub fn strip_to_list(strip: &[u32]) -> Vec<u32> {
    let n = strip.len().saturating_sub(2);
    let mut out = Vec::with_capacity(3 * n);
    for i in 0..n {
        if i % 2 == 0 {
            out.extend_from_slice(&[strip[i], strip[i + 1], strip[i + 2]]);
        } else {
            out.extend_from_slice(&[strip[i], strip[i + 2], strip[i + 1]]);
        }
    }
    out
}

/// Triangle list indices from a fan: triangle `i` is
/// `(v_{i+1}, v_{i+2}, v_0)` (glTF 2.0, 3.7.2.1).
#[must_use]
pub fn fan_to_list(fan: &[u32]) -> Vec<u32> {
    let n = fan.len().saturating_sub(2);
    let mut out = Vec::with_capacity(3 * n);
    for i in 0..n {
        out.extend_from_slice(&[fan[i + 1], fan[i + 2], fan[0]]);
    }
    out
}

fn attribute(p: &json::mesh::Primitive, s: Semantic) -> Option<usize> {
    p.attributes.get(&Checked::Valid(s)).map(|i| i.value())
}

/// A warning of one primitive's build said of primitive `(mesh, prim)`
/// instead (for a primitive that shares the first one's mesh).
pub(crate) fn relocated(w: &Warning, mesh: usize, prim: usize) -> Warning {
    match w {
        Warning::NotTriangles { mode, .. } => Warning::NotTriangles {
            mesh,
            primitive: prim,
            mode: mode.clone(),
        },
        Warning::NoPositions { .. } => Warning::NoPositions {
            mesh,
            primitive: prim,
        },
        Warning::IndicesNotMultipleOfThree { count, .. } => Warning::IndicesNotMultipleOfThree {
            mesh,
            primitive: prim,
            count: *count,
        },
        w => w.clone(),
    }
}

/// Builds primitive `(mesh, prim)`. `Ok(None)` (with a warning pushed)
/// for primitives lumen does not draw: points, lines, no `POSITION`.
pub(crate) fn build(
    r: &Reader<'_>,
    mesh: usize,
    prim: usize,
    p: &json::mesh::Primitive,
    uv: Option<UvSpec>,
    smooth_normals: bool,
    warnings: &mut Vec<Warning>,
) -> Result<Option<(Mesh, lumen_render::shade::PbrVertices)>, ErrorKind> {
    let here = format!("mesh {mesh} primitive {prim}");
    let mode = match p.mode {
        Checked::Valid(m) => m,
        Checked::Invalid => return Err(data(format!("{here}: invalid mode"))),
    };
    if matches!(
        mode,
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
    ) {
        warnings.push(Warning::NotTriangles {
            mesh,
            primitive: prim,
            mode: format!("{mode:?}"),
        });
        return Ok(None);
    }
    let Some(pos) = attribute(p, Semantic::Positions) else {
        warnings.push(Warning::NoPositions {
            mesh,
            primitive: prim,
        });
        return Ok(None);
    };
    let (_, positions) = r.elements_as(
        pos,
        &format!("{here} POSITION"),
        &[Type::Vec3],
        Vec3::from_slice,
    )?;
    let n = positions.len();
    let same_len = |what: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(data(format!(
                "{here}: {what} has {len} elements but POSITION has {n}"
            )))
        }
    };
    let normals = match attribute(p, Semantic::Normals) {
        Some(i) => {
            let (_, v) = r.elements_as(i, &format!("{here} NORMAL"), &[Type::Vec3], |c| {
                Vec3::from_slice(c)
                    .try_normalize()
                    .unwrap_or(Mesh::FALLBACK_NORMAL)
            })?;
            same_len("NORMAL", v.len())?;
            Some(v)
        }
        None => None,
    };
    let colors = match attribute(p, Semantic::Colors(0)) {
        Some(i) => {
            let (_, c) = r.elements_as(
                i,
                &format!("{here} COLOR_0"),
                &[Type::Vec3, Type::Vec4],
                |c| {
                    Color::new(c[0], c[1], c[2])
                        .map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 })
                },
            )?;
            same_len("COLOR_0", c.len())?;
            Some(c)
        }
        None => None,
    };
    let uvs = match uv.and_then(|u| attribute(p, Semantic::TexCoords(u.set)).map(|i| (u, i))) {
        Some((u, i)) => {
            let (_, mut t) = r.elements_as(
                i,
                &format!("{here} TEXCOORD_{}", u.set),
                &[Type::Vec2],
                Vec2::from_slice,
            )?;
            same_len("TEXCOORD", t.len())?;
            if let Some(m) = u.transform {
                for x in &mut t {
                    *x = m.transform_point2(*x);
                }
            }
            Some(t)
        }
        None => None,
    };
    let mut verts = crate::pbr::read_vertices(r, p, &here, n)?;
    let raw: Vec<u32> = match p.indices {
        Some(i) => r.indices(i.value())?,
        None => {
            let n32 = u32::try_from(n).map_err(|_| data(format!("{here}: too many vertices")))?;
            let mut v = r
                .budget
                .vec(format!("{here}: {n} implicit indices"), n)
                .map_err(|e| data(e.to_string()))?;
            v.extend(0..n32);
            v
        }
    };
    if matches!(mode, Mode::TriangleStrip | Mode::TriangleFan) {
        // Every index after the first two becomes a triangle of three.
        r.budget
            .charge_items(
                format!(
                    "{here}: {mode:?} of {} indices as a triangle list",
                    raw.len()
                ),
                raw.len() as u64,
                12,
            )
            .map_err(|e| data(e.to_string()))?;
    }
    let mut indices = match mode {
        Mode::TriangleStrip => strip_to_list(&raw),
        Mode::TriangleFan => fan_to_list(&raw),
        _ => raw,
    };
    if indices.len() % 3 != 0 {
        warnings.push(Warning::IndicesNotMultipleOfThree {
            mesh,
            primitive: prim,
            count: indices.len(),
        });
        indices.truncate(indices.len() / 3 * 3);
    }
    let mut m = Mesh {
        positions,
        normals,
        colors,
        uvs,
        indices,
    };
    m.validate().map_err(|error| ErrorKind::Mesh {
        mesh,
        primitive: prim,
        error,
    })?;
    if m.normals.is_none() {
        // Flat shading unshares every corner (position, normal, colour, uv).
        r.budget
            .charge_items(
                format!("{here}: normals for {} corners", m.indices.len()),
                m.indices.len() as u64,
                48,
            )
            .map_err(|e| data(e.to_string()))?;
        if smooth_normals {
            m.compute_normals(&NormalOptions::new(NormalWeighting::Area));
        } else {
            verts = crate::pbr::gather(&verts, &m.indices);
            m = m.flat_shaded();
        }
    }
    Ok(Some((m, verts)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_the_winding() {
        assert_eq!(
            strip_to_list(&[0, 1, 2, 3, 4]),
            vec![0, 1, 2, 1, 3, 2, 2, 3, 4]
        );
        assert_eq!(fan_to_list(&[0, 1, 2, 3]), vec![1, 2, 0, 2, 3, 0]);
        assert!(strip_to_list(&[0, 1]).is_empty());
        assert!(fan_to_list(&[]).is_empty());
        // A strip over a planar quad: every triangle faces +Z.
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
        let m = Mesh::new(p.to_vec(), strip_to_list(&[0, 1, 2, 3]));
        assert!(m.face_normals().iter().all(|n| *n == Vec3::Z));
        let m = Mesh::new(p.to_vec(), fan_to_list(&[0, 1, 3, 2]));
        assert!(m.face_normals().iter().all(|n| *n == Vec3::Z));
    }
}
