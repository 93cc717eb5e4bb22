//! Measured road profile from CSV: columns `distance_m,left_m,right_m`
//! (header required, distances strictly increasing), linearly interpolated
//! in distance. Blank lines and lines starting with `#` are skipped.

use super::RoadError;

#[derive(Clone, Debug)]
pub(crate) struct CsvProfile {
    pub(crate) path: String,
    pub(crate) s: Vec<f64>,
    pub(crate) left: Vec<f64>,
    pub(crate) right: Vec<f64>,
}

impl CsvProfile {
    /// Parses the text of a profile file; `path` only names it in errors.
    pub(crate) fn parse(text: &str, path: &str) -> Result<Self, RoadError> {
        let err = |line: usize, reason: String| RoadError::CsvFormat {
            path: path.to_string(),
            line,
            reason,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hline, header) = lines.next().ok_or_else(|| {
            err(
                1,
                "empty file; expected header `distance_m,left_m,right_m`".into(),
            )
        })?;
        let cols: Vec<&str> = header.split(',').map(str::trim).collect();
        if cols != ["distance_m", "left_m", "right_m"] {
            return Err(err(
                hline,
                format!("header is `{header}`; expected exactly `distance_m,left_m,right_m`"),
            ));
        }
        let (mut s, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
        for (ln, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != 3 {
                return Err(err(
                    ln,
                    format!("expected 3 comma-separated values, found {}", fields.len()),
                ));
            }
            let mut v = [0.0; 3];
            for (k, f) in fields.iter().enumerate() {
                v[k] = f
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        err(
                            ln,
                            format!("column {} value `{f}` is not a finite number", cols[k]),
                        )
                    })?;
            }
            if let Some(&prev) = s.last() {
                if v[0] <= prev {
                    return Err(err(
                        ln,
                        format!(
                            "distance_m {} does not increase (previous row {prev})",
                            v[0]
                        ),
                    ));
                }
            }
            s.push(v[0]);
            left.push(v[1]);
            right.push(v[2]);
        }
        if s.len() < 2 {
            return Err(err(hline, "needs at least two data rows".into()));
        }
        Ok(Self {
            path: path.to_string(),
            s,
            left,
            right,
        })
    }

    pub(crate) fn first(&self) -> f64 {
        self.s[0]
    }

    pub(crate) fn last(&self) -> f64 {
        *self.s.last().expect("at least two rows")
    }

    /// Height and slope (dq/ds) on the given side at profile distance `p`,
    /// or `None` outside `[first, last]`. On a row, the slope is that of the
    /// segment ahead (the one behind at the last row).
    pub(crate) fn eval(&self, left_side: bool, p: f64) -> Option<(f64, f64)> {
        if !(p >= self.first() && p <= self.last()) {
            return None;
        }
        let v = if left_side { &self.left } else { &self.right };
        // Index of the segment [s[i], s[i+1]] containing p.
        let i = match self.s.partition_point(|&x| x <= p) {
            0 => 0,
            k => (k - 1).min(self.s.len() - 2),
        };
        let ds = self.s[i + 1] - self.s[i];
        let slope = (v[i + 1] - v[i]) / ds;
        Some((v[i] + slope * (p - self.s[i]), slope))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_interpolates() {
        let text = "# measured\ndistance_m, left_m, right_m\n0.0,0.0,0.0\n1.0,0.01,-0.02\n\n3.0,0.03,0.0\n";
        let p = CsvProfile::parse(text, "t.csv").unwrap();
        let (h, sl) = p.eval(true, 0.5).unwrap();
        assert!((h - 0.005).abs() < 1e-15 && (sl - 0.01).abs() < 1e-15);
        let (h, sl) = p.eval(false, 2.0).unwrap();
        assert!((h + 0.01).abs() < 1e-15 && (sl - 0.01).abs() < 1e-15);
        assert_eq!(p.eval(true, 3.0).unwrap().0, 0.03);
        assert!(p.eval(true, 3.0001).is_none());
        assert!(p.eval(true, -1e-9).is_none());
    }

    #[test]
    fn rejects_bad_files_with_line_numbers() {
        let cases = [
            ("0,0,0\n1,0,0\n", 1, "header"),
            ("distance_m,left_m\n0,0\n", 1, "header"),
            ("distance_m,left_m,right_m\n0,0,0\n1,0\n", 3, "3 comma"),
            ("distance_m,left_m,right_m\n0,0,0\n1,x,0\n", 3, "left_m"),
            (
                "distance_m,left_m,right_m\n0,0,0\n\n0,1,0\n",
                4,
                "does not increase",
            ),
            ("distance_m,left_m,right_m\n0,0,nan\n", 2, "finite"),
            ("distance_m,left_m,right_m\n0,0,0\n", 1, "two data rows"),
            ("", 1, "empty"),
        ];
        for (text, line, needle) in cases {
            match CsvProfile::parse(text, "bad.csv") {
                Err(RoadError::CsvFormat {
                    line: l, reason, ..
                }) => {
                    assert_eq!(l, line, "{text:?}: {reason}");
                    assert!(reason.contains(needle), "{text:?}: {reason}");
                }
                other => panic!("{text:?}: expected a format error, got {other:?}"),
            }
        }
    }
}
