//! Accessor reading with every bound checked (the `gltf` crate's reader
//! assumes validated input and may panic or misread otherwise).
//!
//! Integer components of `normalized` accessors are mapped to floats as the
//! glTF specification says: `f = c / 255` (u8), `c / 65535` (u16),
//! `max(c / 127, -1)` (i8), `max(c / 32767, -1)` (i16). Sparse accessors
//! are supported: the base values (or zeros without a buffer view) with the
//! listed elements replaced.

use gltf::json;
use json::accessor::{ComponentType, Type};
use json::validation::Checked;
use lumen_math::budget::Budget;

use crate::error::{ErrorKind, data};

/// The largest element count of an accessor without a buffer view (whose
/// elements are zeros): such an accessor costs memory without costing file
/// size, so its count is bounded.
pub(crate) const MAX_ZERO_FILLED: u64 = 1 << 24;

/// The documents' accessors, views and loaded buffers.
pub(crate) struct Reader<'a> {
    pub(crate) root: &'a json::Root,
    pub(crate) buffers: &'a [Vec<u8>],
    /// Every accessor's values are counted here before they are read.
    pub(crate) budget: &'a Budget,
}

fn comp_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn multiplicity(t: Type) -> usize {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

/// Reads one component as `f64` (integers exactly).
fn component(b: &[u8], c: ComponentType) -> f64 {
    match c {
        ComponentType::I8 => f64::from(b[0] as i8),
        ComponentType::U8 => f64::from(b[0]),
        ComponentType::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        ComponentType::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        ComponentType::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        ComponentType::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    }
}

/// The normalised value of an integer component (see the module docs).
fn normalize(v: f64, c: ComponentType) -> f64 {
    match c {
        ComponentType::I8 => (v / 127.0).max(-1.0),
        ComponentType::U8 => v / 255.0,
        ComponentType::I16 => (v / 32767.0).max(-1.0),
        ComponentType::U16 => v / 65535.0,
        ComponentType::U32 => v / 4_294_967_295.0,
        ComponentType::F32 => v,
    }
}

impl Reader<'_> {
    /// The bytes of buffer view `index` and its stride.
    fn view(&self, index: usize, what: &str) -> Result<(&[u8], Option<usize>), ErrorKind> {
        let v = self
            .root
            .buffer_views
            .get(index)
            .ok_or_else(|| data(format!("{what}: buffer view {index} does not exist")))?;
        let buf = self.buffers.get(v.buffer.value()).ok_or_else(|| {
            data(format!(
                "buffer view {index}: buffer {} does not exist",
                v.buffer.value()
            ))
        })?;
        let off = v.byte_offset.map_or(0, |o| o.0);
        let len = v.byte_length.0;
        let end = off.checked_add(len).filter(|&e| e <= buf.len() as u64).ok_or_else(|| {
            data(format!(
                "buffer view {index} (offset {off}, length {len}) extends beyond buffer {} ({} bytes)",
                v.buffer.value(),
                buf.len()
            ))
        })?;
        let stride = v.byte_stride.map(|s| s.0);
        Ok((&buf[off as usize..end as usize], stride))
    }

    /// The bytes of buffer view `index` (for images stored in a buffer).
    pub(crate) fn view_bytes(&self, index: usize, what: &str) -> Result<&[u8], ErrorKind> {
        self.view(index, what).map(|(b, _)| b)
    }

    /// `count` elements of `elem` bytes from a view at `offset` with
    /// `stride`, checked against the view's length.
    #[allow(clippy::too_many_arguments)]
    fn elements<'b>(
        view: &'b [u8],
        stride: Option<usize>,
        offset: u64,
        count: u64,
        elem: usize,
        what: &str,
    ) -> Result<impl Iterator<Item = &'b [u8]> + 'b, ErrorKind> {
        let stride = stride.unwrap_or(elem);
        if stride < elem {
            return Err(data(format!(
                "{what}: byteStride {stride} is smaller than the element size {elem}"
            )));
        }
        if count > 0 {
            let last = (count - 1)
                .checked_mul(stride as u64)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(elem as u64));
            if last.is_none_or(|l| l > view.len() as u64) {
                return Err(data(format!(
                    "{what}: {count} elements of {elem} bytes (stride {stride}, offset {offset}) do not fit its buffer view of {} bytes",
                    view.len()
                )));
            }
        }
        let offset = offset as usize;
        Ok((0..count as usize).map(move |i| {
            let s = offset + i * stride;
            &view[s..s + elem]
        }))
    }

    /// Reads accessor `index` as raw component values (integers exactly,
    /// not normalised), `n` per element; returns `(n, component type,
    /// normalized, values)`. `allowed` lists the accepted types.
    fn raw(
        &self,
        index: usize,
        what: &str,
        allowed: &[Type],
    ) -> Result<(usize, ComponentType, bool, Vec<f64>), ErrorKind> {
        let what = format!("{what} (accessor {index})");
        let a = self
            .root
            .accessors
            .get(index)
            .ok_or_else(|| data(format!("{what} does not exist")))?;
        let Checked::Valid(ct) = a.component_type else {
            return Err(data(format!("{what}: invalid componentType")));
        };
        let ct = ct.0;
        let Checked::Valid(ty) = a.type_ else {
            return Err(data(format!("{what}: invalid type")));
        };
        if !allowed.contains(&ty) {
            return Err(data(format!(
                "{what}: type {ty:?} where one of {allowed:?} is expected"
            )));
        }
        let n = multiplicity(ty);
        let cs = comp_size(ct);
        let elem = n * cs;
        let count = a.count.0;
        // The raw f64 values and the f32 (or u32) copy made of them.
        let values = count.saturating_mul(n as u64);
        self.budget
            .charge_items(format!("{what}: {count} elements of {ty:?}"), values, 8 + 4)
            .map_err(|e| data(e.to_string()))?;
        let mut out: Vec<f64> = Vec::new();
        out.try_reserve_exact(usize::try_from(values).unwrap_or(usize::MAX))
            .map_err(|_| data(format!("{what}: cannot allocate {count} elements")))?;
        let mut out: Vec<f64> = match a.buffer_view {
            Some(v) => {
                let (bytes, stride) = self.view(v.value(), &what)?;
                let offset = a.byte_offset.map_or(0, |o| o.0);
                let it = Self::elements(bytes, stride, offset, count, elem, &what)?;
                for e in it {
                    out.extend(e.chunks_exact(cs).map(|c| component(c, ct)));
                }
                out
            }
            None => {
                if count > MAX_ZERO_FILLED {
                    return Err(data(format!(
                        "{what}: {count} elements without a buffer view (more than {MAX_ZERO_FILLED})"
                    )));
                }
                out.resize(values as usize, 0.0);
                out
            }
        };
        if let Some(s) = &a.sparse {
            let sc = s.count.0;
            if sc > count {
                return Err(data(format!(
                    "{what}: {sc} sparse elements but only {count} elements"
                )));
            }
            let Checked::Valid(ict) = s.indices.component_type else {
                return Err(data(format!("{what}: invalid sparse index componentType")));
            };
            let ict = ict.0;
            if !matches!(
                ict,
                ComponentType::U8 | ComponentType::U16 | ComponentType::U32
            ) {
                return Err(data(format!("{what}: sparse indices must be unsigned")));
            }
            let (ib, _) = self.view(s.indices.buffer_view.value(), &what)?;
            let ics = comp_size(ict);
            let indices: Vec<u64> =
                Self::elements(ib, None, s.indices.byte_offset.0, sc, ics, &what)?
                    .map(|b| component(b, ict) as u64)
                    .collect();
            let (vb, _) = self.view(s.values.buffer_view.value(), &what)?;
            let values = Self::elements(vb, None, s.values.byte_offset.0, sc, elem, &what)?;
            for (&i, v) in indices.iter().zip(values) {
                if i >= count {
                    return Err(data(format!(
                        "{what}: sparse index {i} is beyond its {count} elements"
                    )));
                }
                let at = i as usize * n;
                for (k, c) in v.chunks_exact(cs).enumerate() {
                    out[at + k] = component(c, ct);
                }
            }
        }
        Ok((n, ct, a.normalized, out))
    }

    /// Reads a float attribute (floats, or integers normalised when the
    /// accessor says `normalized`, or taken as they are otherwise, as
    /// `KHR_mesh_quantization` allows). Returns the component count per
    /// element and the values.
    pub(crate) fn floats(
        &self,
        index: usize,
        what: &str,
        allowed: &[Type],
    ) -> Result<(usize, Vec<f32>), ErrorKind> {
        let (n, ct, normalized, raw) = self.raw(index, what, allowed)?;
        let v = if normalized {
            raw.into_iter().map(|x| normalize(x, ct) as f32).collect()
        } else {
            raw.into_iter().map(|x| x as f32).collect()
        };
        Ok((n, v))
    }

    /// Reads an index accessor (scalar, unsigned integers).
    pub(crate) fn indices(&self, index: usize) -> Result<Vec<u32>, ErrorKind> {
        let (_, ct, _, raw) = self.raw(index, "indices", &[Type::Scalar])?;
        if !matches!(
            ct,
            ComponentType::U8 | ComponentType::U16 | ComponentType::U32
        ) {
            return Err(data(format!(
                "indices (accessor {index}): component type {ct:?}, not an unsigned integer"
            )));
        }
        Ok(raw.into_iter().map(|x| x as u32).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(json: &str) -> json::Root {
        json::deserialize::from_str(json).unwrap()
    }

    #[test]
    fn reads_strided_normalized_and_sparse() {
        // 3 VEC2 u8 normalised elements with stride 4, then a sparse
        // override of element 1 with (255, 0).
        let root = doc(r#"{
            "asset": {"version": "2.0"},
            "buffers": [{"byteLength": 16}],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 12, "byteStride": 4},
                {"buffer": 0, "byteOffset": 12, "byteLength": 1},
                {"buffer": 0, "byteOffset": 13, "byteLength": 2}
            ],
            "accessors": [
                {"bufferView": 0, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC2"},
                {"bufferView": 0, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC2",
                 "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5121},
                            "values": {"bufferView": 2}}},
                {"bufferView": 0, "componentType": 5121, "count": 4, "type": "VEC2"},
                {"componentType": 5123, "count": 2, "type": "SCALAR"}
            ]
        }"#);
        let bytes = vec![0, 255, 9, 9, 51, 102, 9, 9, 255, 0, 9, 9, 1, 255, 0, 0];
        let buffers = vec![bytes];
        let budget = Budget::unlimited();
        let r = Reader {
            budget: &budget,
            root: &root,
            buffers: &buffers,
        };
        let (n, v) = r.floats(0, "uv", &[Type::Vec2]).unwrap();
        assert_eq!(n, 2);
        assert_eq!(v, vec![0.0, 1.0, 0.2, 0.4, 1.0, 0.0]);
        let (_, v) = r.floats(1, "uv", &[Type::Vec2]).unwrap();
        assert_eq!(v, vec![0.0, 1.0, 1.0, 0.0, 1.0, 0.0]);
        // Too many elements for the view.
        let e = r.floats(2, "uv", &[Type::Vec2]).unwrap_err();
        assert!(e.to_string().contains("do not fit"), "{e}");
        // Wrong type.
        assert!(r.floats(0, "position", &[Type::Vec3]).is_err());
        // No view: zeros.
        assert_eq!(r.indices(3).unwrap(), vec![0, 0]);
        assert!(r.indices(0).is_err());
        assert!(r.floats(9, "x", &[Type::Vec2]).is_err());
    }

    #[test]
    fn normalisation_follows_the_spec() {
        assert_eq!(normalize(-128.0, ComponentType::I8), -1.0);
        assert_eq!(normalize(127.0, ComponentType::I8), 1.0);
        assert_eq!(normalize(-32768.0, ComponentType::I16), -1.0);
        assert_eq!(normalize(65535.0, ComponentType::U16), 1.0);
    }
}
