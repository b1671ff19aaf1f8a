//! Where things are in the scene file's text: key paths (`light[1].cutoff`),
//! the span of a key path, the key path at a span, and line and column
//! numbers.
//!
//! The file is parsed once more into toml's spanned document tree
//! ([`DeTable`]), which keeps the byte range of every key and value. serde's
//! errors carry a byte range, which [`path_at`] turns into the key it belongs
//! to; the range checks done after deserialization know their key path, which
//! [`span_of`] turns into a byte range.

use std::fmt;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Seg {
    Key(String),
    Index(usize),
}

/// A key path from the document root, written as TOML would address it:
/// `light[1].cutoff`, `materials.red.back.shininess`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(super) struct KeyPath(Vec<Seg>);

impl KeyPath {
    /// The document root (the empty path).
    pub(super) fn root() -> Self {
        Self::default()
    }

    /// This path followed by the key `k`.
    pub(super) fn key(&self, k: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Key(k.to_owned()));
        p
    }

    /// This path followed by the array index `i`.
    pub(super) fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }

    /// True for the root.
    pub(super) fn is_root(&self) -> bool {
        self.0.is_empty()
    }
}

fn is_bare(k: &str) -> bool {
    !k.is_empty()
        && k.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) => {
                    if i > 0 {
                        f.write_str(".")?;
                    }
                    if is_bare(k) {
                        f.write_str(k)?;
                    } else {
                        write!(f, "\"{}\"", k.escape_default())?;
                    }
                }
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// The byte range of the deepest existing prefix of `path` in the document:
/// the value of the last key found (for a `[table]` or `[[array]]` element,
/// its header). `None` when not even the first key exists.
pub(super) fn span_of(doc: &Spanned<DeTable<'_>>, path: &KeyPath) -> Option<Range<usize>> {
    let mut span = None;
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    let mut array: Option<&toml::de::DeArray<'_>> = None;
    for seg in &path.0 {
        let next = match (seg, table, array) {
            (Seg::Key(k), Some(t), _) => match t.get(k.as_str()) {
                Some(v) => v,
                None => break,
            },
            (Seg::Index(i), _, Some(a)) => match a.get(*i) {
                Some(v) => v,
                None => break,
            },
            _ => break,
        };
        span = Some(next.span());
        (table, array) = match next.get_ref() {
            DeValue::Table(t) => (Some(t), None),
            DeValue::Array(a) => (None, Some(a)),
            _ => (None, None),
        };
    }
    span
}

/// The key path that the byte range `err` belongs to: the innermost key or
/// value whose range contains the start of `err` (ties go to the deeper
/// path). `None` when it lies outside every key and value.
pub(super) fn path_at(doc: &Spanned<DeTable<'_>>, err: &Range<usize>) -> Option<KeyPath> {
    let mut best: Option<(usize, KeyPath)> = None;
    visit_table(doc.get_ref(), &KeyPath::root(), err.start, &mut best);
    best.map(|(_, p)| p)
}

fn contains(span: &Range<usize>, at: usize) -> bool {
    span.start <= at && (at < span.end || at == span.start)
}

fn offer(best: &mut Option<(usize, KeyPath)>, span: &Range<usize>, path: &KeyPath) {
    let len = span.end.saturating_sub(span.start);
    let better = match best {
        None => true,
        Some((l, p)) => len < *l || (len == *l && path.0.len() > p.0.len()),
    };
    if better {
        *best = Some((len, path.clone()));
    }
}

fn visit_table(t: &DeTable<'_>, path: &KeyPath, at: usize, best: &mut Option<(usize, KeyPath)>) {
    for (k, v) in t.iter() {
        let p = path.key(k.get_ref());
        if contains(&k.span(), at) {
            offer(best, &k.span(), &p);
        }
        visit_value(v, &p, at, best);
    }
}

fn visit_value(
    v: &Spanned<DeValue<'_>>,
    path: &KeyPath,
    at: usize,
    best: &mut Option<(usize, KeyPath)>,
) {
    if contains(&v.span(), at) {
        offer(best, &v.span(), path);
    }
    match v.get_ref() {
        DeValue::Table(t) => visit_table(t, path, at, best),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                visit_value(e, &path.index(i), at, best);
            }
        }
        _ => {}
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text`
/// (clamped to the text, and back to a character boundary).
pub(super) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut off = offset.min(text.len());
    while !text.is_char_boundary(off) {
        off -= 1;
    }
    let before = &text[..off];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_print_as_toml_addresses() {
        let p = KeyPath::root().key("light").index(1).key("cutoff");
        assert_eq!(p.to_string(), "light[1].cutoff");
        let p = KeyPath::root().key("materials").key("a b").key("alpha");
        assert_eq!(p.to_string(), "materials.\"a b\".alpha");
        assert!(KeyPath::root().is_root());
    }

    #[test]
    fn spans_and_paths_round_trip() {
        let text =
            "[camera]\nfovy = 30\n\n[[light]]\nposition = [1, 2, 3]\n\n[[light]]\ncutoff = 95\n";
        let doc = DeTable::parse(text).unwrap();
        let p = KeyPath::root().key("light").index(1).key("cutoff");
        let s = span_of(&doc, &p).unwrap();
        assert_eq!(&text[s.clone()], "95");
        assert_eq!(line_col(text, s.start), (8, 10));
        assert_eq!(path_at(&doc, &s), Some(p));
        // A missing key falls back to its table.
        let s = span_of(&doc, &KeyPath::root().key("camera").key("near")).unwrap();
        assert_eq!(&text[s], "[camera]");
        assert_eq!(span_of(&doc, &KeyPath::root().key("render")), None);
    }

    #[test]
    fn line_col_clamps() {
        assert_eq!(line_col("ab\ncd", 100), (2, 3));
        assert_eq!(line_col("é", 1), (1, 1));
        assert_eq!(line_col("", 0), (1, 1));
    }
}
