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
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;

use crate::error::{ErrorKind, data};

/// The largest element count of an accessor without a buffer view (whose
/// elements are zeros): such an accessor costs memory without costing file
/// size, so its count is bounded, by this and by [`zero_filled_cap`].
pub(crate) const MAX_ZERO_FILLED: u64 = 1 << 24;

/// The element count any accessor without a buffer view may have, however
/// small the file's buffers.
pub(crate) const MIN_ZERO_FILLED: u64 = 1 << 16;

/// The most elements an accessor without a buffer view may have in a file
/// whose buffers hold `buffer_bytes` bytes:
/// `min(MAX_ZERO_FILLED, max(MIN_ZERO_FILLED, buffer_bytes))`. Such
/// accessors are sparse morph-target deltas and the like, as long as the
/// mesh whose positions are in the buffers (12 bytes a vertex), so a real
/// file is far inside the cap, while a file of a few KB cannot ask for
/// millions of zeros: what loading costs stays proportional to the input.
#[must_use]
pub(crate) fn zero_filled_cap(buffer_bytes: u64) -> u64 {
    buffer_bytes.clamp(MIN_ZERO_FILLED, MAX_ZERO_FILLED)
}

/// The documents' accessors, views and loaded buffers.
pub(crate) struct Reader<'a> {
    pub(crate) root: &'a json::Root,
    pub(crate) buffers: &'a [Vec<u8>],
    /// Every accessor's values are counted here before they are read.
    pub(crate) budget: &'a Budget,
    /// The accessors decoded so far, by index (each is decoded once).
    cache: RefCell<HashMap<usize, Arc<Raw>>>,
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

impl<'a> Reader<'a> {
    /// A reader of `root`'s accessors over `buffers`, charging `budget`.
    pub(crate) fn new(root: &'a json::Root, buffers: &'a [Vec<u8>], budget: &'a Budget) -> Self {
        Self {
            root,
            buffers,
            budget,
            cache: RefCell::new(HashMap::new()),
        }
    }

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

    /// Accessor `index` after its type is checked against `allowed`:
    /// `(what, accessor, component type, type)`.
    fn header(
        &self,
        index: usize,
        what: &str,
        allowed: &[Type],
    ) -> Result<(String, &json::Accessor, ComponentType, Type), ErrorKind> {
        let what = format!("{what} (accessor {index})");
        let a = self
            .root
            .accessors
            .get(index)
            .ok_or_else(|| data(format!("{what} does not exist")))?;
        let Checked::Valid(ct) = a.component_type else {
            return Err(data(format!("{what}: invalid componentType")));
        };
        let Checked::Valid(ty) = a.type_ else {
            return Err(data(format!("{what}: invalid type")));
        };
        if !allowed.contains(&ty) {
            return Err(data(format!(
                "{what}: type {ty:?} where one of {allowed:?} is expected"
            )));
        }
        Ok((what, a, ct.0, ty))
    }

    /// The raw component values of accessor `index` (integers exactly, not
    /// normalised), decoded once and kept in the reader's cache: every
    /// primitive that uses the accessor shares them, so a file whose
    /// primitives all name one huge (zero-filled or sparse) accessor costs
    /// its values once. Their 4 bytes a value are charged to the budget
    /// when they are decoded.
    fn raw(&self, index: usize, what: &str, allowed: &[Type]) -> Result<Arc<Raw>, ErrorKind> {
        let (what, a, ct, ty) = self.header(index, what, allowed)?;
        if let Some(r) = self.cache.borrow().get(&index) {
            return Ok(r.clone());
        }
        let n = multiplicity(ty);
        let cs = comp_size(ct);
        let elem = n * cs;
        let count = a.count.0;
        let values = count.saturating_mul(n as u64);
        let buffer_bytes: u64 = self.buffers.iter().map(|b| b.len() as u64).sum();
        let cap = zero_filled_cap(buffer_bytes);
        if a.buffer_view.is_none() && count > cap {
            return Err(data(format!(
                "{what}: {count} elements without a buffer view (zeros), more than the \
                 {cap} the file's {buffer_bytes} buffer bytes allow (at least \
                 {MIN_ZERO_FILLED}, at most {MAX_ZERO_FILLED})"
            )));
        }
        // The view's bounds are checked before anything is allocated.
        let base = match a.buffer_view {
            Some(v) => {
                let (bytes, stride) = self.view(v.value(), &what)?;
                let offset = a.byte_offset.map_or(0, |o| o.0);
                Some(Self::elements(bytes, stride, offset, count, elem, &what)?)
            }
            None => None,
        };
        let len = usize::try_from(values).unwrap_or(usize::MAX);
        let what_values = format!("{what}: {count} elements of {ty:?}");
        let mut raw = if ct == ComponentType::U32 {
            Raw::U32(
                self.budget
                    .vec(what_values, len)
                    .map_err(|e| data(e.to_string()))?,
            )
        } else {
            Raw::F32(
                self.budget
                    .vec(what_values, len)
                    .map_err(|e| data(e.to_string()))?,
            )
        };
        match base {
            Some(it) => {
                for e in it {
                    for c in e.chunks_exact(cs) {
                        raw.push(component(c, ct));
                    }
                }
            }
            None => raw.zeros(len),
        }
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
            let indices = Self::elements(ib, None, s.indices.byte_offset.0, sc, ics, &what)?
                .map(|b| component(b, ict) as u64);
            let (vb, _) = self.view(s.values.buffer_view.value(), &what)?;
            let values = Self::elements(vb, None, s.values.byte_offset.0, sc, elem, &what)?;
            for (i, v) in indices.zip(values) {
                if i >= count {
                    return Err(data(format!(
                        "{what}: sparse index {i} is beyond its {count} elements"
                    )));
                }
                let at = i as usize * n;
                for (k, c) in v.chunks_exact(cs).enumerate() {
                    raw.set(at + k, component(c, ct));
                }
            }
        }
        let raw = Arc::new(raw);
        self.cache.borrow_mut().insert(index, raw.clone());
        Ok(raw)
    }

    /// Reads a float attribute (floats, or integers normalised when the
    /// accessor says `normalized`, or taken as they are otherwise, as
    /// `KHR_mesh_quantization` allows) and maps each element's components
    /// with `f` (so the caller's vector is the only copy made). Returns the
    /// component count per element and the mapped elements; the elements
    /// are charged to the budget (`size_of::<T>()` each), since the caller
    /// keeps them.
    pub(crate) fn elements_as<T>(
        &self,
        index: usize,
        what: &str,
        allowed: &[Type],
        mut f: impl FnMut(&[f32]) -> T,
    ) -> Result<(usize, Vec<T>), ErrorKind> {
        let raw = self.raw(index, what, allowed)?;
        let (what, a, ct, ty) = self.header(index, what, allowed)?;
        let n = multiplicity(ty);
        let count = raw.len() / n;
        let mut out: Vec<T> = self
            .budget
            .vec(format!("{what}: {count} elements"), count)
            .map_err(|e| data(e.to_string()))?;
        let norm = |x: f64| {
            if a.normalized {
                normalize(x, ct) as f32
            } else {
                x as f32
            }
        };
        let mut buf = [0f32; 16];
        match &*raw {
            Raw::F32(v) => {
                for c in v.chunks_exact(n) {
                    for (b, &x) in buf.iter_mut().zip(c) {
                        *b = if a.normalized { norm(f64::from(x)) } else { x };
                    }
                    out.push(f(&buf[..n]));
                }
            }
            Raw::U32(v) => {
                for c in v.chunks_exact(n) {
                    for (b, &x) in buf.iter_mut().zip(c) {
                        *b = norm(f64::from(x));
                    }
                    out.push(f(&buf[..n]));
                }
            }
        }
        Ok((n, out))
    }

    /// [`Reader::elements_as`] giving the components as they are, all in
    /// one vector.
    #[cfg(test)]
    pub(crate) fn floats(
        &self,
        index: usize,
        what: &str,
        allowed: &[Type],
    ) -> Result<(usize, Vec<f32>), ErrorKind> {
        let (n, v) = self.elements_as(index, what, allowed, <[f32]>::to_vec)?;
        Ok((n, v.concat()))
    }

    /// Reads an index accessor (scalar, unsigned integers); the indices
    /// are charged to the budget (4 bytes each), since the caller keeps
    /// them.
    pub(crate) fn indices(&self, index: usize) -> Result<Vec<u32>, ErrorKind> {
        let raw = self.raw(index, "indices", &[Type::Scalar])?;
        let (what, _, ct, _) = self.header(index, "indices", &[Type::Scalar])?;
        if !matches!(
            ct,
            ComponentType::U8 | ComponentType::U16 | ComponentType::U32
        ) {
            return Err(data(format!(
                "{what}: component type {ct:?}, not an unsigned integer"
            )));
        }
        let mut out: Vec<u32> = self
            .budget
            .vec(format!("{what}: {} indices", raw.len()), raw.len())
            .map_err(|e| data(e.to_string()))?;
        match &*raw {
            // Exact: 8- and 16-bit integers are exact in f32.
            Raw::F32(v) => out.extend(v.iter().map(|&x| x as u32)),
            Raw::U32(v) => out.extend_from_slice(v),
        }
        Ok(out)
    }
}

/// An accessor's decoded component values: `u32` components as they are,
/// every other type (f32, and 8- and 16-bit integers, which f32 holds
/// exactly) as `f32`.
#[derive(Debug)]
pub(crate) enum Raw {
    F32(Vec<f32>),
    U32(Vec<u32>),
}

impl Raw {
    fn len(&self) -> usize {
        match self {
            Self::F32(v) => v.len(),
            Self::U32(v) => v.len(),
        }
    }

    fn push(&mut self, x: f64) {
        match self {
            Self::F32(v) => v.push(x as f32),
            Self::U32(v) => v.push(x as u32),
        }
    }

    fn set(&mut self, at: usize, x: f64) {
        match self {
            Self::F32(v) => v[at] = x as f32,
            Self::U32(v) => v[at] = x as u32,
        }
    }

    /// `len` zeros (the vector was reserved to hold them).
    fn zeros(&mut self, len: usize) {
        match self {
            Self::F32(v) => v.resize(len, 0.0),
            Self::U32(v) => v.resize(len, 0),
        }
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
        let r = Reader::new(&root, &buffers, &budget);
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
    fn zero_filled_accessors_are_bounded_by_the_buffers() {
        assert_eq!(zero_filled_cap(64), MIN_ZERO_FILLED);
        assert_eq!(zero_filled_cap(1 << 20), 1 << 20);
        assert_eq!(zero_filled_cap(u64::MAX), MAX_ZERO_FILLED);
    }

    #[test]
    fn normalisation_follows_the_spec() {
        assert_eq!(normalize(-128.0, ComponentType::I8), -1.0);
        assert_eq!(normalize(127.0, ComponentType::I8), 1.0);
        assert_eq!(normalize(-32768.0, ComponentType::I16), -1.0);
        assert_eq!(normalize(65535.0, ComponentType::U16), 1.0);
    }
}
