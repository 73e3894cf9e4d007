//! PNG line charts a person can read at a glance: a title, both axes with numbered ticks and
//! labels, a light grid, and a legend naming each series.
//!
//! The chart is rasterised here (no system font or drawing library): text uses the public-domain
//! 8×8 bitmap font of the `font8x8` crate drawn at twice its size, lines are drawn two pixels wide,
//! and the image is written as 8-bit RGB with the `png` crate.

use std::io::BufWriter;
use std::path::Path;

use anyhow::Context;
use font8x8::UnicodeFonts;

/// One named curve: points `(x, y)` in the axes' units, drawn in the given order. Non-finite
/// points break the line.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    pub label: &'a str,
    pub points: &'a [(f64, f64)],
}

/// Image size (pixels).
const WIDTH: usize = 1000;
const HEIGHT: usize = 600;
/// Plot area margins (pixels): room for the tick labels and the axis labels.
const LEFT: usize = 150;
const RIGHT: usize = 30;
const TOP: usize = 60;
const BOTTOM: usize = 80;
/// Text scale: each font pixel becomes `SCALE × SCALE` image pixels (glyphs 16 px).
const SCALE: usize = 2;
const GLYPH: usize = 8 * SCALE;

type Rgb = [u8; 3];
const WHITE: Rgb = [255, 255, 255];
const BLACK: Rgb = [0, 0, 0];
const GRID: Rgb = [225, 225, 225];
/// Distinct colours for up to eight series (then they repeat).
const PALETTE: [Rgb; 8] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// How [`chart`] draws beyond [`line_chart`]: which series are markers instead of lines, and
/// whether the x ticks are whole numbers (episodes, counts).
#[derive(Debug, Clone, Copy, Default)]
pub struct ChartStyle<'a> {
    /// Indices into the series of those drawn as separate square markers (7 px) at their points:
    /// a series of one point is then visible.
    pub markers: &'a [usize],
    /// X ticks on whole numbers only (a step of at least 1).
    pub integer_x: bool,
}

/// Draws `series` as a line chart and writes it to `path` as a PNG (1000 × 600 pixels). The
/// axes span the finite points of all series, rounded out to tick values.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> anyhow::Result<()> {
    chart(path, title, x_label, y_label, series, ChartStyle::default())
}

/// [`line_chart`] with a [`ChartStyle`].
pub fn chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    style: ChartStyle,
) -> anyhow::Result<()> {
    let mut canvas = Canvas::new(WIDTH, HEIGHT);
    let finite = || {
        series.iter().flat_map(|s| s.points.iter()).filter(|p| p.0.is_finite() && p.1.is_finite())
    };
    let (x_range, y_range) = match finite().next() {
        Some(_) => (range(finite().map(|p| p.0)), range(finite().map(|p| p.1))),
        None => ((0.0, 1.0), (0.0, 1.0)),
    };
    let x_axis = if style.integer_x { Axis::whole(x_range, 8) } else { Axis::new(x_range, 8) };
    let y_axis = Axis::new(y_range, 6);
    let (x0, x1, y0, y1) = (LEFT, WIDTH - RIGHT, TOP, HEIGHT - BOTTOM);
    let to_px = |x: f64, y: f64| {
        (
            x0 as f64 + (x - x_axis.lo) / (x_axis.hi - x_axis.lo) * (x1 - x0) as f64,
            y1 as f64 - (y - y_axis.lo) / (y_axis.hi - y_axis.lo) * (y1 - y0) as f64,
        )
    };

    // Grid and ticks.
    for &v in &x_axis.ticks {
        let (px, _) = to_px(v, y_axis.lo);
        let px = px.round() as usize;
        canvas.vline(px, y0, y1, GRID);
        canvas.vline(px, y1, y1 + 6, BLACK);
        let text = x_axis.format(v);
        canvas.text(px.saturating_sub(text_width(&text) / 2), y1 + 12, &text, BLACK);
    }
    for &v in &y_axis.ticks {
        let (_, py) = to_px(x_axis.lo, v);
        let py = py.round() as usize;
        canvas.hline(x0, x1, py, GRID);
        canvas.hline(x0 - 6, x0, py, BLACK);
        let text = y_axis.format(v);
        canvas.text(
            x0.saturating_sub(12 + text_width(&text)),
            py.saturating_sub(GLYPH / 2),
            &text,
            BLACK,
        );
    }
    // Frame.
    canvas.hline(x0, x1, y0, BLACK);
    canvas.hline(x0, x1, y1, BLACK);
    canvas.vline(x0, y0, y1, BLACK);
    canvas.vline(x1, y0, y1, BLACK);

    // Curves, clipped to the plot area.
    canvas.clip = (x0 + 1, y0 + 1, x1 - 1, y1 - 1);
    for (k, s) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        if style.markers.contains(&k) {
            for &(x, y) in s.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                canvas.marker(to_px(x, y), colour);
            }
            continue;
        }
        let mut last: Option<(f64, f64)> = None;
        for &(x, y) in s.points {
            if !(x.is_finite() && y.is_finite()) {
                last = None;
                continue;
            }
            let p = to_px(x, y);
            match last {
                Some(q) => canvas.line(q, p, colour),
                None => canvas.line(p, p, colour),
            }
            last = Some(p);
        }
    }
    canvas.clip = (0, 0, WIDTH - 1, HEIGHT - 1);

    // Title, axis labels, legend.
    canvas.text((WIDTH.saturating_sub(text_width(title))) / 2, 20, title, BLACK);
    let xl = x0 + (x1 - x0) / 2;
    canvas.text(xl.saturating_sub(text_width(x_label) / 2), HEIGHT - 34, x_label, BLACK);
    let yl = y0 + (y1 - y0) / 2 + text_width(y_label) / 2;
    canvas.text_vertical(14, yl.min(HEIGHT - 1), y_label, BLACK);
    draw_legend(&mut canvas, series, style.markers, (x0, y0, x1, y1));

    write_png(path, &canvas).with_context(|| format!("cannot write plot {}", path.display()))
}

/// The legend box in the corner of the plot area `(x0, y0, x1, y1)` that hides the fewest curve
/// pixels (top right first on a tie).
fn draw_legend(
    canvas: &mut Canvas,
    series: &[Series],
    markers: &[usize],
    (x0, y0, x1, y1): (usize, usize, usize, usize),
) {
    if series.is_empty() {
        return;
    }
    let widest = series.iter().map(|s| text_width(s.label)).max().unwrap_or(0);
    let row = GLYPH + 8;
    let (w, h) = (widest + 60, series.len() * row + 8);
    let (left, right) = (x0 + 10, x1.saturating_sub(w + 10).max(x0 + 10));
    let (top, bottom) = (y0 + 10, y1.saturating_sub(h + 10).max(y0 + 10));
    let corners = [(right, top), (left, top), (right, bottom), (left, bottom)];
    let hidden = |&(bx, by): &(usize, usize)| canvas.count_curve_pixels(bx, by, bx + w, by + h);
    let (bx, by) = corners.iter().copied().min_by_key(hidden).unwrap_or(corners[0]);
    canvas.fill(bx, by, bx + w, by + h, WHITE);
    canvas.hline(bx, bx + w, by, BLACK);
    canvas.hline(bx, bx + w, by + h, BLACK);
    canvas.vline(bx, by, by + h, BLACK);
    canvas.vline(bx + w, by, by + h, BLACK);
    for (k, s) in series.iter().enumerate() {
        let y = by + 8 + k * row;
        let colour = PALETTE[k % PALETTE.len()];
        let mid = (y + GLYPH / 2) as f64;
        if markers.contains(&k) {
            canvas.marker(((bx + 24) as f64, mid), colour);
        } else {
            canvas.line(((bx + 8) as f64, mid), ((bx + 40) as f64, mid), colour);
        }
        canvas.text(bx + 50, y, s.label, BLACK);
    }
}

/// `(min, max)` of the values.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

/// An axis: its span, rounded out to whole tick steps, and the tick values.
struct Axis {
    lo: f64,
    hi: f64,
    step: f64,
    ticks: Vec<f64>,
}

impl Axis {
    /// About `target` ticks on a step of 1, 2 or 5 × 10^k covering `(min, max)`.
    fn new((min, max): (f64, f64), target: usize) -> Self {
        let (mut min, mut max) = (min, max);
        if max - min <= f64::EPSILON * max.abs().max(min.abs()).max(1e-300) {
            let pad = if min == 0.0 { 1.0 } else { 0.1 * min.abs() };
            min -= pad;
            max += pad;
        }
        let raw = (max - min) / target as f64;
        let mag = 10f64.powf(raw.log10().floor());
        let step =
            [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|&s| s >= raw).unwrap_or(10.0 * mag);
        let lo = (min / step).floor() * step;
        let hi = (max / step).ceil() * step;
        let n = ((hi - lo) / step).round() as usize;
        let ticks = (0..=n).map(|k| lo + k as f64 * step).collect();
        Self { lo, hi, step, ticks }
    }

    /// As [`Axis::new`] with a step of at least 1, for whole-number data.
    fn whole((min, max): (f64, f64), target: usize) -> Self {
        let axis = Self::new((min, max), target);
        if axis.step >= 1.0 {
            return axis;
        }
        let (lo, hi) = (min.floor().min(max.floor() - 1.0), max.ceil().max(min.floor() + 1.0));
        let ticks = (0..=((hi - lo) as usize)).map(|k| lo + k as f64).collect();
        Self { lo, hi, step: 1.0, ticks }
    }

    /// A tick value with as many decimals as the step needs ("0.25", "-0.010", "1e-05").
    fn format(&self, v: f64) -> String {
        let v = if v.abs() < 1e-9 * self.step { 0.0 } else { v };
        let big = self.hi.abs().max(self.lo.abs());
        if self.step < 1e-4 || big >= 1e6 {
            return format!("{v:.1e}");
        }
        let decimals = (-self.step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// Width in pixels of a line of text.
fn text_width(s: &str) -> usize {
    s.chars().count() * GLYPH
}

fn glyph(c: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .or_else(|| font8x8::GREEK_FONTS.get(c))
        .or_else(|| font8x8::MISC_FONTS.get(c))
        .unwrap_or_else(|| font8x8::BASIC_FONTS.get('?').unwrap_or([0; 8]))
}

/// An RGB image with a clip rectangle `(x0, y0, x1, y1)` (inclusive) for drawing.
struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
    clip: (usize, usize, usize, usize),
}

impl Canvas {
    fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![255; width * height * 3],
            clip: (0, 0, width - 1, height - 1),
        }
    }

    /// Pixels of a curve colour in the rectangle (inclusive, clipped to the image).
    fn count_curve_pixels(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> usize {
        let mut n = 0;
        for y in y0..=y1.min(self.height - 1) {
            for x in x0..=x1.min(self.width - 1) {
                let i = (y * self.width + x) * 3;
                let p = [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]];
                n += PALETTE.contains(&p) as usize;
            }
        }
        n
    }

    fn put(&mut self, x: i64, y: i64, c: Rgb) {
        let (x0, y0, x1, y1) = self.clip;
        if x < x0 as i64 || y < y0 as i64 || x > x1 as i64 || y > y1 as i64 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 3;
        self.pixels[i..i + 3].copy_from_slice(&c);
    }

    fn hline(&mut self, x0: usize, x1: usize, y: usize, c: Rgb) {
        for x in x0..=x1 {
            self.put(x as i64, y as i64, c);
        }
    }

    fn vline(&mut self, x: usize, y0: usize, y1: usize, c: Rgb) {
        for y in y0..=y1 {
            self.put(x as i64, y as i64, c);
        }
    }

    fn fill(&mut self, x0: usize, y0: usize, x1: usize, y1: usize, c: Rgb) {
        for y in y0..=y1 {
            self.hline(x0, x1, y, c);
        }
    }

    /// A filled 7 × 7 square centred on a point (pixel coordinates).
    fn marker(&mut self, (x, y): (f64, f64), c: Rgb) {
        let (x, y) = (x.round() as i64, y.round() as i64);
        for dy in -3..=3 {
            for dx in -3..=3 {
                self.put(x + dx, y + dy, c);
            }
        }
    }

    /// A two-pixel-wide line between two points (pixel coordinates, y down).
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        // Points far outside the image (an extreme value) are clamped so the loop stays short.
        let steps =
            dx.abs().max(dy.abs()).ceil().clamp(1.0, 4.0 * (self.width + self.height) as f64);
        let n = steps as usize;
        for k in 0..=n {
            let s = k as f64 / steps;
            let (x, y) = ((a.0 + s * dx).round() as i64, (a.1 + s * dy).round() as i64);
            self.put(x, y, c);
            self.put(x + 1, y, c);
            self.put(x, y + 1, c);
            self.put(x + 1, y + 1, c);
        }
    }

    /// Text with its top-left corner at `(x, y)`.
    fn text(&mut self, x: usize, y: usize, s: &str, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        let px = x + k * GLYPH + col * SCALE;
                        let py = y + r * SCALE;
                        self.fill(px, py, px + SCALE - 1, py + SCALE - 1, c);
                    }
                }
            }
        }
    }

    /// Text rotated a quarter turn counter-clockwise (read bottom to top), its baseline-left
    /// corner at `(x, y_bottom)`.
    fn text_vertical(&mut self, x: usize, y_bottom: usize, s: &str, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        // Font (col, r) → image (x + r, y_bottom - k·GLYPH - col).
                        let px = x + r * SCALE;
                        let Some(py) = y_bottom.checked_sub(k * GLYPH + (col + 1) * SCALE) else {
                            continue;
                        };
                        self.fill(px, py, px + SCALE - 1, py + SCALE - 1, c);
                    }
                }
            }
        }
    }
}

fn write_png(path: &Path, canvas: &Canvas) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::fs::File::create(path)?;
    let mut encoder =
        png::Encoder::new(BufWriter::new(file), canvas.width as u32, canvas.height as u32);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&canvas.pixels)?;
    writer.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_numbers_covering_the_data() {
        let a = Axis::new((0.013, 0.987), 8);
        assert_eq!(a.step, 0.2);
        assert!(a.lo <= 0.013 && a.hi >= 0.987);
        assert_eq!(a.format(0.4), "0.4");
        let b = Axis::new((-0.012, 0.011), 6);
        assert_eq!(b.step, 0.005);
        assert_eq!(b.format(-0.01), "-0.010");
        let flat = Axis::new((2.0, 2.0), 6);
        assert!(flat.lo < 2.0 && flat.hi > 2.0);
    }

    #[test]
    fn whole_number_ticks_never_fall_between_integers() {
        assert_eq!(Axis::whole((1.0, 2.0), 8).ticks, vec![1.0, 2.0]);
        assert_eq!(Axis::whole((3.0, 3.0), 8).ticks, vec![2.0, 3.0, 4.0]);
        let six = Axis::whole((1.0, 6.0), 8);
        assert!(six.ticks.iter().all(|t| t.fract() == 0.0), "{:?}", six.ticks);
        assert_eq!(Axis::whole((0.0, 400.0), 8).step, Axis::new((0.0, 400.0), 8).step);
    }

    #[test]
    fn a_one_point_marker_series_is_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.png");
        let line = [(1.0, 0.0), (3.0, 1.0)];
        let one = [(2.0, 0.5)];
        let series =
            [Series { label: "line", points: &line }, Series { label: "one", points: &one }];
        let style = ChartStyle { markers: &[1], integer_x: true };
        chart(&path, "t", "x", "y", &series, style).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        let colour = PALETTE[1];
        let n = buf.chunks(3).filter(|p| p == &colour).count();
        // The 7 × 7 marker and the legend's marker.
        assert!(n >= 2 * 49, "{n} pixels of the marker's colour");
    }
}
