//! What `lumen batch` renders: inputs from files, directories and
//! manifests, each with its output key (the path relative to its input
//! root), per-file options, and a deterministic share for `--shard`.

use std::path::{Component, Path, PathBuf};

use serde::Deserialize;

use crate::cli::{INPUT_EXTENSIONS, ShadingArg, parse_size};

/// Options of one input that a JSON-lines manifest may set (each overrides
/// the command line's).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `"size": "WxH"` or `[W, H]`.
    pub size: Option<(u32, u32)>,
    /// `"shading": "gouraud"` (the names of `--shading`).
    pub shading: Option<ShadingArg>,
    /// `"views": N`.
    pub views: Option<u32>,
    /// `"elevation": degrees`.
    pub elevation: Option<f32>,
    /// `"ssaa": 1..4`.
    pub ssaa: Option<u32>,
}

/// One model to render.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The file to load.
    pub path: PathBuf,
    /// Its path relative to its input root with `/` separators: names its
    /// output directory and decides its shard.
    pub key: String,
    /// Per-file options from a manifest.
    pub overrides: Overrides,
}

/// An input that could not be expanded (a missing path, a bad manifest
/// line): reported as an error line, never fatal.
#[derive(Clone, Debug, PartialEq)]
pub struct BadInput {
    /// The path (or `manifest:line`).
    pub path: PathBuf,
    /// Its output key, for the report.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// Whether `path` has an extension lumen reads ([`INPUT_EXTENSIONS`]).
#[must_use]
pub fn is_model(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| INPUT_EXTENSIONS.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

/// Whether `path` is a manifest (`.txt`: one path per line; `.jsonl`: one
/// JSON object per line).
#[must_use]
pub fn is_manifest(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("txt") || e.eq_ignore_ascii_case("jsonl"))
}

/// A relative path as a key: `/`-separated normal components; `..`
/// becomes `__` and a root or prefix is dropped, so that a key never leaves
/// the output directory.
#[must_use]
pub fn key_of(rel: &Path) -> String {
    let parts: Vec<String> = rel
        .components()
        .filter_map(|c| match c {
            Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
            Component::ParentDir => Some("__".to_owned()),
            Component::CurDir | Component::RootDir | Component::Prefix(_) => None,
        })
        .collect();
    parts.join("/")
}

/// Expands the command line's inputs, in the order given (directories
/// sorted). A file is its own root (its key is its file name); a directory
/// is searched recursively for [`INPUT_EXTENSIONS`] (keys relative to it);
/// a manifest lists paths relative to its own directory (keys as written).
/// Any other file is a job too, so that its error is reported (an unknown
/// extension is the loader's error).
#[must_use]
pub fn expand(inputs: &[PathBuf]) -> (Vec<Job>, Vec<BadInput>) {
    let mut jobs = Vec::new();
    let mut bad = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut found = Vec::new();
            walk(input, &mut found, &mut bad);
            found.sort();
            for path in found {
                let rel = path.strip_prefix(input).unwrap_or(&path);
                jobs.push(Job {
                    key: key_of(rel),
                    path,
                    overrides: Overrides::default(),
                });
            }
        } else if is_manifest(input) {
            read_manifest(input, &mut jobs, &mut bad);
        } else {
            let name = input
                .file_name()
                .map_or_else(|| key_of(input), |n| n.to_string_lossy().into_owned());
            jobs.push(Job {
                path: input.clone(),
                key: name,
                overrides: Overrides::default(),
            });
        }
    }
    (jobs, bad)
}

fn walk(dir: &Path, found: &mut Vec<PathBuf>, bad: &mut Vec<BadInput>) {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) => {
            bad.push(BadInput {
                path: dir.to_path_buf(),
                key: key_of(dir),
                message: format!("cannot read the directory: {e}"),
            });
            return;
        }
    };
    for entry in entries.flatten() {
        let path = entry.path();
        // Follows symbolic links to files, not to directories (no cycles).
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir {
            walk(&path, found, bad);
        } else if is_model(&path) {
            found.push(path);
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestLine {
    path: PathBuf,
    size: Option<SizeValue>,
    shading: Option<String>,
    views: Option<u32>,
    elevation: Option<f32>,
    ssaa: Option<u32>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum SizeValue {
    Text(String),
    Pair([u32; 2]),
}

fn read_manifest(manifest: &Path, jobs: &mut Vec<Job>, bad: &mut Vec<BadInput>) {
    let text = match std::fs::read_to_string(manifest) {
        Ok(t) => t,
        Err(e) => {
            bad.push(BadInput {
                path: manifest.to_path_buf(),
                key: key_of(manifest),
                message: format!("cannot read the manifest: {e}"),
            });
            return;
        }
    };
    let base = manifest.parent().unwrap_or(Path::new(""));
    let json = manifest
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("jsonl"));
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let here = PathBuf::from(format!("{}:{}", manifest.display(), i + 1));
        let parsed = if json {
            parse_json_line(line)
        } else {
            Ok((PathBuf::from(line), Overrides::default()))
        };
        match parsed {
            Ok((rel, overrides)) => jobs.push(Job {
                path: base.join(&rel),
                key: key_of(&rel),
                overrides,
            }),
            Err(message) => bad.push(BadInput {
                key: key_of(&here),
                path: here,
                message,
            }),
        }
    }
}

/// Parses one JSON line of a manifest: `{"path": "a.glb", "size": "WxH" or
/// [W, H], "shading": "flat", "views": 4, "elevation": 30, "ssaa": 2}`,
/// every key but `path` optional, and values checked as the command line's.
///
/// # Errors
/// A message naming the key that is wrong.
pub fn parse_json_line(line: &str) -> Result<(PathBuf, Overrides), String> {
    let m: ManifestLine =
        serde_json::from_str(line).map_err(|e| format!("bad manifest line: {e}"))?;
    let size = match m.size {
        None => None,
        Some(SizeValue::Text(s)) => Some(parse_size(&s).map_err(|e| format!("size: {e}"))?),
        Some(SizeValue::Pair([w, h])) => {
            Some(parse_size(&format!("{w}x{h}")).map_err(|e| format!("size: {e}"))?)
        }
    };
    let shading = match m.shading {
        None => None,
        Some(s) => Some(
            <ShadingArg as clap::ValueEnum>::from_str(&s, true)
                .map_err(|_| format!("shading: unknown value {s:?}"))?,
        ),
    };
    if let Some(v) = m.views {
        check_views(v)?;
    }
    if let Some(e) = m.elevation
        && !(-90.0..=90.0).contains(&e)
    {
        return Err(format!("elevation: {e} is not -90 to 90 degrees"));
    }
    if let Some(s) = m.ssaa
        && !(1..=4).contains(&s)
    {
        return Err(format!("ssaa: {s} is not 1 to 4"));
    }
    Ok((
        m.path,
        Overrides {
            size,
            shading,
            views: m.views,
            elevation: m.elevation,
            ssaa: m.ssaa,
        },
    ))
}

/// The most views per model.
pub const MAX_VIEWS: u32 = 3600;

/// Checks a view count: 1 to [`MAX_VIEWS`].
///
/// # Errors
/// A message with the range.
pub fn check_views(v: u32) -> Result<u32, String> {
    if (1..=MAX_VIEWS).contains(&v) {
        Ok(v)
    } else {
        Err(format!("views: {v} is not 1 to {MAX_VIEWS}"))
    }
}

/// FNV-1a, 64 bits, of `bytes`: `h = 14695981039346656037`, then for each
/// byte `h = (h xor byte) * 1099511628211` (mod 2^64).
///
/// Written here rather than taken from a crate because the value is part
/// of the `--shard` contract: it must never change with a dependency, a
/// Rust release or a platform (Rust's own hasher is randomised per process).
#[must_use]
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Whether the input with this key belongs to shard `k` of `n` (0-based):
/// `fnv1a64(key) mod n == k`. Every key is in exactly one shard.
#[must_use]
pub fn in_shard(key: &str, k: u32, n: u32) -> bool {
    n <= 1 || fnv1a64(key.as_bytes()) % u64::from(n) == u64::from(k)
}

/// Parses `--shard K/N`: `0 <= K < N`, `N` at least 1.
///
/// # Errors
/// A message saying what is wrong.
pub fn parse_shard(s: &str) -> Result<(u32, u32), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N such as 0/8 (K from 0 to N-1), got {s:?}"))?;
    let k: u32 = k
        .trim()
        .parse()
        .map_err(|_| format!("{k:?} is not a whole number"))?;
    let n: u32 = n
        .trim()
        .parse()
        .map_err(|_| format!("{n:?} is not a whole number"))?;
    if n == 0 || k >= n {
        return Err(format!(
            "shard {k}/{n}: K is 0-based and must be below N (N at least 1)"
        ));
    }
    Ok((k, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn fnv_matches_its_published_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn shard_arguments_are_checked() {
        assert_eq!(parse_shard("0/1"), Ok((0, 1)));
        assert_eq!(parse_shard("7/8"), Ok((7, 8)));
        assert!(parse_shard("8/8").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("1").is_err());
        assert!(parse_shard("-1/2").is_err());
    }

    #[test]
    fn keys_never_leave_the_output_directory() {
        assert_eq!(key_of(Path::new("a/b/c.glb")), "a/b/c.glb");
        assert_eq!(key_of(Path::new("/abs/c.glb")), "abs/c.glb");
        assert_eq!(key_of(Path::new("../up/./c.glb")), "__/up/c.glb");
    }

    #[test]
    fn json_lines_carry_checked_options() {
        let (p, o) = parse_json_line(
            r#"{"path": "a/b.glb", "size": [64, 32], "shading": "Gouraud", "views": 4}"#,
        )
        .unwrap();
        assert_eq!(p, PathBuf::from("a/b.glb"));
        assert_eq!(o.size, Some((64, 32)));
        assert_eq!(o.shading, Some(ShadingArg::Gouraud));
        assert_eq!(o.views, Some(4));
        assert_eq!(
            parse_json_line(r#"{"path": "x", "size": "8x9"}"#)
                .unwrap()
                .1
                .size,
            Some((8, 9))
        );
        for bad in [
            r#"{"size": "8x8"}"#,
            r#"{"path": "x", "size": "0x8"}"#,
            r#"{"path": "x", "shading": "glossy"}"#,
            r#"{"path": "x", "views": 0}"#,
            r#"{"path": "x", "colour": 1}"#,
            r#"{"path": "x", "ssaa": 9}"#,
            r#"not json"#,
        ] {
            assert!(parse_json_line(bad).is_err(), "{bad}");
        }
    }

    fn path_set() -> impl Strategy<Value = Vec<String>> {
        proptest::collection::btree_set(
            "[a-z0-9_]{1,6}(/[a-zA-Z0-9_. -]{1,8}){0,3}\\.(glb|gltf|toml)",
            0..60,
        )
        .prop_map(|s| s.into_iter().collect())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Every input is in exactly one shard, for N = 1 to 8.
        #[test]
        fn shards_partition_the_inputs(keys in path_set()) {
            for n in 1..=8u32 {
                let mut count = vec![0usize; keys.len()];
                for k in 0..n {
                    for (i, key) in keys.iter().enumerate() {
                        if in_shard(key, k, n) {
                            count[i] += 1;
                        }
                    }
                }
                prop_assert!(count.iter().all(|&c| c == 1), "n = {}: {:?}", n, count);
            }
        }
    }
}
