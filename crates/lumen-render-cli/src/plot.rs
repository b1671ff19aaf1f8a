//! Line plots, such as the intensity along one scanline for flat, Gouraud and Phong
//! shading (steps, kinks and smooth curves: where the Mach bands come from).
//!
//! A [`LinePlot`] renders to an RGBA image of any size with a title, a legend row,
//! axes with "nice" tick labels (1, 2 or 5 times a power of ten), light grid lines and
//! one anti-aliased polyline per [`Series`].

use image::RgbaImage;

use crate::font::{
    blend_pixel, draw_text, fill_rect, line_height, text_height, text_width, wrap_text,
};

/// Length of the tick marks outside the axes, in pixels.
const TICK: u32 = 4;
/// Most ticks drawn on one axis, whatever the range.
const MAX_TICKS: usize = 50;

/// One line of a [`LinePlot`]: sample `i` of `values` is drawn at the `i`-th x position.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Series {
    /// Name shown in the legend.
    pub(crate) label: String,
    /// Colour of the line and its legend swatch.
    pub(crate) color: [u8; 4],
    /// The samples. Non-finite samples (NaN, ±∞) leave a gap in the line.
    pub(crate) values: Vec<f32>,
}

impl Series {
    /// A series named `label`, drawn in `color`.
    #[must_use]
    pub(crate) fn new(label: impl Into<String>, color: [u8; 4], values: Vec<f32>) -> Self {
        Self {
            label: label.into(),
            color,
            values,
        }
    }
}

/// A line plot of one or more [`Series`] over a shared x axis.
///
/// The x axis runs over sample indices: with `n` the length of the longest series,
/// sample `i` is at x value `x_lo + i·(x_hi − x_lo)/(n − 1)`, where `(x_lo, x_hi)` is
/// [`x_range`](Self::x_range) or `(0, n − 1)` by default. Each series is a polyline
/// through its finite samples, `line_width` pixels wide and anti-aliased; segments
/// next to a non-finite sample are left out, and whatever leaves the plot area is
/// clipped.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LinePlot {
    /// Title centred above the plot (blank for none), at twice `font_scale`.
    pub(crate) title: String,
    /// The lines, drawn in order (later ones on top).
    pub(crate) series: Vec<Series>,
    /// Value range of the y axis as `(bottom, top)`. `None` fits the finite samples and
    /// widens the range to whole tick steps. A reversed range is swapped; a range that
    /// is not finite is replaced by the automatic one. An empty range (`lo == hi`, given
    /// or fitted) is widened to `v ± max(0.5, 5 %·|v|)` around its value `v`.
    pub(crate) y_range: Option<(f32, f32)>,
    /// Values of the first and last sample on the x axis; `None` for sample indices.
    /// A non-finite or empty range falls back to sample indices.
    pub(crate) x_range: Option<(f32, f32)>,
    /// Name of the x axis, centred under its tick labels (blank for none).
    pub(crate) x_label: String,
    /// Name of the y axis, written above the axis (blank for none).
    pub(crate) y_label: String,
    /// Width of the lines in pixels (values below 1 or NaN are taken as 1).
    pub(crate) line_width: f32,
    /// Font scale of labels and ticks (0 is taken as 1).
    pub(crate) font_scale: u32,
    /// Colour of the image background and plot area.
    pub(crate) background: [u8; 4],
    /// Colour of the axes, ticks and all text.
    pub(crate) foreground: [u8; 4],
    /// Colour of the grid lines at the ticks.
    pub(crate) grid: [u8; 4],
}

/// Where a [`LinePlot`] of a given size puts things, and how values map to pixels.
///
/// The plot area is the pixel rectangle `left..right` × `top..bottom` (exclusive
/// ends). In continuous image coordinates (pixel `(px, py)` covers `px..px+1`, so its
/// centre is at `px + 0.5`), y value `v` is at
/// `top + 0.5 + (y_hi − v)/(y_hi − y_lo)·(bottom − top − 1)` — `y_hi` on the centre of
/// the first row, `y_lo` on the centre of the last — and x value `u` at
/// `left + 0.5 + (u − x_lo)/(x_hi − x_lo)·(right − left − 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PlotFrame {
    /// First column of the plot area.
    pub(crate) left: u32,
    /// First row of the plot area.
    pub(crate) top: u32,
    /// Column after the plot area; the y axis is drawn on column `left − 1`.
    pub(crate) right: u32,
    /// Row after the plot area; the x axis is drawn on this row.
    pub(crate) bottom: u32,
    /// First row of the legend band.
    pub(crate) legend_top: u32,
    /// Row after the legend band.
    pub(crate) legend_bottom: u32,
    /// First row of the y-axis name.
    pub(crate) y_label_top: u32,
    /// Value at the bottom of the y axis.
    pub(crate) y_lo: f64,
    /// Value at the top of the y axis.
    pub(crate) y_hi: f64,
    /// x value of the first sample.
    pub(crate) x_lo: f64,
    /// x value of the last sample.
    pub(crate) x_hi: f64,
    /// Number of samples on the x axis (length of the longest series).
    pub(crate) samples: usize,
}

impl PlotFrame {
    /// Whether the plot area is big enough (at least 2×2) to draw data in.
    #[must_use]
    pub(crate) fn has_area(&self) -> bool {
        self.right >= self.left + 2 && self.bottom >= self.top + 2
    }

    /// Continuous y coordinate of value `v` (see the type's doc).
    #[must_use]
    pub(crate) fn y_of(&self, v: f64) -> f64 {
        let span = f64::from(self.bottom.saturating_sub(self.top).saturating_sub(1));
        f64::from(self.top) + 0.5 + (self.y_hi - v) / (self.y_hi - self.y_lo) * span
    }

    /// Continuous x coordinate of x value `u` (see the type's doc).
    #[must_use]
    pub(crate) fn x_of(&self, u: f64) -> f64 {
        let span = f64::from(self.right.saturating_sub(self.left).saturating_sub(1));
        f64::from(self.left) + 0.5 + (u - self.x_lo) / (self.x_hi - self.x_lo) * span
    }

    /// x value of sample `i`: `x_lo + i·(x_hi − x_lo)/(samples − 1)` (the middle of the
    /// axis when there is only one sample).
    #[must_use]
    pub(crate) fn sample_x(&self, i: usize) -> f64 {
        if self.samples <= 1 {
            return 0.5 * (self.x_lo + self.x_hi);
        }
        self.x_lo + i as f64 * (self.x_hi - self.x_lo) / (self.samples - 1) as f64
    }
}

impl LinePlot {
    /// A plot with `title` and no series: automatic ranges, 2 px lines, font scale 1,
    /// black on white with light grey grid lines.
    #[must_use]
    pub(crate) fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            series: Vec::new(),
            y_range: None,
            x_range: None,
            x_label: String::new(),
            y_label: String::new(),
            line_width: 2.0,
            font_scale: 1,
            background: [255, 255, 255, 255],
            foreground: [30, 30, 30, 255],
            grid: [225, 225, 225, 255],
        }
    }

    /// Appends a series (builder style).
    #[must_use]
    pub(crate) fn with_series(
        mut self,
        label: impl Into<String>,
        color: [u8; 4],
        values: Vec<f32>,
    ) -> Self {
        self.series.push(Series::new(label, color, values));
        self
    }

    fn scale(&self) -> u32 {
        self.font_scale.max(1)
    }

    fn samples(&self) -> usize {
        self.series
            .iter()
            .map(|s| s.values.len())
            .max()
            .unwrap_or(0)
    }

    /// The y range actually used, as `(lo, hi)` with `lo < hi` (see [`y_range`](Self::y_range)).
    #[must_use]
    pub(crate) fn effective_y_range(&self) -> (f64, f64) {
        if let Some((a, b)) = self.y_range
            && a.is_finite()
            && b.is_finite()
        {
            let (lo, hi) = (f64::from(a.min(b)), f64::from(a.max(b)));
            if lo < hi {
                return (lo, hi);
            }
            return widen(lo);
        }
        let finite = self
            .series
            .iter()
            .flat_map(|s| &s.values)
            .filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(f64::from(v)), hi.max(f64::from(v)))
        });
        if lo > hi {
            return (0.0, 1.0);
        }
        if lo == hi {
            return widen(lo);
        }
        let step = nice_step((hi - lo) / 5.0);
        let (nlo, nhi) = ((lo / step).floor() * step, (hi / step).ceil() * step);
        if nlo.is_finite() && nhi.is_finite() && nlo < nhi {
            (nlo, nhi)
        } else {
            (lo, hi)
        }
    }

    /// The x range actually used, as `(first sample, last sample)` (see
    /// [`x_range`](Self::x_range)).
    #[must_use]
    pub(crate) fn effective_x_range(&self) -> (f64, f64) {
        if let Some((a, b)) = self.x_range
            && a.is_finite()
            && b.is_finite()
            && a != b
        {
            return (f64::from(a), f64::from(b));
        }
        (0.0, self.samples().saturating_sub(1).max(1) as f64)
    }

    fn title_lines(&self, width: u32) -> Vec<String> {
        wrap_text(
            &self.title,
            width.saturating_sub(2 * self.pad()),
            2 * self.scale(),
        )
    }

    fn pad(&self) -> u32 {
        6 * self.scale()
    }

    /// Legend rows: each is a list of `(series index, x offset from the row start)`.
    fn legend_rows(&self, width: u32) -> Vec<Vec<(usize, u32)>> {
        let s = self.scale();
        let mut rows: Vec<Vec<(usize, u32)>> = Vec::new();
        let mut x = 0u32;
        for (i, series) in self.series.iter().enumerate() {
            let entry = swatch_width(s) + 4 * s + text_width(&series.label, s);
            if rows.is_empty() || (x > 0 && x.saturating_add(entry) > width) {
                rows.push(Vec::new());
                x = 0;
            }
            if let Some(row) = rows.last_mut() {
                row.push((i, x));
            }
            x = x.saturating_add(entry).saturating_add(12 * s);
        }
        rows
    }

    /// Computes where everything goes in a `width`×`height` image.
    ///
    /// From the top (`s` the font scale): padding `6·s`, the title lines (`22·s` each),
    /// the legend rows and the y-axis name (`11·s` each), each group followed by a gap
    /// of half a line, the plot area, then ticks, tick labels, the x-axis name and
    /// padding. Left of the area: padding, the widest y tick label and a tick;
    /// right of it: padding plus room for half the last x tick label. In an image too
    /// small for all that the area collapses (see [`PlotFrame::has_area`]).
    #[must_use]
    pub(crate) fn frame(&self, width: u32, height: u32) -> PlotFrame {
        let s = self.scale();
        let pad = self.pad();
        let lh = line_height(s);
        let (y_lo, y_hi) = self.effective_y_range();
        let (x_lo, x_hi) = self.effective_x_range();
        let mut top = pad;
        let title_lines = len_u32(self.title_lines(width).len());
        if title_lines > 0 {
            top = top
                .saturating_add(title_lines.saturating_mul(line_height(2 * s)))
                .saturating_add(lh / 2);
        }
        let legend_top = top;
        let legend_rows = len_u32(self.legend_rows(width.saturating_sub(2 * pad)).len());
        top = top.saturating_add(legend_rows.saturating_mul(lh));
        let legend_bottom = top;
        if legend_rows > 0 {
            top = top.saturating_add(lh / 2);
        }
        let y_label_top = top;
        if !self.y_label.trim().is_empty() {
            top = top.saturating_add(lh);
        }
        top = top.saturating_add(lh / 2);
        // The area's height fixes the y ticks, whose widest label fixes the left edge.
        let mut bottom_margin = TICK + 3 + text_height(s) + pad;
        if !self.x_label.trim().is_empty() {
            bottom_margin = bottom_margin.saturating_add(lh);
        }
        let bottom = height.saturating_sub(bottom_margin).max(top);
        let y_ticks = ticks(y_lo, y_hi, target_ticks(bottom - top, 3 * lh));
        let label_w = y_ticks
            .iter()
            .map(|(_, l)| text_width(l, s))
            .max()
            .unwrap_or(0);
        let left = pad.saturating_add(label_w).saturating_add(TICK + 3 + 1);
        let last_x_label = ticks(x_lo, x_hi, 2)
            .last()
            .map_or(0, |(_, l)| text_width(l, s));
        let right = width
            .saturating_sub(pad.max(last_x_label / 2 + 2))
            .max(left);
        PlotFrame {
            left,
            top,
            right,
            bottom,
            legend_top,
            legend_bottom,
            y_label_top,
            y_lo,
            y_hi,
            x_lo,
            x_hi,
            samples: self.samples(),
        }
    }

    /// Renders the plot into a `width`×`height` image laid out as in [`frame`](Self::frame).
    /// Any size is accepted; a tiny image just shows less.
    #[must_use]
    pub(crate) fn render(&self, width: u32, height: u32) -> RgbaImage {
        let mut img = RgbaImage::from_pixel(width, height, self.background.into());
        let f = self.frame(width, height);
        let s = self.scale();
        let fg = self.foreground;
        let lh = line_height(s);
        // Title.
        let mut y = self.pad();
        for line in self.title_lines(width) {
            let x = (i64::from(width) - i64::from(text_width(&line, 2 * s))) / 2;
            draw_text(&mut img, to_i32(x), to_i32(y.into()), &line, 2 * s, fg);
            y = y.saturating_add(line_height(2 * s));
        }
        // Legend.
        let pad = self.pad();
        let mut ly = f.legend_top;
        for row in self.legend_rows(width.saturating_sub(2 * pad)) {
            for (i, dx) in row {
                let series = &self.series[i];
                let x = pad.saturating_add(dx);
                let mid = i64::from(ly) + i64::from(text_height(s)) / 2;
                let thick = self.line_width() as u64;
                fill_rect(
                    &mut img,
                    x.into(),
                    mid - (thick / 2) as i64,
                    swatch_width(s).into(),
                    thick,
                    series.color,
                );
                let tx = x.saturating_add(swatch_width(s) + 4 * s);
                draw_text(
                    &mut img,
                    to_i32(tx.into()),
                    to_i32(ly.into()),
                    &series.label,
                    s,
                    fg,
                );
            }
            ly = ly.saturating_add(lh);
        }
        if !self.y_label.trim().is_empty() {
            draw_text(
                &mut img,
                to_i32(pad.into()),
                to_i32(f.y_label_top.into()),
                &self.y_label,
                s,
                fg,
            );
        }
        if f.right <= f.left || f.bottom <= f.top {
            return img;
        }
        let (area_w, area_h) = (f.right - f.left, f.bottom - f.top);
        // Grid lines and tick labels.
        let y_ticks = ticks(f.y_lo, f.y_hi, target_ticks(area_h, 3 * lh));
        for (v, label) in &y_ticks {
            let row = f.y_of(*v).floor() as i64;
            fill_rect(&mut img, f.left.into(), row, area_w.into(), 1, self.grid);
            fill_rect(
                &mut img,
                i64::from(f.left) - 1 - i64::from(TICK),
                row,
                TICK.into(),
                1,
                fg,
            );
            let tx = i64::from(f.left) - 1 - i64::from(TICK) - 3 - i64::from(text_width(label, s));
            let ty = row - i64::from(text_height(s)) / 2 + i64::from(s);
            draw_text(&mut img, to_i32(tx), to_i32(ty), label, s, fg);
        }
        let min_gap = ticks(f.x_lo, f.x_hi, 2)
            .iter()
            .map(|(_, l)| text_width(l, s))
            .max()
            .unwrap_or(0)
            .saturating_add(8 * s);
        let x_ticks = ticks(f.x_lo, f.x_hi, target_ticks(area_w, min_gap));
        for (u, label) in &x_ticks {
            let col = f.x_of(*u).floor() as i64;
            fill_rect(&mut img, col, f.top.into(), 1, area_h.into(), self.grid);
            fill_rect(&mut img, col, i64::from(f.bottom) + 1, 1, TICK.into(), fg);
            let tx = col - i64::from(text_width(label, s)) / 2;
            let ty = i64::from(f.bottom) + 1 + i64::from(TICK) + 3;
            draw_text(&mut img, to_i32(tx), to_i32(ty), label, s, fg);
        }
        if !self.x_label.trim().is_empty() {
            let tx = i64::from(f.left)
                + (i64::from(area_w) - i64::from(text_width(&self.x_label, s))) / 2;
            let ty = i64::from(f.bottom) + 1 + i64::from(TICK) + 3 + i64::from(lh);
            draw_text(&mut img, to_i32(tx), to_i32(ty), &self.x_label, s, fg);
        }
        // Axes: the y axis left of the area, the x axis under it.
        fill_rect(
            &mut img,
            i64::from(f.left) - 1,
            f.top.into(),
            1,
            u64::from(area_h) + 1,
            fg,
        );
        fill_rect(
            &mut img,
            i64::from(f.left) - 1,
            f.bottom.into(),
            u64::from(area_w) + 1,
            1,
            fg,
        );
        if f.has_area() {
            for series in &self.series {
                self.draw_series(&mut img, &f, series);
            }
        }
        img
    }

    fn line_width(&self) -> f32 {
        if self.line_width.is_nan() {
            1.0
        } else {
            self.line_width.clamp(1.0, 64.0)
        }
    }

    /// Draws one series as an anti-aliased polyline clipped to the plot area. Coverage
    /// is accumulated per pixel as the maximum over the segments (so joints are not
    /// blended twice) and blended once: a pixel at distance `d` from the polyline gets
    /// coverage `clamp(line_width/2 + 0.5 − d, 0, 1)`.
    fn draw_series(&self, img: &mut RgbaImage, f: &PlotFrame, series: &Series) {
        let (w, h) = ((f.right - f.left) as usize, (f.bottom - f.top) as usize);
        let mut coverage = vec![0f32; w * h];
        let half = f64::from(self.line_width()) / 2.0;
        let reach = half + 1.0;
        let (x0, y0) = (f64::from(f.left), f64::from(f.top));
        let (x1, y1) = (f64::from(f.right), f64::from(f.bottom));
        let point = |i: usize, v: f32| (f.x_of(f.sample_x(i)), f.y_of(f64::from(v)));
        let mut segments: Vec<((f64, f64), (f64, f64))> = Vec::new();
        if series.values.len() == 1 && series.values[0].is_finite() {
            let p = point(0, series.values[0]);
            segments.push((p, p));
        }
        for (i, pair) in series.values.windows(2).enumerate() {
            if pair[0].is_finite() && pair[1].is_finite() {
                segments.push((point(i, pair[0]), point(i + 1, pair[1])));
            }
        }
        for (a, b) in segments {
            let Some((a, b)) = clip_segment(a, b, (x0 - reach, y0 - reach, x1 + reach, y1 + reach))
            else {
                continue;
            };
            let cx0 = ((a.0.min(b.0) - reach).floor().max(x0) - x0) as usize;
            let cx1 = ((a.0.max(b.0) + reach).ceil().min(x1) - x0) as usize;
            let cy0 = ((a.1.min(b.1) - reach).floor().max(y0) - y0) as usize;
            let cy1 = ((a.1.max(b.1) + reach).ceil().min(y1) - y0) as usize;
            for py in cy0..cy1 {
                for px in cx0..cx1 {
                    let centre = (x0 + px as f64 + 0.5, y0 + py as f64 + 0.5);
                    let d = distance_to_segment(centre, a, b);
                    let c = (half + 0.5 - d).clamp(0.0, 1.0) as f32;
                    let slot = &mut coverage[py * w + px];
                    *slot = slot.max(c);
                }
            }
        }
        for py in 0..h {
            for px in 0..w {
                let c = coverage[py * w + px];
                if c > 0.0 {
                    let pixel = img.get_pixel_mut(f.left + px as u32, f.top + py as u32);
                    blend_pixel(pixel, series.color, c);
                }
            }
        }
    }
}

/// Width of a legend swatch at font scale `s`.
fn swatch_width(s: u32) -> u32 {
    16 * s
}

fn len_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn to_i32(v: i64) -> i32 {
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

/// How many ticks fit along `length` pixels with at least `min_gap` between them
/// (2 to 10).
fn target_ticks(length: u32, min_gap: u32) -> usize {
    (length / min_gap.max(1)).clamp(2, 10) as usize
}

/// The smallest of 1, 2, 5 or 10 times a power of ten that is at least `raw` (1 for
/// non-positive or non-finite `raw`).
fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|&step| step >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * magnitude)
}

/// `v ± max(0.5, 5 %·|v|)`: a non-empty range around `v` even where 0.5 is below the
/// precision of `v`.
fn widen(v: f64) -> (f64, f64) {
    let d = (0.05 * v.abs()).max(0.5);
    (v - d, v + d)
}

/// Tick values in `[lo, hi]` (either order) at a nice step giving about `target`
/// intervals, each with its label. Labels have as many decimals as the step needs;
/// when the values reach 10⁶ or the step is below 10⁻⁶ they are written in scientific
/// notation with as many significant digits as the step needs (at most 7).
/// At most [`MAX_TICKS`] ticks; none for a non-finite or empty range.
fn ticks(lo: f64, hi: f64, target: usize) -> Vec<(f64, String)> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Vec::new();
    }
    let step = nice_step((hi - lo) / target.max(1) as f64);
    let step_exp = step.log10().floor();
    let max_exp = lo.abs().max(hi.abs()).log10().floor();
    let scientific = max_exp >= 6.0 || step_exp < -6.0;
    let decimals = if scientific {
        (max_exp - step_exp).clamp(0.0, 6.0) as usize
    } else {
        (-step_exp).clamp(0.0, 6.0) as usize
    };
    let first = (lo / step - 1e-9).ceil();
    let mut out = Vec::new();
    for k in 0..MAX_TICKS {
        let mut v = (first + k as f64) * step;
        if v > hi + step * 1e-9 {
            break;
        }
        if v.abs() < step * 1e-6 {
            v = 0.0; // no "-0.0"
        }
        let label = if scientific {
            format!("{v:.decimals$e}")
        } else {
            format!("{v:.decimals$}")
        };
        out.push((v, label));
    }
    out
}

/// Liang–Barsky clipping of segment `a`–`b` to the rectangle `(x0, y0, x1, y1)`.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    rect: (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - rect.0),
        (dx, rect.2 - a.0),
        (-dy, a.1 - rect.1),
        (dy, rect.3 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 || !t0.is_finite() || !t1.is_finite() {
        return None;
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Euclidean distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const RED: [u8; 4] = [220, 20, 30, 255];
    const BLUE: [u8; 4] = [20, 60, 220, 255];

    fn count_colour(
        img: &RgbaImage,
        c: [u8; 4],
        rows: std::ops::Range<u32>,
        cols: std::ops::Range<u32>,
    ) -> usize {
        rows.flat_map(|y| cols.clone().map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 == c)
            .count()
    }

    /// Intensity along one scanline across a circle of radius 1 tessellated into
    /// `facets` flat pieces, lit by a directional light: ambient + diffuse·(N·L) +
    /// specular·(R·V)^shininess, with the normal per facet (flat), the intensity
    /// interpolated between the facet's vertices (Gouraud) or the normal interpolated
    /// and renormalised (Phong).
    fn scanline(samples: usize, facets: usize) -> [Vec<f32>; 3] {
        let light = {
            let (x, y) = (-0.5f64, 1.0f64);
            let n = (x * x + y * y).sqrt();
            (x / n, y / n)
        };
        let intensity = |n: (f64, f64)| {
            let ndotl = (n.0 * light.0 + n.1 * light.1).max(0.0);
            // Viewer along +y: R = 2(N·L)N − L, R·V = R.y.
            let r_dot_v = (2.0 * ndotl * n.1 - light.1).max(0.0);
            0.1 + 0.6 * ndotl + 0.3 * r_dot_v.powf(20.0)
        };
        let vertex = |k: usize| {
            let a = std::f64::consts::PI * (1.0 - k as f64 / facets as f64);
            (a.cos(), a.sin())
        };
        let mut out = [Vec::new(), Vec::new(), Vec::new()];
        for i in 0..samples {
            let x = -1.0 + 2.0 * (i as f64 + 0.5) / samples as f64;
            let k = (0..facets)
                .find(|&k| x <= vertex(k + 1).0)
                .unwrap_or(facets - 1);
            let (a, b) = (vertex(k), vertex(k + 1));
            let t = ((x - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
            let mid = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
            let len = (mid.0 * mid.0 + mid.1 * mid.1).sqrt();
            out[0].push(intensity((mid.0 / len, mid.1 / len)) as f32);
            out[1].push((intensity(a) * (1.0 - t) + intensity(b) * t) as f32);
            let n = (a.0 * (1.0 - t) + b.0 * t, a.1 * (1.0 - t) + b.1 * t);
            let len = (n.0 * n.0 + n.1 * n.1).sqrt();
            out[2].push(intensity((n.0 / len, n.1 / len)) as f32);
        }
        out
    }

    fn mach_band_plot() -> LinePlot {
        let [flat, gouraud, phong] = scanline(240, 7);
        let mut plot = LinePlot::new("Intensity along one scanline");
        plot.x_label = "pixel x".into();
        plot.y_label = "intensity".into();
        plot.y_range = Some((0.0, 1.0));
        plot.with_series("flat", [200, 60, 40, 255], flat)
            .with_series("Gouraud", [40, 120, 200, 255], gouraud)
            .with_series("Phong", [40, 160, 60, 255], phong)
    }

    /// Writes an example plot and a captioned figure to `$LUMEN_PREVIEW_DIR` when set,
    /// and checks that each series shows up in the image.
    #[test]
    fn example_plot() {
        let plot = mach_band_plot();
        let img = plot.render(720, 360);
        assert_eq!(img.dimensions(), (720, 360));
        let f = plot.frame(720, 360);
        for s in &plot.series {
            let n = count_colour(&img, s.color, f.top..f.bottom, f.left..f.right);
            assert!(n > 300, "{} has only {n} full pixels", s.label);
        }
        if let Some(dir) = std::env::var_os("LUMEN_PREVIEW_DIR") {
            let dir = std::path::Path::new(&dir);
            img.save(dir.join("plot_test.png"))
                .expect("write plot preview");
            let mut big = plot.clone();
            big.font_scale = 2;
            big.render(1000, 560)
                .save(dir.join("plot_test_scale2.png"))
                .expect("write plot preview");
            let strip = image::RgbaImage::from_fn(720, 40, |x, _| {
                let i = (x as usize * 240 / 720).min(239);
                let v = (plot.series[0].values[i].clamp(0.0, 1.0) * 255.0) as u8;
                image::Rgba([v, v, v, 255])
            });
            let figure = crate::sheet::vstack(&[strip, img], 6, [255, 255, 255, 255]);
            crate::sheet::caption_with(
                &figure,
                "Figure 3: flat shading makes steps, Gouraud kinks, Phong a smooth highlight",
                &crate::sheet::CaptionStyle::default(),
            )
            .save(dir.join("figure_test.png"))
            .expect("write figure preview");
        }
    }

    #[test]
    fn constant_series_is_a_horizontal_line_at_its_row() {
        for (v, height) in [(0.5f32, 121u32), (0.25, 160), (0.9, 97)] {
            let mut plot = LinePlot::new("t").with_series("c", RED, vec![v; 30]);
            plot.y_range = Some((0.0, 1.0));
            let img = plot.render(200, height);
            let f = plot.frame(200, height);
            assert!(f.has_area());
            let y = f.y_of(f64::from(v));
            // Expected row from the documented mapping, computed independently.
            let expected =
                f64::from(f.top) + 0.5 + f64::from(1.0 - v) * f64::from(f.bottom - f.top - 1);
            assert!((y - expected).abs() < 1e-9);
            let row = y.floor() as u32;
            for x in f.left + 1..f.right - 1 {
                assert_eq!(img.get_pixel(x, row).0, RED, "column {x}, row {row}");
            }
            // Nothing red more than the line's reach away from it.
            let far = count_colour(&img, RED, f.top..row.saturating_sub(2), 0..200)
                + count_colour(&img, RED, row + 3..height, 0..200);
            assert_eq!(far, 0);
        }
    }

    #[test]
    fn ramp_follows_the_value_mapping() {
        let values: Vec<f32> = (0..50).map(|i| i as f32 / 49.0).collect();
        let mut plot = LinePlot::new("").with_series("ramp", BLUE, values);
        plot.y_range = Some((0.0, 1.0));
        let img = plot.render(300, 200);
        let f = plot.frame(300, 200);
        for x in (f.left + 2..f.right - 2).step_by(7) {
            let u = f.x_lo
                + (f64::from(x) + 0.5 - f64::from(f.left) - 0.5) / f64::from(f.right - f.left - 1)
                    * (f.x_hi - f.x_lo);
            let v = u / 49.0;
            let expected = f.y_of(v);
            let rows: Vec<u32> = (f.top..f.bottom)
                .filter(|&y| img.get_pixel(x, y).0 == BLUE)
                .collect();
            assert!(!rows.is_empty(), "column {x}");
            let mean = rows.iter().map(|&r| f64::from(r) + 0.5).sum::<f64>() / rows.len() as f64;
            assert!(
                (mean - expected).abs() <= 1.0,
                "column {x}: {mean} vs {expected}"
            );
        }
    }

    #[test]
    fn non_finite_samples_leave_gaps() {
        let mut values = vec![0.5f32; 21];
        values[10] = f32::NAN;
        values[15] = f32::INFINITY;
        let mut plot = LinePlot::new("").with_series("gappy", RED, values);
        plot.y_range = Some((0.0, 1.0));
        let img = plot.render(400, 150);
        let f = plot.frame(400, 150);
        for gap in [10, 15] {
            let col = f.x_of(f.sample_x(gap)).floor() as u32;
            assert_eq!(
                count_colour(&img, RED, f.top..f.bottom, col - 3..col + 4),
                0
            );
        }
        let col = f.x_of(f.sample_x(5)).floor() as u32;
        assert!(count_colour(&img, RED, f.top..f.bottom, col..col + 1) > 0);
    }

    #[test]
    fn later_series_are_drawn_on_top_and_legend_shows_colours() {
        let mut plot = LinePlot::new("Two")
            .with_series("under", RED, vec![0.5; 10])
            .with_series("over", BLUE, vec![0.5; 10]);
        plot.y_range = Some((0.0, 1.0));
        let img = plot.render(300, 200);
        let f = plot.frame(300, 200);
        let row = f.y_of(0.5).floor() as u32;
        assert_eq!(img.get_pixel((f.left + f.right) / 2, row).0, BLUE);
        assert!(f.legend_bottom > f.legend_top && f.legend_bottom <= f.top);
        for c in [RED, BLUE] {
            assert!(
                count_colour(&img, c, f.legend_top..f.legend_bottom, 0..300) >= 16,
                "swatch {c:?}"
            );
        }
        // Tick labels are left of the y axis and under the x axis.
        let fg = plot.foreground;
        assert!(count_colour(&img, fg, f.top..f.bottom, 0..f.left - 1 - TICK) > 0);
        assert!(count_colour(&img, fg, f.bottom + 1 + TICK..200, f.left..f.right) > 0);
        // The axes themselves.
        assert_eq!(img.get_pixel(f.left - 1, f.top + 3).0, fg);
        assert_eq!(img.get_pixel(f.left + 3, f.bottom).0, fg);
    }

    #[test]
    fn ranges() {
        let auto = |values: Vec<f32>| {
            LinePlot::new("")
                .with_series("", RED, values)
                .effective_y_range()
        };
        assert_eq!(auto(vec![0.13, 0.87, f32::NAN]), (0.0, 1.0));
        assert_eq!(auto(vec![3.0, 3.0]), (2.5, 3.5));
        assert_eq!(auto(vec![f32::NAN]), (0.0, 1.0));
        assert_eq!(auto(vec![]), (0.0, 1.0));
        assert_eq!(auto(vec![-3.0, 7.0]), (-4.0, 8.0));
        let mut p = LinePlot::new("");
        p.y_range = Some((1.0, -1.0));
        assert_eq!(p.effective_y_range(), (-1.0, 1.0));
        p.y_range = Some((2.0, 2.0));
        assert_eq!(p.effective_y_range(), (1.5, 2.5));
        p.y_range = Some((1e38, 1e38));
        let (lo, hi) = p.effective_y_range();
        assert!(lo < 1e38 && hi > 1e38 && (hi - lo - 1e37).abs() < 1e30);
        p.y_range = Some((f32::NAN, 2.0));
        assert_eq!(p.effective_y_range(), (0.0, 1.0));
        assert_eq!(p.effective_x_range(), (0.0, 1.0));
        let p = p.with_series("", RED, vec![0.0; 11]);
        assert_eq!(p.effective_x_range(), (0.0, 10.0));
        let mut p = p;
        p.x_range = Some((-1.0, 1.0));
        assert_eq!(p.effective_x_range(), (-1.0, 1.0));
        let f = p.frame(200, 100);
        assert_eq!((f.sample_x(0), f.sample_x(10)), (-1.0, 1.0));
        assert!((f.sample_x(5)).abs() < 1e-12);
    }

    #[test]
    fn nice_ticks() {
        let labels = |lo, hi, n| {
            ticks(lo, hi, n)
                .into_iter()
                .map(|(_, l)| l)
                .collect::<Vec<_>>()
        };
        assert_eq!(
            labels(0.0, 1.0, 5),
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        );
        assert_eq!(labels(-1.0, 1.0, 4), ["-1.0", "-0.5", "0.0", "0.5", "1.0"]);
        assert_eq!(labels(0.0, 239.0, 5), ["0", "50", "100", "150", "200"]);
        assert_eq!(labels(1.0, 0.0, 2), ["0.0", "0.5", "1.0"]);
        assert_eq!(
            labels(-0.3, 0.3, 3),
            ["-0.2", "0.0", "0.2"],
            "no negative zero"
        );
        assert!(ticks(0.0, f64::NAN, 5).is_empty());
        assert!(ticks(1.0, 1.0, 5).is_empty());
        assert!(ticks(0.0, 1e300, 5).len() <= MAX_TICKS);
        assert_eq!(labels(0.0, 3e7, 3), ["0e0", "1e7", "2e7", "3e7"]);
        assert_eq!(
            labels(0.0, 3e6, 6),
            [
                "0.0e0", "5.0e5", "1.0e6", "1.5e6", "2.0e6", "2.5e6", "3.0e6"
            ]
        );
        assert_eq!(labels(1e-7, 5e-7, 2), ["2e-7", "4e-7"]);
        assert_eq!(labels(-1e38, 1e38, 2), ["-1e38", "0e0", "1e38"]);
        assert_eq!(nice_step(0.148), 0.2);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(-1.0), 1.0);
    }

    #[test]
    fn segment_helpers() {
        let rect = (0.0, 0.0, 10.0, 10.0);
        assert_eq!(
            clip_segment((-5.0, 5.0), (15.0, 5.0), rect),
            Some(((0.0, 5.0), (10.0, 5.0)))
        );
        assert_eq!(clip_segment((-5.0, -5.0), (-1.0, 20.0), rect), None);
        assert_eq!(
            clip_segment((2.0, 2.0), (2.0, 2.0), rect),
            Some(((2.0, 2.0), (2.0, 2.0)))
        );
        assert!(clip_segment((5.0, -1e300), (5.0, 1e300), rect).is_some());
        assert_eq!(
            distance_to_segment((0.0, 3.0), (-1.0, 0.0), (1.0, 0.0)),
            3.0
        );
        assert_eq!(distance_to_segment((4.0, 4.0), (0.0, 0.0), (1.0, 0.0)), 5.0);
        assert_eq!(distance_to_segment((1.0, 1.0), (1.0, 2.0), (1.0, 2.0)), 1.0);
    }

    #[test]
    fn tiny_and_odd_sizes() {
        let plot = mach_band_plot();
        for (w, h) in [(0, 0), (1, 1), (30, 20), (5, 400), (400, 5)] {
            assert_eq!(plot.render(w, h).dimensions(), (w, h));
        }
        let mut thick = plot.clone();
        thick.line_width = f32::NAN;
        assert_eq!(thick.line_width(), 1.0);
        thick.line_width = 1e9;
        assert_eq!(thick.render(120, 80).dimensions(), (120, 80));
        let single = LinePlot::new("").with_series("dot", RED, vec![0.5]);
        let img = single.render(100, 80);
        let f = single.frame(100, 80);
        let (x, y) = (
            f.x_of(f.sample_x(0)).floor() as u32,
            f.y_of(0.5).floor() as u32,
        );
        assert_eq!(img.get_pixel(x, y).0, RED, "a single sample is a dot");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        /// Any data, range and size: no panic, the requested size, and fully covered
        /// series pixels only in the plot area or the legend band.
        #[test]
        fn plots_never_panic_and_stay_in_the_frame(
            values in prop::collection::vec(
                prop_oneof![4 => -2.0f32..2.0, 1 => Just(f32::NAN), 1 => Just(f32::INFINITY), 1 => any::<f32>()],
                0..60,
            ),
            y_range in prop::option::of((any::<f32>(), any::<f32>())),
            width in 0u32..260,
            height in 0u32..200,
            title in "[ -~]{0,30}",
            line_width in 0.0f32..6.0,
        ) {
            let colour = [1, 2, 253, 255];
            let mut plot = LinePlot::new(title).with_series("s", colour, values);
            plot.y_range = y_range;
            plot.line_width = line_width;
            let img = plot.render(width, height);
            prop_assert_eq!(img.dimensions(), (width, height));
            let f = plot.frame(width, height);
            for (x, y, p) in img.enumerate_pixels() {
                if p.0 == colour {
                    let in_area = (f.left..f.right).contains(&x) && (f.top..f.bottom).contains(&y);
                    let in_legend = (f.legend_top..f.legend_bottom).contains(&y);
                    prop_assert!(in_area || in_legend, "({}, {}) outside {:?}", x, y, f);
                }
            }
        }
    }
}
