//! Plot writers with no font or graphics library beyond `png` and the
//! `font8x8` bitmap font: line plots (PNG and SVG), spectrograms with a colour
//! bar and overlaid order lines (PNG and SVG), and raw RGB images (PNG).
//!
//! A plot is laid out once into a list of primitives (polylines, rectangles,
//! text, embedded images) in pixel coordinates (origin top-left, y down); the
//! list is then either rasterised (anti-aliased lines by distance-to-segment
//! coverage, 8×8 glyphs scaled by an integer factor, text along y rotated by
//! 90°) or written as SVG (text as `<text>` in a monospace face sized so a
//! character is as wide as the bitmap glyph; images as embedded PNG).
//!
//! Axes: linear axes get 1–2–5 × 10^k ticks; logarithmic axes get a labelled
//! tick per decade (`0.1`, `1`, `10`, …) and unlabelled minor ticks at 2…9
//! (labels at 2 and 5 too when the axis spans less than two decades).
//! Automatic y limits are the data range padded by 5 % and widened to whole
//! tick steps; automatic x limits are the data range.
//!
//! ```no_run
//! use emvib::record::plot::LinePlot;
//! let f: Vec<f64> = (1..=1000).map(|i| 0.1 * 1.00693f64.powi(i)).collect();
//! let db: Vec<f64> = f.iter().map(|f| -20.0 * (1.0 + f * f).log10()).collect();
//! LinePlot::new("Transmissibility", "Frequency [Hz]", "|T| [dB]")
//!     .log_x()
//!     .series("seat", f.clone(), db)
//!     .write_png("frf.png")
//!     .unwrap();
//! ```

use crate::signal::stft::Spectrogram;
use std::fmt::Write as _;
use std::path::Path;

/// An 8-bit RGB colour.
pub type Rgb = [u8; 3];

/// Errors of the plot writers.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file could not be created or written.
    #[error("cannot write `{path}`: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The PNG encoder failed.
    #[error("PNG encoding failed for `{path}`: {message}")]
    Png { path: String, message: String },
    /// The plot description is unusable.
    #[error("invalid plot input `{name}`: {reason}")]
    Invalid { name: &'static str, reason: String },
}

fn invalid(name: &'static str, reason: impl Into<String>) -> PlotError {
    PlotError::Invalid {
        name,
        reason: reason.into(),
    }
}

/// Distinct series colours (the "tab10" palette).
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// Order-line colours on a spectrogram (bright on the dark end of the map).
const LINE_PALETTE: [Rgb; 6] = [
    [255, 255, 255],
    [255, 90, 90],
    [90, 230, 255],
    [255, 130, 255],
    [255, 190, 60],
    [170, 255, 130],
];

const WHITE: Rgb = [255, 255, 255];
const BLACK: Rgb = [0, 0, 0];
const AXIS: Rgb = [40, 40, 40];
const GRID: Rgb = [222, 222, 222];
const GRID_MINOR: Rgb = [240, 240, 240];

/// Largest plot side [px].
pub const MAX_SIDE: u32 = 16_384;

/// Glyph size of the bitmap font at scale 1 [px].
const GLYPH: f64 = 8.0;

// ---------------------------------------------------------------------------
// Raster image and PNG output
// ---------------------------------------------------------------------------

/// An RGB raster image, row-major, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// `3 · width · height` bytes, rows top to bottom.
    pub rgb: Vec<u8>,
}

impl Image {
    /// Image filled with `bg`.
    pub fn new(width: u32, height: u32, bg: Rgb) -> Self {
        let n = width as usize * height as usize;
        let mut rgb = Vec::with_capacity(3 * n);
        for _ in 0..n {
            rgb.extend_from_slice(&bg);
        }
        Self { width, height, rgb }
    }

    /// Pixel at `(x, y)` (None outside).
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgb> {
        if x < self.width && y < self.height {
            let i = 3 * (y as usize * self.width as usize + x as usize);
            Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
        } else {
            None
        }
    }

    /// Blends `c` with coverage `a ∈ [0, 1]` into pixel `(x, y)`.
    fn blend(&mut self, x: i64, y: i64, c: Rgb, a: f64) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || a <= 0.0 {
            return;
        }
        let a = a.min(1.0);
        let i = 3 * (y as usize * self.width as usize + x as usize);
        for (dst, &src) in self.rgb[i..i + 3].iter_mut().zip(&c) {
            let p = *dst as f64;
            *dst = (p + (src as f64 - p) * a).round().clamp(0.0, 255.0) as u8;
        }
    }

    fn set(&mut self, x: i64, y: i64, c: Rgb) {
        self.blend(x, y, c, 1.0);
    }

    /// Encodes the image as PNG into memory.
    pub fn encode_png(&self) -> Result<Vec<u8>, PlotError> {
        let mut out = Vec::new();
        encode_png_into(&mut out, self.width, self.height, &self.rgb, "<memory>")?;
        Ok(out)
    }

    /// Writes the image as an 8-bit RGB PNG.
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        write_png_rgb(path, self.width, self.height, &self.rgb)
    }
}

fn encode_png_into<W: std::io::Write>(
    w: W,
    width: u32,
    height: u32,
    rgb: &[u8],
    path: &str,
) -> Result<(), PlotError> {
    let png_err = |e: png::EncodingError| PlotError::Png {
        path: path.to_string(),
        message: e.to_string(),
    };
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(png_err)?;
    writer.write_image_data(rgb).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

/// Writes `rgb` (`3·w·h` bytes, rows top to bottom) as an 8-bit RGB PNG.
pub fn write_png_rgb(
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
    rgb: &[u8],
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    if width == 0 || height == 0 {
        return Err(invalid(
            "width/height",
            format!("image must be at least 1×1 px, got {width}×{height}"),
        ));
    }
    let need = 3 * width as usize * height as usize;
    if rgb.len() != need {
        return Err(invalid(
            "rgb",
            format!("{width}×{height} RGB needs {need} bytes, got {}", rgb.len()),
        ));
    }
    let file = std::fs::File::create(path).map_err(|source| PlotError::Io {
        path: name.clone(),
        source,
    })?;
    encode_png_into(std::io::BufWriter::new(file), width, height, rgb, &name)
}

// ---------------------------------------------------------------------------
// Primitives
// ---------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn w(&self) -> f64 {
        self.x1 - self.x0
    }
    fn h(&self) -> f64 {
        self.y1 - self.y0
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Anchor {
    Start,
    Middle,
    End,
}

#[derive(Clone, Debug)]
enum Prim {
    /// Filled and/or outlined axis-aligned rectangle.
    Rect {
        r: Rect,
        fill: Option<Rgb>,
        stroke: Option<Rgb>,
    },
    /// Polyline; a NaN point breaks it. Clipped to `clip`.
    Line {
        pts: Vec<(f64, f64)>,
        colour: Rgb,
        width: f64,
        clip: Option<Rect>,
    },
    /// Text; `(x, y)` is the anchor point on the top edge (horizontal) or,
    /// for vertical text (reading upwards), on the left edge.
    Text {
        x: f64,
        y: f64,
        text: String,
        colour: Rgb,
        scale: u32,
        anchor: Anchor,
        vertical: bool,
    },
    /// Embedded raster placed at `r` (sizes must match).
    Raster { r: Rect, img: Image },
}

fn text_width(s: &str, scale: u32) -> f64 {
    s.chars().count() as f64 * GLYPH * scale as f64
}

fn glyph(c: char) -> [u8; 8] {
    use font8x8::UnicodeFonts;
    let c = match c {
        '\u{2212}' | '\u{2013}' => '-',
        c => c,
    };
    font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .or_else(|| font8x8::GREEK_FONTS.get(c))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

// ---------------------------------------------------------------------------
// Rasteriser
// ---------------------------------------------------------------------------

/// Liang–Barsky clip of segment `p→q` to `r`.
fn clip_segment(p: (f64, f64), q: (f64, f64), r: &Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (pk, qk) in [
        (-dx, p.0 - r.x0),
        (dx, r.x1 - p.0),
        (-dy, p.1 - r.y0),
        (dy, r.y1 - p.1),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let t = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (p.0 + t0 * dx, p.1 + t0 * dy),
        (p.0 + t1 * dx, p.1 + t1 * dy),
    ))
}

/// Coverage accumulator for one polyline (max over segments, so joints do
/// not darken).
struct Coverage {
    w: usize,
    h: usize,
    a: Vec<f32>,
    bbox: (usize, usize, usize, usize),
}

impl Coverage {
    fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            a: vec![0.0; w * h],
            bbox: (usize::MAX, usize::MAX, 0, 0),
        }
    }

    fn put(&mut self, x: i64, y: i64, v: f64, clip: &Rect) {
        if v <= 0.0 || x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
            return;
        }
        let (xc, yc) = (x as f64 + 0.5, y as f64 + 0.5);
        if xc < clip.x0 || xc > clip.x1 || yc < clip.y0 || yc > clip.y1 {
            return;
        }
        let (xu, yu) = (x as usize, y as usize);
        let i = yu * self.w + xu;
        let v = v.min(1.0) as f32;
        if v > self.a[i] {
            self.a[i] = v;
        }
        let b = &mut self.bbox;
        b.0 = b.0.min(xu);
        b.1 = b.1.min(yu);
        b.2 = b.2.max(xu);
        b.3 = b.3.max(yu);
    }

    /// Anti-aliased thick segment: pixels within `hw + 0.5` of the segment,
    /// coverage `hw + 0.5 − distance`.
    fn segment(&mut self, p: (f64, f64), q: (f64, f64), hw: f64, clip: &Rect) {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let len2 = dx * dx + dy * dy;
        let reach = hw + 1.0;
        let dist = |x: f64, y: f64| {
            let t = if len2 > 0.0 {
                (((x - p.0) * dx + (y - p.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (cx, cy) = (p.0 + t * dx, p.1 + t * dy);
            ((x - cx).powi(2) + (y - cy).powi(2)).sqrt()
        };
        if dx.abs() >= dy.abs() {
            let (xa, xb) = (p.0.min(q.0) - reach, p.0.max(q.0) + reach);
            let slope = if dx != 0.0 { dy / dx } else { 0.0 };
            let half = reach * (1.0 + slope * slope).sqrt() + 1.0;
            for xi in xa.floor() as i64..=xb.ceil() as i64 {
                let xc = xi as f64 + 0.5;
                let xt = xc.clamp(p.0.min(q.0), p.0.max(q.0));
                let yc = if dx != 0.0 {
                    p.1 + (xt - p.0) * slope
                } else {
                    p.1
                };
                for yi in (yc - half).floor() as i64..=(yc + half).ceil() as i64 {
                    let d = dist(xc, yi as f64 + 0.5);
                    self.put(xi, yi, hw + 0.5 - d, clip);
                }
            }
        } else {
            let (ya, yb) = (p.1.min(q.1) - reach, p.1.max(q.1) + reach);
            let slope = dx / dy;
            let half = reach * (1.0 + slope * slope).sqrt() + 1.0;
            for yi in ya.floor() as i64..=yb.ceil() as i64 {
                let yc = yi as f64 + 0.5;
                let yt = yc.clamp(p.1.min(q.1), p.1.max(q.1));
                let xc = p.0 + (yt - p.1) * slope;
                for xi in (xc - half).floor() as i64..=(xc + half).ceil() as i64 {
                    let d = dist(xi as f64 + 0.5, yc);
                    self.put(xi, yi, hw + 0.5 - d, clip);
                }
            }
        }
    }

    fn composite(&self, img: &mut Image, c: Rgb) {
        let (x0, y0, x1, y1) = self.bbox;
        if x0 > x1 || y0 > y1 {
            return;
        }
        for y in y0..=y1 {
            for x in x0..=x1 {
                let a = self.a[y * self.w + x];
                if a > 0.0 {
                    img.blend(x as i64, y as i64, c, a as f64);
                }
            }
        }
    }
}

/// Text placement and style.
struct TextStyle {
    colour: Rgb,
    scale: u32,
    anchor: Anchor,
    vertical: bool,
}

fn draw_text(img: &mut Image, x: f64, y: f64, s: &str, st: &TextStyle) {
    let (c, scale, anchor, vertical) = (st.colour, st.scale, st.anchor, st.vertical);
    let w = text_width(s, scale);
    let off = match anchor {
        Anchor::Start => 0.0,
        Anchor::Middle => w / 2.0,
        Anchor::End => w,
    };
    let sc = scale as i64;
    let (x, y) = (x.round() as i64, y.round() as i64);
    let off = off.round() as i64;
    for (ci, ch) in s.chars().enumerate() {
        let g = glyph(ch);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                for dy in 0..sc {
                    for dx in 0..sc {
                        // Glyph-local pixel (u along the text, v across it).
                        let u = ci as i64 * 8 * sc + col as i64 * sc + dx - off;
                        let v = row as i64 * sc + dy;
                        if vertical {
                            // Reading upwards: along-text goes to −y.
                            img.set(x + v, y - u, c);
                        } else {
                            img.set(x + u, y + v, c);
                        }
                    }
                }
            }
        }
    }
}

fn rasterise(prims: &[Prim], w: u32, h: u32) -> Image {
    let mut img = Image::new(w, h, WHITE);
    let full = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: w as f64,
        y1: h as f64,
    };
    for p in prims {
        match p {
            Prim::Rect { r, fill, stroke } => {
                let (x0, y0) = (r.x0.round() as i64, r.y0.round() as i64);
                let (x1, y1) = (r.x1.round() as i64, r.y1.round() as i64);
                if let Some(c) = fill {
                    for y in y0..y1 {
                        for x in x0..x1 {
                            img.set(x, y, *c);
                        }
                    }
                }
                if let Some(c) = stroke {
                    for x in x0..=x1 {
                        img.set(x, y0, *c);
                        img.set(x, y1, *c);
                    }
                    for y in y0..=y1 {
                        img.set(x0, y, *c);
                        img.set(x1, y, *c);
                    }
                }
            }
            Prim::Line {
                pts,
                colour,
                width,
                clip,
            } => {
                let clip = clip.unwrap_or(full);
                let mut cov = Coverage::new(w as usize, h as usize);
                let pad = width + 2.0;
                let big = Rect {
                    x0: clip.x0 - pad,
                    y0: clip.y0 - pad,
                    x1: clip.x1 + pad,
                    y1: clip.y1 + pad,
                };
                for s in pts.windows(2) {
                    let (a, b) = (s[0], s[1]);
                    if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
                        continue;
                    }
                    if let Some((a, b)) = clip_segment(a, b, &big) {
                        cov.segment(a, b, width / 2.0, &clip);
                    }
                }
                if pts.len() == 1 && pts[0].0.is_finite() && pts[0].1.is_finite() {
                    cov.segment(pts[0], pts[0], width / 2.0 + 0.5, &clip);
                }
                cov.composite(&mut img, *colour);
            }
            Prim::Text {
                x,
                y,
                text,
                colour,
                scale,
                anchor,
                vertical,
            } => {
                let st = TextStyle {
                    colour: *colour,
                    scale: *scale,
                    anchor: *anchor,
                    vertical: *vertical,
                };
                draw_text(&mut img, *x, *y, text, &st);
            }
            Prim::Raster { r, img: src } => {
                let (x0, y0) = (r.x0.round() as i64, r.y0.round() as i64);
                for y in 0..src.height {
                    for x in 0..src.width {
                        if let Some(c) = src.pixel(x, y) {
                            img.set(x0 + x as i64, y0 + y as i64, c);
                        }
                    }
                }
            }
        }
    }
    img
}

// ---------------------------------------------------------------------------
// SVG writer
// ---------------------------------------------------------------------------

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for ch in data.chunks(3) {
        let b = [ch[0], *ch.get(1).unwrap_or(&0), *ch.get(2).unwrap_or(&0)];
        let n = ((b[0] as u32) << 16) | ((b[1] as u32) << 8) | b[2] as u32;
        out.push(T[(n >> 18) as usize & 63] as char);
        out.push(T[(n >> 12) as usize & 63] as char);
        out.push(if ch.len() > 1 {
            T[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if ch.len() > 2 {
            T[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

fn to_svg(prims: &[Prim], w: u32, h: u32) -> Result<String, PlotError> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let mut clip_ids: Vec<Rect> = Vec::new();
    for p in prims {
        match p {
            Prim::Rect { r, fill, stroke } => {
                // Raster strokes cover pixels x0 and x1: centre the SVG stroke
                // on those pixels.
                let off = if stroke.is_some() { 0.5 } else { 0.0 };
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" stroke="{}"/>"#,
                    r.x0 + off,
                    r.y0 + off,
                    r.w(),
                    r.h(),
                    fill.map_or("none".into(), hex),
                    stroke.map_or("none".into(), hex)
                );
            }
            Prim::Line {
                pts,
                colour,
                width,
                clip,
            } => {
                let clip_attr = if let Some(c) = clip {
                    let id = match clip_ids.iter().position(|r| r == c) {
                        Some(i) => i,
                        None => {
                            clip_ids.push(*c);
                            let i = clip_ids.len() - 1;
                            let _ = writeln!(
                                s,
                                r#"<clipPath id="c{i}"><rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}"/></clipPath>"#,
                                c.x0,
                                c.y0,
                                c.w(),
                                c.h()
                            );
                            i
                        }
                    };
                    format!(r#" clip-path="url(#c{id})""#)
                } else {
                    String::new()
                };
                for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
                    if run.is_empty() {
                        continue;
                    }
                    let mut d = String::new();
                    for (x, y) in run {
                        let _ = write!(d, "{x:.2},{y:.2} ");
                    }
                    let _ = writeln!(
                        s,
                        r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width}" stroke-linejoin="round"{clip_attr}/>"#,
                        d.trim_end(),
                        hex(*colour)
                    );
                }
            }
            Prim::Text {
                x,
                y,
                text,
                colour,
                scale,
                anchor,
                vertical,
            } => {
                let size = GLYPH * *scale as f64 / 0.6;
                let anchor = match anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                // Baseline about 7/8 of the glyph box below its top edge.
                let base = 0.875 * GLYPH * *scale as f64;
                let t = xml_escape(text);
                if *vertical {
                    let _ = writeln!(
                        s,
                        r#"<text transform="translate({:.1},{:.1}) rotate(-90)" y="{base:.1}" font-family="monospace" font-size="{size:.1}" text-anchor="{anchor}" fill="{}">{t}</text>"#,
                        x,
                        y,
                        hex(*colour)
                    );
                } else {
                    let _ = writeln!(
                        s,
                        r#"<text x="{:.1}" y="{:.1}" font-family="monospace" font-size="{size:.1}" text-anchor="{anchor}" fill="{}">{t}</text>"#,
                        x,
                        y + base,
                        hex(*colour)
                    );
                }
            }
            Prim::Raster { r, img } => {
                let png = img.encode_png()?;
                let _ = writeln!(
                    s,
                    r#"<image x="{:.1}" y="{:.1}" width="{}" height="{}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{}"/>"#,
                    r.x0,
                    r.y0,
                    img.width,
                    img.height,
                    base64(&png)
                );
            }
        }
    }
    s.push_str("</svg>\n");
    Ok(s)
}

fn write_text_file(path: &Path, text: &str) -> Result<(), PlotError> {
    std::fs::write(path, text).map_err(|source| PlotError::Io {
        path: path.display().to_string(),
        source,
    })
}

// ---------------------------------------------------------------------------
// Axes
// ---------------------------------------------------------------------------

/// Axis mapping from data to pixels.
#[derive(Clone, Copy, Debug)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
    p0: f64,
    p1: f64,
}

impl Scale {
    fn map(&self, v: f64) -> f64 {
        let (a, b, v) = if self.log {
            if v <= 0.0 {
                return f64::NAN;
            }
            (self.lo.log10(), self.hi.log10(), v.log10())
        } else {
            (self.lo, self.hi, v)
        };
        self.p0 + (v - a) / (b - a) * (self.p1 - self.p0)
    }
}

#[derive(Clone, Debug)]
struct Tick {
    v: f64,
    label: Option<String>,
    major: bool,
}

fn nice_step(range: f64, target: f64) -> f64 {
    let raw = range / target.max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm < 1.5 {
        1.0
    } else if norm < 3.0 {
        2.0
    } else if norm < 7.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn format_linear(v: f64, step: f64) -> String {
    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
    let big = v.abs().max(step);
    if big >= 1e6 || step < 1e-4 {
        let s = format!("{v:.1e}");
        return s.replace("e0", "").replace(".0e", "e");
    }
    let dec = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.dec$}")
}

fn format_decade(k: i32, mant: f64) -> String {
    let v = mant * 10f64.powi(k);
    if (-3..=4).contains(&k) {
        let dec = (-k).max(0) as usize;
        format!("{v:.dec$}")
    } else if mant == 1.0 {
        format!("1e{k}")
    } else {
        format!("{mant}e{k}")
    }
}

fn linear_ticks(lo: f64, hi: f64, target: f64) -> (Vec<Tick>, f64) {
    let step = nice_step(hi - lo, target);
    if !(step.is_finite() && step > 0.0 && (hi - lo) / step <= 1000.0) {
        // Degenerate range: label the ends only.
        let t = |v: f64| Tick {
            v,
            label: Some(format!("{v:.3e}")),
            major: true,
        };
        return (vec![t(lo), t(hi)], hi - lo);
    }
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let ticks = (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            Tick {
                v,
                label: Some(format_linear(v, step)),
                major: true,
            }
        })
        .collect();
    (ticks, step)
}

fn log_ticks(lo: f64, hi: f64) -> Vec<Tick> {
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let few = hi / lo < 100.0;
    let mut t = Vec::new();
    for k in k0..=k1 {
        for m in 1..=9 {
            let v = m as f64 * 10f64.powi(k);
            if v < lo * (1.0 - 1e-9) || v > hi * (1.0 + 1e-9) {
                continue;
            }
            let labelled = m == 1 || (few && (m == 2 || m == 5));
            t.push(Tick {
                v,
                label: labelled.then(|| format_decade(k, m as f64)),
                major: m == 1,
            });
        }
    }
    t
}

/// Automatic y limits: data range padded by 5 %, widened to whole steps.
fn auto_linear_range(lo: f64, hi: f64, target: f64) -> (f64, f64) {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    };
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let step = nice_step(hi - lo, target);
    ((lo / step).floor() * step, (hi / step).ceil() * step)
}

fn finite_extent(vals: impl Iterator<Item = f64>, positive: bool) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for v in vals {
        if !v.is_finite() || (positive && v <= 0.0) {
            continue;
        }
        r = Some(match r {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    r
}

/// Drops labels that would overlap (keeps every n-th labelled tick).
fn thin_labels(ticks: &mut [Tick], scale: &Scale, size_of: impl Fn(&str) -> f64, gap: f64) {
    let labelled: Vec<usize> = (0..ticks.len())
        .filter(|&i| ticks[i].label.is_some())
        .collect();
    if labelled.len() < 2 {
        return;
    }
    let mut stride = 1;
    while stride < labelled.len() {
        let ok = labelled
            .iter()
            .step_by(stride)
            .collect::<Vec<_>>()
            .windows(2)
            .all(|w| {
                let (a, b) = (&ticks[*w[0]], &ticks[*w[1]]);
                let dist = (scale.map(a.v) - scale.map(b.v)).abs();
                let need = (size_of(a.label.as_deref().unwrap_or(""))
                    + size_of(b.label.as_deref().unwrap_or("")))
                    / 2.0
                    + gap;
                dist >= need
            });
        if ok {
            break;
        }
        stride += 1;
    }
    for (j, &i) in labelled.iter().enumerate() {
        if j % stride != 0 {
            ticks[i].label = None;
        }
    }
}

/// Draws frame, grid, ticks and tick labels of one plot area.
struct AxesStyle {
    grid: bool,
    tick_scale: u32,
}

fn draw_axes(
    prims: &mut Vec<Prim>,
    area: Rect,
    xs: &Scale,
    ys: &Scale,
    xt: &[Tick],
    yt: &[Tick],
    style: &AxesStyle,
) {
    let ts = style.tick_scale;
    if style.grid {
        for t in xt {
            let x = xs.map(t.v).round() + 0.5;
            let c = if t.major || t.label.is_some() {
                GRID
            } else {
                GRID_MINOR
            };
            prims.push(Prim::Line {
                pts: vec![(x, area.y0), (x, area.y1)],
                colour: c,
                width: 1.0,
                clip: None,
            });
        }
        for t in yt {
            let y = ys.map(t.v).round() + 0.5;
            let c = if t.major || t.label.is_some() {
                GRID
            } else {
                GRID_MINOR
            };
            prims.push(Prim::Line {
                pts: vec![(area.x0, y), (area.x1, y)],
                colour: c,
                width: 1.0,
                clip: None,
            });
        }
    }
    for t in xt {
        let x = xs.map(t.v).round() + 0.5;
        let len = if t.major || t.label.is_some() {
            6.0
        } else {
            3.0
        };
        prims.push(Prim::Line {
            pts: vec![(x, area.y1), (x, area.y1 + len)],
            colour: AXIS,
            width: 1.0,
            clip: None,
        });
        if let Some(l) = &t.label {
            prims.push(Prim::Text {
                x,
                y: area.y1 + 9.0,
                text: l.clone(),
                colour: AXIS,
                scale: ts,
                anchor: Anchor::Middle,
                vertical: false,
            });
        }
    }
    for t in yt {
        let y = ys.map(t.v).round() + 0.5;
        let len = if t.major || t.label.is_some() {
            6.0
        } else {
            3.0
        };
        prims.push(Prim::Line {
            pts: vec![(area.x0 - len, y), (area.x0, y)],
            colour: AXIS,
            width: 1.0,
            clip: None,
        });
        if let Some(l) = &t.label {
            prims.push(Prim::Text {
                x: area.x0 - 9.0,
                y: y - GLYPH * ts as f64 / 2.0,
                text: l.clone(),
                colour: AXIS,
                scale: ts,
                anchor: Anchor::End,
                vertical: false,
            });
        }
    }
}

fn frame(area: Rect) -> Prim {
    Prim::Rect {
        r: Rect {
            x0: area.x0.round(),
            y0: area.y0.round(),
            x1: area.x1.round(),
            y1: area.y1.round(),
        },
        fill: None,
        stroke: Some(AXIS),
    }
}

fn max_label_width(ticks: &[Tick], scale: u32) -> f64 {
    ticks
        .iter()
        .filter_map(|t| t.label.as_deref())
        .map(|l| text_width(l, scale))
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------
// Line plot
// ---------------------------------------------------------------------------

/// One curve of a [`LinePlot`].
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry (empty: not listed).
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (NaN or ±∞ break the curve).
    pub y: Vec<f64>,
    /// Colour; `None` takes the next palette colour.
    pub colour: Option<Rgb>,
}

impl Series {
    /// Series with an automatic colour.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            colour: None,
        }
    }
}

/// Where the legend box goes (inside the plot area).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendPosition {
    TopRight,
    TopLeft,
    BottomRight,
    BottomLeft,
    /// No legend.
    Hidden,
}

/// Several curves on one pair of axes, e.g. FRF magnitudes in dB against log
/// frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis (non-positive x are skipped).
    pub x_log: bool,
    /// Logarithmic y axis (non-positive y are skipped).
    pub y_log: bool,
    /// The curves.
    pub series: Vec<Series>,
    /// Fixed x limits (default: data range).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y limits (default: padded data range).
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPosition,
    /// Image width [px].
    pub width: u32,
    /// Image height [px].
    pub height: u32,
    /// Curve width [px].
    pub line_width: f64,
}

impl LinePlot {
    /// Empty plot, 960 × 600 px, linear axes, legend top right.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_log: false,
            y_log: false,
            series: Vec::new(),
            x_range: None,
            y_range: None,
            legend: LegendPosition::TopRight,
            width: 960,
            height: 600,
            line_width: 1.6,
        }
    }

    /// Logarithmic x axis.
    pub fn log_x(mut self) -> Self {
        self.x_log = true;
        self
    }

    /// Logarithmic y axis.
    pub fn log_y(mut self) -> Self {
        self.y_log = true;
        self
    }

    /// Adds a curve (builder form).
    pub fn series(mut self, name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        self.series.push(Series::new(name, x, y));
        self
    }

    /// Adds a curve.
    pub fn push(&mut self, s: Series) {
        self.series.push(s);
    }

    /// Fixes the x limits.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y limits.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Image size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// Legend placement.
    pub fn legend(mut self, pos: LegendPosition) -> Self {
        self.legend = pos;
        self
    }

    fn check_range(name: &'static str, r: (f64, f64), log: bool) -> Result<(), PlotError> {
        if !(r.0.is_finite() && r.1.is_finite() && r.1 > r.0) || (log && r.0 <= 0.0) {
            return Err(invalid(
                name,
                format!("need finite lo < hi (lo > 0 on a log axis), got {r:?}"),
            ));
        }
        Ok(())
    }

    fn layout(&self) -> Result<Vec<Prim>, PlotError> {
        if self.width < 200 || self.height < 150 || self.width > MAX_SIDE || self.height > MAX_SIDE
        {
            return Err(invalid(
                "width/height",
                format!(
                    "plot must be 200×150 to 16384×16384 px, got {}×{}",
                    self.width, self.height
                ),
            ));
        }
        if self.series.is_empty() {
            return Err(invalid(
                "series",
                "nothing to plot: add at least one series",
            ));
        }
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(invalid(
                    "series",
                    format!(
                        "`{}` has {} x but {} y values",
                        s.name,
                        s.x.len(),
                        s.y.len()
                    ),
                ));
            }
        }
        let usable = |s: &Series, i: usize| {
            s.x[i].is_finite()
                && s.y[i].is_finite()
                && (!self.x_log || s.x[i] > 0.0)
                && (!self.y_log || s.y[i] > 0.0)
        };
        let xs_data = self.series.iter().flat_map(|s| {
            (0..s.x.len())
                .filter(move |&i| usable(s, i))
                .map(move |i| s.x[i])
        });
        let x_ext = finite_extent(xs_data, self.x_log);
        let ys_data = self.series.iter().flat_map(|s| {
            (0..s.y.len())
                .filter(move |&i| usable(s, i))
                .map(move |i| s.y[i])
        });
        let y_ext = finite_extent(ys_data, self.y_log);
        let (Some(x_ext), Some(y_ext)) = (x_ext, y_ext) else {
            return Err(invalid(
                "series",
                "no finite (and, on log axes, positive) points to plot",
            ));
        };
        let (w, h) = (self.width as f64, self.height as f64);
        let ts = 1u32; // tick labels
        let ls = 1u32; // axis labels
        let title_scale = if text_width(&self.title, 2) <= w - 40.0 {
            2
        } else {
            1
        };
        let top = 12.0 + GLYPH * title_scale as f64 + 14.0;
        let bottom_pad = 9.0 + GLYPH * ts as f64 + 10.0 + GLYPH * ls as f64 + 12.0;
        let plot_h = h - top - bottom_pad;

        // x limits
        let x_range = match self.x_range {
            Some(r) => {
                Self::check_range("x_range", r, self.x_log)?;
                r
            }
            None if x_ext.1 > x_ext.0 => x_ext,
            None => {
                let d = if self.x_log {
                    x_ext.0 * 0.5
                } else if x_ext.0 == 0.0 {
                    1.0
                } else {
                    0.1 * x_ext.0.abs()
                };
                if self.x_log {
                    (x_ext.0 - d, x_ext.1 * 2.0)
                } else {
                    (x_ext.0 - d, x_ext.1 + d)
                }
            }
        };
        // y limits and ticks
        let y_target = (plot_h / 60.0).clamp(3.0, 10.0);
        let y_range = match self.y_range {
            Some(r) => {
                Self::check_range("y_range", r, self.y_log)?;
                r
            }
            None if self.y_log => {
                let (a, b) = y_ext;
                let (a, b) = if b > a { (a, b) } else { (a / 2.0, b * 2.0) };
                (10f64.powf(a.log10().floor()), 10f64.powf(b.log10().ceil()))
            }
            None => auto_linear_range(y_ext.0, y_ext.1, y_target),
        };
        let mut yt = if self.y_log {
            log_ticks(y_range.0, y_range.1)
        } else {
            linear_ticks(y_range.0, y_range.1, y_target).0
        };
        let left = 12.0 + GLYPH * ls as f64 + 10.0 + max_label_width(&yt, ts) + 10.0;
        let right = 24.0;
        let area = Rect {
            x0: left.round(),
            y0: top.round(),
            x1: (w - right).round(),
            y1: (top + plot_h).round(),
        };
        let xs = Scale {
            lo: x_range.0,
            hi: x_range.1,
            log: self.x_log,
            p0: area.x0,
            p1: area.x1,
        };
        let ys = Scale {
            lo: y_range.0,
            hi: y_range.1,
            log: self.y_log,
            p0: area.y1,
            p1: area.y0,
        };
        let x_target = (area.w() / 90.0).clamp(3.0, 12.0);
        let mut xt = if self.x_log {
            log_ticks(x_range.0, x_range.1)
        } else {
            linear_ticks(x_range.0, x_range.1, x_target).0
        };
        thin_labels(&mut xt, &xs, |l| text_width(l, ts), 10.0);
        thin_labels(&mut yt, &ys, |_| GLYPH * ts as f64, 6.0);

        let mut prims = Vec::new();
        draw_axes(
            &mut prims,
            area,
            &xs,
            &ys,
            &xt,
            &yt,
            &AxesStyle {
                grid: true,
                tick_scale: ts,
            },
        );
        // Curves
        let mut auto_colour = 0usize;
        let mut legend_entries = Vec::new();
        for s in &self.series {
            let colour = s.colour.unwrap_or_else(|| {
                let c = PALETTE[auto_colour % PALETTE.len()];
                auto_colour += 1;
                c
            });
            let pts = reduce_points((0..s.x.len()).map(|i| {
                if usable(s, i) {
                    (xs.map(s.x[i]), ys.map(s.y[i]))
                } else {
                    (f64::NAN, f64::NAN)
                }
            }));
            prims.push(Prim::Line {
                pts,
                colour,
                width: self.line_width,
                clip: Some(area),
            });
            if !s.name.is_empty() {
                legend_entries.push((s.name.clone(), colour));
            }
        }
        prims.push(frame(area));
        // Legend
        if self.legend != LegendPosition::Hidden && !legend_entries.is_empty() {
            let row = GLYPH * ts as f64 + 8.0;
            let swatch = 24.0;
            let lw = 10.0
                + swatch
                + 8.0
                + legend_entries
                    .iter()
                    .map(|(n, _)| text_width(n, ts))
                    .fold(0.0, f64::max)
                + 10.0;
            let lh = 8.0 + row * legend_entries.len() as f64;
            let (bx, by) = match self.legend {
                LegendPosition::TopRight => (area.x1 - 10.0 - lw, area.y0 + 10.0),
                LegendPosition::TopLeft => (area.x0 + 10.0, area.y0 + 10.0),
                LegendPosition::BottomRight => (area.x1 - 10.0 - lw, area.y1 - 10.0 - lh),
                LegendPosition::BottomLeft | LegendPosition::Hidden => {
                    (area.x0 + 10.0, area.y1 - 10.0 - lh)
                }
            };
            let (bx, by) = (bx.round(), by.round());
            prims.push(Prim::Rect {
                r: Rect {
                    x0: bx,
                    y0: by,
                    x1: bx + lw,
                    y1: by + lh,
                },
                fill: Some(WHITE),
                stroke: Some([160, 160, 160]),
            });
            for (i, (name, c)) in legend_entries.iter().enumerate() {
                let yc = by + 4.0 + row * (i as f64 + 0.5);
                prims.push(Prim::Line {
                    pts: vec![(bx + 10.0, yc), (bx + 10.0 + swatch, yc)],
                    colour: *c,
                    width: 2.5,
                    clip: None,
                });
                prims.push(Prim::Text {
                    x: bx + 10.0 + swatch + 8.0,
                    y: (yc - GLYPH * ts as f64 / 2.0).round(),
                    text: name.clone(),
                    colour: BLACK,
                    scale: ts,
                    anchor: Anchor::Start,
                    vertical: false,
                });
            }
        }
        // Title and axis labels
        prims.push(Prim::Text {
            x: (area.x0 + area.x1) / 2.0,
            y: 12.0,
            text: self.title.clone(),
            colour: BLACK,
            scale: title_scale,
            anchor: Anchor::Middle,
            vertical: false,
        });
        prims.push(Prim::Text {
            x: (area.x0 + area.x1) / 2.0,
            y: area.y1 + 9.0 + GLYPH * ts as f64 + 10.0,
            text: self.x_label.clone(),
            colour: BLACK,
            scale: ls,
            anchor: Anchor::Middle,
            vertical: false,
        });
        prims.push(Prim::Text {
            x: 12.0,
            y: (area.y0 + area.y1) / 2.0,
            text: self.y_label.clone(),
            colour: BLACK,
            scale: ls,
            anchor: Anchor::Middle,
            vertical: true,
        });
        Ok(prims)
    }

    /// Renders the plot to an RGB image.
    pub fn render(&self) -> Result<Image, PlotError> {
        Ok(rasterise(&self.layout()?, self.width, self.height))
    }

    /// Writes the plot as PNG.
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        self.render()?.write_png(path)
    }

    /// The plot as an SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        to_svg(&self.layout()?, self.width, self.height)
    }

    /// Writes the plot as SVG.
    pub fn write_svg(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        write_text_file(path.as_ref(), &self.to_svg()?)
    }
}

/// Reduces runs of points that fall in the same pixel column to their first,
/// extreme and last points (the drawn curve is unchanged at pixel level).
fn reduce_points(pts: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut group: Vec<(f64, f64)> = Vec::new();
    let mut col = i64::MIN;
    let flush = |group: &mut Vec<(f64, f64)>, out: &mut Vec<(f64, f64)>| {
        if group.len() <= 4 {
            out.append(group);
            return;
        }
        let first = group[0];
        let last = group[group.len() - 1];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in group.iter().enumerate() {
            if p.1 < group[imin].1 {
                imin = i;
            }
            if p.1 > group[imax].1 {
                imax = i;
            }
        }
        out.push(first);
        let (a, b) = if imin < imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push(group[a]);
        out.push(group[b]);
        out.push(last);
        group.clear();
    };
    for p in pts {
        if !(p.0.is_finite() && p.1.is_finite()) {
            flush(&mut group, &mut out);
            out.push((f64::NAN, f64::NAN));
            col = i64::MIN;
            continue;
        }
        let c = p.0.floor() as i64;
        if c != col {
            flush(&mut group, &mut out);
            col = c;
        }
        group.push(p);
    }
    flush(&mut group, &mut out);
    out
}

// ---------------------------------------------------------------------------
// Spectrogram plot
// ---------------------------------------------------------------------------

/// Viridis-like colour map, `u ∈ [0, 1]`.
pub fn colour_map(u: f64) -> Rgb {
    const STOPS: [Rgb; 9] = [
        [68, 1, 84],
        [71, 44, 122],
        [59, 81, 139],
        [44, 113, 142],
        [33, 144, 141],
        [39, 173, 129],
        [92, 200, 99],
        [170, 220, 50],
        [253, 231, 37],
    ];
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = u * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [0, 1, 2].map(|k| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * f).round() as u8)
}

/// Time–frequency map in dB with colour bar and overlaid order lines.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectrogramPlot {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Colour-bar label.
    pub colour_label: String,
    /// Column times [s] (ascending).
    pub times_s: Vec<f64>,
    /// Row frequencies [Hz] (ascending).
    pub freqs_hz: Vec<f64>,
    /// Row-major `[time][frequency]` values in dB.
    pub values_db: Vec<f64>,
    /// Colour limits `(low, high)` in dB (default: `(max − 80, max)`).
    pub db_range: Option<(f64, f64)>,
    /// Highest frequency shown (default: last row).
    pub f_max_hz: Option<f64>,
    /// Lines `(label, [(t, f)])` drawn over the map.
    pub order_lines: Vec<(String, Vec<(f64, f64)>)>,
    /// Image width [px].
    pub width: u32,
    /// Image height [px].
    pub height: u32,
}

impl SpectrogramPlot {
    /// Plot of `values_db` (`times.len() × freqs.len()`, row-major by time),
    /// 960 × 600 px.
    pub fn new(
        title: impl Into<String>,
        times_s: Vec<f64>,
        freqs_hz: Vec<f64>,
        values_db: Vec<f64>,
    ) -> Result<Self, PlotError> {
        if times_s.is_empty() || freqs_hz.is_empty() {
            return Err(invalid(
                "times_s/freqs_hz",
                "need at least one time and one frequency",
            ));
        }
        if values_db.len() != times_s.len() * freqs_hz.len() {
            return Err(invalid(
                "values_db",
                format!(
                    "{} times × {} freqs needs {} values, got {}",
                    times_s.len(),
                    freqs_hz.len(),
                    times_s.len() * freqs_hz.len(),
                    values_db.len()
                ),
            ));
        }
        for (name, v) in [("times_s", &times_s), ("freqs_hz", &freqs_hz)] {
            if v.iter().any(|x| !x.is_finite()) || v.windows(2).any(|w| w[1] <= w[0]) {
                return Err(invalid(
                    if name == "times_s" {
                        "times_s"
                    } else {
                        "freqs_hz"
                    },
                    "must be finite and strictly increasing",
                ));
            }
        }
        Ok(Self {
            title: title.into(),
            x_label: "Time [s]".into(),
            y_label: "Frequency [Hz]".into(),
            colour_label: "dB".into(),
            times_s,
            freqs_hz,
            values_db,
            db_range: None,
            f_max_hz: None,
            order_lines: Vec::new(),
            width: 960,
            height: 600,
        })
    }

    /// Plot of an STFT in dB re 1 unit (densities 10 log10, amplitudes
    /// 20 log10), floored at `floor_db`.
    pub fn from_spectrogram(
        title: impl Into<String>,
        s: &Spectrogram,
        floor_db: f64,
    ) -> Result<Self, PlotError> {
        let db = s
            .to_db(1.0, floor_db)
            .map_err(|e| invalid("spectrogram", e.to_string()))?;
        let mut p = Self::new(title, s.times_s.clone(), s.freqs_hz.clone(), db)?;
        p.colour_label = match s.scaling {
            crate::signal::stft::StftScaling::Psd => "dB re 1 unit²/Hz".into(),
            crate::signal::stft::StftScaling::Amplitude => "dB re 1 unit".into(),
        };
        Ok(p)
    }

    /// Adds an order line.
    pub fn order_line(mut self, label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        self.order_lines.push((label.into(), points));
        self
    }

    /// Fixes the colour limits [dB].
    pub fn db_range(mut self, lo: f64, hi: f64) -> Self {
        self.db_range = Some((lo, hi));
        self
    }

    /// Limits the frequency axis [Hz].
    pub fn f_max(mut self, f_max_hz: f64) -> Self {
        self.f_max_hz = Some(f_max_hz);
        self
    }

    /// Sets the axis and colour-bar labels.
    pub fn labels(
        mut self,
        x: impl Into<String>,
        y: impl Into<String>,
        colour: impl Into<String>,
    ) -> Self {
        self.x_label = x.into();
        self.y_label = y.into();
        self.colour_label = colour.into();
        self
    }

    /// Image size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    fn layout(&self) -> Result<Vec<Prim>, PlotError> {
        if self.width < 300 || self.height < 200 || self.width > MAX_SIDE || self.height > MAX_SIDE
        {
            return Err(invalid(
                "width/height",
                format!(
                    "spectrogram must be 300×200 to 16384×16384 px, got {}×{}",
                    self.width, self.height
                ),
            ));
        }
        let (nt, nf) = (self.times_s.len(), self.freqs_hz.len());
        if self.values_db.len() != nt * nf {
            return Err(invalid("values_db", "length must be times × freqs"));
        }
        let (lo_db, hi_db) = match self.db_range {
            Some((a, b)) if a.is_finite() && b.is_finite() && b > a => (a, b),
            Some(r) => {
                return Err(invalid(
                    "db_range",
                    format!("need finite lo < hi, got {r:?}"),
                ));
            }
            None => {
                let m = self
                    .values_db
                    .iter()
                    .cloned()
                    .filter(|v| v.is_finite())
                    .fold(f64::NEG_INFINITY, f64::max);
                if !m.is_finite() {
                    return Err(invalid("values_db", "no finite values"));
                }
                (m - 80.0, m)
            }
        };
        // Cell edges: half-way between centres, extended by half a step.
        let half = |v: &[f64], i: usize| {
            if v.len() == 1 {
                0.5
            } else if i == 0 {
                (v[1] - v[0]) / 2.0
            } else {
                (v[i] - v[i - 1]) / 2.0
            }
        };
        let t0 = self.times_s[0] - half(&self.times_s, 0);
        let t1 = self.times_s[nt - 1] + half(&self.times_s, nt - 1);
        let f0 = (self.freqs_hz[0] - half(&self.freqs_hz, 0)).max(0.0_f64.min(self.freqs_hz[0]));
        let f_top = self.freqs_hz[nf - 1] + half(&self.freqs_hz, nf - 1);
        let f1 = match self.f_max_hz {
            Some(f) if f.is_finite() && f > f0 => f.min(f_top),
            Some(f) => {
                return Err(invalid(
                    "f_max_hz",
                    format!("must exceed the lowest frequency {f0}, got {f}"),
                ));
            }
            None => f_top,
        };
        let (w, h) = (self.width as f64, self.height as f64);
        let ts = 1u32;
        let title_scale = if text_width(&self.title, 2) <= w - 40.0 {
            2
        } else {
            1
        };
        let top = 12.0 + GLYPH * title_scale as f64 + 14.0;
        let bottom_pad = 9.0 + GLYPH + 10.0 + GLYPH + 12.0;
        let plot_h = h - top - bottom_pad;
        let y_target = (plot_h / 60.0).clamp(3.0, 10.0);
        let (mut yt, _) = linear_ticks(f0, f1, y_target);
        let (mut ct, _) = linear_ticks(lo_db, hi_db, y_target);
        let left = 12.0 + GLYPH + 10.0 + max_label_width(&yt, ts) + 10.0;
        let cbar_w = 16.0;
        let right = 16.0 + cbar_w + 10.0 + max_label_width(&ct, ts) + 10.0 + GLYPH + 12.0;
        let area = Rect {
            x0: left.round(),
            y0: top.round(),
            x1: (w - right).round(),
            y1: (top + plot_h).round(),
        };
        let xs = Scale {
            lo: t0,
            hi: t1,
            log: false,
            p0: area.x0,
            p1: area.x1,
        };
        let ys = Scale {
            lo: f0,
            hi: f1,
            log: false,
            p0: area.y1,
            p1: area.y0,
        };
        let (mut xt, _) = linear_ticks(t0, t1, (area.w() / 90.0).clamp(3.0, 12.0));
        thin_labels(&mut xt, &xs, |l| text_width(l, ts), 10.0);
        thin_labels(&mut yt, &ys, |_| GLYPH, 6.0);

        // Map raster (nearest cell per pixel).
        let (pw, ph) = (area.w() as u32, area.h() as u32);
        let nearest = |v: &[f64], x: f64| {
            let i = v.partition_point(|&c| c < x);
            if i == 0 {
                0
            } else if i >= v.len() {
                v.len() - 1
            } else if (x - v[i - 1]) <= (v[i] - x) {
                i - 1
            } else {
                i
            }
        };
        let cols: Vec<usize> = (0..pw)
            .map(|px| {
                nearest(
                    &self.times_s,
                    t0 + (px as f64 + 0.5) / pw as f64 * (t1 - t0),
                )
            })
            .collect();
        let rows: Vec<usize> = (0..ph)
            .map(|py| {
                nearest(
                    &self.freqs_hz,
                    f1 - (py as f64 + 0.5) / ph as f64 * (f1 - f0),
                )
            })
            .collect();
        let mut map = Image::new(pw, ph, BLACK);
        for (py, &j) in rows.iter().enumerate() {
            for (px, &i) in cols.iter().enumerate() {
                let v = self.values_db[i * nf + j];
                let c = colour_map((v - lo_db) / (hi_db - lo_db));
                let k = 3 * (py * pw as usize + px);
                map.rgb[k..k + 3].copy_from_slice(&c);
            }
        }
        let mut prims = vec![Prim::Raster {
            r: Rect {
                x0: area.x0,
                y0: area.y0,
                x1: area.x0 + pw as f64,
                y1: area.y0 + ph as f64,
            },
            img: map,
        }];
        draw_axes(
            &mut prims,
            area,
            &xs,
            &ys,
            &xt,
            &yt,
            &AxesStyle {
                grid: false,
                tick_scale: ts,
            },
        );
        // Order lines with labels at their right-most visible point.
        for (k, (label, pts)) in self.order_lines.iter().enumerate() {
            let c = LINE_PALETTE[k % LINE_PALETTE.len()];
            let px: Vec<(f64, f64)> = pts
                .iter()
                .map(|&(t, f)| {
                    if t.is_finite() && f.is_finite() {
                        (xs.map(t), ys.map(f))
                    } else {
                        (f64::NAN, f64::NAN)
                    }
                })
                .collect();
            prims.push(Prim::Line {
                pts: px.clone(),
                colour: c,
                width: 1.5,
                clip: Some(area),
            });
            let inside = px.iter().rev().find(|p| {
                p.0 >= area.x0 && p.0 <= area.x1 && p.1 >= area.y0 + 2.0 && p.1 <= area.y1 - 2.0
            });
            if let (Some(&(x, y)), false) = (inside, label.is_empty()) {
                let tw = text_width(label, ts);
                let x = (x - 4.0).min(area.x1 - 4.0).max(area.x0 + tw + 8.0);
                let y = (y - GLYPH - 5.0).max(area.y0 + 3.0);
                prims.push(Prim::Rect {
                    r: Rect {
                        x0: (x - tw - 3.0).round(),
                        y0: (y - 2.0).round(),
                        x1: (x + 2.0).round(),
                        y1: (y + GLYPH + 2.0).round(),
                    },
                    fill: Some([20, 20, 20]),
                    stroke: None,
                });
                prims.push(Prim::Text {
                    x: x.round(),
                    y: y.round(),
                    text: label.clone(),
                    colour: c,
                    scale: ts,
                    anchor: Anchor::End,
                    vertical: false,
                });
            }
        }
        prims.push(frame(area));
        // Colour bar.
        let cb = Rect {
            x0: area.x1 + 16.0,
            y0: area.y0,
            x1: area.x1 + 16.0 + cbar_w,
            y1: area.y1,
        };
        let mut bar = Image::new(cbar_w as u32, ph, BLACK);
        for py in 0..ph {
            let c = colour_map(1.0 - (py as f64 + 0.5) / ph as f64);
            for px in 0..cbar_w as u32 {
                let k = 3 * (py as usize * cbar_w as usize + px as usize);
                bar.rgb[k..k + 3].copy_from_slice(&c);
            }
        }
        prims.push(Prim::Raster {
            r: Rect {
                x0: cb.x0,
                y0: cb.y0,
                x1: cb.x1,
                y1: cb.y0 + ph as f64,
            },
            img: bar,
        });
        prims.push(frame(cb));
        let cs = Scale {
            lo: lo_db,
            hi: hi_db,
            log: false,
            p0: cb.y1,
            p1: cb.y0,
        };
        thin_labels(&mut ct, &cs, |_| GLYPH, 6.0);
        for t in &ct {
            let y = cs.map(t.v).round() + 0.5;
            prims.push(Prim::Line {
                pts: vec![(cb.x1, y), (cb.x1 + 5.0, y)],
                colour: AXIS,
                width: 1.0,
                clip: None,
            });
            if let Some(l) = &t.label {
                prims.push(Prim::Text {
                    x: cb.x1 + 10.0,
                    y: y - GLYPH / 2.0,
                    text: l.clone(),
                    colour: AXIS,
                    scale: ts,
                    anchor: Anchor::Start,
                    vertical: false,
                });
            }
        }
        let cl_x = cb.x1 + 10.0 + max_label_width(&ct, ts) + 10.0;
        prims.push(Prim::Text {
            x: cl_x,
            y: (cb.y0 + cb.y1) / 2.0,
            text: self.colour_label.clone(),
            colour: BLACK,
            scale: 1,
            anchor: Anchor::Middle,
            vertical: true,
        });
        // Title and labels.
        prims.push(Prim::Text {
            x: (area.x0 + area.x1) / 2.0,
            y: 12.0,
            text: self.title.clone(),
            colour: BLACK,
            scale: title_scale,
            anchor: Anchor::Middle,
            vertical: false,
        });
        prims.push(Prim::Text {
            x: (area.x0 + area.x1) / 2.0,
            y: area.y1 + 9.0 + GLYPH + 10.0,
            text: self.x_label.clone(),
            colour: BLACK,
            scale: 1,
            anchor: Anchor::Middle,
            vertical: false,
        });
        prims.push(Prim::Text {
            x: 12.0,
            y: (area.y0 + area.y1) / 2.0,
            text: self.y_label.clone(),
            colour: BLACK,
            scale: 1,
            anchor: Anchor::Middle,
            vertical: true,
        });
        Ok(prims)
    }

    /// Renders to an RGB image.
    pub fn render(&self) -> Result<Image, PlotError> {
        Ok(rasterise(&self.layout()?, self.width, self.height))
    }

    /// Writes the plot as PNG.
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        self.render()?.write_png(path)
    }

    /// Writes the plot as SVG (the map is embedded as a PNG image).
    pub fn write_svg(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        write_text_file(
            path.as_ref(),
            &to_svg(&self.layout()?, self.width, self.height)?,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::psd::WelchConfig;
    use crate::signal::stft::{FrequencyTrace, StftScaling, harmonic_line, stft};
    use std::f64::consts::PI;

    fn out_dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("emvib-plot-test-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    fn px(buf: &[u8], w: u32, x: u32, y: u32) -> Rgb {
        let i = 3 * (y as usize * w as usize + x as usize);
        [buf[i], buf[i + 1], buf[i + 2]]
    }

    fn near(a: Rgb, b: Rgb, tol: i32) -> bool {
        (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= tol)
    }

    /// 2nd-order transmissibility |T| in dB vs log f, two damping ratios.
    fn frf_plot() -> LinePlot {
        let f: Vec<f64> = (0..=600)
            .map(|i| 0.1 * 10f64.powf(3.0 * i as f64 / 600.0))
            .collect();
        let t = |zeta: f64| -> Vec<f64> {
            f.iter()
                .map(|&fi| {
                    let r = fi / 1.5;
                    let num = 1.0 + (2.0 * zeta * r).powi(2);
                    let den = (1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2);
                    10.0 * (num / den).log10()
                })
                .collect()
        };
        LinePlot::new("Seat transmissibility", "Frequency [Hz]", "|T| [dB]")
            .log_x()
            .series("zeta = 0.1", f.clone(), t(0.1))
            .series("zeta = 0.3", f.clone(), t(0.3))
    }

    #[test]
    fn line_plot_png_decodes_with_curves_where_expected() {
        let dir = out_dir("line");
        let path = dir.join("frf.png");
        let plot = frf_plot();
        plot.write_png(&path).unwrap();
        let (w, h, buf) = decode(&path);
        assert_eq!((w, h), (960, 600));
        // Recompute the layout mapping to find where the first curve lies.
        let prims = plot.layout().unwrap();
        let (area, pts) = prims
            .iter()
            .find_map(|p| match p {
                Prim::Line {
                    pts,
                    clip: Some(a),
                    colour,
                    ..
                } if *colour == PALETTE[0] => Some((*a, pts.clone())),
                _ => None,
            })
            .unwrap();
        // Curve pixels carry the series colour (within anti-aliasing).
        let mut hits = 0;
        for &(x, y) in pts.iter().step_by(25) {
            if x > area.x0 + 2.0 && x < area.x1 - 2.0 && y > area.y0 + 2.0 && y < area.y1 - 2.0 {
                let c = px(&buf, w, x as u32, y as u32);
                if near(c, PALETTE[0], 60) {
                    hits += 1;
                }
            }
        }
        assert!(hits >= 15, "only {hits} curve samples found");
        // Corners of the image are background; the frame is dark.
        assert_eq!(px(&buf, w, 1, h - 2), WHITE);
        assert!(near(
            px(&buf, w, area.x0 as u32, ((area.y0 + area.y1) / 2.0) as u32),
            AXIS,
            10
        ));
        // Non-background pixels exist in the title band (text drawn).
        let title_ink = (0..w)
            .flat_map(|x| (12..28).map(move |y| (x, y)))
            .filter(|&(x, y)| px(&buf, w, x, y) != WHITE)
            .count();
        assert!(title_ink > 100);
        // SVG counterpart.
        let svg_path = dir.join("frf.svg");
        plot.write_svg(&svg_path).unwrap();
        let svg = std::fs::read_to_string(&svg_path).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.matches("<polyline").count() >= 2);
        assert!(
            svg.contains("Seat transmissibility") && svg.contains(">10<") && svg.contains(">0.1<")
        );
        if let Ok(keep) = std::env::var("EMVIB_PLOT_DIR") {
            plot.write_png(Path::new(&keep).join("frf.png")).unwrap();
            plot.write_svg(Path::new(&keep).join("frf.svg")).unwrap();
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn log_ticks_label_decades() {
        let t = log_ticks(0.1, 100.0);
        let labels: Vec<&str> = t.iter().filter_map(|t| t.label.as_deref()).collect();
        assert_eq!(labels, vec!["0.1", "1", "10", "100"]);
        assert_eq!(t.len(), 28);
        let t = log_ticks(1.0, 20.0);
        let labels: Vec<&str> = t.iter().filter_map(|t| t.label.as_deref()).collect();
        assert_eq!(labels, vec!["1", "2", "5", "10", "20"]);
        let (lt, step) = linear_ticks(-43.0, 17.0, 6.0);
        assert_eq!(step, 10.0);
        assert_eq!(lt.first().unwrap().label.as_deref(), Some("-40"));
        assert_eq!(lt.last().unwrap().label.as_deref(), Some("10"));
        assert_eq!(format_linear(0.25, 0.05), "0.25");
        assert_eq!(auto_linear_range(-41.2, 12.3, 6.0), (-50.0, 20.0));
    }

    #[test]
    fn spectrogram_png_shows_ridge_and_order_line() {
        // Run-up: f_c(t) = 5 + 10 t Hz; the signal holds the 4th order.
        let fs = 1000.0;
        let n = 10_000;
        let fc = |t: f64| 5.0 + 10.0 * t;
        let mut phase = 0.0;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                phase += 2.0 * PI * 4.0 * fc(t) / fs;
                phase.sin()
            })
            .collect();
        let s = stft(
            &x,
            fs,
            0.0,
            &WelchConfig::hann(256).with_overlap(192),
            StftScaling::Amplitude,
        )
        .unwrap();
        let trace = FrequencyTrace::new(vec![0.0, 10.0], vec![fc(0.0), fc(10.0)]).unwrap();
        let plot = SpectrogramPlot::from_spectrogram("Run-up, order 4", &s, -100.0)
            .unwrap()
            .f_max(500.0)
            .order_line("4 f_c", harmonic_line(&s.times_s, &trace, 4.0))
            .order_line("8 f_c", harmonic_line(&s.times_s, &trace, 8.0));
        let dir = out_dir("spec");
        let path = dir.join("spec.png");
        plot.write_png(&path).unwrap();
        let (w, h, buf) = decode(&path);
        assert_eq!((w, h), (960, 600));
        let prims = plot.layout().unwrap();
        let area = prims
            .iter()
            .find_map(|p| match p {
                Prim::Raster { r, .. } => Some(*r),
                _ => None,
            })
            .unwrap();
        let xs = Scale {
            lo: s.times_s[0] - 0.032,
            hi: *s.times_s.last().unwrap() + 0.032,
            log: false,
            p0: area.x0,
            p1: area.x1,
        };
        let f_top = 500.0;
        let ys = Scale {
            lo: 0.0,
            hi: f_top,
            log: false,
            p0: area.y0 + area.h(),
            p1: area.y0,
        };
        // Away from the ridge the map is at the dark end; on the ridge at
        // the bright end. Sample at t = 3 s: ridge at 140 Hz (the order line
        // is drawn over it, so look 6 px beside the line centre in f).
        let xp = xs.map(3.0) as u32;
        let dark = px(&buf, w, xp, ys.map(400.0) as u32);
        assert!(dark[0] < 120 && dark[1] < 60, "{dark:?}");
        let mut brightest = 0u32;
        for dy in -12i32..=12 {
            if dy.abs() < 3 {
                continue;
            }
            let c = px(&buf, w, xp, (ys.map(140.0) as i32 + dy) as u32);
            brightest = brightest.max(c[1] as u32);
        }
        assert!(brightest > 180, "ridge green channel {brightest}");
        // The order line itself is white at its centre.
        let ol = px(&buf, w, xp, ys.map(140.0).round() as u32);
        assert!(ol.iter().all(|&v| v > 150), "{ol:?}");
        // Colour bar: top is yellow, bottom purple.
        let cb = prims
            .iter()
            .filter_map(|p| match p {
                Prim::Raster { r, .. } => Some(*r),
                _ => None,
            })
            .nth(1)
            .unwrap();
        let top = px(&buf, w, (cb.x0 + 8.0) as u32, (cb.y0 + 2.0) as u32);
        let bot = px(&buf, w, (cb.x0 + 8.0) as u32, (cb.y1 - 2.0) as u32);
        assert!(
            near(top, [253, 231, 37], 12) && near(bot, [68, 1, 84], 12),
            "{top:?} {bot:?}"
        );
        plot.write_svg(dir.join("spec.svg")).unwrap();
        if let Ok(keep) = std::env::var("EMVIB_PLOT_DIR") {
            plot.write_png(Path::new(&keep).join("spec.png")).unwrap();
            plot.write_svg(Path::new(&keep).join("spec.svg")).unwrap();
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn log_log_and_linear_time_plots_render() {
        use crate::signal::psd::welch_psd;
        use crate::signal::test_util::white_noise;
        let fs = 2000.0;
        let x = white_noise(1 << 14, 1e-3, 3);
        let p = welch_psd(&x, fs, &WelchConfig::hann(512)).unwrap();
        let (f, g): (Vec<f64>, Vec<f64>) = p
            .freqs_hz
            .iter()
            .zip(&p.density)
            .skip(1)
            .map(|(a, b)| (*a, *b * (1.0 + a * a / 1e4)))
            .unzip();
        let psd_plot = LinePlot::new("Acceleration PSD", "Frequency [Hz]", "G [(m/s²)²/Hz]")
            .log_x()
            .log_y()
            .series("seat z", f, g);
        let img = psd_plot.render().unwrap();
        assert_eq!((img.width, img.height), (960, 600));
        let t: Vec<f64> = (0..2000).map(|i| i as f64 / fs).collect();
        let trace = LinePlot::new("Seat acceleration", "Time [s]", "a_z [m/s²]")
            .series("raw", t.clone(), x[..2000].to_vec())
            .series("", t, x[..2000].iter().map(|v| 0.5 * v).collect())
            .legend(LegendPosition::BottomLeft)
            .size(640, 360);
        let img2 = trace.render().unwrap();
        assert_eq!((img2.width, img2.height), (640, 360));
        let ink = img2.rgb.chunks(3).filter(|c| c != &WHITE).count();
        assert!(ink > 5000, "{ink}");
        if let Ok(keep) = std::env::var("EMVIB_PLOT_DIR") {
            img.write_png(Path::new(&keep).join("psd.png")).unwrap();
            img2.write_png(Path::new(&keep).join("trace.png")).unwrap();
        }
    }

    #[test]
    fn raw_rgb_round_trip_and_errors() {
        let dir = out_dir("raw");
        let path = dir.join("raw.png");
        let (w, h) = (7u32, 3u32);
        let data: Vec<u8> = (0..(3 * w * h) as usize)
            .map(|i| (i * 11 % 256) as u8)
            .collect();
        write_png_rgb(&path, w, h, &data).unwrap();
        let (dw, dh, buf) = decode(&path);
        assert_eq!((dw, dh), (w, h));
        assert_eq!(buf, data);
        assert!(matches!(
            write_png_rgb(&path, w, h, &data[1..]),
            Err(PlotError::Invalid { .. })
        ));
        assert!(matches!(
            write_png_rgb(dir.join("no/such/dir.png"), w, h, &data),
            Err(PlotError::Io { .. })
        ));
        assert!(LinePlot::new("t", "x", "y").render().is_err());
        assert!(
            LinePlot::new("t", "x", "y")
                .series("a", vec![1.0], vec![])
                .render()
                .is_err()
        );
        assert!(
            LinePlot::new("t", "x", "y")
                .log_x()
                .series("a", vec![-1.0, 0.0], vec![1.0, 2.0])
                .render()
                .is_err()
        );
        assert!(SpectrogramPlot::new("t", vec![0.0, 1.0], vec![0.0], vec![0.0]).is_err());
        assert!(SpectrogramPlot::new("t", vec![1.0, 0.0], vec![0.0], vec![0.0, 0.0]).is_err());
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// The numbers behind a map as CSV text, one header row and one row per
/// cell (time-major): `time_s,freq_hz,<value> [<unit>]`.
pub fn spectrogram_csv(s: &crate::signal::stft::Spectrogram, value: &str) -> String {
    let mut out = format!("time_s,freq_hz,{value}\n");
    let nf = s.freqs_hz.len();
    for (i, t) in s.times_s.iter().enumerate() {
        for (k, f) in s.freqs_hz.iter().enumerate() {
            out.push_str(&format!("{t:.6},{f:.6},{:.6e}\n", s.values[i * nf + k]));
        }
    }
    out
}
