//! Order lines f(t) = Σ cᵢ fᵢ(t) over frequency traces: the expansion of a
//! line family (`{ orders = { fs = 1, fc = [-3, 3] } }` is the two lines
//! fs − 3fc and fs + 3fc), their labels (`fs-3fc`, `6fc`, `2fs`, `2.25fc`,
//! the paper's way of writing them), and their points at a map's segment
//! times, broken where a stepwise trace steps or the line leaves the map.

use super::{LineDesc, Multiples};
use crate::signal::stft::{FrequencyTrace, order_line};

/// One order line: (trace index, multiple) terms and its label.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub label: String,
    pub terms: Vec<(usize, f64)>,
}

/// Expands the families of `descs` over the trace names `traces`; `what`
/// names the table in errors.
pub fn expand(descs: &[LineDesc], traces: &[&str], what: &str) -> Result<Vec<Line>, String> {
    let mut out = Vec::new();
    for (i, d) in descs.iter().enumerate() {
        let at = format!("{what}.lines[{i}]");
        if d.orders.is_empty() {
            return Err(format!(
                "{at}: orders is empty; give multiples of traces, e.g. orders = {{ fc = [2, 4] }}"
            ));
        }
        let mut lists = 0;
        let mut width = 1;
        let mut terms: Vec<(usize, &Multiples)> = Vec::new();
        for (name, m) in &d.orders {
            let k = traces.iter().position(|t| t == name).ok_or_else(|| {
                let names: Vec<String> = traces.iter().map(|s| s.to_string()).collect();
                format!(
                    "{at}: '{name}' is not in [analysis.traces]{}",
                    crate::model::overrides::suggest(name, &names, "")
                )
            })?;
            let vals: &[f64] = match m {
                Multiples::One(v) => std::slice::from_ref(v),
                Multiples::Many(v) => {
                    lists += 1;
                    width = v.len();
                    v
                }
            };
            if vals.is_empty() || vals.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "{at}: multiples of '{name}' must be finite and at least one (use 0 to leave a trace out)"
                ));
            }
            terms.push((k, m));
        }
        if lists > 1 {
            return Err(format!(
                "{at}: at most one trace may list several multiples (one line per entry)"
            ));
        }
        if d.label.is_some() && width > 1 {
            return Err(format!(
                "{at}: a label names a single line; drop it to label each line by its orders"
            ));
        }
        for j in 0..width {
            let terms: Vec<(usize, f64)> = terms
                .iter()
                .map(|(k, m)| {
                    let c = match m {
                        Multiples::One(v) => *v,
                        Multiples::Many(v) => v[j],
                    };
                    (*k, c)
                })
                .collect();
            let label = d.label.clone().unwrap_or_else(|| label(&terms, traces));
            out.push(Line { label, terms });
        }
    }
    Ok(out)
}

/// The label of Σ cᵢ fᵢ: `fs+3fc`, `-2fc`, `2fs`, `2.25fc`; `0` if every
/// multiple is 0.
pub fn label(terms: &[(usize, f64)], names: &[&str]) -> String {
    let num = |x: f64| {
        if x == x.round() {
            format!("{}", x as i64)
        } else {
            format!("{x}")
        }
    };
    let mut s = String::new();
    for &(k, c) in terms.iter().filter(|t| t.1 != 0.0) {
        if c < 0.0 {
            s.push('-');
        } else if !s.is_empty() {
            s.push('+');
        }
        if c.abs() != 1.0 {
            s.push_str(&num(c.abs()));
        }
        s.push_str(names[k]);
    }
    if s.is_empty() { "0".into() } else { s }
}

/// Points of `line` at `times`, broken (a NaN point) where a stepwise trace
/// with a nonzero multiple steps or the line leaves `[0, f_max]`.
pub fn points(
    times: &[f64],
    line: &Line,
    traces: &[FrequencyTrace],
    stepwise: &[bool],
    f_max: f64,
) -> Vec<(f64, f64)> {
    let terms: Vec<(f64, &FrequencyTrace)> =
        line.terms.iter().map(|&(k, c)| (c, &traces[k])).collect();
    let pts = order_line(times, &terms, 0.0);
    let steps: Vec<usize> = line
        .terms
        .iter()
        .filter(|&&(k, c)| c != 0.0 && stepwise[k])
        .map(|&(k, _)| k)
        .collect();
    let mut prev: Vec<Option<f64>> = vec![None; steps.len()];
    let mut out = Vec::with_capacity(pts.len());
    for (t, f) in pts {
        let mut jump = false;
        for (p, &k) in prev.iter_mut().zip(&steps) {
            let now = traces[k].at(t);
            jump |= p.is_some_and(|p| (p - now).abs() > 1e-6 * p.abs().max(1.0));
            *p = Some(now);
        }
        if jump {
            out.push((f64::NAN, f64::NAN));
        }
        if (0.0..=f_max).contains(&f) {
            out.push((t, f));
        } else if out.last().is_some_and(|p: &(f64, f64)| p.0.is_finite()) {
            out.push((f64::NAN, f64::NAN));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(text: &str) -> Result<Vec<Line>, String> {
        #[derive(serde::Deserialize)]
        struct L {
            lines: Vec<LineDesc>,
        }
        let l: L = toml::from_str(text).unwrap();
        expand(&l.lines, &["fs", "fc", "rotor"], "analysis.spectrograms.m")
    }

    #[test]
    fn labels_read_like_the_paper() {
        let n = ["fs", "fc"];
        assert_eq!(label(&[(1, 6.0)], &n), "6fc");
        assert_eq!(label(&[(1, 1.0)], &n), "fc");
        assert_eq!(label(&[(0, 1.0), (1, 3.0)], &n), "fs+3fc");
        assert_eq!(label(&[(0, 1.0), (1, -9.0)], &n), "fs-9fc");
        assert_eq!(label(&[(0, 2.0), (1, 0.0)], &n), "2fs");
        assert_eq!(label(&[(1, 2.25)], &n), "2.25fc");
        assert_eq!(label(&[(1, -2.0)], &n), "-2fc");
        assert_eq!(label(&[(0, 0.0)], &n), "0");
    }

    #[test]
    fn families_expand_over_their_list() {
        let l = lines("lines = [{ orders = { fs = 1, fc = [-3, 3] } }, { orders = { rotor = 12 }, label = \"12x rotor\" }]").unwrap();
        assert_eq!(l.len(), 3);
        assert_eq!(l[0].terms, vec![(0, 1.0), (1, -3.0)]);
        assert_eq!(l[1].label, "fs+3fc");
        assert_eq!(l[2].label, "12x rotor");
        assert_eq!(l[2].terms, vec![(2, 12.0)]);
        let e = lines("lines = [{ orders = { fz = [1] } }]").unwrap_err();
        assert!(
            e.contains("'fz' is not in [analysis.traces]") && e.contains("fs"),
            "{e}"
        );
        let e = lines("lines = [{ orders = { fs = [1, 2], fc = [1, 2] } }]").unwrap_err();
        assert!(e.contains("at most one trace"), "{e}");
        let e = lines("lines = [{ orders = { fc = [1, 2] }, label = \"x\" }]").unwrap_err();
        assert!(e.contains("single line"), "{e}");
        let e = lines("lines = [{ orders = { fc = [] } }]").unwrap_err();
        assert!(e.contains("at least one"), "{e}");
        assert!(
            lines("lines = [{ orders = {} }]")
                .unwrap_err()
                .contains("empty")
        );
        assert!(
            toml::from_str::<LineDesc>("orders = { fc = 1 }\nlabel = \"a\"\ntypo = 1\n").is_err()
        );
    }

    #[test]
    fn lines_follow_the_traces_and_break_at_switching_steps() {
        let times: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        // f_c rises 0 → 90 Hz; f_s steps from 2000 to 2500 Hz at 0.45 s.
        let fc = FrequencyTrace::new(vec![0.0, 0.9], vec![0.0, 90.0]).unwrap();
        let fs = FrequencyTrace::new(
            vec![0.0, 0.44, 0.46, 1.0],
            vec![2000.0, 2000.0, 2500.0, 2500.0],
        )
        .unwrap();
        let tr = [fs, fc];
        let step = [true, false];
        let line = Line {
            label: "fs-3fc".into(),
            terms: vec![(0, 1.0), (1, -3.0)],
        };
        let p = points(&times, &line, &tr, &step, 5000.0);
        let finite: Vec<&(f64, f64)> = p.iter().filter(|q| q.0.is_finite()).collect();
        assert_eq!(finite.len(), 10);
        assert!((finite[2].1 - (2000.0 - 3.0 * 20.0)).abs() < 1e-9);
        assert!((finite[7].1 - (2500.0 - 3.0 * 70.0)).abs() < 1e-9);
        assert_eq!(p.iter().filter(|q| q.0.is_nan()).count(), 1, "{p:?}");
        // A line above f_max is not drawn; a line without the stepwise
        // trace does not break at its steps.
        let high = Line {
            label: "100fc".into(),
            terms: vec![(1, 100.0)],
        };
        let q = points(&times, &high, &tr, &step, 5000.0);
        assert!(q.iter().filter(|x| x.0.is_finite()).all(|x| x.1 <= 5000.0));
        assert!(q.iter().any(|x| x.0.is_nan()));
        let low = Line {
            label: "fc".into(),
            terms: vec![(0, 0.0), (1, 1.0)],
        };
        assert!(
            points(&times, &low, &tr, &step, 5000.0)
                .iter()
                .all(|x| x.0.is_finite())
        );
    }
}
