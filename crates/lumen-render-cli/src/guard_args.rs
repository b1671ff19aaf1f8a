//! The work cap of `lumen render`: `--max-overdraw` (the memory budget is
//! the global `--max-memory`).

use clap::Args;
use lumen_render::RenderOptions;

/// `--max-overdraw`.
#[derive(Clone, Copy, Debug, Default, Args)]
pub struct GuardArgs {
    /// The most times the triangles' screen boxes may cover the frame, an
    /// estimate of the rasterizer's pixel work made before drawing
    /// (default 1024; `inf` for no cap). A scene above it is refused.
    #[arg(long, value_name = "TIMES", value_parser = parse_overdraw)]
    pub max_overdraw: Option<f32>,
}

impl GuardArgs {
    /// Sets the options' cap when one was given.
    pub fn apply(&self, options: &mut RenderOptions) {
        if let Some(m) = self.max_overdraw {
            options.max_overdraw = m;
        }
    }
}

/// A positive number of times, or `inf`.
fn parse_overdraw(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if v > 0.0 && !v.is_nan() => Ok(v),
        _ => Err(format!("{s:?} is not a positive number (or inf)")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caps_parse() {
        assert_eq!(parse_overdraw("64"), Ok(64.0));
        assert_eq!(parse_overdraw("inf"), Ok(f32::INFINITY));
        assert!(parse_overdraw("0").is_err());
        assert!(parse_overdraw("-3").is_err());
        assert!(parse_overdraw("NaN").is_err());
        assert!(parse_overdraw("x").is_err());
    }
}
