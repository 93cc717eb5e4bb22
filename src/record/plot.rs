//! Plot writers on `plotters`: line plots with optional second panel (PNG and
//! SVG), spectrograms with a colour bar and overlaid order lines (PNG and
//! SVG), and raw RGB images (PNG).
//!
//! The layout is ours: a plot is laid out once into a list of primitives
//! (polylines, rectangles, text, embedded images) in pixel coordinates
//! (origin top-left, y down), with tick choice, label thinning, legend and
//! order-line label placement computed here. The primitives are then drawn by
//! `plotters` on its bitmap backend (anti-aliased lines, TrueType text) or
//! its SVG backend (text as `<text>`; images embedded as base64 PNG).
//!
//! Text is set in DejaVu Sans, embedded in the binary
//! (`assets/fonts/DejaVuSans.ttf`, its licence beside it) and rasterised by
//! `ab_glyph`: no system font library or font file is needed at run time.
//! Sizes are in pixels (the font's ascent − descent). Labels may carry sub-
//! and superscripts: `_{…}` and `^{…}` (braces required, one level), e.g.
//! `"f_{c}"`, `"PSD [(m/s²)²/Hz]"`, `"10^{-3}"`; everything else is literal
//! (channel names such as `m.i_a` stay as they are).
//!
//! Axes: linear axes get 1–2–5 × 10^k ticks; logarithmic axes get a labelled
//! tick per decade (`0.1`, `1`, `10`, …, `10⁵` beyond 10⁴) and unlabelled
//! minor ticks at 2…9 (labels at 2 and 5 too when the axis spans less than
//! two decades). Automatic y limits are the data range padded by 5 % and
//! widened to whole tick steps; automatic x limits are the data range.
//!
//! ```no_run
//! use emvib::record::plot::{LinePlot, Panel};
//! let f: Vec<f64> = (1..=1000).map(|i| 0.1 * 1.00693f64.powi(i)).collect();
//! let db: Vec<f64> = f.iter().map(|f| -20.0 * (1.0 + f * f).log10()).collect();
//! let ph: Vec<f64> = f.iter().map(|f| -f.atan().to_degrees()).collect();
//! LinePlot::new("Transmissibility", "Frequency [Hz]", "|T| [dB]")
//!     .log_x()
//!     .series("seat", f.clone(), db)
//!     .panel(Panel::phase_deg().series("seat", f, ph))
//!     .write_png("frf.png")
//!     .unwrap();
//! ```

use crate::signal::stft::Spectrogram;
use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::style::colors::colormaps::{BlackWhite, Bone, ColorMap, ViridisRGB};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{
    Color, FontDesc, FontFamily, FontStyle, FontTransform, RGBColor, ShapeStyle, TextStyle,
};
use std::path::Path;
use std::sync::OnceLock;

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
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}

fn invalid(name: &'static str, reason: impl Into<String>) -> PlotError {
    PlotError::Invalid {
        name,
        reason: reason.into(),
    }
}

fn draw_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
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

// ---------------------------------------------------------------------------
// Embedded font and rich text
// ---------------------------------------------------------------------------

/// Family name the embedded font is registered under (and named in SVG).
const FONT_FAMILY: &str = "DejaVu Sans";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// DejaVu Sans vertical metrics (hhea: ascender 1901, descender −483 of
/// 2048 units per em). `ab_glyph` scales a font so that ascent − descent is
/// the requested pixel size s, so the ascent is `ASCENT·s` and the em
/// `EM·s`.
const ASCENT: f64 = 1901.0 / 2384.0;
const EM: f64 = 2048.0 / 2384.0;

/// Text sizes [px]: tick labels, axis labels and legend, title.
const TICK_PX: f64 = 13.0;
const LABEL_PX: f64 = 15.0;
const TITLE_PX: f64 = 19.0;

/// Sub- and superscripts: size relative to the text, baseline shift
/// (positive down) relative to the text size.
const SCRIPT_SCALE: f64 = 0.7;
const SUP_SHIFT: f64 = -0.36;
const SUB_SHIFT: f64 = 0.17;

/// Registers the embedded font with `plotters` once.
fn font() -> Result<(), PlotError> {
    static OK: OnceLock<bool> = OnceLock::new();
    let ok = *OK.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(invalid("font", "the embedded TrueType font does not parse"))
    }
}

fn font_desc(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::Name(FONT_FAMILY), size, FontStyle::Normal)
}

/// A piece of text at one level: 0 normal, 1 superscript, −1 subscript.
#[derive(Clone, Debug, PartialEq)]
struct Run {
    text: String,
    level: i8,
}

/// Splits `s` at `^{…}` and `_{…}` into runs.
fn runs(s: &str) -> Vec<Run> {
    let mut out = Vec::new();
    let mut plain = String::new();
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        let level = match c {
            '^' => 1,
            '_' => -1,
            _ => 0,
        };
        if level != 0 && rest[1..].starts_with('{') {
            if let Some(end) = rest[2..].find('}') {
                if !plain.is_empty() {
                    out.push(Run {
                        text: std::mem::take(&mut plain),
                        level: 0,
                    });
                }
                out.push(Run {
                    text: rest[2..2 + end].to_string(),
                    level,
                });
                rest = &rest[3 + end..];
                continue;
            }
        }
        plain.push(c);
        rest = &rest[c.len_utf8()..];
    }
    if !plain.is_empty() {
        out.push(Run {
            text: plain,
            level: 0,
        });
    }
    out
}

fn run_size(size: f64, level: i8) -> f64 {
    if level == 0 {
        size
    } else {
        SCRIPT_SCALE * size
    }
}

fn run_shift(size: f64, level: i8) -> f64 {
    match level.signum() {
        1 => SUP_SHIFT * size,
        -1 => SUB_SHIFT * size,
        _ => 0.0,
    }
}

/// Advance width of plain text at `size` [px] (glyph advances and kerning).
fn plain_width(s: &str, size: f64) -> f64 {
    if s.is_empty() {
        return 0.0;
    }
    font_desc(size).box_size(s).map_or(0.0, |(w, _)| w as f64)
}

/// Width of text with sub- and superscripts at `size` [px].
fn text_width(s: &str, size: f64) -> f64 {
    runs(s)
        .iter()
        .map(|r| plain_width(&r.text, run_size(size, r.level)))
        .sum()
}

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
        Self {
            width,
            height,
            rgb: bg.repeat(n),
        }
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
    /// Filled and/or outlined axis-aligned rectangle (fill covers pixels
    /// `x0..x1`, the outline pixels `x0` and `x1`).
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
    /// Text of `size` px; `(x, y)` is the anchor point on the top edge of
    /// the line box (horizontal) or, for vertical text (reading upwards), on
    /// its left edge.
    Text {
        x: f64,
        y: f64,
        text: String,
        colour: Rgb,
        size: f64,
        anchor: Anchor,
        vertical: bool,
    },
    /// Embedded raster placed at `r` (sizes must match).
    Raster { r: Rect, img: Image },
}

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

/// Pieces of a polyline inside `clip`, in backend (integer pixel)
/// coordinates, repeated points dropped.
fn clipped_runs(pts: &[(f64, f64)], clip: &Rect) -> Vec<Vec<(i32, i32)>> {
    let px = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut out: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut open = false;
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    if pts.len() == 1 && finite(&pts[0]) {
        return vec![vec![px(pts[0])]];
    }
    for s in pts.windows(2) {
        let (a, b) = (s[0], s[1]);
        if !(finite(&a) && finite(&b)) {
            open = false;
            continue;
        }
        let Some((ca, cb)) = clip_segment(a, b, clip) else {
            open = false;
            continue;
        };
        if !open || ca != a {
            out.push(vec![px(ca)]);
        }
        let run = out.last_mut().expect("run started");
        if run.last() != Some(&px(cb)) {
            run.push(px(cb));
        }
        // The run continues only if the segment was not cut at its end.
        open = cb == b;
    }
    out
}

/// Which backend the primitives go to (the two place text baselines
/// differently: `plotters`' bitmap text has its baseline at half the size
/// below the anchor, SVG text at 0.76 em with a font size of size/1.24).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    Bitmap,
    Svg,
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn paint_text<DB: DrawingBackend>(db: &mut DB, target: Target, p: &Prim) -> Result<(), PlotError> {
    let Prim::Text {
        x,
        y,
        text,
        colour,
        size,
        anchor,
        vertical,
    } = p
    else {
        return Ok(());
    };
    let (x, y, colour, size, vertical) = (*x, *y, *colour, *size, *vertical);
    let runs = runs(text);
    let widths: Vec<f64> = runs
        .iter()
        .map(|r| plain_width(&r.text, run_size(size, r.level)))
        .collect();
    let total: f64 = widths.iter().sum();
    let mut along = match anchor {
        Anchor::Start => 0.0,
        Anchor::Middle => -total / 2.0,
        Anchor::End => -total,
    };
    let colour = rgb(colour);
    for (r, w) in runs.iter().zip(widths) {
        let s = run_size(size, r.level);
        // Baseline across the text direction, from the top edge of the box.
        let baseline = ASCENT * size + run_shift(size, r.level);
        let (draw_size, base_in_box) = match target {
            Target::Bitmap => (s, 0.5 * s),
            // Same em as the bitmap text: font-size = size/1.24 = EM·s.
            Target::Svg => (EM * s * 1.24, 0.76 * EM * s),
        };
        let across = baseline - base_in_box;
        let (pos, trans) = if vertical {
            ((x + across, y - along), FontTransform::Rotate270)
        } else {
            ((x + along, y + across), FontTransform::None)
        };
        let style = TextStyle {
            font: font_desc(draw_size).transform(trans),
            color: colour.to_backend_color(),
            pos: Pos::new(HPos::Left, VPos::Top),
        };
        db.draw_text(
            &r.text,
            &style,
            (pos.0.round() as i32, pos.1.round() as i32),
        )
        .map_err(draw_err)?;
        along += w;
    }
    Ok(())
}

/// Draws the primitives in order; rasters only on the bitmap target (the
/// SVG writer embeds them itself).
fn paint<DB: DrawingBackend>(db: &mut DB, prims: &[Prim], target: Target) -> Result<(), PlotError> {
    let (w, h) = db.get_size();
    let full = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: w as f64,
        y1: h as f64,
    };
    let rx = |v: f64| v.round() as i32;
    for p in prims {
        match p {
            Prim::Rect { r, fill, stroke } => {
                let (x0, y0, x1, y1) = (rx(r.x0), rx(r.y0), rx(r.x1), rx(r.y1));
                if let Some(c) = fill {
                    // Bitmap fills are inclusive of the corner pixel.
                    let k = if target == Target::Bitmap { 1 } else { 0 };
                    db.draw_rect((x0, y0), (x1 - k, y1 - k), &rgb(*c).filled(), true)
                        .map_err(draw_err)?;
                }
                if let Some(c) = stroke {
                    db.draw_rect((x0, y0), (x1, y1), &rgb(*c).stroke_width(1), false)
                        .map_err(draw_err)?;
                }
            }
            Prim::Line {
                pts,
                colour,
                width,
                clip,
            } => {
                let style = ShapeStyle {
                    color: rgb(*colour).to_rgba(),
                    filled: false,
                    stroke_width: (width.round() as u32).max(1),
                };
                for run in clipped_runs(pts, &clip.unwrap_or(full)) {
                    if run.len() == 1 {
                        db.draw_pixel(run[0], style.color.to_backend_color())
                            .map_err(draw_err)?;
                    } else if style.stroke_width == 1 || target == Target::Svg {
                        db.draw_path(run, &style).map_err(draw_err)?;
                    } else {
                        // Wide bitmap lines segment by segment: plotters
                        // fills a wide path as one polygon, which leaves
                        // holes where a dense curve folds back on itself.
                        for s in run.windows(2) {
                            db.draw_line(s[0], s[1], &style).map_err(draw_err)?;
                        }
                    }
                }
            }
            Prim::Text { .. } => paint_text(db, target, p)?,
            Prim::Raster { r, img } => {
                if target == Target::Bitmap {
                    db.blit_bitmap((rx(r.x0), rx(r.y0)), (img.width, img.height), &img.rgb)
                        .map_err(draw_err)?;
                }
            }
        }
    }
    Ok(())
}

fn rasterise(prims: &[Prim], w: u32, h: u32) -> Result<Image, PlotError> {
    font()?;
    let mut img = Image::new(w, h, WHITE);
    {
        let mut db = BitMapBackend::with_buffer(&mut img.rgb, (w, h));
        paint(&mut db, prims, Target::Bitmap)?;
        db.present().map_err(draw_err)?;
    }
    Ok(img)
}

fn to_svg(prims: &[Prim], w: u32, h: u32) -> Result<String, PlotError> {
    use base64::Engine as _;
    font()?;
    let mut doc = String::new();
    {
        let mut db = SVGBackend::with_string(&mut doc, (w, h));
        paint(&mut db, prims, Target::Svg)?;
        db.present().map_err(draw_err)?;
    }
    // Background and rasters go first, under everything plotters drew (the
    // rasters are the bottom layer of every plot here).
    let mut under = format!("\n<rect width=\"{w}\" height=\"{h}\" fill=\"#FFFFFF\"/>");
    for p in prims {
        if let Prim::Raster { r, img } = p {
            let data = base64::engine::general_purpose::STANDARD.encode(img.encode_png()?);
            under.push_str(&format!(
                "\n<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{data}\"/>",
                r.x0.round(),
                r.y0.round(),
                img.width,
                img.height
            ));
        }
    }
    let at = doc
        .find("<svg")
        .and_then(|i| doc[i..].find('>').map(|j| i + j + 1))
        .ok_or_else(|| PlotError::Draw("SVG backend wrote no <svg> element".into()))?;
    doc.insert_str(at, &under);
    Ok(inline_text(&doc))
}

/// Puts the content of each `<text>` element on the element's line
/// (`plotters` writes it on lines of its own; SVG collapses that white space
/// anyway), so the document reads `<text …>10</text>`.
fn inline_text(doc: &str) -> String {
    let mut out = String::with_capacity(doc.len());
    let mut rest = doc;
    while let Some(i) = rest.find("<text") {
        let Some(j) = rest[i..].find('>').map(|j| i + j + 1) else {
            break;
        };
        let Some(k) = rest[j..].find("</text>").map(|k| j + k) else {
            break;
        };
        out.push_str(&rest[..j]);
        out.push_str(rest[j..k].trim_matches('\n'));
        rest = &rest[k..];
    }
    out.push_str(rest);
    out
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

impl Tick {
    /// A major or labelled tick: a darker grid line and a longer tick mark.
    fn strong(&self) -> bool {
        self.major || self.label.is_some()
    }
}

/// A 1 px unclipped line through `pts`.
fn thin_line(pts: Vec<(f64, f64)>, colour: Rgb) -> Prim {
    Prim::Line {
        pts,
        colour,
        width: 1.0,
        clip: None,
    }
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
        format!("10^{{{k}}}")
    } else {
        format!("{mant}·10^{{{k}}}")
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
    (ticks_with_step(lo, hi, step), step)
}

/// Ticks at the multiples of `step` in `[lo, hi]`.
fn ticks_with_step(lo: f64, hi: f64, step: f64) -> Vec<Tick> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            Tick {
                v,
                label: Some(format_linear(v, step)),
                major: true,
            }
        })
        .collect()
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
    /// Tick label size [px].
    tick_px: f64,
    /// Label the x ticks (false on an upper panel sharing its x axis).
    x_labels: bool,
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
    let ts = style.tick_px;
    if style.grid {
        for t in xt {
            let x = xs.map(t.v).round() + 0.5;
            let c = if t.strong() { GRID } else { GRID_MINOR };
            prims.push(thin_line(vec![(x, area.y0), (x, area.y1)], c));
        }
        for t in yt {
            let y = ys.map(t.v).round() + 0.5;
            let c = if t.strong() { GRID } else { GRID_MINOR };
            prims.push(thin_line(vec![(area.x0, y), (area.x1, y)], c));
        }
    }
    for t in xt {
        let x = xs.map(t.v).round() + 0.5;
        let len = if t.strong() { 6.0 } else { 3.0 };
        prims.push(thin_line(vec![(x, area.y1), (x, area.y1 + len)], AXIS));
        if let (Some(l), true) = (&t.label, style.x_labels) {
            prims.push(Prim::Text {
                x,
                y: area.y1 + 9.0,
                text: l.clone(),
                colour: AXIS,
                size: ts,
                anchor: Anchor::Middle,
                vertical: false,
            });
        }
    }
    for t in yt {
        let y = ys.map(t.v).round() + 0.5;
        let len = if t.strong() { 6.0 } else { 3.0 };
        prims.push(thin_line(vec![(area.x0 - len, y), (area.x0, y)], AXIS));
        if let Some(l) = &t.label {
            prims.push(Prim::Text {
                x: area.x0 - 9.0,
                y: y - ts / 2.0,
                text: l.clone(),
                colour: AXIS,
                size: ts,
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

fn max_label_width(ticks: &[Tick], size: f64) -> f64 {
    ticks
        .iter()
        .filter_map(|t| t.label.as_deref())
        .map(|l| text_width(l, size))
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
    /// A second panel below, sharing the x axis (default: none).
    pub lower: Option<Panel>,
}

/// A panel below the main one of a [`LinePlot`], sharing its x axis (for
/// example the phase of an FRF under its magnitude). Its curves take the
/// palette colours in order, like the main panel's, so the n-th curve of
/// both panels has the same colour; it has no legend of its own.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// y-axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Fixed y limits (default: padded data range).
    pub y_range: Option<(f64, f64)>,
    /// Fixed y tick step (default: automatic).
    pub y_step: Option<f64>,
    /// A curve breaks where consecutive ordinates differ by more than this
    /// (a wrapped phase jumping by 360°).
    pub break_above: Option<f64>,
    /// Share of the plotting height given to this panel, in [0.1, 0.9].
    pub share: f64,
}

impl Panel {
    /// Empty panel with linear axes, a third of the height.
    pub fn new(y_label: impl Into<String>) -> Self {
        Self {
            y_label: y_label.into(),
            series: Vec::new(),
            y_range: None,
            y_step: None,
            break_above: None,
            share: 0.35,
        }
    }

    /// Phase panel: −180° to 180° with ticks every 90°, curves broken at
    /// wrap-around jumps.
    pub fn phase_deg() -> Self {
        Self {
            y_range: Some((-180.0, 180.0)),
            y_step: Some(90.0),
            break_above: Some(180.0),
            ..Self::new("Phase [°]")
        }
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
}

/// One panel's view for the layout (the main panel or the lower one).
struct PanelView<'a> {
    y_label: &'a str,
    series: &'a [Series],
    y_log: bool,
    y_range: Option<(f64, f64)>,
    y_step: Option<f64>,
    break_above: Option<f64>,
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
            lower: None,
        }
    }

    /// Adds a panel below the main one, sharing the x axis.
    pub fn panel(mut self, p: Panel) -> Self {
        self.lower = Some(p);
        self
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

    /// The main panel and the lower one (if any).
    fn panels(&self) -> Vec<PanelView<'_>> {
        let mut v = vec![PanelView {
            y_label: &self.y_label,
            series: &self.series,
            y_log: self.y_log,
            y_range: self.y_range,
            y_step: None,
            break_above: None,
        }];
        if let Some(p) = &self.lower {
            v.push(PanelView {
                y_label: &p.y_label,
                series: &p.series,
                y_log: false,
                y_range: p.y_range,
                y_step: p.y_step,
                break_above: p.break_above,
            });
        }
        v
    }

    fn usable(&self, y_log: bool, s: &Series, i: usize) -> bool {
        s.x[i].is_finite()
            && s.y[i].is_finite()
            && (!self.x_log || s.x[i] > 0.0)
            && (!y_log || s.y[i] > 0.0)
    }

    fn validate(&self) -> Result<(), PlotError> {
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
        if let Some(p) = &self.lower {
            if !(0.1..=0.9).contains(&p.share) {
                return Err(invalid(
                    "panel.share",
                    format!("must lie in [0.1, 0.9], got {}", p.share),
                ));
            }
            if p.y_step.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
                return Err(invalid("panel.y_step", "must be finite and > 0"));
            }
        }
        for panel in self.panels() {
            for s in panel.series {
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
        }
        Ok(())
    }

    /// x limits: fixed, or the range of the usable points of all panels.
    fn x_limits(&self) -> Result<(f64, f64), PlotError> {
        let mut ext: Option<(f64, f64)> = None;
        for p in self.panels() {
            let xs = p.series.iter().flat_map(|s| {
                (0..s.x.len())
                    .filter(move |&i| self.usable(p.y_log, s, i))
                    .map(move |i| s.x[i])
            });
            if let Some((a, b)) = finite_extent(xs, self.x_log) {
                ext = Some(ext.map_or((a, b), |(c, d)| (a.min(c), b.max(d))));
            }
        }
        let Some(x_ext) = ext else {
            return Err(invalid(
                "series",
                "no finite (and, on log axes, positive) points to plot",
            ));
        };
        Ok(match self.x_range {
            Some(r) => {
                Self::check_range("x_range", r, self.x_log)?;
                r
            }
            None if x_ext.1 > x_ext.0 => x_ext,
            None if self.x_log => (x_ext.0 * 0.5, x_ext.1 * 2.0),
            None => {
                let d = if x_ext.0 == 0.0 {
                    1.0
                } else {
                    0.1 * x_ext.0.abs()
                };
                (x_ext.0 - d, x_ext.1 + d)
            }
        })
    }

    /// y limits and ticks of one panel of height `plot_h` [px].
    fn y_axis(&self, p: &PanelView, plot_h: f64) -> Result<((f64, f64), Vec<Tick>), PlotError> {
        let ys = p.series.iter().flat_map(|s| {
            (0..s.y.len())
                .filter(move |&i| self.usable(p.y_log, s, i))
                .map(move |i| s.y[i])
        });
        let y_ext = finite_extent(ys, p.y_log);
        let y_target = (plot_h / 60.0).clamp(3.0, 10.0);
        let range = match (p.y_range, y_ext) {
            (Some(r), _) => {
                Self::check_range("y_range", r, p.y_log)?;
                r
            }
            (None, None) => {
                return Err(invalid(
                    "series",
                    format!(
                        "panel `{}`: no finite (and, on log axes, positive) points to plot",
                        p.y_label
                    ),
                ));
            }
            (None, Some((a, b))) if p.y_log => {
                let (a, b) = if b > a { (a, b) } else { (a / 2.0, b * 2.0) };
                (10f64.powf(a.log10().floor()), 10f64.powf(b.log10().ceil()))
            }
            (None, Some((a, b))) => auto_linear_range(a, b, y_target),
        };
        let ticks = if p.y_log {
            log_ticks(range.0, range.1)
        } else if let Some(step) = p.y_step {
            ticks_with_step(range.0, range.1, step)
        } else {
            linear_ticks(range.0, range.1, y_target).0
        };
        Ok((range, ticks))
    }

    fn layout(&self) -> Result<Vec<Prim>, PlotError> {
        self.validate()?;
        font()?;
        let x_range = self.x_limits()?;
        let (w, h) = (self.width as f64, self.height as f64);
        let (ts, ls) = (TICK_PX, LABEL_PX);
        let title_px = if text_width(&self.title, TITLE_PX) <= w - 40.0 {
            TITLE_PX
        } else {
            LABEL_PX
        };
        let top = 12.0 + title_px + 12.0;
        let bottom_pad = 9.0 + ts + 10.0 + ls + 12.0;
        let plot_h = h - top - bottom_pad;
        let gap = 14.0;
        let panels = self.panels();
        // Heights of the panels, top to bottom.
        let heights: Vec<f64> = match &self.lower {
            Some(p) => {
                let lh = ((plot_h - gap) * p.share).round();
                vec![plot_h - gap - lh, lh]
            }
            None => vec![plot_h],
        };
        let mut axes = Vec::new();
        for (p, &ph) in panels.iter().zip(&heights) {
            axes.push(self.y_axis(p, ph)?);
        }
        let label_w = axes
            .iter()
            .map(|(_, t)| max_label_width(t, ts))
            .fold(0.0, f64::max);
        let left = (12.0 + ls + 10.0 + label_w + 10.0).round();
        let right = (w - 24.0).round();
        let mut y0 = top;
        let areas: Vec<Rect> = heights
            .iter()
            .map(|&ph| {
                let a = Rect {
                    x0: left,
                    y0: y0.round(),
                    x1: right,
                    y1: (y0 + ph).round(),
                };
                y0 += ph + gap;
                a
            })
            .collect();
        let xs = Scale {
            lo: x_range.0,
            hi: x_range.1,
            log: self.x_log,
            p0: left,
            p1: right,
        };
        let x_target = ((right - left) / 90.0).clamp(3.0, 12.0);
        let mut xt = if self.x_log {
            log_ticks(x_range.0, x_range.1)
        } else {
            linear_ticks(x_range.0, x_range.1, x_target).0
        };
        thin_labels(&mut xt, &xs, |l| text_width(l, ts), 10.0);

        let mut prims = Vec::new();
        let mut legend_entries = Vec::new();
        let last = panels.len() - 1;
        for (k, (p, ((y_range, mut yt), area))) in
            panels.iter().zip(axes.into_iter().zip(&areas)).enumerate()
        {
            let ys = Scale {
                lo: y_range.0,
                hi: y_range.1,
                log: p.y_log,
                p0: area.y1,
                p1: area.y0,
            };
            thin_labels(&mut yt, &ys, |_| ts, 6.0);
            let style = AxesStyle {
                grid: true,
                tick_px: ts,
                x_labels: k == last,
            };
            draw_axes(&mut prims, *area, &xs, &ys, &xt, &yt, &style);
            let entries = self.curves(&mut prims, p, *area, &xs, &ys);
            if k == 0 {
                legend_entries = entries;
            }
            prims.push(frame(*area));
            prims.push(Prim::Text {
                x: 12.0,
                y: (area.y0 + area.y1) / 2.0,
                text: p.y_label.to_string(),
                colour: BLACK,
                size: ls,
                anchor: Anchor::Middle,
                vertical: true,
            });
        }
        self.legend_box(&mut prims, areas[0], &legend_entries);
        let (first, bottom) = (areas[0], areas[last]);
        prims.push(Prim::Text {
            x: (first.x0 + first.x1) / 2.0,
            y: 12.0,
            text: self.title.clone(),
            colour: BLACK,
            size: title_px,
            anchor: Anchor::Middle,
            vertical: false,
        });
        prims.push(Prim::Text {
            x: (bottom.x0 + bottom.x1) / 2.0,
            y: bottom.y1 + 9.0 + ts + 10.0,
            text: self.x_label.clone(),
            colour: BLACK,
            size: ls,
            anchor: Anchor::Middle,
            vertical: false,
        });
        Ok(prims)
    }

    /// Curves of one panel; returns the legend entries.
    fn curves(
        &self,
        prims: &mut Vec<Prim>,
        p: &PanelView,
        area: Rect,
        xs: &Scale,
        ys: &Scale,
    ) -> Vec<(String, Rgb)> {
        let mut auto_colour = 0usize;
        let mut entries = Vec::new();
        for s in p.series {
            let colour = s.colour.unwrap_or_else(|| {
                let c = PALETTE[auto_colour % PALETTE.len()];
                auto_colour += 1;
                c
            });
            let mut prev: Option<f64> = None;
            let pts = reduce_points((0..s.x.len()).flat_map(|i| {
                let jump = match (p.break_above, prev) {
                    (Some(lim), Some(y0)) => (s.y[i] - y0).abs() > lim,
                    _ => false,
                };
                prev = Some(s.y[i]).filter(|v| v.is_finite());
                let brk = jump.then_some((f64::NAN, f64::NAN));
                let pt = if self.usable(p.y_log, s, i) {
                    (xs.map(s.x[i]), ys.map(s.y[i]))
                } else {
                    (f64::NAN, f64::NAN)
                };
                brk.into_iter().chain(std::iter::once(pt))
            }));
            prims.push(Prim::Line {
                pts,
                colour,
                width: self.line_width,
                clip: Some(area),
            });
            if !s.name.is_empty() {
                entries.push((s.name.clone(), colour));
            }
        }
        entries
    }

    fn legend_box(&self, prims: &mut Vec<Prim>, area: Rect, entries: &[(String, Rgb)]) {
        if self.legend == LegendPosition::Hidden || entries.is_empty() {
            return;
        }
        let ts = LABEL_PX;
        let row = ts + 6.0;
        let swatch = 24.0;
        let lw = 10.0
            + swatch
            + 8.0
            + entries
                .iter()
                .map(|(n, _)| text_width(n, ts))
                .fold(0.0, f64::max)
            + 10.0;
        let lh = 8.0 + row * entries.len() as f64;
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
                x1: bx + lw.round(),
                y1: by + lh.round(),
            },
            fill: Some(WHITE),
            stroke: Some([160, 160, 160]),
        });
        for (i, (name, c)) in entries.iter().enumerate() {
            let yc = by + 4.0 + row * (i as f64 + 0.5);
            prims.push(Prim::Line {
                pts: vec![(bx + 10.0, yc), (bx + 10.0 + swatch, yc)],
                colour: *c,
                width: 2.5,
                clip: None,
            });
            prims.push(Prim::Text {
                x: bx + 10.0 + swatch + 8.0,
                y: (yc - ts / 2.0).round(),
                text: name.clone(),
                colour: BLACK,
                size: ts,
                anchor: Anchor::Start,
                vertical: false,
            });
        }
    }

    /// Renders the plot to an RGB image.
    pub fn render(&self) -> Result<Image, PlotError> {
        rasterise(&self.layout()?, self.width, self.height)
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

/// Colour maps of a [`SpectrogramPlot`] (from `plotters`), low to high.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColourMap {
    /// Viridis (perceptually uniform, purple → yellow).
    #[default]
    Viridis,
    /// Black → white.
    Grey,
    /// Black → blue → white.
    Bone,
}

impl ColourMap {
    /// Colour at `u ∈ [0, 1]` (clamped; NaN gives the low end).
    pub fn at(self, u: f64) -> Rgb {
        let u = if u.is_finite() {
            u.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let RGBColor(r, g, b) = match self {
            ColourMap::Viridis => ViridisRGB.get_color(u),
            ColourMap::Grey => BlackWhite.get_color(u),
            ColourMap::Bone => Bone.get_color(u),
        };
        [r, g, b]
    }
}

/// Viridis colour map, `u ∈ [0, 1]`.
pub fn colour_map(u: f64) -> Rgb {
    ColourMap::Viridis.at(u)
}

fn unit_or(u: &str) -> &str {
    let u = u.trim();
    if u.is_empty() { "unit" } else { u }
}

/// The square of a unit as a label writes it: `m²`, `(m/s²)²`, `unit²` for
/// an empty unit (PSD axes: `PSD [(m/s²)²/Hz]`).
pub fn squared_unit(u: &str) -> String {
    let u = unit_or(u);
    if u.chars().all(char::is_alphanumeric) {
        format!("{u}²")
    } else {
        format!("({u})²")
    }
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
    /// Colour map (default: viridis).
    pub colours: ColourMap,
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
            colours: ColourMap::Viridis,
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
        Self::from_spectrogram_in(title, s, floor_db, "")
    }

    /// As [`Self::from_spectrogram`], with the colour bar in the channel's
    /// `unit` (`dB re 1 (m/s²)²/Hz`; empty: `unit`).
    pub fn from_spectrogram_in(
        title: impl Into<String>,
        s: &Spectrogram,
        floor_db: f64,
        unit: &str,
    ) -> Result<Self, PlotError> {
        let db = s
            .to_db(1.0, floor_db)
            .map_err(|e| invalid("spectrogram", e.to_string()))?;
        let mut p = Self::new(title, s.times_s.clone(), s.freqs_hz.clone(), db)?;
        p.colour_label = match s.scaling {
            crate::signal::stft::StftScaling::Psd => {
                format!("dB re 1 {}/Hz", squared_unit(unit))
            }
            crate::signal::stft::StftScaling::Amplitude => format!("dB re 1 {}", unit_or(unit)),
        };
        Ok(p)
    }

    /// Sets the colour map.
    pub fn colours(mut self, map: ColourMap) -> Self {
        self.colours = map;
        self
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

    /// Colour limits [dB].
    fn colour_limits(&self) -> Result<(f64, f64), PlotError> {
        match self.db_range {
            Some((a, b)) if a.is_finite() && b.is_finite() && b > a => Ok((a, b)),
            Some(r) => Err(invalid(
                "db_range",
                format!("need finite lo < hi, got {r:?}"),
            )),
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
                Ok((m - 80.0, m))
            }
        }
    }

    /// Extent of the map `(t0, t1, f0, f1)`: cell edges half-way between
    /// centres, the outer cells extended by half a step; f1 cut at f_max.
    fn extent(&self) -> Result<(f64, f64, f64, f64), PlotError> {
        let (nt, nf) = (self.times_s.len(), self.freqs_hz.len());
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
        Ok((t0, t1, f0, f1))
    }

    /// The map raster of `area` (nearest cell per pixel).
    fn map_raster(&self, area: Rect, xs: &Scale, ys: &Scale, db: (f64, f64)) -> Prim {
        let nf = self.freqs_hz.len();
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
        let (t0, t1, f0, f1) = (xs.lo, xs.hi, ys.lo, ys.hi);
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
                let c = self.colours.at((v - db.0) / (db.1 - db.0));
                let k = 3 * (py * pw as usize + px);
                map.rgb[k..k + 3].copy_from_slice(&c);
            }
        }
        Prim::Raster {
            r: Rect {
                x0: area.x0,
                y0: area.y0,
                x1: area.x0 + pw as f64,
                y1: area.y0 + ph as f64,
            },
            img: map,
        }
    }

    /// Order lines with labels at their right-most visible point.
    fn order_line_prims(&self, prims: &mut Vec<Prim>, area: Rect, xs: &Scale, ys: &Scale) {
        let ts = TICK_PX;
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
                let y = (y - ts - 5.0).max(area.y0 + 3.0);
                prims.push(Prim::Rect {
                    r: Rect {
                        x0: (x - tw - 3.0).round(),
                        y0: (y - 1.0).round(),
                        x1: (x + 2.0).round(),
                        y1: (y + ts + 1.0).round(),
                    },
                    fill: Some([20, 20, 20]),
                    stroke: None,
                });
                prims.push(Prim::Text {
                    x: x.round(),
                    y: y.round(),
                    text: label.clone(),
                    colour: c,
                    size: ts,
                    anchor: Anchor::End,
                    vertical: false,
                });
            }
        }
    }

    /// Colour bar `cb` with its ticks and label.
    fn colour_bar(&self, prims: &mut Vec<Prim>, cb: Rect, db: (f64, f64), mut ct: Vec<Tick>) {
        let ts = TICK_PX;
        let (bw, bh) = (cb.w() as u32, cb.h() as u32);
        let mut bar = Image::new(bw, bh, BLACK);
        for py in 0..bh {
            let c = self.colours.at(1.0 - (py as f64 + 0.5) / bh as f64);
            for px in 0..bw {
                let k = 3 * (py as usize * bw as usize + px as usize);
                bar.rgb[k..k + 3].copy_from_slice(&c);
            }
        }
        prims.push(Prim::Raster { r: cb, img: bar });
        prims.push(frame(cb));
        let cs = Scale {
            lo: db.0,
            hi: db.1,
            log: false,
            p0: cb.y1,
            p1: cb.y0,
        };
        thin_labels(&mut ct, &cs, |_| ts, 6.0);
        for t in &ct {
            let y = cs.map(t.v).round() + 0.5;
            prims.push(thin_line(vec![(cb.x1, y), (cb.x1 + 5.0, y)], AXIS));
            if let Some(l) = &t.label {
                prims.push(Prim::Text {
                    x: cb.x1 + 10.0,
                    y: y - ts / 2.0,
                    text: l.clone(),
                    colour: AXIS,
                    size: ts,
                    anchor: Anchor::Start,
                    vertical: false,
                });
            }
        }
        prims.push(Prim::Text {
            x: cb.x1 + 10.0 + max_label_width(&ct, ts) + 10.0,
            y: (cb.y0 + cb.y1) / 2.0,
            text: self.colour_label.clone(),
            colour: BLACK,
            size: LABEL_PX,
            anchor: Anchor::Middle,
            vertical: true,
        });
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
        if self.values_db.len() != self.times_s.len() * self.freqs_hz.len() {
            return Err(invalid("values_db", "length must be times × freqs"));
        }
        font()?;
        let db = self.colour_limits()?;
        let (t0, t1, f0, f1) = self.extent()?;
        let (w, h) = (self.width as f64, self.height as f64);
        let (ts, ls) = (TICK_PX, LABEL_PX);
        let title_px = if text_width(&self.title, TITLE_PX) <= w - 40.0 {
            TITLE_PX
        } else {
            LABEL_PX
        };
        let top = 12.0 + title_px + 12.0;
        let bottom_pad = 9.0 + ts + 10.0 + ls + 12.0;
        let plot_h = h - top - bottom_pad;
        let y_target = (plot_h / 60.0).clamp(3.0, 10.0);
        let (mut yt, _) = linear_ticks(f0, f1, y_target);
        let (ct, _) = linear_ticks(db.0, db.1, y_target);
        let left = 12.0 + ls + 10.0 + max_label_width(&yt, ts) + 10.0;
        let cbar_w = 16.0;
        let right = 16.0 + cbar_w + 10.0 + max_label_width(&ct, ts) + 10.0 + ls + 12.0;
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
        thin_labels(&mut yt, &ys, |_| ts, 6.0);
        let mut prims = vec![self.map_raster(area, &xs, &ys, db)];
        let style = AxesStyle {
            grid: false,
            tick_px: ts,
            x_labels: true,
        };
        draw_axes(&mut prims, area, &xs, &ys, &xt, &yt, &style);
        self.order_line_prims(&mut prims, area, &xs, &ys);
        prims.push(frame(area));
        let cb = Rect {
            x0: area.x1 + 16.0,
            y0: area.y0,
            x1: area.x1 + 16.0 + cbar_w,
            y1: area.y1,
        };
        self.colour_bar(&mut prims, cb, db, ct);
        let mid = (area.x0 + area.x1) / 2.0;
        for (x, y, text, size, vertical) in [
            (mid, 12.0, &self.title, title_px, false),
            (mid, area.y1 + 9.0 + ts + 10.0, &self.x_label, ls, false),
            (12.0, (area.y0 + area.y1) / 2.0, &self.y_label, ls, true),
        ] {
            prims.push(Prim::Text {
                x,
                y,
                text: text.clone(),
                colour: BLACK,
                size,
                anchor: Anchor::Middle,
                vertical,
            });
        }
        Ok(prims)
    }

    /// Renders to an RGB image.
    pub fn render(&self) -> Result<Image, PlotError> {
        rasterise(&self.layout()?, self.width, self.height)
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
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Non-background pixels in the rectangle `[x0, x1) × [y0, y1)`.
    fn ink(img: &Image, x0: u32, x1: u32, y0: u32, y1: u32) -> usize {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y).is_some_and(|c| c != WHITE))
            .count()
    }

    #[test]
    fn rich_text_splits_scripts_and_keeps_channel_names() {
        let r = runs("f_{c} = 10^{-3} m.i_a");
        let parts: Vec<(&str, i8)> = r.iter().map(|r| (r.text.as_str(), r.level)).collect();
        assert_eq!(
            parts,
            vec![("f", 0), ("c", -1), (" = 10", 0), ("-3", 1), (" m.i_a", 0)]
        );
        assert_eq!(
            runs("a_{b"),
            vec![Run {
                text: "a_{b".into(),
                level: 0
            }]
        );
        font().unwrap();
        // Scripts are set smaller: "10^{3}" is narrower than "103", and the
        // font is proportional ("i" narrower than "W") and scalable.
        assert!(text_width("10^{3}", 20.0) < text_width("103", 20.0) - 2.0);
        assert!(text_width("iiii", 20.0) < 0.5 * text_width("WWWW", 20.0));
        let (a, b) = (text_width("Frequency", 10.0), text_width("Frequency", 30.0));
        assert!((b / a - 3.0).abs() < 0.15, "{a} {b}");
        assert_eq!(format_decade(6, 1.0), "10^{6}");
        assert_eq!(squared_unit("m/s²"), "(m/s²)²");
        assert_eq!(squared_unit("m"), "m²");
        assert_eq!(squared_unit(""), "unit²");
    }

    #[test]
    fn labels_are_drawn_where_the_layout_puts_them() {
        // A superscript label: its script ink reaches above the caps of the
        // same label without it.
        let plot = |y: &str| {
            LinePlot::new("t", "Frequency [Hz]", y)
                .series("", vec![1.0, 2.0], vec![1.0, 2.0])
                .size(400, 300)
        };
        let img = plot("WWWW").render().unwrap();
        let prims = plot("WWWW").layout().unwrap();
        let label = prims
            .iter()
            .find_map(|p| match p {
                Prim::Text {
                    x,
                    y,
                    text,
                    vertical: true,
                    ..
                } if text == "WWWW" => Some((*x, *y)),
                _ => None,
            })
            .unwrap();
        // Vertical y label: ink in the band x ∈ [x, x + size), around y.
        let (x, y) = (label.0 as u32, label.1 as u32);
        assert!(ink(&img, x, x + LABEL_PX as u32, y - 40, y + 40) > 60);
        // Nothing left of the label band.
        assert_eq!(ink(&img, 0, x.saturating_sub(1), 0, 300), 0);
        // x label: ink in its line box under the axis.
        let xl = prims
            .iter()
            .find_map(|p| match p {
                Prim::Text { x, y, text, .. } if text == "Frequency [Hz]" => Some((*x, *y)),
                _ => None,
            })
            .unwrap();
        let (x, y) = (xl.0 as u32, xl.1 as u32);
        assert!(ink(&img, x - 60, x + 60, y, y + LABEL_PX as u32) > 150);
        // Superscript: the rotated label "W^{WW}" has ink further left
        // (above, in reading direction) than "WWW".
        let left_edge = |img: &Image| {
            (0..60u32)
                .find(|&x| ink(img, x, x + 1, 50, 250) > 0)
                .unwrap()
        };
        let plain = plot("WWW").render().unwrap();
        let sup = plot("W^{WW}").render().unwrap();
        assert!(left_edge(&sup) + 1 < left_edge(&plain));
    }

    #[test]
    fn frf_with_phase_panel_has_two_framed_panels_sharing_x() {
        let f: Vec<f64> = (0..=300)
            .map(|i| 0.1 * 10f64.powf(3.0 * i as f64 / 300.0))
            .collect();
        // Phase of 1/(1 + j f/f0)^3 wraps through ±180°.
        let ph: Vec<f64> = f
            .iter()
            .map(|&fi| {
                let a = -3.0 * (fi / 1.5).atan();
                (a + PI).rem_euclid(2.0 * PI).to_degrees() - 180.0
            })
            .collect();
        let db: Vec<f64> = f
            .iter()
            .map(|&fi| -30.0 * (1.0 + (fi / 1.5).powi(2)).log10())
            .collect();
        let plot = LinePlot::new("FRF", "Frequency [Hz]", "|H| [dB]")
            .log_x()
            .series("out", f.clone(), db)
            .panel(Panel::phase_deg().series("out", f, ph));
        let prims = plot.layout().unwrap();
        let areas: Vec<Rect> = prims
            .iter()
            .filter_map(|p| match p {
                Prim::Line {
                    clip: Some(a),
                    colour,
                    ..
                } if *colour == PALETTE[0] => Some(*a),
                _ => None,
            })
            .collect();
        assert_eq!(areas.len(), 2);
        let (top, low) = (areas[0], areas[1]);
        assert_eq!((top.x0, top.x1), (low.x0, low.x1));
        assert!(low.y0 > top.y1 && low.h() < top.h());
        // Phase ticks every 90°, labelled -180 … 180.
        let labels: Vec<&str> = prims
            .iter()
            .filter_map(|p| match p {
                Prim::Text { text, x, .. } if *x < low.x0 => Some(text.as_str()),
                _ => None,
            })
            .collect();
        for l in ["-180", "-90", "0", "90", "180", "Phase [°]"] {
            assert!(labels.contains(&l), "{l} not in {labels:?}");
        }
        // The wrapped phase is broken at its jump (a NaN in the curve), so
        // no segment crosses the panel.
        let phase_pts = prims
            .iter()
            .filter_map(|p| match p {
                Prim::Line {
                    pts, clip: Some(a), ..
                } if *a == low => Some(pts),
                _ => None,
            })
            .next()
            .unwrap();
        assert!(phase_pts.iter().any(|p| p.0.is_nan()));
        assert!(
            phase_pts
                .windows(2)
                .all(|w| !(w[1].1 - w[0].1).is_finite() || (w[1].1 - w[0].1).abs() < low.h() / 2.0)
        );
        // Both panels carry the curve colour; x tick labels only below.
        let img = plot.render().unwrap();
        let colour_in = |a: &Rect| {
            (a.x0 as u32 + 2..a.x1 as u32 - 2)
                .flat_map(|x| (a.y0 as u32 + 2..a.y1 as u32 - 2).map(move |y| (x, y)))
                .filter(|&(x, y)| near(img.pixel(x, y).unwrap(), PALETTE[0], 40))
                .count()
        };
        assert!(colour_in(&top) > 300 && colour_in(&low) > 300);
        let mid = ((top.x0 + top.x1) / 2.0) as u32;
        assert_eq!(
            ink(
                &img,
                mid - 200,
                mid + 200,
                top.y1 as u32 + 8,
                low.y0 as u32 - 1
            ),
            0
        );
        assert!(
            ink(
                &img,
                low.x0 as u32,
                low.x1 as u32,
                low.y1 as u32 + 8,
                low.y1 as u32 + 24
            ) > 50
        );
        let svg = plot.to_svg().unwrap();
        assert!(svg.contains(">Phase [°]<") && svg.contains(">-90<"));
        if let Ok(keep) = std::env::var("EMVIB_PLOT_DIR") {
            img.write_png(Path::new(&keep).join("frf_phase.png"))
                .unwrap();
            std::fs::write(Path::new(&keep).join("frf_phase.svg"), svg).unwrap();
        }
    }

    #[test]
    fn svg_embeds_the_map_as_png_and_names_the_unit() {
        use base64::Engine as _;
        let times: Vec<f64> = (0..20).map(|i| i as f64 * 0.1).collect();
        let freqs: Vec<f64> = (0..50).map(|i| i as f64 * 10.0).collect();
        let db: Vec<f64> = (0..20 * 50).map(|k| -((k % 50) as f64)).collect();
        let plot = SpectrogramPlot::new("map", times, freqs, db)
            .unwrap()
            .colours(ColourMap::Grey)
            .size(500, 300);
        let prims = plot.layout().unwrap();
        let area = prims
            .iter()
            .find_map(|p| match p {
                Prim::Raster { r, .. } => Some(*r),
                _ => None,
            })
            .unwrap();
        let svg = to_svg(&prims, 500, 300).unwrap();
        let images: Vec<&str> = svg.split("base64,").skip(1).collect();
        assert_eq!(images.len(), 2, "map and colour bar");
        let b64 = &images[0][..images[0].find('"').unwrap()];
        let png = base64::engine::general_purpose::STANDARD
            .decode(b64)
            .unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(
            (info.width, info.height),
            (area.w() as u32, area.h() as u32)
        );
        // Grey map: the low end is black, the high end white.
        assert_eq!(ColourMap::Grey.at(0.0), [0, 0, 0]);
        assert_eq!(ColourMap::Grey.at(1.0), [255, 255, 255]);
        // The background comes before the map, the axes after it.
        let (bg, map, text) = (
            svg.find("fill=\"#FFFFFF\"").unwrap(),
            svg.find("<image").unwrap(),
            svg.find("<text").unwrap(),
        );
        assert!(bg < map && map < text);
        // The colour bar of a PSD map says the channel's unit.
        let x: Vec<f64> = (0..4096).map(|i| (i as f64 * 0.3).sin()).collect();
        let s = crate::signal::stft::stft(
            &x,
            100.0,
            0.0,
            &crate::signal::psd::WelchConfig::hann(256),
            crate::signal::stft::StftScaling::Psd,
        )
        .unwrap();
        let p = SpectrogramPlot::from_spectrogram_in("a", &s, -200.0, "m/s²").unwrap();
        assert_eq!(p.colour_label, "dB re 1 (m/s²)²/Hz");
        let p = SpectrogramPlot::from_spectrogram("a", &s, -200.0).unwrap();
        assert_eq!(p.colour_label, "dB re 1 unit²/Hz");
    }
}
