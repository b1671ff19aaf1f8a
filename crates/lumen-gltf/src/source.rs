//! Buffers and images: data URIs, GLB chunks and files next to the model,
//! under lumen's URI policy.
//!
//! The policy: a URI is either a `data:` URI (base64 or percent-encoded) or
//! a *relative* reference resolved against the model's folder. Anything that
//! could leave that folder is refused rather than followed: other schemes
//! (`file:`, `http:`, Windows drive letters), absolute paths, `..`
//! components, and (checked after resolution, so symbolic links count too)
//! any path whose canonical form is not inside the folder's canonical form.

use std::path::{Component, Path, PathBuf};

use gltf::json;
use lumen_math::budget::Budget;

use crate::error::{ErrorKind, data};

/// Percent-decodes `s` (`%20` to a space); a `%` not followed by two hex
/// digits is kept as is.
pub(crate) fn percent_decode(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push(h * 16 + l);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    out
}

fn hex(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'a'..=b'f' => Some(c - b'a' + 10),
        b'A'..=b'F' => Some(c - b'A' + 10),
        _ => None,
    }
}

/// Whether `uri` is a `data:` URI (without decoding it).
pub(crate) fn is_data_uri(uri: &str) -> bool {
    uri.get(..5)
        .is_some_and(|p| p.eq_ignore_ascii_case("data:"))
}

/// Decodes a `data:[<media type>][;base64],<data>` URI, or returns `None`
/// when `uri` is not a data URI.
pub(crate) fn decode_data_uri(uri: &str) -> Option<Result<Vec<u8>, String>> {
    let rest = uri
        .get(..5)
        .filter(|p| p.eq_ignore_ascii_case("data:"))
        .map(|_| &uri[5..])?;
    let Some((header, payload)) = rest.split_once(',') else {
        return Some(Err("data URI without a comma".into()));
    };
    if header.to_ascii_lowercase().ends_with(";base64") {
        let cleaned: Vec<u8> = payload
            .bytes()
            .filter(|c| !c.is_ascii_whitespace())
            .collect();
        Some(base64::decode(cleaned).map_err(|e| format!("bad base64 in data URI: {e}")))
    } else {
        Some(Ok(percent_decode(payload)))
    }
}

/// The file a relative URI refers to, under the policy in the module docs
/// (the canonical-path check is done by [`read_file_uri`]).
pub(crate) fn resolve_relative(uri: &str, base: Option<&Path>) -> Result<PathBuf, ErrorKind> {
    let refuse = |reason: &str| ErrorKind::UriRefused {
        uri: uri.to_owned(),
        reason: reason.to_owned(),
    };
    // A scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" before any
    // "/" (this also catches "C:\..." drive letters).
    if let Some(colon) = uri.find(':') {
        let scheme = &uri[..colon];
        if !scheme.is_empty()
            && !scheme.contains('/')
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        {
            return Err(refuse(
                "only data: URIs and paths relative to the model's folder are allowed",
            ));
        }
    }
    // Drop a query or fragment.
    let uri_path = uri.split(['?', '#']).next().unwrap_or("");
    let decoded = String::from_utf8(percent_decode(uri_path))
        .map_err(|_| refuse("the decoded path is not UTF-8"))?;
    if decoded.is_empty() {
        return Err(refuse("empty path"));
    }
    if decoded.contains('\0') {
        return Err(refuse("the path contains a NUL character"));
    }
    if decoded.starts_with('/') || decoded.starts_with('\\') {
        return Err(refuse("absolute paths are not allowed"));
    }
    let mut rel = PathBuf::new();
    for part in decoded.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => return Err(refuse("'..' would leave the model's folder")),
            p => rel.push(p),
        }
    }
    // Belt and braces: every component must be a plain name.
    if rel.components().any(|c| !matches!(c, Component::Normal(_))) || rel.as_os_str().is_empty() {
        return Err(refuse("not a plain relative path"));
    }
    let Some(base) = base else {
        return Err(refuse(
            "the model was loaded from memory without a base folder",
        ));
    };
    Ok(base.join(rel))
}

/// Reads the file a relative URI refers to, refusing it when its canonical
/// path is outside the canonical base folder (a symbolic link out).
pub(crate) fn read_file_uri(
    uri: &str,
    base: Option<&Path>,
    what: &str,
    budget: &Budget,
) -> Result<Vec<u8>, ErrorKind> {
    let path = resolve_relative(uri, base)?;
    let missing = |source| ErrorKind::MissingFile {
        what: what.to_owned(),
        uri: uri.to_owned(),
        path: path.clone(),
        source,
    };
    let canonical = path.canonicalize().map_err(missing)?;
    if let Some(base) = base
        && let Ok(cb) = base.canonicalize()
        && !canonical.starts_with(&cb)
    {
        return Err(ErrorKind::UriRefused {
            uri: uri.to_owned(),
            reason: format!(
                "it resolves to {}, outside the model's folder",
                canonical.display()
            ),
        });
    }
    // A FIFO or device named as a buffer or image would block or never
    // end: only a regular file is read, and its size is charged to the
    // budget before it is.
    lumen_render::input::read_file(&canonical, budget, &format!("{what} ({})", path.display()))
        .map_err(|m| data(format!("{what} {uri:?}: {m}")))
}

/// Reads data from a URI (data URI or relative file), charging `budget`
/// for the bytes before they are read or decoded (a data URI's decoded
/// size is at most its text's length).
pub(crate) fn read_uri(
    uri: &str,
    base: Option<&Path>,
    what: &str,
    budget: &Budget,
) -> Result<Vec<u8>, ErrorKind> {
    match decode_data_uri_charged(uri, budget, what) {
        Some(r) => r,
        None => read_file_uri(uri, base, what, budget),
    }
}

/// [`decode_data_uri`] after charging `budget` for the decoded bytes
/// and the copy of its text that is decoded (each at most as many bytes
/// as the URI has characters).
fn decode_data_uri_charged(
    uri: &str,
    budget: &Budget,
    what: &str,
) -> Option<Result<Vec<u8>, ErrorKind>> {
    if !is_data_uri(uri) {
        return None;
    }
    // The decoded bytes and the whitespace-free copy of the text decoded.
    if let Err(e) = budget.charge(format!("{what} (a data URI)"), 2 * uri.len() as u64) {
        return Some(Err(data(e.to_string())));
    }
    decode_data_uri(uri).map(|r| r.map_err(|e| data(format!("{what}: {e}"))))
}

/// Loads every buffer: the GLB binary chunk for a buffer without a URI
/// (the first one), data URIs, and files next to the model. Each must hold
/// at least `byteLength` bytes (a longer one is truncated to it).
pub(crate) fn load_buffers(
    root: &json::Root,
    blob: Option<Vec<u8>>,
    base: Option<&Path>,
    budget: &Budget,
) -> Result<Vec<Vec<u8>>, ErrorKind> {
    let mut blob = blob;
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        let what = format!("buffer {i}");
        let mut bytes = match &b.uri {
            Some(uri) => read_uri(uri, base, &what, budget)?,
            None => blob.take().ok_or_else(|| {
                data(format!(
                    "{what} has no uri and there is no (unused) GLB binary chunk for it"
                ))
            })?,
        };
        let len = usize::try_from(b.byte_length.0).map_err(|_| {
            data(format!(
                "{what}: byteLength {} is too large",
                b.byte_length.0
            ))
        })?;
        if bytes.len() < len {
            return Err(data(format!(
                "{what} holds {} bytes but its byteLength is {len} (truncated file?)",
                bytes.len()
            )));
        }
        bytes.truncate(len);
        out.push(bytes);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_uris_resolve_and_escapes_are_refused() {
        let base = Path::new("/models/box");
        assert_eq!(
            resolve_relative("tex/a%20b.png", Some(base)).unwrap(),
            base.join("tex").join("a b.png")
        );
        assert_eq!(
            resolve_relative("./a.bin", Some(base)).unwrap(),
            base.join("a.bin")
        );
        for bad in [
            "../secret.bin",
            "a/../../b.bin",
            "%2e%2e/x.bin",
            "/etc/passwd",
            "\\\\server\\share",
            "file:///etc/passwd",
            "http://example.com/a.bin",
            "C:\\Windows\\a.bin",
            "",
            "a\\..\\..\\b",
        ] {
            let e = resolve_relative(bad, Some(base)).unwrap_err();
            assert!(matches!(e, ErrorKind::UriRefused { .. }), "{bad}: {e}");
        }
        assert!(matches!(
            resolve_relative("a.bin", None),
            Err(ErrorKind::UriRefused { .. })
        ));
    }

    #[test]
    fn data_uris_decode() {
        assert_eq!(
            decode_data_uri("data:application/octet-stream;base64,AAEC").unwrap(),
            Ok(vec![0, 1, 2])
        );
        assert_eq!(decode_data_uri("DATA:,a%20b").unwrap(), Ok(b"a b".to_vec()));
        assert!(decode_data_uri("data:;base64,@@@").unwrap().is_err());
        assert!(decode_data_uri("data:nocomma").unwrap().is_err());
        assert!(decode_data_uri("box.bin").is_none());
        assert_eq!(percent_decode("%4"), b"%4".to_vec());
        assert_eq!(percent_decode("%41%zz"), b"A%zz".to_vec());
    }
}
