//! The files the page may open: everything under `--root` (after resolving
//! symlinks), plus the file given on the command line and the models a
//! scene file beside it refers to.
//!
//! A path from the page is refused unless it is relative, made only of
//! plain names (no `..`, no `.`, no drive or root), and its canonical form
//! (symlinks resolved) still lies under the canonical root. The listing
//! applies the same rule to each entry, so a symlink that points out of the
//! root is neither listed nor opened.

use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};

/// File extensions the page can open.
pub const EXTENSIONS: [&str; 3] = ["toml", "gltf", "glb"];
/// The most files listed.
pub const MAX_LISTED: usize = 2000;
/// How deep the listing descends below the root.
pub const MAX_DEPTH: usize = 6;

/// Where files may come from.
#[derive(Clone, Debug)]
pub struct Files {
    root: PathBuf,
    argument: Option<PathBuf>,
}

impl Files {
    /// The files under `root`, and `argument` (the command line's file).
    ///
    /// # Errors
    /// The root or the argument does not exist (a message naming it).
    pub fn new(root: &Path, argument: Option<&Path>) -> Result<Self, String> {
        let root = root
            .canonicalize()
            .map_err(|e| format!("{}: {e}", root.display()))?;
        if !root.is_dir() {
            return Err(format!("{}: not a directory", root.display()));
        }
        let argument = match argument {
            None => None,
            Some(a) => {
                let c = a
                    .canonicalize()
                    .map_err(|e| format!("{}: {e}", a.display()))?;
                if !c.is_file() {
                    return Err(format!("{}: not a file", a.display()));
                }
                if !has_extension(&c) {
                    return Err(format!(
                        "{}: not a .toml scene file or a .gltf/.glb model",
                        a.display()
                    ));
                }
                Some(c)
            }
        };
        Ok(Self { root, argument })
    }

    /// The canonical root.
    #[must_use]
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The command line's file, canonical, if one was given.
    #[must_use]
    pub fn argument(&self) -> Option<&Path> {
        self.argument.as_deref()
    }

    /// The canonical path of `relative` under the root.
    ///
    /// # Errors
    /// The path is empty, absolute, has a `..`, `.`, root or drive
    /// component, does not exist, is not a file of a known extension, or
    /// resolves (through symlinks) outside the root.
    pub fn resolve(&self, relative: &str) -> Result<PathBuf, String> {
        if relative.is_empty() || relative.len() > 4096 || relative.contains('\0') {
            return Err("the file name is empty, too long or has a NUL".into());
        }
        let p = Path::new(relative);
        if relative.starts_with(['/', '\\']) || p.is_absolute() {
            return Err(format!("\"{relative}\": absolute paths are refused"));
        }
        if !p.components().all(|c| matches!(c, Component::Normal(_)))
            || relative
                .split(['/', '\\'])
                .any(|s| s.is_empty() || s == "." || s == "..")
        {
            return Err(format!(
                "\"{relative}\": only plain names under the root are allowed (no `..` or `.`)"
            ));
        }
        let c = self
            .root
            .join(p)
            .canonicalize()
            .map_err(|_| format!("\"{relative}\": no such file under the root"))?;
        if !c.starts_with(&self.root) {
            return Err(format!("\"{relative}\": leads outside the root"));
        }
        if !c.is_file() || !has_extension(&c) {
            return Err(format!(
                "\"{relative}\": not a .toml scene file or a .gltf/.glb model"
            ));
        }
        Ok(c)
    }

    /// Whether a model file a scene refers to may be read: its canonical
    /// path lies under the root or beside the command line's file.
    #[must_use]
    pub fn may_read(&self, path: &Path) -> bool {
        let Ok(c) = path.canonicalize() else {
            return false;
        };
        c.starts_with(&self.root)
            || self
                .argument
                .as_deref()
                .and_then(Path::parent)
                .is_some_and(|d| c.starts_with(d))
    }

    /// The openable files under the root, `/`-separated and sorted, at most
    /// [`MAX_LISTED`], at most [`MAX_DEPTH`] folders deep; hidden entries
    /// and `target` folders are skipped, and so is every entry whose
    /// canonical path leaves the root.
    #[must_use]
    pub fn list(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut seen = HashSet::new();
        self.walk(&self.root.clone(), String::new(), 0, &mut seen, &mut out);
        out.sort();
        out
    }

    fn walk(
        &self,
        dir: &Path,
        prefix: String,
        depth: usize,
        seen: &mut HashSet<PathBuf>,
        out: &mut Vec<String>,
    ) {
        let Ok(canonical) = dir.canonicalize() else {
            return;
        };
        if depth > MAX_DEPTH || !canonical.starts_with(&self.root) || !seen.insert(canonical) {
            return;
        }
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
        entries.sort_by_key(std::fs::DirEntry::file_name);
        for e in entries {
            if out.len() >= MAX_LISTED {
                return;
            }
            let Some(name) = e.file_name().to_str().map(str::to_owned) else {
                continue;
            };
            if name.starts_with('.') || name == "target" {
                continue;
            }
            let path = e.path();
            let Ok(c) = path.canonicalize() else { continue };
            if !c.starts_with(&self.root) {
                continue;
            }
            let rel = if prefix.is_empty() {
                name
            } else {
                format!("{prefix}/{name}")
            };
            if c.is_dir() {
                self.walk(&path, rel, depth + 1, seen, out);
            } else if c.is_file() && has_extension(&path) {
                out.push(rel);
            }
        }
    }
}

fn has_extension(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Whether `p` names a scene file (`.toml`) rather than a model.
#[must_use]
pub fn is_scene_file(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}
