//! Reader and writer for MF-Tyre / ADAMS tyre property files (`.tir`).
//!
//! # Format
//! A `.tir` file is line oriented (the "TeimOrbit" layout that MF-Tyre, MSC
//! ADAMS, Project Chrono and MFeval read):
//!
//! ```text
//! [MDI_HEADER]                      section header
//! FILE_TYPE  = 'tir'                quoted string value
//! $------------------------- model  full-line comment / separator (`$` or `!`)
//! [MODEL]
//! LONGVL     = 16.67   $ m/s        number with a trailing comment
//! [SHAPE]
//! {radial width}                    table header ...
//!  1.0 0.0                          ... followed by rows of numbers
//! ```
//!
//! Rules applied here:
//! - section names and keys are case-insensitive and stored upper-case;
//! - `$` and `!` start a comment anywhere outside a quoted string;
//! - a value is either a quoted string `'...'` or a number in any notation
//!   that `f64` parsing accepts (`1`, `-0.5`, `.5`, `1.75e+005`), plus the
//!   Fortran exponent letter `D` (`1.0D-3`); `inf`/`nan` and out-of-range
//!   numbers are rejected;
//! - a key may appear once per section and a section once per file;
//! - a line inside a section that has a `{...}` table header may be a row of
//!   numbers; any other line that is not a header, `KEY = value`, comment or
//!   blank is an error.
//!
//! Every error names the file, the line (where one applies) and what is wrong
//! ([`TirError`]).
//!
//! # Typed view
//! [`Tir`] pulls what the longitudinal tyre laws of this crate use. Required
//! keys: `[VERTICAL] FNOMIN`, `[DIMENSION] UNLOADED_RADIUS`,
//! `[LONGITUDINAL_COEFFICIENTS] PCX1, PDX1, PKX1`. Other Magic Formula
//! coefficients that are absent are 0 and absent scaling factors are 1 (the
//! MF-Tyre convention for property files); their names are listed in
//! [`Tir::defaulted`] so a caller can report them. If a `[UNITS]` section is
//! present it must declare SI units (meter, newton, radian, kg, second).
//!
//! Longitudinal relaxation-length data, first match wins:
//! 1. `[LONGITUDINAL_COEFFICIENTS] PTX1` (with optional `PTX2`, `PTX3`, and
//!    `[SCALING_COEFFICIENTS] LSGKP`): the MF-Tyre 5.2 form
//!    σ_κ = F_z (PTX1 + PTX2 df_z) exp(−PTX3 df_z) (R0/FNOMIN) λ_σκ;
//! 2. `[STRUCTURAL] LONGITUDINAL_STIFFNESS` (with optional `PCFX1`, `PCFX2`):
//!    the MF 6.1 carcass form σ_κ = K_xκ / C_x,
//!    C_x = LONGITUDINAL_STIFFNESS (1 + PCFX1 df_z + PCFX2 df_z²);
//! 3. neither: [`Tir::relaxation`] is `None`.
//!
//! [`write_tir`] writes a typed view back; parse → write → parse gives the same
//! `f64` bit patterns (numbers are written in the shortest form that parses back
//! to the same value).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Error while reading, interpreting or writing a `.tir` file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TirError {
    /// The file could not be read or written.
    #[error("{file}: cannot access the file: {message}")]
    Io { file: String, message: String },
    /// A line does not follow the `.tir` syntax.
    #[error("{file}:{line}: {message}")]
    Syntax {
        file: String,
        line: usize,
        message: String,
    },
    /// The same key appears twice in one section.
    #[error(
        "{file}:{line}: duplicate key {key} in section [{section}] (first given on line {first_line}); keep only one"
    )]
    DuplicateKey {
        file: String,
        line: usize,
        section: String,
        key: String,
        first_line: usize,
    },
    /// The same section header appears twice.
    #[error(
        "{file}:{line}: duplicate section [{section}] (first opened on line {first_line}); merge the two"
    )]
    DuplicateSection {
        file: String,
        line: usize,
        section: String,
        first_line: usize,
    },
    /// A value that must be a number is not one.
    #[error(
        "{file}:{line}: value of {key} in [{section}] must be a finite number, found `{found}`"
    )]
    NotNumeric {
        file: String,
        line: usize,
        section: String,
        key: String,
        found: String,
    },
    /// A key that the typed view needs is absent.
    #[error("{file}: missing required key {key} in section [{section}]{note}")]
    MissingKey {
        file: String,
        section: String,
        key: String,
        /// Extra explanation, e.g. that the whole section is absent.
        note: String,
    },
    /// A value is present but not acceptable.
    #[error("{file}{}: invalid {key} in [{section}]: {message}", at_line(*.line))]
    InvalidValue {
        file: String,
        line: Option<usize>,
        section: String,
        key: String,
        message: String,
    },
}

fn at_line(line: Option<usize>) -> String {
    match line {
        Some(l) => format!(":{l}"),
        None => String::new(),
    }
}

impl TirError {
    /// Line number (1-based) the error refers to, where there is one.
    pub fn line(&self) -> Option<usize> {
        match self {
            TirError::Syntax { line, .. }
            | TirError::DuplicateKey { line, .. }
            | TirError::DuplicateSection { line, .. }
            | TirError::NotNumeric { line, .. } => Some(*line),
            TirError::InvalidValue { line, .. } => *line,
            TirError::Io { .. } | TirError::MissingKey { .. } => None,
        }
    }
}

/// A value on the right of `KEY = value`.
#[derive(Debug, Clone, PartialEq)]
pub enum TirValue {
    /// A number.
    Number(f64),
    /// A quoted string, without the quotes.
    Text(String),
}

/// One `KEY = value` line.
#[derive(Debug, Clone, PartialEq)]
pub struct TirEntry {
    /// The value.
    pub value: TirValue,
    /// 1-based line number in the file.
    pub line: usize,
}

/// One `[SECTION]` with its entries and its optional table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TirSection {
    /// 1-based line number of the header.
    pub line: usize,
    /// Entries by upper-case key.
    pub entries: BTreeMap<String, TirEntry>,
    /// Column names from a `{...}` table header, if the section has one.
    pub table_columns: Option<Vec<String>>,
    /// Table rows with their line numbers.
    pub table_rows: Vec<(usize, Vec<f64>)>,
}

/// A whole `.tir` file as a generic map: every section, every key.
#[derive(Debug, Clone, PartialEq)]
pub struct TirDocument {
    /// File name used in error messages.
    pub file: String,
    /// Sections by upper-case name.
    pub sections: BTreeMap<String, TirSection>,
}

impl TirDocument {
    /// Parses the text of a `.tir` file; `file` names it in error messages.
    pub fn parse(text: &str, file: &str) -> Result<Self, TirError> {
        parse_document(text, file)
    }

    /// Looks up an entry (section and key case-insensitive).
    pub fn get(&self, section: &str, key: &str) -> Option<&TirEntry> {
        self.sections
            .get(&section.to_ascii_uppercase())
            .and_then(|s| s.entries.get(&key.to_ascii_uppercase()))
    }
}

fn syntax(file: &str, line: usize, message: impl Into<String>) -> TirError {
    TirError::Syntax {
        file: file.to_string(),
        line,
        message: message.into(),
    }
}

/// Removes a trailing `$`/`!` comment outside quotes; errors on an open quote.
fn strip_comment<'a>(raw: &'a str, file: &str, line: usize) -> Result<&'a str, TirError> {
    let mut in_quote = false;
    for (i, ch) in raw.char_indices() {
        match ch {
            '\'' => in_quote = !in_quote,
            '$' | '!' if !in_quote => return Ok(&raw[..i]),
            _ => {}
        }
    }
    if in_quote {
        return Err(syntax(
            file,
            line,
            "unterminated quoted string: add the closing `'`",
        ));
    }
    Ok(raw)
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    match chars.next() {
        Some(c) if c.is_ascii_alphabetic() || c == '_' => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Parses a number as written in `.tir` files; `None` if it is not one.
///
/// Accepts what `f64::from_str` accepts for finite decimal numbers, plus the
/// Fortran exponent letter `D`/`d`. Rejects `inf`, `nan` and overflow.
pub fn parse_tir_number(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty()
        || !s.bytes().any(|b| b.is_ascii_digit())
        || !s.bytes().all(|b| {
            b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E' | b'd' | b'D')
        })
    {
        return None;
    }
    let normalized: String = s
        .chars()
        .map(|c| if c == 'd' || c == 'D' { 'e' } else { c })
        .collect();
    let v: f64 = normalized.parse().ok()?;
    v.is_finite().then_some(v)
}

fn parse_document(text: &str, file: &str) -> Result<TirDocument, TirError> {
    let mut p = DocParser {
        file,
        sections: BTreeMap::new(),
        current: None,
    };
    for (idx, raw_line) in text.lines().enumerate() {
        let line = idx + 1;
        let raw_line = if idx == 0 {
            raw_line.trim_start_matches('\u{feff}')
        } else {
            raw_line
        };
        let trimmed = raw_line.trim();
        if trimmed.is_empty() || trimmed.starts_with('$') || trimmed.starts_with('!') {
            continue;
        }
        let content = strip_comment(trimmed, file, line)?.trim();
        if content.is_empty() {
            continue;
        }
        if let Some(rest) = content.strip_prefix('[') {
            p.section_header(content, rest, line)?;
            continue;
        }
        if let Some(rest) = content.strip_prefix('{') {
            p.table_header(content, rest, line)?;
            continue;
        }
        if let Some(eq) = content.find('=') {
            p.key_value(content, eq, line)?;
            continue;
        }
        if p.table_row(content, line)? {
            continue;
        }
        return Err(syntax(
            file,
            line,
            format!(
                "unknown syntax `{content}`: expected `[SECTION]`, `KEY = value`, a table row after `{{...}}`, or a `$`/`!` comment"
            ),
        ));
    }
    Ok(TirDocument {
        file: file.to_string(),
        sections: p.sections,
    })
}

/// State of [`parse_document`]: the sections read so far and the open one.
struct DocParser<'a> {
    /// File name used in error messages.
    file: &'a str,
    /// Sections by upper-case name.
    sections: BTreeMap<String, TirSection>,
    /// Upper-case name of the section the following lines belong to.
    current: Option<String>,
}

impl DocParser<'_> {
    /// Opens the section of a `[NAME]` line (`rest`: the text after `[`).
    fn section_header(&mut self, content: &str, rest: &str, line: usize) -> Result<(), TirError> {
        let file = self.file;
        let Some(name) = rest.strip_suffix(']') else {
            return Err(syntax(
                file,
                line,
                format!("malformed section header `{content}`: expected `[NAME]`"),
            ));
        };
        let name = name.trim();
        if !is_identifier(name) {
            return Err(syntax(
                file,
                line,
                format!("malformed section name `{name}`: use letters, digits and `_` only"),
            ));
        }
        let upper = name.to_ascii_uppercase();
        if let Some(prev) = self.sections.get(&upper) {
            return Err(TirError::DuplicateSection {
                file: file.to_string(),
                line,
                section: upper,
                first_line: prev.line,
            });
        }
        self.sections.insert(
            upper.clone(),
            TirSection {
                line,
                ..TirSection::default()
            },
        );
        self.current = Some(upper);
        Ok(())
    }

    /// Reads a `{col col ...}` table header (`rest`: the text after `{`).
    fn table_header(&mut self, content: &str, rest: &str, line: usize) -> Result<(), TirError> {
        let file = self.file;
        let Some(inner) = rest.strip_suffix('}') else {
            return Err(syntax(
                file,
                line,
                format!("malformed table header `{content}`: expected `{{col col ...}}`"),
            ));
        };
        let Some(sec_name) = self.current.as_ref() else {
            return Err(syntax(
                file,
                line,
                "table header outside any section: put a `[SECTION]` line above it",
            ));
        };
        let sec = self
            .sections
            .get_mut(sec_name)
            .expect("current section exists");
        if sec.table_columns.is_some() {
            return Err(syntax(
                file,
                line,
                format!("second table header in section [{sec_name}]"),
            ));
        }
        sec.table_columns = Some(inner.split_whitespace().map(str::to_string).collect());
        Ok(())
    }

    /// Reads a `KEY = value` line (`eq`: the byte index of the `=`).
    fn key_value(&mut self, content: &str, eq: usize, line: usize) -> Result<(), TirError> {
        let file = self.file;
        let key = content[..eq].trim();
        let value = content[eq + 1..].trim();
        if !is_identifier(key) {
            return Err(syntax(
                file,
                line,
                format!("malformed key `{key}`: use letters, digits and `_` only"),
            ));
        }
        let key = key.to_ascii_uppercase();
        let Some(sec_name) = self.current.as_ref() else {
            return Err(syntax(
                file,
                line,
                format!("key {key} outside any section: put a `[SECTION]` line above it"),
            ));
        };
        if value.is_empty() {
            return Err(syntax(file, line, format!("key {key} has no value")));
        }
        let parsed = if let Some(q) = value.strip_prefix('\'') {
            match q.strip_suffix('\'') {
                Some(inner) if !inner.contains('\'') => TirValue::Text(inner.to_string()),
                _ => {
                    return Err(syntax(
                        file,
                        line,
                        format!("malformed quoted string for {key}: `{value}`"),
                    ));
                }
            }
        } else if let Some(v) = parse_tir_number(value) {
            TirValue::Number(v)
        } else {
            return Err(TirError::NotNumeric {
                file: file.to_string(),
                line,
                section: sec_name.clone(),
                key,
                found: format!("{value} (strings must be quoted: '...')"),
            });
        };
        let sec = self
            .sections
            .get_mut(sec_name)
            .expect("current section exists");
        if let Some(prev) = sec.entries.get(&key) {
            return Err(TirError::DuplicateKey {
                file: file.to_string(),
                line,
                section: sec_name.clone(),
                key,
                first_line: prev.line,
            });
        }
        sec.entries.insert(
            key,
            TirEntry {
                value: parsed,
                line,
            },
        );
        Ok(())
    }

    /// Reads a table row if the open section has a table header; `false`: not a row.
    fn table_row(&mut self, content: &str, line: usize) -> Result<bool, TirError> {
        let Some(sec_name) = self.current.as_ref() else {
            return Ok(false);
        };
        let sec = self
            .sections
            .get_mut(sec_name)
            .expect("current section exists");
        if sec.table_columns.is_none() {
            return Ok(false);
        }
        let mut row = Vec::new();
        for tok in content.split_whitespace() {
            match parse_tir_number(tok) {
                Some(v) => row.push(v),
                None => {
                    return Err(syntax(
                        self.file,
                        line,
                        format!("table row in [{sec_name}] has a non-numeric entry `{tok}`"),
                    ));
                }
            }
        }
        sec.table_rows.push((line, row));
        Ok(true)
    }
}

// ---------------------------------------------------------------------------
// Typed view
// ---------------------------------------------------------------------------

/// `[MODEL]` entries used here (all optional).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TirModel {
    /// `FITTYP`: Magic Formula version code (6 = MF 5.2, 61 = MF 6.1, 62 = MF 6.2).
    pub fittyp: Option<u32>,
    /// `LONGVL`: reference (measurement) speed V0, m/s.
    pub longvl: Option<f64>,
    /// `VXLOW`: low-speed threshold, m/s.
    pub vxlow: Option<f64>,
    /// `TYRESIDE`: side the tyre was measured on (`'LEFT'`, `'RIGHT'`, ...).
    pub tyreside: Option<String>,
}

/// `[DIMENSION]` entries.
#[derive(Debug, Clone, PartialEq)]
pub struct TirDimension {
    /// `UNLOADED_RADIUS` R0, m (required).
    pub unloaded_radius: f64,
    /// `WIDTH`: nominal section width, m.
    pub width: Option<f64>,
    /// `ASPECT_RATIO`: nominal aspect ratio, – (e.g. 0.6).
    pub aspect_ratio: Option<f64>,
    /// `RIM_RADIUS`: nominal rim radius, m.
    pub rim_radius: Option<f64>,
}

/// `[VERTICAL]` entries.
#[derive(Debug, Clone, PartialEq)]
pub struct TirVertical {
    /// `FNOMIN` F_z0: nominal (rated) wheel load, N (required).
    pub fnomin: f64,
    /// `VERTICAL_STIFFNESS`, N/m.
    pub vertical_stiffness: Option<f64>,
    /// `VERTICAL_DAMPING`, N·s/m.
    pub vertical_damping: Option<f64>,
}

/// `[LONGITUDINAL_COEFFICIENTS]` of pure longitudinal slip (dimensionless).
#[allow(missing_docs)]
#[derive(Debug, Clone, PartialEq)]
pub struct LongitudinalCoefficients {
    pub pcx1: f64,
    pub pdx1: f64,
    pub pdx2: f64,
    /// Camber dependence of μ_x; read and written but unused (γ = 0).
    pub pdx3: f64,
    pub pex1: f64,
    pub pex2: f64,
    pub pex3: f64,
    pub pex4: f64,
    pub pkx1: f64,
    pub pkx2: f64,
    pub pkx3: f64,
    pub phx1: f64,
    pub phx2: f64,
    pub pvx1: f64,
    pub pvx2: f64,
}

/// `[SCALING_COEFFICIENTS]` used by the longitudinal laws (absent → 1).
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingCoefficients {
    /// `LFZO` λ_Fz0: nominal load.
    pub lfzo: f64,
    /// `LCX` λ_Cx: shape factor.
    pub lcx: f64,
    /// `LMUX` λ_μx: peak friction.
    pub lmux: f64,
    /// `LEX` λ_Ex: curvature.
    pub lex: f64,
    /// `LKX` λ_Kxκ: slip stiffness.
    pub lkx: f64,
    /// `LHX` λ_Hx: horizontal shift.
    pub lhx: f64,
    /// `LVX` λ_Vx: vertical shift.
    pub lvx: f64,
    /// `LSGKP` λ_σκ: longitudinal relaxation length.
    pub lsgkp: f64,
}

impl Default for ScalingCoefficients {
    fn default() -> Self {
        Self {
            lfzo: 1.0,
            lcx: 1.0,
            lmux: 1.0,
            lex: 1.0,
            lkx: 1.0,
            lhx: 1.0,
            lvx: 1.0,
            lsgkp: 1.0,
        }
    }
}

/// Longitudinal relaxation-length data found in the file.
#[derive(Debug, Clone, PartialEq)]
pub enum TirRelaxation {
    /// MF-Tyre 5.2 coefficients from `[LONGITUDINAL_COEFFICIENTS]`
    /// (`PTX1`: σ_κ0/F_z at FNOMIN in units of R0/FNOMIN, `PTX2`: load
    /// variation, `PTX3`: exponent of the load variation).
    Ptx { ptx1: f64, ptx2: f64, ptx3: f64 },
    /// MF 6.1 `[STRUCTURAL]` carcass data: `LONGITUDINAL_STIFFNESS` C_x0 in
    /// N/m, `PCFX1`/`PCFX2` its linear/quadratic load dependence.
    Carcass {
        longitudinal_stiffness: f64,
        pcfx1: f64,
        pcfx2: f64,
    },
}

/// Typed view of a `.tir` file: what the longitudinal tyre laws use.
#[derive(Debug, Clone, PartialEq)]
pub struct Tir {
    /// File name (for messages).
    pub file: String,
    /// `[MODEL]`.
    pub model: TirModel,
    /// `[DIMENSION]`.
    pub dimension: TirDimension,
    /// `[VERTICAL]`.
    pub vertical: TirVertical,
    /// `[LONGITUDINAL_COEFFICIENTS]`.
    pub longitudinal: LongitudinalCoefficients,
    /// `[SCALING_COEFFICIENTS]`.
    pub scaling: ScalingCoefficients,
    /// Relaxation-length data, if the file has any (see module doc).
    pub relaxation: Option<TirRelaxation>,
    /// `SECTION/KEY` of every optional coefficient or scaling factor that was
    /// absent and set to its default (0 or 1).
    pub defaulted: Vec<String>,
    /// Line numbers of the keys read, as `SECTION/KEY` → line.
    pub key_lines: BTreeMap<String, usize>,
}

struct Reader<'a> {
    doc: &'a TirDocument,
    defaulted: Vec<String>,
    key_lines: BTreeMap<String, usize>,
}

impl<'a> Reader<'a> {
    fn entry(&mut self, section: &str, key: &str) -> Option<&'a TirEntry> {
        let e = self.doc.sections.get(section)?.entries.get(key)?;
        self.key_lines.insert(format!("{section}/{key}"), e.line);
        Some(e)
    }

    fn opt_num(&mut self, section: &str, key: &str) -> Result<Option<f64>, TirError> {
        match self.entry(section, key) {
            None => Ok(None),
            Some(TirEntry {
                value: TirValue::Number(v),
                ..
            }) => Ok(Some(*v)),
            Some(TirEntry {
                value: TirValue::Text(t),
                line,
            }) => Err(TirError::NotNumeric {
                file: self.doc.file.clone(),
                line: *line,
                section: section.to_string(),
                key: key.to_string(),
                found: format!("'{t}'"),
            }),
        }
    }

    fn req_num(&mut self, section: &str, key: &str) -> Result<f64, TirError> {
        match self.opt_num(section, key)? {
            Some(v) => Ok(v),
            None => Err(TirError::MissingKey {
                file: self.doc.file.clone(),
                section: section.to_string(),
                key: key.to_string(),
                note: if self.doc.sections.contains_key(section) {
                    String::new()
                } else {
                    format!(" (the file has no [{section}] section)")
                },
            }),
        }
    }

    fn num_or(&mut self, section: &str, key: &str, default: f64) -> Result<f64, TirError> {
        match self.opt_num(section, key)? {
            Some(v) => Ok(v),
            None => {
                self.defaulted.push(format!("{section}/{key}"));
                Ok(default)
            }
        }
    }

    fn opt_text(&mut self, section: &str, key: &str) -> Result<Option<String>, TirError> {
        match self.entry(section, key) {
            None => Ok(None),
            Some(TirEntry {
                value: TirValue::Text(t),
                ..
            }) => Ok(Some(t.clone())),
            Some(TirEntry {
                value: TirValue::Number(v),
                line,
            }) => Err(TirError::InvalidValue {
                file: self.doc.file.clone(),
                line: Some(*line),
                section: section.to_string(),
                key: key.to_string(),
                message: format!("expected a quoted string, found the number {v}"),
            }),
        }
    }

    fn invalid(&self, section: &str, key: &str, message: String) -> TirError {
        invalid_value(&self.doc.file, &self.key_lines, section, key, message)
    }
}

/// Invalid-value error for `section/key` of `file`, with its line from `key_lines` if known.
fn invalid_value(
    file: &str,
    key_lines: &BTreeMap<String, usize>,
    section: &str,
    key: &str,
    message: String,
) -> TirError {
    TirError::InvalidValue {
        file: file.to_string(),
        line: key_lines.get(&format!("{section}/{key}")).copied(),
        section: section.to_string(),
        key: key.to_string(),
        message,
    }
}

const UNITS_SI: [(&str, &[&str]); 5] = [
    ("LENGTH", &["METER", "METERS", "METRE", "M"]),
    ("FORCE", &["NEWTON", "NEWTONS", "N"]),
    ("ANGLE", &["RADIAN", "RADIANS", "RAD"]),
    ("MASS", &["KG", "KILOGRAM"]),
    ("TIME", &["SECOND", "SECONDS", "SEC", "S"]),
];

impl Tir {
    /// Parses `.tir` text and builds the typed view; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, TirError> {
        Self::from_document(&TirDocument::parse(text, file)?)
    }

    /// Reads and parses a `.tir` file.
    pub fn read(path: &Path) -> Result<Self, TirError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| TirError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::parse(&text, &file)
    }

    /// Builds the typed view from a parsed document.
    pub fn from_document(doc: &TirDocument) -> Result<Self, TirError> {
        let mut r = Reader {
            doc,
            defaulted: Vec::new(),
            key_lines: BTreeMap::new(),
        };

        // [UNITS]: SI only.
        for (key, accepted) in UNITS_SI {
            if let Some(unit) = r.opt_text("UNITS", key)? {
                let u = unit.trim().to_ascii_uppercase();
                if !accepted.contains(&u.as_str()) {
                    return Err(r.invalid(
                        "UNITS",
                        key,
                        format!(
                            "unit '{unit}' is not supported; only SI property files are read (use '{}')",
                            accepted[0].to_ascii_lowercase()
                        ),
                    ));
                }
            }
        }

        // [MODEL]
        let fittyp = match r.opt_num("MODEL", "FITTYP")? {
            None => None,
            Some(v) if v >= 0.0 && v.fract() == 0.0 && v <= f64::from(u32::MAX) => Some(v as u32),
            Some(v) => {
                return Err(r.invalid(
                    "MODEL",
                    "FITTYP",
                    format!("must be a non-negative integer, found {v}"),
                ));
            }
        };
        let model = TirModel {
            fittyp,
            longvl: r.opt_num("MODEL", "LONGVL")?,
            vxlow: r.opt_num("MODEL", "VXLOW")?,
            tyreside: r.opt_text("MODEL", "TYRESIDE")?,
        };

        let dimension = TirDimension {
            unloaded_radius: r.req_num("DIMENSION", "UNLOADED_RADIUS")?,
            width: r.opt_num("DIMENSION", "WIDTH")?,
            aspect_ratio: r.opt_num("DIMENSION", "ASPECT_RATIO")?,
            rim_radius: r.opt_num("DIMENSION", "RIM_RADIUS")?,
        };
        let vertical = TirVertical {
            fnomin: r.req_num("VERTICAL", "FNOMIN")?,
            vertical_stiffness: r.opt_num("VERTICAL", "VERTICAL_STIFFNESS")?,
            vertical_damping: r.opt_num("VERTICAL", "VERTICAL_DAMPING")?,
        };

        const L: &str = "LONGITUDINAL_COEFFICIENTS";
        let longitudinal = LongitudinalCoefficients {
            pcx1: r.req_num(L, "PCX1")?,
            pdx1: r.req_num(L, "PDX1")?,
            pdx2: r.num_or(L, "PDX2", 0.0)?,
            pdx3: r.num_or(L, "PDX3", 0.0)?,
            pex1: r.num_or(L, "PEX1", 0.0)?,
            pex2: r.num_or(L, "PEX2", 0.0)?,
            pex3: r.num_or(L, "PEX3", 0.0)?,
            pex4: r.num_or(L, "PEX4", 0.0)?,
            pkx1: r.req_num(L, "PKX1")?,
            pkx2: r.num_or(L, "PKX2", 0.0)?,
            pkx3: r.num_or(L, "PKX3", 0.0)?,
            phx1: r.num_or(L, "PHX1", 0.0)?,
            phx2: r.num_or(L, "PHX2", 0.0)?,
            pvx1: r.num_or(L, "PVX1", 0.0)?,
            pvx2: r.num_or(L, "PVX2", 0.0)?,
        };

        const S: &str = "SCALING_COEFFICIENTS";
        let scaling = ScalingCoefficients {
            lfzo: r.num_or(S, "LFZO", 1.0)?,
            lcx: r.num_or(S, "LCX", 1.0)?,
            lmux: r.num_or(S, "LMUX", 1.0)?,
            lex: r.num_or(S, "LEX", 1.0)?,
            lkx: r.num_or(S, "LKX", 1.0)?,
            lhx: r.num_or(S, "LHX", 1.0)?,
            lvx: r.num_or(S, "LVX", 1.0)?,
            lsgkp: r.num_or(S, "LSGKP", 1.0)?,
        };

        let relaxation = if let Some(ptx1) = r.opt_num(L, "PTX1")? {
            Some(TirRelaxation::Ptx {
                ptx1,
                ptx2: r.num_or(L, "PTX2", 0.0)?,
                ptx3: r.num_or(L, "PTX3", 0.0)?,
            })
        } else if let Some(cx) = r.opt_num("STRUCTURAL", "LONGITUDINAL_STIFFNESS")? {
            Some(TirRelaxation::Carcass {
                longitudinal_stiffness: cx,
                pcfx1: r.num_or("STRUCTURAL", "PCFX1", 0.0)?,
                pcfx2: r.num_or("STRUCTURAL", "PCFX2", 0.0)?,
            })
        } else {
            None
        };

        let tir = Tir {
            file: doc.file.clone(),
            model,
            dimension,
            vertical,
            longitudinal,
            scaling,
            relaxation,
            defaulted: r.defaulted,
            key_lines: r.key_lines,
        };
        tir.validate()?;
        Ok(tir)
    }

    /// Error for `section/key` with its line number if known.
    pub fn invalid(&self, section: &str, key: &str, message: impl Into<String>) -> TirError {
        invalid_value(&self.file, &self.key_lines, section, key, message.into())
    }

    /// Checks values that no tyre law can use (sign and range checks).
    pub fn validate(&self) -> Result<(), TirError> {
        let positive = |v: f64, section: &str, key: &str, what: &str| {
            if v > 0.0 {
                Ok(())
            } else {
                Err(self.invalid(section, key, format!("must be > 0 ({what}), found {v}")))
            }
        };
        positive(
            self.vertical.fnomin,
            "VERTICAL",
            "FNOMIN",
            "nominal wheel load in N",
        )?;
        positive(
            self.dimension.unloaded_radius,
            "DIMENSION",
            "UNLOADED_RADIUS",
            "free tyre radius in m",
        )?;
        let optional_nonneg = [
            (self.dimension.width, "DIMENSION", "WIDTH"),
            (self.dimension.aspect_ratio, "DIMENSION", "ASPECT_RATIO"),
            (self.dimension.rim_radius, "DIMENSION", "RIM_RADIUS"),
            (
                self.vertical.vertical_stiffness,
                "VERTICAL",
                "VERTICAL_STIFFNESS",
            ),
            (
                self.vertical.vertical_damping,
                "VERTICAL",
                "VERTICAL_DAMPING",
            ),
            (self.model.longvl, "MODEL", "LONGVL"),
        ];
        for (v, s, k) in optional_nonneg {
            if let Some(v) = v {
                if v < 0.0 {
                    return Err(self.invalid(s, k, format!("must be >= 0, found {v}")));
                }
            }
        }
        if let Some(v) = self.model.vxlow {
            positive(v, "MODEL", "VXLOW", "low-speed threshold in m/s")?;
        }
        positive(
            self.scaling.lfzo,
            "SCALING_COEFFICIENTS",
            "LFZO",
            "scale factor of the nominal load",
        )?;
        if let Some(rel) = &self.relaxation {
            match rel {
                TirRelaxation::Ptx { ptx1, .. } => positive(
                    *ptx1,
                    "LONGITUDINAL_COEFFICIENTS",
                    "PTX1",
                    "relaxation length at FNOMIN in units of R0",
                )?,
                TirRelaxation::Carcass {
                    longitudinal_stiffness,
                    ..
                } => positive(
                    *longitudinal_stiffness,
                    "STRUCTURAL",
                    "LONGITUDINAL_STIFFNESS",
                    "carcass stiffness in N/m",
                )?,
            }
            positive(
                self.scaling.lsgkp,
                "SCALING_COEFFICIENTS",
                "LSGKP",
                "scale factor of the relaxation length",
            )?;
        }
        Ok(())
    }

    /// Same parameter set, ignoring file name, line numbers and the list of
    /// defaulted keys.
    pub fn same_parameters(&self, other: &Tir) -> bool {
        self.model == other.model
            && self.dimension == other.dimension
            && self.vertical == other.vertical
            && self.longitudinal == other.longitudinal
            && self.scaling == other.scaling
            && self.relaxation == other.relaxation
    }
}

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

/// Formats a number so that parsing it back gives the same `f64`.
pub fn format_tir_number(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn kv(out: &mut String, key: &str, value: &str, comment: &str) {
    let _ = writeln!(out, "{key:<25}= {value:<24} $ {comment}");
}

fn kn(out: &mut String, key: &str, value: f64, comment: &str) {
    kv(out, key, &format_tir_number(value), comment);
}

fn header(out: &mut String, section: &str) {
    let dashes = "-".repeat(60usize.saturating_sub(section.len()));
    let _ = writeln!(out, "${dashes}{}", section.to_ascii_lowercase());
    let _ = writeln!(out, "[{section}]");
}

/// `key = value` for a present optional number; nothing when absent.
fn kn_opt(out: &mut String, key: &str, value: Option<f64>, comment: &str) {
    if let Some(v) = value {
        kn(out, key, v, comment);
    }
}

/// Writes a typed parameter set as `.tir` text (SI units).
///
/// Fails only if `TYRESIDE` contains a character that cannot be written inside
/// a quoted `.tir` string (`'` or a line break).
pub fn write_tir(tir: &Tir) -> Result<String, TirError> {
    let mut out = String::new();
    write_file_header(&mut out);
    write_model(&mut out, tir)?;
    write_dimension(&mut out, &tir.dimension);
    write_vertical(&mut out, &tir.vertical);
    write_scaling(&mut out, &tir.scaling);
    write_longitudinal(&mut out, &tir.longitudinal, tir.relaxation.as_ref());
    Ok(out)
}

/// `[MDI_HEADER]` and the SI `[UNITS]`.
fn write_file_header(out: &mut String) {
    out.push_str("[MDI_HEADER]\n");
    kv(out, "FILE_TYPE", "'tir'", "tyre property file");
    kv(out, "FILE_VERSION", "3.0", "file format version");
    kv(out, "FILE_FORMAT", "'ASCII'", "text file");
    header(out, "UNITS");
    kv(out, "LENGTH", "'meter'", "");
    kv(out, "FORCE", "'newton'", "");
    kv(out, "ANGLE", "'radian'", "");
    kv(out, "MASS", "'kg'", "");
    kv(out, "TIME", "'second'", "");
}

/// `[MODEL]`; fails if `TYRESIDE` cannot be written as a quoted string.
fn write_model(out: &mut String, tir: &Tir) -> Result<(), TirError> {
    header(out, "MODEL");
    if let Some(f) = tir.model.fittyp {
        kv(out, "FITTYP", &f.to_string(), "Magic Formula version code");
    }
    kn_opt(out, "LONGVL", tir.model.longvl, "reference speed V0, m/s");
    kn_opt(out, "VXLOW", tir.model.vxlow, "low-speed threshold, m/s");
    if let Some(side) = &tir.model.tyreside {
        if side.contains('\'') || side.contains('\n') || side.contains('\r') {
            return Err(tir.invalid(
                "MODEL",
                "TYRESIDE",
                "contains a quote or line break and cannot be written",
            ));
        }
        kv(out, "TYRESIDE", &format!("'{side}'"), "measured side");
    }
    Ok(())
}

/// `[DIMENSION]`.
fn write_dimension(out: &mut String, d: &TirDimension) {
    header(out, "DIMENSION");
    kn(
        out,
        "UNLOADED_RADIUS",
        d.unloaded_radius,
        "free tyre radius R0, m",
    );
    kn_opt(out, "WIDTH", d.width, "nominal section width, m");
    kn_opt(out, "ASPECT_RATIO", d.aspect_ratio, "nominal aspect ratio");
    kn_opt(out, "RIM_RADIUS", d.rim_radius, "nominal rim radius, m");
}

/// `[VERTICAL]`.
fn write_vertical(out: &mut String, v: &TirVertical) {
    header(out, "VERTICAL");
    kn(out, "FNOMIN", v.fnomin, "nominal wheel load, N");
    kn_opt(
        out,
        "VERTICAL_STIFFNESS",
        v.vertical_stiffness,
        "vertical stiffness, N/m",
    );
    kn_opt(
        out,
        "VERTICAL_DAMPING",
        v.vertical_damping,
        "vertical damping, N s/m",
    );
}

/// `[SCALING_COEFFICIENTS]`.
fn write_scaling(out: &mut String, s: &ScalingCoefficients) {
    header(out, "SCALING_COEFFICIENTS");
    kn(out, "LFZO", s.lfzo, "scale factor of nominal load");
    kn(out, "LCX", s.lcx, "scale factor of Fx shape factor");
    kn(out, "LMUX", s.lmux, "scale factor of Fx peak friction");
    kn(out, "LEX", s.lex, "scale factor of Fx curvature");
    kn(out, "LKX", s.lkx, "scale factor of Fx slip stiffness");
    kn(out, "LHX", s.lhx, "scale factor of Fx horizontal shift");
    kn(out, "LVX", s.lvx, "scale factor of Fx vertical shift");
    kn(
        out,
        "LSGKP",
        s.lsgkp,
        "scale factor of Fx relaxation length",
    );
}

/// `[LONGITUDINAL_COEFFICIENTS]` with the relaxation data (PTX or a `[STRUCTURAL]` section).
fn write_longitudinal(
    out: &mut String,
    c: &LongitudinalCoefficients,
    relaxation: Option<&TirRelaxation>,
) {
    header(out, "LONGITUDINAL_COEFFICIENTS");
    kn(out, "PCX1", c.pcx1, "shape factor Cfx");
    kn(out, "PDX1", c.pdx1, "friction mux at Fznom");
    kn(out, "PDX2", c.pdx2, "variation of mux with load");
    kn(out, "PDX3", c.pdx3, "variation of mux with camber squared");
    kn(out, "PEX1", c.pex1, "curvature Efx at Fznom");
    kn(out, "PEX2", c.pex2, "variation of Efx with load");
    kn(out, "PEX3", c.pex3, "variation of Efx with load squared");
    kn(out, "PEX4", c.pex4, "factor in Efx while driving");
    kn(out, "PKX1", c.pkx1, "slip stiffness Kfx/Fz at Fznom");
    kn(out, "PKX2", c.pkx2, "variation of Kfx/Fz with load");
    kn(out, "PKX3", c.pkx3, "exponent in Kfx/Fz with load");
    kn(out, "PHX1", c.phx1, "horizontal shift Shx at Fznom");
    kn(out, "PHX2", c.phx2, "variation of Shx with load");
    kn(out, "PVX1", c.pvx1, "vertical shift Svx/Fz at Fznom");
    kn(out, "PVX2", c.pvx2, "variation of Svx/Fz with load");
    match relaxation {
        Some(TirRelaxation::Ptx { ptx1, ptx2, ptx3 }) => {
            kn(out, "PTX1", *ptx1, "relaxation length SigKap0/Fz at Fznom");
            kn(out, "PTX2", *ptx2, "variation of SigKap0/Fz with load");
            kn(out, "PTX3", *ptx3, "exponent of SigKap0/Fz with load");
        }
        Some(TirRelaxation::Carcass {
            longitudinal_stiffness,
            pcfx1,
            pcfx2,
        }) => {
            header(out, "STRUCTURAL");
            kn(
                out,
                "LONGITUDINAL_STIFFNESS",
                *longitudinal_stiffness,
                "longitudinal carcass stiffness, N/m",
            );
            kn(out, "PCFX1", *pcfx1, "linear load dependence of stiffness");
            kn(
                out,
                "PCFX2",
                *pcfx2,
                "quadratic load dependence of stiffness",
            );
        }
        None => {}
    }
}

/// Writes a typed parameter set to a `.tir` file.
pub fn write_tir_file(tir: &Tir, path: &Path) -> Result<(), TirError> {
    let text = write_tir(tir)?;
    std::fs::write(path, text).map_err(|e| TirError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const MINIMAL: &str = "\
[MDI_HEADER]
FILE_TYPE = 'tir'
$---------------------------------------------------------------- units
[UNITS]
LENGTH = 'meter'
[MODEL]
FITTYP = 6   $ MF 5.2
tyreside = 'LEFT' ! trailing bang comment
[DIMENSION]
UNLOADED_RADIUS = 0.3135
[VERTICAL]
FNOMIN = 4.0e+003
[LONGITUDINAL_COEFFICIENTS]
PCX1 = 1.65
PDX1 = 1
PKX1 = 2.1D1
[SHAPE]
{radial width}
 1.0 0.0
 0.9 1.0
";

    #[test]
    fn parses_minimal_file_and_defaults() {
        let doc = TirDocument::parse(MINIMAL, "min.tir").unwrap();
        assert_eq!(
            doc.get("model", "TYRESIDE").unwrap().value,
            TirValue::Text("LEFT".into())
        );
        assert_eq!(doc.get("MODEL", "tyreside").unwrap().line, 8);
        let shape = &doc.sections["SHAPE"];
        assert_eq!(
            shape.table_columns.as_deref(),
            Some(&["radial".to_string(), "width".to_string()][..])
        );
        assert_eq!(
            shape.table_rows,
            vec![(19, vec![1.0, 0.0]), (20, vec![0.9, 1.0])]
        );

        let tir = Tir::from_document(&doc).unwrap();
        assert_eq!(tir.model.fittyp, Some(6));
        assert_eq!(tir.vertical.fnomin, 4000.0);
        assert_eq!(tir.longitudinal.pkx1, 21.0);
        assert_eq!(tir.longitudinal.pex4, 0.0);
        assert_eq!(tir.scaling.lmux, 1.0);
        assert!(tir.relaxation.is_none());
        assert!(
            tir.defaulted
                .contains(&"LONGITUDINAL_COEFFICIENTS/PEX4".to_string())
        );
        assert!(
            tir.defaulted
                .contains(&"SCALING_COEFFICIENTS/LFZO".to_string())
        );
        assert!(
            !tir.defaulted
                .contains(&"LONGITUDINAL_COEFFICIENTS/PCX1".to_string())
        );
        assert_eq!(tir.key_lines["VERTICAL/FNOMIN"], 12);
    }

    #[test]
    fn number_notations() {
        for (s, v) in [
            ("1", 1.0),
            ("-0.5", -0.5),
            (".5", 0.5),
            ("5.", 5.0),
            ("+3", 3.0),
            ("1.75e+005", 1.75e5),
            ("-3.7604e-005", -3.7604e-5),
            ("1.0D-3", 1.0e-3),
            ("2d2", 200.0),
            ("1E3", 1000.0),
        ] {
            assert_eq!(parse_tir_number(s), Some(v), "{s}");
        }
        for s in ["inf", "NaN", "1e999", "abc", "1.2.3", "", "-", "e5", "0x10"] {
            assert_eq!(parse_tir_number(s), None, "{s}");
        }
    }

    fn err_of(text: &str) -> TirError {
        Tir::parse(text, "bad.tir").unwrap_err()
    }

    #[test]
    fn malformed_files_report_line_numbers() {
        // Unknown syntax on line 3.
        let e = err_of("[MODEL]\nFITTYP = 6\nthis is not a key value line\n");
        assert!(matches!(e, TirError::Syntax { line: 3, .. }), "{e}");
        assert!(
            e.to_string().starts_with("bad.tir:3: unknown syntax"),
            "{e}"
        );

        // Duplicate key on line 4, first on line 2 (case-insensitive).
        let e = err_of("[VERTICAL]\nFNOMIN = 4000\n$ comment\nfnomin = 3000\n");
        assert_eq!(
            e,
            TirError::DuplicateKey {
                file: "bad.tir".into(),
                line: 4,
                section: "VERTICAL".into(),
                key: "FNOMIN".into(),
                first_line: 2
            }
        );

        // Non-numeric value on line 5.
        let e = err_of("[MDI_HEADER]\n\n[VERTICAL]\nFNOMIN = 4000\nVERTICAL_STIFFNESS = stiff\n");
        assert!(
            matches!(&e, TirError::NotNumeric { line: 5, key, section, .. } if key == "VERTICAL_STIFFNESS" && section == "VERTICAL"),
            "{e}"
        );

        // Quoted string where a number is required: line of the key.
        let text = MINIMAL.replace("PDX1 = 1", "PDX1 = 'one'");
        let e = err_of(&text);
        assert!(
            matches!(&e, TirError::NotNumeric { line: 15, key, .. } if key == "PDX1"),
            "{e}"
        );

        // Missing required key names key and section.
        let text = MINIMAL.replace("PKX1 = 2.1D1\n", "");
        let e = err_of(&text);
        assert_eq!(
            e,
            TirError::MissingKey {
                file: "bad.tir".into(),
                section: "LONGITUDINAL_COEFFICIENTS".into(),
                key: "PKX1".into(),
                note: String::new()
            }
        );
        assert!(
            e.to_string().contains("PKX1") && e.to_string().contains("[LONGITUDINAL_COEFFICIENTS]")
        );

        // Missing section.
        let text = MINIMAL.replace("[VERTICAL]\nFNOMIN = 4.0e+003\n", "");
        let e = err_of(&text);
        assert!(
            matches!(&e, TirError::MissingKey { key, note, .. } if key == "FNOMIN" && note.contains("no [VERTICAL]")),
            "{e}"
        );

        // Unterminated quote on line 2.
        let e = err_of("[MODEL]\nTYRESIDE = 'LEFT\n");
        assert!(matches!(e, TirError::Syntax { line: 2, .. }), "{e}");

        // Key before any section on line 2.
        let e = err_of("$ header\nFNOMIN = 4000\n");
        assert!(matches!(e, TirError::Syntax { line: 2, .. }), "{e}");

        // Duplicate section.
        let e = err_of("[MODEL]\n[VERTICAL]\n[model]\n");
        assert!(
            matches!(
                e,
                TirError::DuplicateSection {
                    line: 3,
                    first_line: 1,
                    ..
                }
            ),
            "{e}"
        );

        // Malformed header.
        let e = err_of("[MODEL\n");
        assert!(matches!(e, TirError::Syntax { line: 1, .. }), "{e}");

        // Non-numeric table entry on line 4.
        let e = err_of("[SHAPE]\n{radial width}\n1.0 0.0\n1.0 x\n");
        assert!(matches!(e, TirError::Syntax { line: 4, .. }), "{e}");

        // Invalid value: FNOMIN <= 0 reported at its line.
        let text = MINIMAL.replace("FNOMIN = 4.0e+003", "FNOMIN = -1");
        let e = err_of(&text);
        assert!(
            matches!(&e, TirError::InvalidValue { line: Some(12), key, .. } if key == "FNOMIN"),
            "{e}"
        );

        // Non-SI units rejected.
        let text = MINIMAL.replace("LENGTH = 'meter'", "LENGTH = 'mm'");
        let e = err_of(&text);
        assert!(
            matches!(&e, TirError::InvalidValue { line: Some(5), key, .. } if key == "LENGTH"),
            "{e}"
        );

        // FITTYP must be an integer.
        let text = MINIMAL.replace("FITTYP = 6", "FITTYP = 6.5");
        let e = err_of(&text);
        assert!(
            matches!(&e, TirError::InvalidValue { line: Some(7), key, .. } if key == "FITTYP"),
            "{e}"
        );
    }

    #[test]
    fn comment_characters_inside_quotes_are_kept() {
        let doc = TirDocument::parse("[X]\nA = 'cost $5 !'  $ real comment\n", "q.tir").unwrap();
        assert_eq!(
            doc.get("X", "A").unwrap().value,
            TirValue::Text("cost $5 !".into())
        );
    }

    fn random_tir(rng: &mut ChaCha8Rng, relaxation: Option<TirRelaxation>) -> Tir {
        // Values spread over many magnitudes, including awkward decimals.
        let mut r = || -> f64 {
            let m: f64 = rng.random_range(-1.0..1.0);
            let e: i32 = rng.random_range(-12..12);
            m * 10f64.powi(e)
        };
        Tir {
            file: "random".into(),
            model: TirModel {
                fittyp: Some(61),
                longvl: Some(16.7),
                vxlow: Some(1.0),
                tyreside: Some("RIGHT".into()),
            },
            dimension: TirDimension {
                unloaded_radius: 0.1 + 0.2,
                width: Some(0.205),
                aspect_ratio: None,
                rim_radius: Some(0.1905),
            },
            vertical: TirVertical {
                fnomin: 4000.0 / 3.0,
                vertical_stiffness: Some(2.1e5),
                vertical_damping: Some(0.0),
            },
            longitudinal: LongitudinalCoefficients {
                pcx1: r(),
                pdx1: r(),
                pdx2: r(),
                pdx3: r(),
                pex1: r(),
                pex2: r(),
                pex3: r(),
                pex4: r(),
                pkx1: r(),
                pkx2: r(),
                pkx3: r(),
                phx1: r(),
                phx2: 1e-300,
                pvx1: -0.0,
                pvx2: 1.7976931348623157e308,
            },
            scaling: ScalingCoefficients {
                lfzo: 0.81,
                lcx: r(),
                lmux: r(),
                lex: r(),
                lkx: r(),
                lhx: r(),
                lvx: r(),
                lsgkp: 1.0 / 7.0,
            },
            relaxation,
            defaulted: vec![],
            key_lines: BTreeMap::new(),
        }
    }

    fn bits(t: &Tir) -> Vec<u64> {
        let c = &t.longitudinal;
        let s = &t.scaling;
        let mut v = vec![
            c.pcx1,
            c.pdx1,
            c.pdx2,
            c.pdx3,
            c.pex1,
            c.pex2,
            c.pex3,
            c.pex4,
            c.pkx1,
            c.pkx2,
            c.pkx3,
            c.phx1,
            c.phx2,
            c.pvx1,
            c.pvx2,
            s.lfzo,
            s.lcx,
            s.lmux,
            s.lex,
            s.lkx,
            s.lhx,
            s.lvx,
            s.lsgkp,
            t.vertical.fnomin,
            t.dimension.unloaded_radius,
        ];
        match t.relaxation {
            Some(TirRelaxation::Ptx { ptx1, ptx2, ptx3 }) => v.extend([ptx1, ptx2, ptx3]),
            Some(TirRelaxation::Carcass {
                longitudinal_stiffness,
                pcfx1,
                pcfx2,
            }) => v.extend([longitudinal_stiffness, pcfx1, pcfx2]),
            None => {}
        }
        v.into_iter().map(f64::to_bits).collect()
    }

    #[test]
    fn round_trip_gives_identical_numbers() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..30 {
            let relax = match case % 3 {
                0 => None,
                1 => Some(TirRelaxation::Ptx {
                    ptx1: 2.3657,
                    ptx2: rng.random_range(-2.0..2.0),
                    ptx3: 0.1 + 0.2,
                }),
                _ => Some(TirRelaxation::Carcass {
                    longitudinal_stiffness: 358066.0,
                    pcfx1: rng.random_range(-1.0..1.0),
                    pcfx2: 1e-17,
                }),
            };
            let a = random_tir(&mut rng, relax);
            let text = write_tir(&a).unwrap();
            let b = Tir::parse(&text, "rt.tir").unwrap();
            assert!(a.same_parameters(&b), "case {case}\n{text}");
            assert_eq!(bits(&a), bits(&b), "case {case}");
            assert!(b.defaulted.is_empty(), "{:?}", b.defaulted);
            // Second trip is textually stable.
            assert_eq!(write_tir(&b).unwrap(), text);
        }
    }

    #[test]
    fn number_format_round_trips_bitwise() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..2000 {
            let v = f64::from_bits(rng.random::<u64>());
            if !v.is_finite() {
                continue;
            }
            let s = format_tir_number(v);
            assert_eq!(
                parse_tir_number(&s).map(f64::to_bits),
                Some(v.to_bits()),
                "{s}"
            );
        }
    }

    #[test]
    fn ptx_relaxation_is_read() {
        let text = MINIMAL.replace("PKX1 = 2.1D1\n", "PKX1 = 21\nPTX1 = 2.3657\nPTX3 = 0.5\n");
        let tir = Tir::parse(&text, "p.tir").unwrap();
        assert_eq!(
            tir.relaxation,
            Some(TirRelaxation::Ptx {
                ptx1: 2.3657,
                ptx2: 0.0,
                ptx3: 0.5
            })
        );
        assert!(
            tir.defaulted
                .contains(&"LONGITUDINAL_COEFFICIENTS/PTX2".to_string())
        );
    }
}
