//! Tutorial: one triangle with your own fragment shader.
//!
//! `cargo run -p lumen-raster --example own_shader [OUT.ppm]`
//!
//! The rasterizer interpolates any number of varyings per vertex (here 3:
//! the barycentric weights, one vertex each) perspective-correctly and calls
//! the shader for each covered pixel that passes the depth test; the shader
//! returns a linear RGBA colour or `None` to discard the pixel. This one
//! draws the weights as colours with a checkerboard cut out of them, then
//! prints the picture as text and writes it as a binary PPM (no image crate
//! needed).

use lumen_raster::{Fragment, RasterState, Renderer, Target, Vec4, Vertex};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = (48, 24);
    let mut target = Target::new(w, h)?;
    target.clear([0, 0, 0, 255], 1.0);
    // Clip-space positions (w = 1: no perspective), one weight per vertex.
    let vertices = [
        Vertex::new(Vec4::new(-0.9, -0.9, 0.0, 1.0), [1.0, 0.0, 0.0]),
        Vertex::new(Vec4::new(0.9, -0.9, 0.0, 1.0), [0.0, 1.0, 0.0]),
        Vertex::new(Vec4::new(0.0, 0.9, 0.0, 1.0), [0.0, 0.0, 1.0]),
    ];
    // Your shader: any `Fn(&Fragment<N>) -> Option<[f32; 4]> + Sync`.
    let shader = |f: &Fragment<3>| {
        let [a, b, c] = f.varyings;
        let checker = ((a * 8.0) as i32 + (b * 8.0) as i32) % 2 == 0;
        checker.then_some([a, b, c, 1.0])
    };
    let stats = Renderer::new().draw(&mut target, &RasterState::default(), &vertices, &shader);
    println!("{stats:?}");
    for y in 0..h {
        let row: String = (0..w)
            .map(|x| match target.pixel(x, y) {
                Some([0, 0, 0, _]) | None => ' ',
                Some([r, g, b, _]) if r >= g && r >= b => 'r',
                Some([_, g, b, _]) if g >= b => 'g',
                Some(_) => 'b',
            })
            .collect();
        println!("|{row}|");
    }
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "own_shader.ppm".into());
    let mut ppm = format!("P6\n{w} {h}\n255\n").into_bytes();
    for px in target.color() {
        ppm.extend_from_slice(&px[..3]);
    }
    std::fs::write(&out, ppm)?;
    println!("wrote {out}");
    Ok(())
}
