//! A built-in bitmap font for captions, labels and plot ticks.
//!
//! Each glyph is 5 pixels wide and 9 tall on a fixed grid: rows 0..=6 hold the
//! capitals and digits (cap height 7, baseline under row 6), lowercase letters
//! have an x-height of 5 (rows 2..=6), and rows 7..=8 hold descenders (`g j p q y`,
//! `,` `;` `_`). The pen advances 6 pixels per character (one blank column between
//! glyphs) and 11 pixels per line (two blank rows between lines). `scale` blows
//! every font pixel up to a `scale`×`scale` block.
//!
//! The font covers printable ASCII (32..=126). Every other character (non-ASCII,
//! tab and other control characters) is drawn as a hollow box of one advance, so a
//! caption never loses a character silently; `\n` starts a new line and `\r` is
//! ignored (so CRLF text lays out like LF text).

use image::{Rgba, RgbaImage};

/// Width of a glyph in font pixels.
pub(crate) const GLYPH_WIDTH: u32 = 5;
/// Height of a glyph cell in font pixels, descenders included.
pub(crate) const GLYPH_HEIGHT: u32 = 9;
/// Horizontal pen advance per character in font pixels (glyph + 1 blank column).
pub(crate) const ADVANCE: u32 = 6;
/// Vertical pen advance per line in font pixels (glyph cell + 2 blank rows).
pub(crate) const LINE_HEIGHT: u32 = 11;

/// Number of glyphs: printable ASCII 32..=126 plus the box for unknown characters.
const GLYPH_COUNT: usize = 96;
/// Index of the box drawn for characters the font does not cover.
const UNKNOWN: usize = GLYPH_COUNT - 1;
/// Glyphs per band of [`BANDS`].
const PER_BAND: usize = 8;
/// Number of bands in [`BANDS`].
const BAND_COUNT: usize = GLYPH_COUNT / PER_BAND;

/// The glyph bitmaps, drawn as text: `#` is ink, `.` is blank. Each band holds eight
/// consecutive code points side by side (separated by one space), starting at 32;
/// the last slot (code point 127, DEL) is the box used for unknown characters.
const BANDS: [[&str; GLYPH_HEIGHT as usize]; BAND_COUNT] = [
    // space '!' '"' '#' '$' '%' '&' "'"
    [
        "..... ..#.. .#.#. .#.#. ..#.. ##... .##.. ..#..",
        "..... ..#.. .#.#. .#.#. .#### ##..# #..#. ..#..",
        "..... ..#.. .#.#. ##### #.#.. ...#. #.#.. ..#..",
        "..... ..#.. ..... .#.#. .###. ..#.. .#... .....",
        "..... ..#.. ..... ##### ..#.# .#... #.#.# .....",
        "..... ..... ..... .#.#. ####. #..## #..#. .....",
        "..... ..#.. ..... .#.#. ..#.. ...## .##.# .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // '(' ')' '*' '+' ',' '-' '.' '/'
    [
        "...#. .#... ..... ..... ..... ..... ..... .....",
        "..#.. ..#.. ..#.. ..#.. ..... ..... ..... ....#",
        ".#... ...#. #.#.# ..#.. ..... ..... ..... ...#.",
        ".#... ...#. .###. ##### ..... ##### ..... ..#..",
        ".#... ...#. #.#.# ..#.. ..... ..... ..... .#...",
        "..#.. ..#.. ..#.. ..#.. .##.. ..... .##.. #....",
        "...#. .#... ..... ..... .##.. ..... .##.. .....",
        "..... ..... ..... ..... ..#.. ..... ..... .....",
        "..... ..... ..... ..... .#... ..... ..... .....",
    ],
    // '0' '1' '2' '3' '4' '5' '6' '7'
    [
        ".###. ..#.. .###. ##### ...#. ##### ..##. #####",
        "#...# .##.. #...# ...#. ..##. #.... .#... ....#",
        "#..## ..#.. ....# ..#.. .#.#. ####. #.... ...#.",
        "#.#.# ..#.. ...#. ...#. #..#. ....# ####. ..#..",
        "##..# ..#.. ..#.. ....# ##### ....# #...# .#...",
        "#...# ..#.. .#... #...# ...#. #...# #...# .#...",
        ".###. .###. ##### .###. ...#. .###. .###. .#...",
        "..... ..... ..... ..... ..... ..... ..... .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // '8' '9' ':' ';' '<' '=' '>' '?'
    [
        ".###. .###. ..... ..... ...#. ..... .#... .###.",
        "#...# #...# .##.. .##.. ..#.. ..... ..#.. #...#",
        "#...# #...# .##.. .##.. .#... ##### ...#. ....#",
        ".###. .#### ..... ..... #.... ..... ....# ...#.",
        "#...# ....# .##.. .##.. .#... ##### ...#. ..#..",
        "#...# ...#. .##.. .##.. ..#.. ..... ..#.. .....",
        ".###. .##.. ..... ..#.. ...#. ..... .#... ..#..",
        "..... ..... ..... .#... ..... ..... ..... .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // '@' 'A' 'B' 'C' 'D' 'E' 'F' 'G'
    [
        ".###. .###. ####. .###. ###.. ##### ##### .###.",
        "#...# #...# #...# #...# #..#. #.... #.... #...#",
        "....# #...# #...# #.... #...# #.... #.... #....",
        ".##.# ##### ####. #.... #...# ####. ####. #.###",
        "#.#.# #...# #...# #.... #...# #.... #.... #...#",
        "#.#.# #...# #...# #...# #..#. #.... #.... #...#",
        ".###. #...# ####. .###. ###.. ##### #.... .####",
        "..... ..... ..... ..... ..... ..... ..... .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // 'H' 'I' 'J' 'K' 'L' 'M' 'N' 'O'
    [
        "#...# .###. ..### #...# #.... #...# #...# .###.",
        "#...# ..#.. ...#. #..#. #.... ##.## #...# #...#",
        "#...# ..#.. ...#. #.#.. #.... #.#.# ##..# #...#",
        "##### ..#.. ...#. ##... #.... #.#.# #.#.# #...#",
        "#...# ..#.. ...#. #.#.. #.... #...# #..## #...#",
        "#...# ..#.. #..#. #..#. #.... #...# #...# #...#",
        "#...# .###. .##.. #...# ##### #...# #...# .###.",
        "..... ..... ..... ..... ..... ..... ..... .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // 'P' 'Q' 'R' 'S' 'T' 'U' 'V' 'W'
    [
        "####. .###. ####. .#### ##### #...# #...# #...#",
        "#...# #...# #...# #.... ..#.. #...# #...# #...#",
        "#...# #...# #...# #.... ..#.. #...# #...# #...#",
        "####. #...# ####. .###. ..#.. #...# #...# #.#.#",
        "#.... #.#.# #.#.. ....# ..#.. #...# #...# #.#.#",
        "#.... #..#. #..#. ....# ..#.. #...# .#.#. #.#.#",
        "#.... .##.# #...# ####. ..#.. .###. ..#.. .#.#.",
        "..... ..... ..... ..... ..... ..... ..... .....",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // 'X' 'Y' 'Z' '[' '\\' ']' '^' '_'
    [
        "#...# #...# ##### .###. ..... .###. ..#.. .....",
        "#...# #...# ....# .#... #.... ...#. .#.#. .....",
        ".#.#. .#.#. ...#. .#... .#... ...#. #...# .....",
        "..#.. ..#.. ..#.. .#... ..#.. ...#. ..... .....",
        ".#.#. ..#.. .#... .#... ...#. ...#. ..... .....",
        "#...# ..#.. #.... .#... ....# ...#. ..... .....",
        "#...# ..#.. ##### .###. ..... .###. ..... .....",
        "..... ..... ..... ..... ..... ..... ..... #####",
        "..... ..... ..... ..... ..... ..... ..... .....",
    ],
    // '`' 'a' 'b' 'c' 'd' 'e' 'f' 'g'
    [
        ".#... ..... #.... ..... ....# ..... ..##. .....",
        "..#.. ..... #.... ..... ....# ..... .#..# .....",
        "...#. .###. #.##. .###. .##.# .###. .#... .####",
        "..... ....# ##..# #.... #..## #...# ###.. #...#",
        "..... .#### #...# #.... #...# ##### .#... #...#",
        "..... #...# #...# #...# #...# #.... .#... #...#",
        "..... .#### ####. .###. .#### .###. .#... .####",
        "..... ..... ..... ..... ..... ..... ..... ....#",
        "..... ..... ..... ..... ..... ..... ..... .###.",
    ],
    // 'h' 'i' 'j' 'k' 'l' 'm' 'n' 'o'
    [
        "#.... ..#.. ...#. #.... .##.. ..... ..... .....",
        "#.... ..... ..... #.... ..#.. ..... ..... .....",
        "#.##. .##.. ..##. #..#. ..#.. ##.#. #.##. .###.",
        "##..# ..#.. ...#. #.#.. ..#.. #.#.# ##..# #...#",
        "#...# ..#.. ...#. ##... ..#.. #.#.# #...# #...#",
        "#...# ..#.. ...#. #.#.. ..#.. #.#.# #...# #...#",
        "#...# .###. ...#. #..#. .###. #.#.# #...# .###.",
        "..... ..... #..#. ..... ..... ..... ..... .....",
        "..... ..... .##.. ..... ..... ..... ..... .....",
    ],
    // 'p' 'q' 'r' 's' 't' 'u' 'v' 'w'
    [
        "..... ..... ..... ..... .#... ..... ..... .....",
        "..... ..... ..... ..... .#... ..... ..... .....",
        "####. .#### #.##. .#### ###.. #...# #...# #...#",
        "#...# #...# ##..# #.... .#... #...# #...# #...#",
        "#...# #...# #.... .###. .#... #...# #...# #.#.#",
        "#...# #...# #.... ....# .#..# #..## .#.#. #.#.#",
        "####. .#### #.... ####. ..##. .##.# ..#.. .#.#.",
        "#.... ....# ..... ..... ..... ..... ..... .....",
        "#.... ....# ..... ..... ..... ..... ..... .....",
    ],
    // 'x' 'y' 'z' '{' '|' '}' '~' DEL
    [
        "..... ..... ..... ...#. ..#.. .#... ..... #####",
        "..... ..... ..... ..#.. ..#.. ..#.. ..... #...#",
        "#...# #...# ##### ..#.. ..#.. ..#.. .#... #...#",
        ".#.#. #...# ...#. .#... ..#.. ...#. #.#.# #...#",
        "..#.. #...# ..#.. ..#.. ..#.. ..#.. ...#. #...#",
        ".#.#. #...# .#... ..#.. ..#.. ..#.. ..... #...#",
        "#...# .#### ##### ...#. ..#.. .#... ..... #####",
        "..... ....# ..... ..... ..#.. ..... ..... .....",
        "..... .###. ..... ..... ..... ..... ..... .....",
    ],
];

/// The glyphs as bit rows: bit 4 is the leftmost column, bit 0 the rightmost.
static GLYPHS: [[u8; GLYPH_HEIGHT as usize]; GLYPH_COUNT] = parse_bands(&BANDS);

/// Turns [`BANDS`] into bit rows at compile time; malformed art is a compile error.
const fn parse_bands(
    bands: &[[&str; GLYPH_HEIGHT as usize]; BAND_COUNT],
) -> [[u8; GLYPH_HEIGHT as usize]; GLYPH_COUNT] {
    let w = GLYPH_WIDTH as usize;
    let mut out = [[0u8; GLYPH_HEIGHT as usize]; GLYPH_COUNT];
    let mut band = 0;
    while band < BAND_COUNT {
        let mut row = 0;
        while row < GLYPH_HEIGHT as usize {
            let line = bands[band][row].as_bytes();
            assert!(
                line.len() == PER_BAND * (w + 1) - 1,
                "band row has the wrong length"
            );
            let mut g = 0;
            while g < PER_BAND {
                let mut bits = 0u8;
                let mut col = 0;
                while col < w {
                    match line[g * (w + 1) + col] {
                        b'#' => bits |= 1 << (w - 1 - col),
                        b'.' => {}
                        _ => panic!("glyph art may only use '#' and '.'"),
                    }
                    col += 1;
                }
                out[band * PER_BAND + g][row] = bits;
                g += 1;
            }
            row += 1;
        }
        band += 1;
    }
    out
}

/// The bit rows of the glyph drawn for `c` (the box for characters outside 32..=126).
fn glyph(c: char) -> &'static [u8; GLYPH_HEIGHT as usize] {
    let code = c as u32;
    let index = if (32..=126).contains(&code) {
        (code - 32) as usize
    } else {
        UNKNOWN
    };
    &GLYPHS[index]
}

/// The characters of one line that take a glyph slot (`\r` takes none).
fn line_chars(line: &str) -> impl Iterator<Item = char> + '_ {
    line.chars().filter(|&c| c != '\r')
}

/// `scale` as used for drawing and measuring: 0 is treated as 1.
fn effective_scale(scale: u32) -> u32 {
    scale.max(1)
}

/// Width in pixels of the widest line of `text` at `scale`:
/// `(6·n − 1)·scale` for a line of `n` characters (no trailing gap), 0 for empty text.
/// Saturates at `u32::MAX`. `scale` 0 is treated as 1.
#[must_use]
pub(crate) fn text_width(text: &str, scale: u32) -> u32 {
    let s = u64::from(effective_scale(scale));
    let widest = text
        .split('\n')
        .map(|line| line_chars(line).count() as u64)
        .max()
        .unwrap_or(0);
    if widest == 0 {
        return 0;
    }
    let px = (widest.saturating_mul(u64::from(ADVANCE)) - 1).saturating_mul(s);
    u32::try_from(px).unwrap_or(u32::MAX)
}

/// Height in pixels of one line of glyphs at `scale`: `9·scale`, descenders included.
/// Saturates at `u32::MAX`. `scale` 0 is treated as 1. See [`block_height`] for
/// multi-line text and [`line_height`] for the pen advance between lines.
#[must_use]
pub(crate) fn text_height(scale: u32) -> u32 {
    GLYPH_HEIGHT.saturating_mul(effective_scale(scale))
}

/// Distance in pixels between the tops of consecutive lines at `scale`: `11·scale`.
/// Saturates at `u32::MAX`. `scale` 0 is treated as 1.
#[must_use]
pub(crate) fn line_height(scale: u32) -> u32 {
    LINE_HEIGHT.saturating_mul(effective_scale(scale))
}

/// Height in pixels of all lines of `text` at `scale`:
/// `(lines − 1)·line_height + text_height`, where `lines` counts the `\n`-separated
/// lines (empty text is one empty line, so this is never 0). Saturates at `u32::MAX`.
#[must_use]
pub(crate) fn block_height(text: &str, scale: u32) -> u32 {
    let lines = u32::try_from(text.split('\n').count()).unwrap_or(u32::MAX);
    (lines - 1)
        .saturating_mul(line_height(scale))
        .saturating_add(text_height(scale))
}

/// Blends `color` (straight, not premultiplied alpha) over `dst` with the given
/// `coverage` in 0..=1 (source-over): with `a = alpha·coverage`,
/// `out_alpha = a + dst_alpha·(1 − a)` and
/// `out_rgb = (rgb·a + dst_rgb·dst_alpha·(1 − a)) / out_alpha`.
/// Coverage outside 0..=1 is clamped; NaN coverage leaves `dst` unchanged.
pub(crate) fn blend_pixel(dst: &mut Rgba<u8>, color: [u8; 4], coverage: f32) {
    let coverage = if coverage.is_nan() {
        0.0
    } else {
        coverage.clamp(0.0, 1.0)
    };
    let a = f32::from(color[3]) / 255.0 * coverage;
    if a <= 0.0 {
        return;
    }
    if a >= 1.0 {
        dst.0 = color;
        return;
    }
    let da = f32::from(dst.0[3]) / 255.0;
    let out_a = a + da * (1.0 - a);
    for (d, &c) in dst.0.iter_mut().zip(&color).take(3) {
        let mixed = f32::from(c) * a + f32::from(*d) * da * (1.0 - a);
        *d = (mixed / out_a).round().clamp(0.0, 255.0) as u8;
    }
    dst.0[3] = (out_a * 255.0).round().clamp(0.0, 255.0) as u8;
}

/// Blends `color` over the rectangle with top-left `(x, y)` and size `w`×`h`,
/// clipped to the image (any position, including far outside, is fine).
pub(crate) fn fill_rect(img: &mut RgbaImage, x: i64, y: i64, w: u64, h: u64, color: [u8; 4]) {
    let x0 = x.max(0);
    let y0 = y.max(0);
    let x1 = x
        .saturating_add(i64::try_from(w).unwrap_or(i64::MAX))
        .min(i64::from(img.width()));
    let y1 = y
        .saturating_add(i64::try_from(h).unwrap_or(i64::MAX))
        .min(i64::from(img.height()));
    for py in y0..y1 {
        for px in x0..x1 {
            // In range: 0 <= px < width and 0 <= py < height, both fit in u32.
            blend_pixel(img.get_pixel_mut(px as u32, py as u32), color, 1.0);
        }
    }
}

/// Draws `text` with its top-left corner at `(x, y)` in `color` (blended with its
/// alpha), each font pixel a `scale`×`scale` block (`scale` 0 is treated as 1).
///
/// Line `k` (0-based, split at `\n`) starts at `y + k·line_height(scale)`, and
/// character `j` of a line at `x + j·6·scale`. Everything is clipped to the image:
/// any position, including negative and far-off ones, and any text is fine; work is
/// proportional to the visible glyphs plus the length of `text`.
pub(crate) fn draw_text(
    img: &mut RgbaImage,
    x: i32,
    y: i32,
    text: &str,
    scale: u32,
    color: [u8; 4],
) {
    let s = i64::from(effective_scale(scale));
    let (w, h) = (i64::from(img.width()), i64::from(img.height()));
    let advance = i64::from(ADVANCE) * s;
    let line_step = i64::from(LINE_HEIGHT) * s;
    let glyph_w = i64::from(GLYPH_WIDTH) * s;
    let glyph_h = i64::from(GLYPH_HEIGHT) * s;
    let mut top = i64::from(y);
    for line in text.split('\n') {
        if top >= h {
            break;
        }
        if top.saturating_add(glyph_h) > 0 {
            let mut left = i64::from(x);
            for c in line_chars(line) {
                if left >= w {
                    break;
                }
                if left.saturating_add(glyph_w) > 0 {
                    draw_glyph(img, left, top, glyph(c), s, color);
                }
                left = left.saturating_add(advance);
            }
        }
        top = top.saturating_add(line_step);
    }
}

/// Draws one glyph's ink pixels as `s`×`s` blocks with top-left at `(left, top)`.
fn draw_glyph(
    img: &mut RgbaImage,
    left: i64,
    top: i64,
    rows: &[u8; GLYPH_HEIGHT as usize],
    s: i64,
    color: [u8; 4],
) {
    let size = s.unsigned_abs();
    for (r, bits) in (0i64..).zip(rows) {
        for c in 0..i64::from(GLYPH_WIDTH) {
            if bits & (1 << (i64::from(GLYPH_WIDTH) - 1 - c)) != 0 {
                let px = left.saturating_add(c.saturating_mul(s));
                let py = top.saturating_add(r.saturating_mul(s));
                fill_rect(img, px, py, size, size, color);
            }
        }
    }
}

/// Breaks `text` into lines no wider than `max_width` pixels at `scale`.
///
/// Existing `\n` line breaks are kept; within a line, words (runs of non-whitespace)
/// are packed greedily, separated by single spaces. A word longer than a line is
/// split into line-sized pieces. At least one character goes on each line, so with
/// `max_width` narrower than one glyph every line holds one character (and is wider
/// than `max_width`). Blank text gives no lines; a blank line between paragraphs is
/// kept as an empty string.
#[must_use]
pub(crate) fn wrap_text(text: &str, max_width: u32, scale: u32) -> Vec<String> {
    if text.trim().is_empty() {
        return Vec::new();
    }
    // n characters fit iff (6n - 1)·s <= max_width  <=>  n <= (max_width/s + 1) / 6.
    let per_line = ((max_width / effective_scale(scale)).saturating_add(1) / ADVANCE).max(1);
    let per_line = usize::try_from(per_line).unwrap_or(usize::MAX);
    let mut lines = Vec::new();
    for paragraph in text.split('\n') {
        let mut current = String::new();
        let mut current_len = 0usize;
        let mut any = false;
        for word in paragraph.split_whitespace() {
            any = true;
            let chars: Vec<char> = word.chars().collect();
            let needed = if current_len == 0 {
                chars.len()
            } else {
                current_len + 1 + chars.len()
            };
            if needed <= per_line {
                if current_len > 0 {
                    current.push(' ');
                    current_len += 1;
                }
                current.extend(&chars);
                current_len += chars.len();
                continue;
            }
            if current_len > 0 {
                lines.push(std::mem::take(&mut current));
                current_len = 0;
            }
            let mut pieces = chars.chunks(per_line).peekable();
            while let Some(piece) = pieces.next() {
                if pieces.peek().is_some() {
                    lines.push(piece.iter().collect());
                } else {
                    current = piece.iter().collect();
                    current_len = piece.len();
                }
            }
        }
        if any {
            lines.push(current);
        } else {
            lines.push(String::new());
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const INK: [u8; 4] = [200, 30, 40, 255];
    const PAPER: [u8; 4] = [255, 255, 255, 255];

    /// Bounding box `(x0, y0, x1, y1)` (exclusive ends) of pixels differing from `bg`.
    fn ink_box(img: &RgbaImage, bg: [u8; 4]) -> Option<(u32, u32, u32, u32)> {
        let mut b: Option<(u32, u32, u32, u32)> = None;
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 != bg {
                b = Some(match b {
                    None => (x, y, x + 1, y + 1),
                    Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1)),
                });
            }
        }
        b
    }

    fn canvas(w: u32, h: u32) -> RgbaImage {
        RgbaImage::from_pixel(w, h, PAPER.into())
    }

    /// Writes every glyph at scale 2 (and a sample caption) to
    /// `$LUMEN_PREVIEW_DIR/font_test.png` when that variable is set, so the font can be
    /// looked at; always checks that the sheet has ink in every glyph cell but space's.
    #[test]
    fn glyph_sheet() {
        let scale = 2;
        let cols = 16u32;
        let cell = ADVANCE * scale + 4;
        let row_h = LINE_HEIGHT * scale + 4;
        let sample = "Gouraud vs Phong: I = ka*Ia + kd*(N.L) + ks*(R.V)^n\n\
                      flat [steps], 100% (Mach bands?) <x,y> jumpy quiz_#3 'e' -> 'é'";
        let width = (cols * cell).max(text_width(sample, 1)) + 8;
        let mut img = canvas(width, 6 * row_h + block_height(sample, 1) + 12);
        for code in 32u32..=127 {
            let i = code - 32;
            let c = char::from_u32(code).unwrap_or('?');
            let (x, y) = (4 + (i % cols) * cell, 4 + (i / cols) * row_h);
            let before = img.clone();
            draw_text(
                &mut img,
                x as i32,
                y as i32,
                &c.to_string(),
                scale,
                [0, 0, 0, 255],
            );
            assert_eq!(img != before, code != 32, "ink of {c:?}");
        }
        draw_text(
            &mut img,
            4,
            (4 + 6 * row_h + 4) as i32,
            sample,
            1,
            [0, 0, 90, 255],
        );
        if let Some(dir) = std::env::var_os("LUMEN_PREVIEW_DIR") {
            img.save(std::path::Path::new(&dir).join("font_test.png"))
                .expect("write font preview");
        }
    }

    #[test]
    fn printable_glyphs_are_distinct_and_inked() {
        for a in 33u8..=126 {
            let ga = glyph(char::from(a));
            assert!(ga.iter().any(|&r| r != 0), "{:?} has no ink", char::from(a));
            assert_ne!(
                ga,
                &GLYPHS[UNKNOWN],
                "{:?} looks like the unknown box",
                char::from(a)
            );
            for b in (a + 1)..=126 {
                assert_ne!(
                    ga,
                    glyph(char::from(b)),
                    "{:?} == {:?}",
                    char::from(a),
                    char::from(b)
                );
            }
        }
        assert!(glyph(' ').iter().all(|&r| r == 0));
    }

    #[test]
    fn every_glyph_fits_in_five_columns() {
        for g in &GLYPHS {
            assert!(g.iter().all(|&r| r < 1 << GLYPH_WIDTH));
        }
    }

    #[test]
    fn text_is_drawn_inside_its_box() {
        let mut img = canvas(80, 40);
        draw_text(&mut img, 3, 5, "Hi, g!", 2, INK);
        let (x0, y0, x1, y1) = ink_box(&img, PAPER).expect("text changed pixels");
        assert!(x0 >= 3 && y0 >= 5);
        assert!(x1 <= 3 + text_width("Hi, g!", 2) && y1 <= 5 + text_height(2));
        // 'H' touches the left edge and the top; 'g' descends to the bottom row.
        assert_eq!((x0, y0), (3, 5));
        assert_eq!(y1, 5 + text_height(2), "g descends to the last row");
        assert_eq!(img.get_pixel(3, 5).0, INK);
    }

    #[test]
    fn width_matches_drawn_extent() {
        // Strings starting and ending with full-width glyphs span exactly text_width.
        for (text, scale) in [
            ("H", 1),
            ("HH", 3),
            ("M-W", 2),
            ("Hello WORLD", 1),
            ("#%", 4),
        ] {
            let w = text_width(text, scale);
            let mut img = canvas(w + 20, text_height(scale) + 20);
            draw_text(&mut img, 10, 10, text, scale, INK);
            let (x0, _, x1, _) = ink_box(&img, PAPER).expect("ink");
            assert_eq!((x0, x1), (10, 10 + w), "{text:?} at scale {scale}");
        }
        assert_eq!(text_width("", 3), 0);
        assert_eq!(text_width("abc", 1), 17);
        assert_eq!(text_width("ab\nlonger\n", 2), (6 * 6 - 1) * 2);
        assert_eq!(text_width("x\r", 1), 5, "\\r takes no slot");
    }

    #[test]
    fn newline_starts_a_new_line() {
        let mut one = canvas(40, 40);
        draw_text(&mut one, 2, 2 + line_height(1) as i32, "T", 1, INK);
        let mut two = canvas(40, 40);
        draw_text(&mut two, 2, 2, "\nT", 1, INK);
        assert_eq!(one, two);
        assert_eq!(block_height("a\nb\nc", 2), 2 * 22 + 18);
        assert_eq!(block_height("", 1), 9);
        let mut crlf = canvas(40, 40);
        draw_text(&mut crlf, 2, 2, "\r\nT", 1, INK);
        assert_eq!(crlf, two);
    }

    #[test]
    fn unknown_characters_draw_the_box() {
        for c in ['é', '\t', '\u{7f}', '→', '\u{0}'] {
            let mut img = canvas(10, 12);
            draw_text(&mut img, 1, 1, &c.to_string(), 1, INK);
            assert_eq!(ink_box(&img, PAPER), Some((1, 1, 6, 8)), "{c:?}");
            assert_eq!(img.get_pixel(3, 3).0, PAPER, "box is hollow");
        }
        assert_eq!(text_width("é", 1), text_width("e", 1));
    }

    #[test]
    fn scale_zero_is_scale_one_and_huge_scale_is_clipped() {
        let mut a = canvas(20, 12);
        let mut b = canvas(20, 12);
        draw_text(&mut a, 1, 1, "Ok", 0, INK);
        draw_text(&mut b, 1, 1, "Ok", 1, INK);
        assert_eq!(a, b);
        assert_eq!(text_width("Ok", 0), text_width("Ok", 1));
        let mut big = canvas(8, 8);
        draw_text(&mut big, 0, 0, "H", u32::MAX, INK);
        assert!(
            big.pixels().all(|p| p.0 == INK),
            "the first font pixel covers everything"
        );
        assert_eq!(text_width("HH", u32::MAX), u32::MAX);
        assert_eq!(line_height(u32::MAX), u32::MAX);
    }

    #[test]
    fn blending() {
        let mut p = Rgba([10, 20, 30, 255]);
        blend_pixel(&mut p, [200, 200, 200, 0], 1.0);
        assert_eq!(p.0, [10, 20, 30, 255]);
        blend_pixel(&mut p, [200, 200, 200, 255], f32::NAN);
        assert_eq!(p.0, [10, 20, 30, 255]);
        blend_pixel(&mut p, [210, 220, 230, 255], 0.5);
        assert_eq!(p.0, [110, 120, 130, 255]);
        blend_pixel(&mut p, [1, 2, 3, 255], 7.0);
        assert_eq!(p.0, [1, 2, 3, 255]);
        let mut clear = Rgba([0, 0, 0, 0]);
        blend_pixel(&mut clear, [100, 50, 0, 128], 1.0);
        assert_eq!(
            clear.0,
            [100, 50, 0, 128],
            "over transparent keeps the colour"
        );
    }

    #[test]
    fn wrapping() {
        // 3 chars at scale 1 need 17 px.
        assert_eq!(wrap_text("aa bb cc", 17, 1), ["aa", "bb", "cc"]);
        assert_eq!(wrap_text("aa bb cc", 29, 1), ["aa bb", "cc"]);
        assert_eq!(wrap_text("abcdefg", 17, 1), ["abc", "def", "g"]);
        assert_eq!(wrap_text("x abcdefg y", 17, 1), ["x", "abc", "def", "g y"]);
        assert_eq!(wrap_text("  \n ", 100, 1), Vec::<String>::new());
        assert_eq!(wrap_text("a\n\nb", 100, 1), ["a", "", "b"]);
        assert_eq!(wrap_text("abc", 0, 1), ["a", "b", "c"]);
        assert_eq!(wrap_text("ab cd", 34, 2), ["ab", "cd"]);
    }

    fn any_text() -> impl Strategy<Value = String> {
        prop_oneof!["[ -~]{0,12}", "[ -~\n\r\té→]{0,12}", any::<String>(),]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Any position, text, scale and canvas: no panic, and ink stays inside the
        /// text's box (`text_width` × `block_height`) clipped to the canvas.
        #[test]
        fn clipping_never_panics(
            x in prop_oneof![any::<i32>(), -60i32..60],
            y in prop_oneof![any::<i32>(), -60i32..60],
            text in any_text(),
            scale in prop_oneof![0u32..4, any::<u32>()],
            w in 0u32..40,
            h in 0u32..40,
        ) {
            let mut img = canvas(w, h);
            draw_text(&mut img, x, y, &text, scale, INK);
            if let Some((x0, y0, x1, y1)) = ink_box(&img, PAPER) {
                let (x, y) = (i64::from(x), i64::from(y));
                prop_assert!(i64::from(x0) >= x && i64::from(y0) >= y);
                prop_assert!(i64::from(x1) <= x + i64::from(text_width(&text, scale)));
                prop_assert!(i64::from(y1) <= y + i64::from(block_height(&text, scale)));
            }
        }

        /// Clipping is exact: drawing partly off a small canvas gives the same pixels as
        /// cropping the same drawing on a canvas large enough to hold it.
        #[test]
        fn clipping_equals_cropping(
            x in -40i32..40,
            y in -40i32..40,
            text in "[ -~\n]{0,10}",
            scale in 1u32..3,
        ) {
            let mut small = canvas(24, 20);
            draw_text(&mut small, x, y, &text, scale, INK);
            let pad = 40;
            let mut big = canvas(24 + 2 * pad + 130, 20 + 2 * pad + 230);
            draw_text(&mut big, x + pad as i32, y + pad as i32, &text, scale, INK);
            let crop = image::imageops::crop_imm(&big, pad, pad, 24, 20).to_image();
            prop_assert_eq!(small, crop);
        }

        /// Wrapped lines fit (when a line can hold a character) and keep every word in order.
        #[test]
        fn wrapped_lines_fit_and_keep_the_words(
            text in "[a-z ]{0,40}",
            max_width in 0u32..120,
            scale in 1u32..3,
        ) {
            let lines = wrap_text(&text, max_width, scale);
            if max_width >= GLYPH_WIDTH * scale {
                for l in &lines {
                    prop_assert!(text_width(l, scale) <= max_width, "{:?} too wide", l);
                }
            }
            let joined: String = lines.concat().chars().filter(|c| *c != ' ').collect();
            let original: String = text.chars().filter(|c| *c != ' ').collect();
            prop_assert_eq!(joined, original);
        }
    }
}
