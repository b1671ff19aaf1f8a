//! The `lumen` command's library: the lecture's figures as scenes (the
//! built-in demo and the gallery), the command line, and safe output.
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! the top rung: the `lumen` command, on `lumen-render` and `lumen-gltf`.
//!
//! The binary (`src/main.rs`) only installs a panic hook and calls
//! [`cli::main_with_args`]. Everything it draws is here, so that the
//! golden-image tests can render the gallery at a small size:
//!
//! ```
//! use lumen_render_cli::figures::{GALLERY, Look};
//!
//! let fig = &GALLERY[0];
//! assert_eq!(fig.file, "01-terms.png");
//! let img = fig.render(&Look::new(32, 1)).unwrap();
//! // Four 32-pixel panels side by side, with labels and a caption.
//! assert!(img.width() > 4 * 32 && img.height() > 32);
//! ```
//!
//! Commands (see `lumen --help`):
//!
//! - `lumen` (no arguments): the demo, a contact sheet of the lecture's key
//!   figures, written to `lumen-demo.png` in the current directory;
//! - `lumen render SCENE -o out.png [...]`: a `.toml` scene file or a
//!   `.gltf`/`.glb` model;
//! - `lumen info FILE`: what a scene file or model holds;
//! - `lumen batch INPUT... -o DIR [--views N] [--depth npy]`: many models
//!   and views with a report ([`batch`]);
//! - `lumen serve [FILE] [--root DIR]`: the lecture as a live page
//!   ([`serve`], the `lumen-serve` crate);
//! - `lumen gallery -o DIR`: each figure of the lecture as its own captioned
//!   PNG ([`figures::GALLERY`]) and an index, `DIR/README.md`.
//!
//! Errors name the file and what is wrong and exit non-zero; outputs are
//! written atomically ([`output::write_atomic`]) and never over an input
//! ([`output::check_not_input`]); sizes are checked before anything is
//! allocated ([`cli::check_size`]).

pub mod batch;
pub mod cli;
pub mod figures;
pub mod guard_args;
pub mod output;
pub mod process;

mod meshes;
pub mod pbr_args;
pub mod serve;

mod font;
mod plot;
mod sheet;
pub mod shots;
pub mod traced;
