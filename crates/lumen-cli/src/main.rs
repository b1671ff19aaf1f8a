//! The `lumen` command.
//!
//! Placeholder: only declares the picture-composition modules until the real
//! command line lands.

mod font;
mod plot;
mod sheet;

fn main() {}
