//! Each crate's front-page example (the first code block of its `lib.rs`
//! docs) compiles in a new project that depends on that crate alone, by
//! path, as a user who read only that crate's docs would write it.
//!
//! One scratch cargo project per crate under `target/single-crate-examples/`
//! (each its own workspace, with the workspace's `Cargo.lock` copied in so
//! that no newer versions are needed), checked with `cargo check --offline`
//! into one shared target directory. Checking, not building, keeps it fast.
//! When cargo cannot run offline here (no cached registry), the test skips
//! with a message, except in CI (`CI` set), where that is a failure.

use std::path::PathBuf;
use std::process::Command;

/// Every library crate: (package, folder under `crates/`).
const CRATES: &[&str] = &[
    "lumen-math",
    "lumen-light",
    "lumen-raster",
    "lumen-shade",
    "lumen-render",
    "lumen-gltf",
    "lumen-meshio",
    "lumen-trace",
    "lumen-serve",
    "lumen-render-cli",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The first Rust code block of the `//!` docs of `lib_rs`, with rustdoc's
/// hidden-line markers (`# `) removed.
fn front_page_example(lib_rs: &str) -> Option<String> {
    first_rust_block(lib_rs.lines().filter_map(|l| {
        let doc = l.strip_prefix("//!")?;
        Some(doc.strip_prefix(' ').unwrap_or(doc))
    }))
}

/// The first Rust code block of a Markdown file (a crate's README).
fn readme_example(readme: &str) -> Option<String> {
    first_rust_block(readme.lines())
}

/// The first code block (of Rust: fence info empty or `rust`) of `lines`.
fn first_rust_block<'a>(lines: impl Iterator<Item = &'a str>) -> Option<String> {
    let mut code = None::<Vec<String>>;
    // Inside a block of another language (```text).
    let mut other = false;
    for doc in lines {
        match &mut code {
            None => {
                if let Some(info) = doc.trim().strip_prefix("```") {
                    if other {
                        other = false;
                    } else if info.is_empty() || info == "rust" {
                        code = Some(Vec::new());
                    } else {
                        other = true;
                    }
                }
            }
            Some(lines) => {
                if doc.trim() == "```" {
                    return Some(lines.join("\n"));
                }
                let l = if doc.trim() == "#" {
                    ""
                } else {
                    doc.strip_prefix("# ").unwrap_or(doc)
                };
                lines.push(l.to_owned());
            }
        }
    }
    None
}

/// The example as a program, wrapped as rustdoc does: in a closure (so that
/// `?` works when it ends with `Ok::<(), E>(())`) inside `main`.
fn program(example: &str) -> String {
    if example.contains("fn main") {
        return example.to_owned();
    }
    format!("#![allow(unused)]\nfn main() {{\n    let _ = (|| {{\n{example}\n    }})();\n}}\n")
}

#[test]
fn front_page_examples_compile_with_one_dependency() {
    let root = root();
    let scratch = root.join("target/single-crate-examples");
    let lock = std::fs::read(root.join("Cargo.lock")).expect("the workspace's Cargo.lock");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let in_ci = std::env::var_os("CI").is_some();
    let mut failures = Vec::new();
    let mut examples = Vec::new();
    for name in CRATES {
        let dir = root.join("crates").join(name);
        let lib_rs = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap();
        let example = front_page_example(&lib_rs)
            .unwrap_or_else(|| panic!("{name}: lib.rs has no front-page example"));
        examples.push((*name, "lib", example));
        let readme = std::fs::read_to_string(dir.join("README.md"))
            .unwrap_or_else(|e| panic!("{name}: no README.md: {e}"));
        // The command's README shows shell lines, not Rust.
        if let Some(example) = readme_example(&readme) {
            examples.push((*name, "readme", example));
        }
    }
    for (name, source, example) in examples {
        let dir = root.join("crates").join(name);
        let project = scratch.join(format!("{name}-{source}"));
        std::fs::create_dir_all(project.join("src")).unwrap();
        std::fs::write(
            project.join("Cargo.toml"),
            format!(
                "[package]\nname = \"example-{name}-{source}\"\nversion = \"0.0.0\"\nedition = \"2024\"\n\
                 publish = false\n\n[dependencies]\n{name} = {{ path = {:?} }}\n\n\
                 # Its own workspace, not a member of lumen's.\n[workspace]\n",
                dir.display().to_string()
            ),
        )
        .unwrap();
        std::fs::write(project.join("Cargo.lock"), &lock).unwrap();
        std::fs::write(project.join("src/main.rs"), program(&example)).unwrap();
        let out = match Command::new(&cargo)
            .args(["check", "--offline", "--quiet", "--manifest-path"])
            .arg(project.join("Cargo.toml"))
            .env("CARGO_TARGET_DIR", scratch.join("target"))
            .output()
        {
            Ok(out) => out,
            Err(e) if !in_ci => {
                eprintln!("single_crate_examples: cannot run {cargo} ({e}); skipping");
                return;
            }
            Err(e) => panic!("cannot run {cargo}: {e}"),
        };
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() {
            let offline = stderr.contains("--offline") || stderr.contains("offline mode");
            if offline && !in_ci {
                eprintln!(
                    "single_crate_examples: cargo cannot resolve {name}'s dependencies offline \
                     here; skipping:\n{stderr}"
                );
                return;
            }
            failures.push(format!(
                "{name}'s {source} example ({}):\n{stderr}",
                project.display()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "front-page examples that do not compile with one dependency:\n{}",
        failures.join("\n")
    );
}

#[test]
fn example_extraction_strips_hidden_lines() {
    let md = "Text\n```sh\nls\n```\n```rust\nfn main() {}\n```\n";
    assert_eq!(readme_example(md).unwrap(), "fn main() {}");
    let lib = "//! Text.\n//!\n//! ```\n//! let a = 1;\n//! # let b = 2;\n//! #\n//! ```\n";
    assert_eq!(front_page_example(lib).unwrap(), "let a = 1;\nlet b = 2;\n");
    assert!(front_page_example("//! ```text\n//! no\n//! ```\n").is_none());
    let after_text = "//! ```text\nno\n//! ```\n//! ```\n//! yes();\n//! ```\n";
    assert_eq!(front_page_example(after_text).unwrap(), "yes();");
    assert!(program("fn main() {}").starts_with("fn main"));
}
