//! Picture composition: contact sheets of labelled tiles, captioned figures, and
//! vertical stacks of images.
//!
//! All output is straight-alpha RGBA; pictures are blended (source-over) onto the
//! background, so translucent tiles show the background through. Text uses the
//! built-in bitmap font of [`crate::font`].

use image::RgbaImage;

use crate::font::{self, blend_pixel, block_height, draw_text, line_height, text_width, wrap_text};

/// Pixels between a tile and its label band.
pub(crate) const LABEL_PAD: u32 = 4;
/// Pixels between the title band and the grid.
pub(crate) const TITLE_PAD: u32 = 8;

/// A grid of equally sized cells, each holding one picture (centred in its cell) and
/// its word-wrapped label, with an optional title above the grid.
///
/// # Layout
///
/// With `n` tiles, `ls = label_scale`, `ts = title_scale` and `lh(s) = 11·s` (the font's
/// line height):
///
/// - cell width `cw = max(widest tile, min_cell_width, 1)`; tile area height
///   `th = tallest tile`;
/// - each label is wrapped to `cw` ([`wrap_text`]); `L` = most lines of any label;
///   label band `lb = LABEL_PAD + L·lh(ls)`, or 0 when every label is blank;
/// - cell height `ch = th + lb`;
/// - `cols = min(max(columns, 1), n)`, `rows = ceil(n / cols)`;
/// - grid `gw = cols·cw + (cols − 1)·gap`, `gh = rows·ch + (rows − 1)·gap`;
/// - the title is wrapped to `gw` (not wrapped at all when there are no tiles), `T` lines;
///   title band `tb = T·lh(ts) + TITLE_PAD`, or 0 without a (non-blank) title;
/// - content width `w = max(gw, widest title line)`;
/// - image `(2·margin + w) × (2·margin + tb + gh)`, at least 1×1.
///
/// Tiles fill the grid row by row; the grid and each title line are centred in the
/// content width; tile `i` sits in cell `(i mod cols, i div cols)` whose top-left is
/// `(grid_left + col·(cw + gap), grid_top + row·(ch + gap))`. Sizes saturate at
/// `u32::MAX` instead of overflowing.
#[derive(Clone, Debug)]
pub(crate) struct ContactSheet {
    /// Cells per row (0 is treated as 1).
    pub(crate) columns: u32,
    /// Title drawn centred above the grid; `None` or blank for none.
    pub(crate) title: Option<String>,
    /// Background colour of the whole sheet.
    pub(crate) background: [u8; 4],
    /// Colour of the title and labels.
    pub(crate) text_color: [u8; 4],
    /// Empty border around everything, in pixels.
    pub(crate) margin: u32,
    /// Space between neighbouring cells, in pixels.
    pub(crate) gap: u32,
    /// Font scale of the labels.
    pub(crate) label_scale: u32,
    /// Font scale of the title.
    pub(crate) title_scale: u32,
    /// Smallest cell width, so that small tiles still get readable labels.
    pub(crate) min_cell_width: u32,
    tiles: Vec<(RgbaImage, String)>,
}

/// Where things go on a [`ContactSheet`]; see its doc for the formulas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SheetLayout {
    /// Width of the rendered sheet.
    pub(crate) width: u32,
    /// Height of the rendered sheet.
    pub(crate) height: u32,
    /// Columns actually used (`min(columns, tiles)`, 0 without tiles).
    pub(crate) columns: u32,
    /// Rows of cells.
    pub(crate) rows: u32,
    /// Width of every cell.
    pub(crate) cell_width: u32,
    /// Height of every cell (tile area plus label band).
    pub(crate) cell_height: u32,
    /// Height of the tile area of a cell (the tallest tile).
    pub(crate) tile_height: u32,
    /// Height of the label band of a cell.
    pub(crate) label_height: u32,
    /// Most lines of any wrapped label.
    pub(crate) label_lines: u32,
    /// Height of the title band (0 without a title).
    pub(crate) title_height: u32,
    /// X of the grid's left edge.
    pub(crate) grid_left: u32,
    /// Y of the grid's top edge.
    pub(crate) grid_top: u32,
    /// Space between cells (copied from the sheet).
    pub(crate) gap: u32,
}

impl SheetLayout {
    /// Top-left corner of cell `index` (row-major).
    #[must_use]
    pub(crate) fn cell_origin(&self, index: usize) -> (u32, u32) {
        let cols = self.columns.max(1) as usize;
        let (col, row) = ((index % cols) as u32, (index / cols) as u32);
        (
            self.grid_left
                .saturating_add(col.saturating_mul(self.cell_width.saturating_add(self.gap))),
            self.grid_top
                .saturating_add(row.saturating_mul(self.cell_height.saturating_add(self.gap))),
        )
    }
}

impl ContactSheet {
    /// An empty sheet with `columns` cells per row, white background, black text,
    /// 16 px margin, 12 px gap, labels under the tiles at font scale 2 and the title at
    /// scale 3.
    #[must_use]
    pub(crate) fn new(columns: u32) -> Self {
        Self {
            columns,
            title: None,
            background: [255, 255, 255, 255],
            text_color: [20, 20, 20, 255],
            margin: 16,
            gap: 12,
            label_scale: 2,
            title_scale: 3,
            min_cell_width: 0,
            tiles: Vec::new(),
        }
    }

    /// Appends a tile with its label (may be empty) in the next free cell.
    pub(crate) fn add(&mut self, image: RgbaImage, label: impl Into<String>) -> &mut Self {
        self.tiles.push((image, label.into()));
        self
    }

    fn title_lines(&self, grid_width: u32) -> Vec<String> {
        let Some(title) = self.title.as_deref() else {
            return Vec::new();
        };
        if self.tiles.is_empty() {
            // Nothing to wrap to: keep the title's own lines.
            return wrap_text(title, u32::MAX, self.title_scale);
        }
        wrap_text(title, grid_width, self.title_scale)
    }

    /// Computes the layout described in the type's doc.
    #[must_use]
    pub(crate) fn layout(&self) -> SheetLayout {
        let n = u32::try_from(self.tiles.len()).unwrap_or(u32::MAX);
        let widest = self.tiles.iter().map(|(t, _)| t.width()).max().unwrap_or(0);
        let cell_width = widest.max(self.min_cell_width).max(1);
        let tile_height = self
            .tiles
            .iter()
            .map(|(t, _)| t.height())
            .max()
            .unwrap_or(0);
        let label_lines = self
            .tiles
            .iter()
            .map(|(_, l)| wrap_text(l, cell_width, self.label_scale).len())
            .max()
            .unwrap_or(0);
        let label_lines = u32::try_from(label_lines).unwrap_or(u32::MAX);
        let label_height = if label_lines == 0 {
            0
        } else {
            LABEL_PAD.saturating_add(label_lines.saturating_mul(line_height(self.label_scale)))
        };
        let cell_height = tile_height.saturating_add(label_height);
        let columns = self.columns.max(1).min(n);
        let rows = if n == 0 { 0 } else { n.div_ceil(columns) };
        let grid_width = span(columns, cell_width, self.gap);
        let grid_height = span(rows, cell_height, self.gap);
        let title = self.title_lines(grid_width);
        let title_lines = u32::try_from(title.len()).unwrap_or(u32::MAX);
        let title_height = if title_lines == 0 {
            0
        } else {
            TITLE_PAD.saturating_add(title_lines.saturating_mul(line_height(self.title_scale)))
        };
        let title_width = title
            .iter()
            .map(|l| text_width(l, self.title_scale))
            .max()
            .unwrap_or(0);
        let content_width = grid_width.max(title_width);
        let twice_margin = self.margin.saturating_mul(2);
        SheetLayout {
            width: twice_margin.saturating_add(content_width).max(1),
            height: twice_margin
                .saturating_add(title_height)
                .saturating_add(grid_height)
                .max(1),
            columns,
            rows,
            cell_width,
            cell_height,
            tile_height,
            label_height,
            label_lines,
            title_height,
            grid_left: self.margin.saturating_add((content_width - grid_width) / 2),
            grid_top: self.margin.saturating_add(title_height),
            gap: self.gap,
        }
    }

    /// Renders the sheet into one image laid out as in the type's doc.
    #[must_use]
    pub(crate) fn render(&self) -> RgbaImage {
        let layout = self.layout();
        let mut out = RgbaImage::from_pixel(layout.width, layout.height, self.background.into());
        let content_width = layout.width.saturating_sub(self.margin.saturating_mul(2));
        let title = self.title_lines(span(layout.columns, layout.cell_width, self.gap));
        let mut y = i64::from(self.margin);
        for line in &title {
            let x =
                i64::from(self.margin) + centred(content_width, text_width(line, self.title_scale));
            draw_text(
                &mut out,
                clamp_i32(x),
                clamp_i32(y),
                line,
                self.title_scale,
                self.text_color,
            );
            y += i64::from(line_height(self.title_scale));
        }
        let lh = i64::from(line_height(self.label_scale));
        for (index, (tile, label)) in self.tiles.iter().enumerate() {
            let (cx, cy) = layout.cell_origin(index);
            let (cx, cy) = (i64::from(cx), i64::from(cy));
            let lines = wrap_text(label, layout.cell_width, self.label_scale);
            let mut label_top = cy + i64::from(layout.tile_height) + i64::from(LABEL_PAD);
            let tx = cx + centred(layout.cell_width, tile.width());
            let ty = cy + centred(layout.tile_height, tile.height());
            blit(&mut out, tile, tx, ty);
            for line in &lines {
                let lx = cx + centred(layout.cell_width, text_width(line, self.label_scale));
                draw_text(
                    &mut out,
                    clamp_i32(lx),
                    clamp_i32(label_top),
                    line,
                    self.label_scale,
                    self.text_color,
                );
                label_top += lh;
            }
        }
        out
    }
}

/// `count` items of `size` with `gap` between neighbours (0 for no items), saturating.
fn span(count: u32, size: u32, gap: u32) -> u32 {
    if count == 0 {
        return 0;
    }
    count
        .saturating_mul(size)
        .saturating_add((count - 1).saturating_mul(gap))
}

/// Offset that centres `inner` in `outer` (negative when `inner` is larger).
fn centred(outer: u32, inner: u32) -> i64 {
    (i64::from(outer) - i64::from(inner)) / 2
}

/// Saturating conversion for text positions.
fn clamp_i32(v: i64) -> i32 {
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

/// Blends `src` onto `dst` with its top-left at `(x, y)`, clipped to `dst`.
pub(crate) fn blit(dst: &mut RgbaImage, src: &RgbaImage, x: i64, y: i64) {
    let x0 = x.max(0);
    let y0 = y.max(0);
    let x1 = x
        .saturating_add(i64::from(src.width()))
        .min(i64::from(dst.width()));
    let y1 = y
        .saturating_add(i64::from(src.height()))
        .min(i64::from(dst.height()));
    for py in y0..y1 {
        for px in x0..x1 {
            // px - x and py - y are within src's bounds by the clipping above.
            let s = src.get_pixel((px - x) as u32, (py - y) as u32).0;
            blend_pixel(dst.get_pixel_mut(px as u32, py as u32), s, 1.0);
        }
    }
}

/// How [`caption_with`] draws its band.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CaptionStyle {
    /// Font scale of the caption text.
    pub(crate) scale: u32,
    /// Pixels of band above, below and beside the text.
    pub(crate) padding: u32,
    /// Colour of the band.
    pub(crate) background: [u8; 4],
    /// Colour of the text.
    pub(crate) color: [u8; 4],
}

impl Default for CaptionStyle {
    /// Scale 2, 6 px padding, near-black text on white.
    fn default() -> Self {
        Self {
            scale: 2,
            padding: 6,
            background: [255, 255, 255, 255],
            color: [20, 20, 20, 255],
        }
    }
}

/// Adds a band with `text` (word-wrapped, each line centred) under `image`.
///
/// The output is `w × (image height + band)`, with `w = max(image width,
/// 2·padding + 5·scale)` (so there is room for at least one glyph; a narrower image is
/// centred) and band `= 2·padding + block height of the n wrapped lines`
/// (`(n − 1)·11·scale + 9·scale`). Text is wrapped to `w − 2·padding`. Blank text
/// adds no band: the result is a copy of `image`. Sizes saturate at `u32::MAX`.
#[must_use]
pub(crate) fn caption_with(image: &RgbaImage, text: &str, style: &CaptionStyle) -> RgbaImage {
    if text.trim().is_empty() {
        return image.clone();
    }
    let pad2 = style.padding.saturating_mul(2);
    let width = image
        .width()
        .max(pad2.saturating_add(font::GLYPH_WIDTH.saturating_mul(style.scale.max(1))));
    let lines = wrap_text(text, width - pad2, style.scale);
    let band = pad2.saturating_add(block_height(&lines.join("\n"), style.scale));
    let mut out = RgbaImage::from_pixel(
        width,
        image.height().saturating_add(band),
        style.background.into(),
    );
    blit(&mut out, image, centred(width, image.width()), 0);
    let mut y = i64::from(image.height()) + i64::from(style.padding);
    for line in &lines {
        let x = centred(width, text_width(line, style.scale));
        draw_text(
            &mut out,
            clamp_i32(x),
            clamp_i32(y),
            line,
            style.scale,
            style.color,
        );
        y += i64::from(line_height(style.scale));
    }
    out
}

/// Stacks `images` top to bottom with `gap` pixels between them, each centred
/// horizontally, on `background`. Output: width of the widest image, height = sum of
/// heights + gaps. Images with zero width or height are skipped; with none left the
/// result is a single background pixel.
#[must_use]
pub(crate) fn vstack(images: &[RgbaImage], gap: u32, background: [u8; 4]) -> RgbaImage {
    let parts: Vec<&RgbaImage> = images
        .iter()
        .filter(|i| i.width() > 0 && i.height() > 0)
        .collect();
    if parts.is_empty() {
        return RgbaImage::from_pixel(1, 1, background.into());
    }
    let width = parts.iter().map(|i| i.width()).max().unwrap_or(1);
    let count = u32::try_from(parts.len()).unwrap_or(u32::MAX);
    let height = parts
        .iter()
        .fold(0u32, |acc, i| acc.saturating_add(i.height()))
        .saturating_add((count - 1).saturating_mul(gap));
    let mut out = RgbaImage::from_pixel(width, height, background.into());
    let mut y = 0i64;
    for part in parts {
        blit(&mut out, part, centred(width, part.width()), y);
        y += i64::from(part.height()) + i64::from(gap);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const WHITE: [u8; 4] = [255, 255, 255, 255];

    fn solid(w: u32, h: u32, c: [u8; 4]) -> RgbaImage {
        RgbaImage::from_pixel(w, h, c.into())
    }

    /// A distinct opaque colour per index (never white or the text colour).
    fn colour(i: usize) -> [u8; 4] {
        [
            (40 + i * 37 % 200) as u8,
            (90 + i * 53 % 150) as u8,
            (i * 11 % 256) as u8,
            255,
        ]
    }

    fn has_ink(img: &RgbaImage, x0: u32, y0: u32, x1: u32, y1: u32, bg: [u8; 4]) -> bool {
        (y0..y1.min(img.height()))
            .any(|y| (x0..x1.min(img.width())).any(|x| img.get_pixel(x, y).0 != bg))
    }

    /// A Lambert-lit sphere of diameter `size` on a transparent background, quantised
    /// to `levels` grey levels (0 for smooth).
    fn sphere(size: u32, tint: [f32; 3], levels: u32) -> RgbaImage {
        RgbaImage::from_fn(size, size, |x, y| {
            let r = size as f32 / 2.0;
            let (u, v) = ((x as f32 + 0.5 - r) / r, (y as f32 + 0.5 - r) / r);
            let d2 = u * u + v * v;
            if d2 > 1.0 {
                return image::Rgba([0, 0, 0, 0]);
            }
            let n = (u, -v, (1.0 - d2).sqrt());
            let mut i = (0.15 + 0.85 * (-0.4 * n.0 + 0.5 * n.1 + 0.77 * n.2).max(0.0)).min(1.0);
            if levels > 0 {
                i = (i * levels as f32).floor() / levels as f32;
            }
            let c = |k: usize| (255.0 * i * tint[k]) as u8;
            image::Rgba([c(0), c(1), c(2), 255])
        })
    }

    /// Writes an example contact sheet to `$LUMEN_PREVIEW_DIR/sheet_test.png` (and one
    /// with labels above to `sheet_above_test.png`) when that variable is set; always
    /// checks the result has the layout's size.
    #[test]
    fn example_sheet() {
        let mut sheet = ContactSheet::new(3);
        sheet.title = Some("lumen demo: flat, Gouraud and Phong shading".into());
        sheet.background = [240, 240, 236, 255];
        sheet.min_cell_width = 190;
        sheet.add(
            sphere(128, [1.0, 0.45, 0.3], 6),
            "flat (one normal per face)",
        );
        sheet.add(
            sphere(128, [0.3, 0.6, 1.0], 24),
            "Gouraud: intensity interpolated",
        );
        sheet.add(
            sphere(128, [0.4, 0.9, 0.4], 0),
            "Phong: normals interpolated, shininess 32",
        );
        sheet.add(sphere(64, [1.0, 1.0, 1.0], 0), "small tile");
        sheet.add(
            solid(128, 40, [90, 60, 160, 255]),
            "wide tile, unknown char: é",
        );
        let img = sheet.render();
        assert_eq!(
            img.dimensions(),
            (sheet.layout().width, sheet.layout().height)
        );
        if let Some(dir) = std::env::var_os("LUMEN_PREVIEW_DIR") {
            let dir = std::path::Path::new(&dir);
            img.save(dir.join("sheet_test.png"))
                .expect("write sheet preview");
        }
    }

    #[test]
    fn layout_follows_the_documented_formulas() {
        let mut sheet = ContactSheet::new(3);
        sheet.title = Some("Shading".into());
        for (i, (w, h)) in [(40, 30), (20, 10), (40, 30), (30, 30), (10, 5)]
            .into_iter()
            .enumerate()
        {
            sheet.add(solid(w, h, colour(i)), format!("t{i}"));
        }
        let l = sheet.layout();
        // cw = 40, th = 30, one label line at scale 2: lb = 4 + 22 = 26, ch = 56.
        assert_eq!(
            (l.cell_width, l.tile_height, l.label_height, l.cell_height),
            (40, 30, 26, 56)
        );
        assert_eq!((l.columns, l.rows, l.label_lines), (3, 2, 1));
        // Title "Shading" (7 chars, scale 3) is 123 px wide; grid is 3·40 + 2·12 = 144.
        assert_eq!(l.title_height, 33 + TITLE_PAD);
        assert_eq!(l.width, 2 * 16 + 144);
        assert_eq!(l.height, 2 * 16 + 41 + (2 * 56 + 12));
        assert_eq!((l.grid_left, l.grid_top), (16, 16 + 41));
        assert_eq!(l.cell_origin(4), (16 + 52, 57 + 68));
        let img = sheet.render();
        assert_eq!(img.dimensions(), (l.width, l.height));
        // Title ink is inside the title band, centred: it starts at 16 + (144 - 123) / 2.
        assert!(has_ink(&img, 26, 16, 26 + 123, 16 + 27, WHITE));
        assert!(!has_ink(&img, 0, 16, 26, 16 + 27, WHITE));
        assert!(!has_ink(&img, 26 + 123, 16, l.width, 16 + 27, WHITE));
    }

    #[test]
    fn smaller_tiles_are_centred_and_labels_go_below() {
        let mut sheet = ContactSheet::new(2);
        sheet.margin = 5;
        sheet.gap = 3;
        sheet.add(solid(20, 20, colour(1)), "big");
        sheet.add(solid(6, 4, colour(2)), "small");
        let img = sheet.render();
        let l = sheet.layout();
        let (cx, cy) = l.cell_origin(1);
        assert_eq!((cx, cy), (5 + 23, 5));
        // The 6×4 tile sits at (7, 8) inside its 20×20 tile area.
        assert_eq!(img.get_pixel(cx + 7, cy + 8).0, colour(2));
        assert_eq!(img.get_pixel(cx + 12, cy + 11).0, colour(2));
        assert_eq!(img.get_pixel(cx + 6, cy + 8).0, WHITE);
        assert_eq!(img.get_pixel(cx + 13, cy + 11).0, WHITE);
        assert_eq!(img.get_pixel(cx + 7, cy + 7).0, WHITE);
        // Labels are under the tile area, not over it.
        let band = cy + 20 + LABEL_PAD;
        assert!(has_ink(&img, cx, band, cx + 20, band + 18, WHITE));
        assert!(!has_ink(&img, cx, cy + 20, cx + 20, band, WHITE));
    }

    #[test]
    fn long_labels_wrap_to_the_cell() {
        let mut sheet = ContactSheet::new(2);
        sheet.gap = 0;
        sheet.margin = 0;
        sheet.add(
            solid(50, 10, colour(5)),
            "Phong shading interpolates normals",
        );
        sheet.add(solid(50, 10, colour(6)), "");
        let l = sheet.layout();
        assert!(l.label_lines >= 3, "{l:?}");
        let img = sheet.render();
        // Nothing spills into the neighbouring (unlabelled) cell.
        assert!(!has_ink(&img, 50, 10, 100, l.height, WHITE));
        assert!(has_ink(&img, 0, 10, 50, l.height, WHITE));
    }

    #[test]
    fn degenerate_sheets() {
        let empty = ContactSheet::new(0);
        assert_eq!(empty.render().dimensions(), (32, 32));
        let mut bare = ContactSheet::new(4);
        bare.margin = 0;
        assert_eq!(bare.render().dimensions(), (1, 1));
        bare.title = Some("Title".into());
        let l = bare.layout();
        assert_eq!(
            (l.width, l.height),
            (text_width("Title", 3), 33 + TITLE_PAD)
        );
        // columns 0 behaves as 1; zero-sized tiles are fine.
        let mut one = ContactSheet::new(0);
        one.add(RgbaImage::new(0, 0), "")
            .add(solid(3, 3, colour(7)), "");
        let l = one.layout();
        assert_eq!((l.columns, l.rows, l.label_height), (1, 2, 0));
        assert_eq!(one.render().dimensions(), (32 + 3, 32 + 3 + 12 + 3));
    }

    #[test]
    fn translucent_tiles_blend_over_the_background() {
        let mut sheet = ContactSheet::new(1);
        sheet.margin = 0;
        sheet.background = [0, 0, 0, 255];
        sheet.add(solid(2, 2, [255, 255, 255, 0]), "");
        sheet.add(solid(2, 2, [200, 100, 50, 255]), "");
        let img = sheet.render();
        assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0, 255]);
        assert_eq!(img.get_pixel(1, 15).0, [200, 100, 50, 255]);
    }

    #[test]
    fn captions() {
        // "Figure 1: Gouraud" is 17 characters: (17·6 − 1)·2 = 202 px ≤ 240 − 2·6.
        let img = solid(240, 40, colour(8));
        let s = CaptionStyle::default();
        let out = caption_with(&img, "Figure 1: Gouraud", &s);
        assert_eq!(out.dimensions(), (240, 40 + 2 * s.padding + 18));
        assert_eq!(out.get_pixel(239, 39).0, colour(8));
        // Centred: ink spans x = 19..221 of the band, 6 px below the image.
        assert!(has_ink(&out, 19, 46, 221, 64, s.background));
        assert!(!has_ink(&out, 0, 40, 240, 46, s.background));
        assert!(!has_ink(&out, 0, 40, 19, 70, s.background));
        assert!(!has_ink(&out, 221, 40, 240, 70, s.background));
        // Long text wraps to more lines; blank text adds nothing.
        let long = caption_with(
            &img,
            "a caption that is far too long for two hundred and forty pixels",
            &s,
        );
        // 19 characters a line: "a caption that is" / "far too long for" / "two hundred and" / "forty pixels".
        assert_eq!(long.height(), 40 + 12 + 3 * 22 + 18);
        assert_eq!(caption_with(&img, "  ", &s), img);
        // A zero-width image still gets room for a glyph.
        let thin = caption_with(&RgbaImage::new(0, 0), "x", &s);
        assert_eq!(thin.dimensions(), (12 + 10, 12 + 18));
        let style = CaptionStyle {
            scale: 1,
            padding: 0,
            ..CaptionStyle::default()
        };
        assert_eq!(caption_with(&img, "x\ny", &style).height(), 40 + 20);
    }

    #[test]
    fn stacks() {
        let a = solid(10, 4, colour(1));
        let b = solid(4, 6, colour(2));
        let v = vstack(&[a.clone(), RgbaImage::new(0, 5), b.clone()], 2, WHITE);
        assert_eq!(v.dimensions(), (10, 4 + 2 + 6));
        assert_eq!(v.get_pixel(0, 3).0, colour(1));
        assert_eq!(v.get_pixel(3, 6).0, colour(2));
        assert_eq!(v.get_pixel(2, 6).0, WHITE, "b is centred: starts at x = 3");
        assert_eq!(v.get_pixel(7, 6).0, WHITE);
        assert_eq!(v.get_pixel(0, 4).0, WHITE, "gap");
        assert_eq!(vstack(&[], 3, WHITE).dimensions(), (1, 1));
        assert_eq!(
            vstack(&[RgbaImage::new(5, 0)], 3, WHITE).dimensions(),
            (1, 1)
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// For any tiles, labels and settings the render has the layout's size, and
        /// every tile shows its colour at its cell's centred position.
        #[test]
        fn tiles_land_where_the_layout_says(
            sizes in prop::collection::vec((1u32..30, 1u32..30), 0..7),
            labels in prop::collection::vec("[ -~]{0,30}", 7),
            columns in 0u32..5,
            margin in 0u32..10,
            gap in 0u32..6,
            label_scale in 0u32..3,
            title in prop::option::of("[ -~]{0,40}"),
        ) {
            let mut sheet = ContactSheet::new(columns);
            sheet.margin = margin;
            sheet.gap = gap;
            sheet.label_scale = label_scale;
            sheet.title = title;
            for (i, &(w, h)) in sizes.iter().enumerate() {
                sheet.add(solid(w, h, colour(i)), labels[i].clone());
            }
            let l = sheet.layout();
            let img = sheet.render();
            prop_assert_eq!(img.dimensions(), (l.width, l.height));
            let cols = l.columns.max(1);
            prop_assert_eq!(l.rows, (sizes.len() as u32).div_ceil(cols));
            for (i, &(w, h)) in sizes.iter().enumerate() {
                let (cx, cy) = l.cell_origin(i);
                let top = cy;
                let x = cx + (l.cell_width - w) / 2;
                let y = top + (l.tile_height - h) / 2;
                prop_assert_eq!(img.get_pixel(x, y).0, colour(i));
                prop_assert_eq!(img.get_pixel(x + w - 1, y + h - 1).0, colour(i));
            }
        }
    }
}
