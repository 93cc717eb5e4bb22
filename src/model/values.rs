//! Checks on plain TOML values and message text, shared by the loader, the
//! `--set` overrides and [`super::validate`] (no dependency on the
//! description schema): the first non-finite float of a value, and error
//! excerpts of bounded length.

/// Longest line of a file quoted in an error message [characters].
pub const MAX_EXCERPT: usize = 200;

/// Shortens every line of `msg` longer than [`MAX_EXCERPT`] characters (a
/// parser quoting a 50 MB line).
pub fn excerpt(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(4096));
    for (i, line) in msg.lines().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let n = line.chars().count();
        if n > MAX_EXCERPT {
            out.extend(line.chars().take(MAX_EXCERPT));
            out.push_str(&format!("… ({} more characters)", n - MAX_EXCERPT));
        } else {
            out.push_str(line);
        }
    }
    out
}

/// The dotted key and value of the first non-finite float (NaN, ±inf) in
/// `v` (arrays by index).
pub fn find_non_finite(v: &toml::Value, key: &str) -> Option<(String, f64)> {
    match v {
        toml::Value::Float(f) if !f.is_finite() => Some((key.to_string(), *f)),
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| find_non_finite(x, &format!("{key}[{i}]"))),
        toml::Value::Table(t) => t.iter().find_map(|(k, x)| {
            let sub = if key.is_empty() {
                k.clone()
            } else {
                format!("{key}.{k}")
            };
            find_non_finite(x, &sub)
        }),
        _ => None,
    }
}
