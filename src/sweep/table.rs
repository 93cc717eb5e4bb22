//! Per-case result files and the merged results table (CSV + Arrow IPC).
//!
//! A case file (`<out>/cases/<case>.json`) holds the case's key (the hash of
//! everything its result depends on), its status and error, and each value
//! as its f64 bit pattern (hex) beside a readable copy, so merging never
//! rounds. The table has one row per case: `case`, `name`, `status`,
//! `error`, the parameter columns, then the metric columns. CSV: `#` header
//! lines, column names with `[unit]`, numbers in Rust's shortest round-trip
//! form. Arrow: one record batch in an IPC file, units in each field's
//! metadata (`unit`), the header lines in the schema metadata.

use super::{Case, Column, Plan, Value};
use crate::error::{Error, Result};
use rerun::external::arrow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The result of one case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    pub index: usize,
    pub name: String,
    pub key: String,
    /// The error that stopped the case (None: ok).
    pub error: Option<String>,
    /// Exit-code class of the error (0 ok, 1 simulation/output, 2 input).
    pub exit_code: u8,
    pub values: Vec<(String, f64)>,
}

impl CaseResult {
    pub fn ok(case: &Case, values: Vec<(String, f64)>) -> Self {
        CaseResult {
            index: case.index,
            name: case.name.clone(),
            key: case.key.clone(),
            error: None,
            exit_code: 0,
            values,
        }
    }
    pub fn failed(case: &Case, e: &Error) -> Self {
        CaseResult {
            index: case.index,
            name: case.name.clone(),
            key: case.key.clone(),
            error: Some(e.to_string()),
            exit_code: e.exit_code(),
            values: Vec::new(),
        }
    }
}

/// Writes a case file (atomically: a temporary file renamed into place).
pub fn write_case(path: &Path, r: &CaseResult) -> Result<()> {
    let vals: Vec<serde_json::Value> = r
        .values
        .iter()
        .map(|(n, v)| serde_json::json!([n, format!("{:016x}", v.to_bits()), v.to_string()]))
        .collect();
    let j = serde_json::json!({
        "index": r.index,
        "name": r.name,
        "key": r.key,
        "error": r.error,
        "exit_code": r.exit_code,
        "values": vals,
    });
    let text = serde_json::to_string_pretty(&j).expect("serializable");
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| Error::output(d, e))?;
    }
    let tmp = path.with_extension(format!("json.tmp{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| Error::output(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::output(path, e))
}

/// Reads a case file.
pub fn read_case(path: &Path) -> Result<CaseResult> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::output(path, e))?;
    let bad = |m: &str| Error::output(path, format!("not a sweep case file: {m}"));
    let j: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(&e.to_string()))?;
    let mut values = Vec::new();
    for v in j["values"].as_array().ok_or_else(|| bad("values"))? {
        let n = v[0].as_str().ok_or_else(|| bad("value name"))?;
        let bits = v[1]
            .as_str()
            .and_then(|s| u64::from_str_radix(s, 16).ok())
            .ok_or_else(|| bad("value bits"))?;
        values.push((n.to_string(), f64::from_bits(bits)));
    }
    Ok(CaseResult {
        index: j["index"].as_u64().ok_or_else(|| bad("index"))? as usize,
        name: j["name"].as_str().ok_or_else(|| bad("name"))?.to_string(),
        key: j["key"].as_str().ok_or_else(|| bad("key"))?.to_string(),
        error: j["error"].as_str().map(str::to_string),
        exit_code: j["exit_code"].as_u64().unwrap_or(0) as u8,
        values,
    })
}

/// The finished results of every case (those whose key matches), in case order.
pub fn gather(plan: &Plan) -> Vec<Option<CaseResult>> {
    plan.cases
        .iter()
        .map(|c| {
            read_case(&super::case_path(plan, c))
                .ok()
                .filter(|r| r.key == c.key)
        })
        .collect()
}

fn header(c: &Column) -> String {
    match &c.unit {
        Some(u) => format!("{} [{u}]", c.name),
        None => c.name.clone(),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Paths of the merged table.
pub fn table_paths(plan: &Plan) -> (PathBuf, PathBuf) {
    (
        plan.out.join(format!("{}.csv", plan.name)),
        plan.out.join(format!("{}.arrow", plan.name)),
    )
}

/// Writes the table from finished results; every case must have one.
pub fn write(plan: &Plan, results: &[Option<CaseResult>]) -> Result<(PathBuf, PathBuf)> {
    let missing: Vec<&str> = plan
        .cases
        .iter()
        .zip(results)
        .filter(|(_, r)| r.is_none())
        .map(|(c, _)| c.name.as_str())
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(10).copied().collect();
        return Err(Error::output(
            plan.out.join("cases"),
            format!(
                "{} of {} cases have no current result ({}{}); run them (emvib sweep {} [--case K]) before collecting",
                missing.len(),
                plan.cases.len(),
                shown.join(", "),
                if missing.len() > shown.len() {
                    ", …"
                } else {
                    ""
                },
                plan.path.display()
            ),
        ));
    }
    let results: Vec<&CaseResult> = results
        .iter()
        .map(|r| r.as_ref().expect("checked"))
        .collect();
    let maps: Vec<HashMap<&str, f64>> = results
        .iter()
        .map(|r| r.values.iter().map(|(n, v)| (n.as_str(), *v)).collect())
        .collect();
    let (csv_path, arrow_path) = table_paths(plan);
    std::fs::create_dir_all(&plan.out).map_err(|e| Error::output(&plan.out, e))?;
    // CSV.
    let mut s = String::new();
    for l in &plan.provenance {
        s.push_str(&format!("# {l}\n"));
    }
    let mut head = vec![
        "case".to_string(),
        "name".into(),
        "status".into(),
        "error".into(),
    ];
    head.extend(plan.param_columns.iter().map(header));
    head.extend(plan.metric_columns.iter().map(header));
    s.push_str(
        &head
            .iter()
            .map(String::as_str)
            .map(csv_field)
            .collect::<Vec<_>>()
            .join(","),
    );
    s.push('\n');
    for ((c, r), m) in plan.cases.iter().zip(&results).zip(&maps) {
        let mut row = vec![
            c.index.to_string(),
            csv_field(&c.name),
            if r.error.is_some() { "failed" } else { "ok" }.to_string(),
            csv_field(r.error.as_deref().unwrap_or("")),
        ];
        for v in &c.params {
            row.push(match v {
                Value::Num(x) => x.to_string(),
                Value::Text(t) => csv_field(t),
            });
        }
        for col in &plan.metric_columns {
            row.push(
                m.get(col.name.as_str())
                    .map(|v| v.to_string())
                    .unwrap_or_default(),
            );
        }
        s.push_str(&row.join(","));
        s.push('\n');
    }
    crate::cli::write_file(&csv_path, &s)?;
    write_arrow(plan, &results, &maps, &arrow_path)?;
    Ok((csv_path, arrow_path))
}

fn write_arrow(
    plan: &Plan,
    results: &[&CaseResult],
    maps: &[HashMap<&str, f64>],
    path: &Path,
) -> Result<()> {
    use arrow::array::{ArrayRef, Float64Array, StringArray, UInt64Array};
    use arrow::datatypes::{DataType, Field, Schema};
    let field = |c: &Column, t: DataType| {
        let f = Field::new(c.name.clone(), t, true);
        match &c.unit {
            Some(u) => f.with_metadata([("unit".to_string(), u.clone())].into()),
            None => f,
        }
    };
    let mut fields = vec![
        Field::new("case", DataType::UInt64, false),
        Field::new("name", DataType::Utf8, false),
        Field::new("status", DataType::Utf8, false),
        Field::new("error", DataType::Utf8, true),
    ];
    let mut cols: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(
            plan.cases.iter().map(|c| c.index as u64),
        )),
        Arc::new(StringArray::from_iter_values(
            plan.cases.iter().map(|c| c.name.clone()),
        )),
        Arc::new(StringArray::from_iter_values(
            results
                .iter()
                .map(|r| if r.error.is_some() { "failed" } else { "ok" }),
        )),
        Arc::new(StringArray::from_iter(
            results.iter().map(|r| r.error.clone()),
        )),
    ];
    for (k, c) in plan.param_columns.iter().enumerate() {
        let numeric = plan
            .cases
            .iter()
            .all(|cs| matches!(cs.params[k], Value::Num(_)));
        if numeric {
            fields.push(field(c, DataType::Float64));
            cols.push(Arc::new(Float64Array::from_iter_values(
                plan.cases.iter().map(|cs| match cs.params[k] {
                    Value::Num(x) => x,
                    Value::Text(_) => unreachable!("numeric column"),
                }),
            )));
        } else {
            fields.push(field(c, DataType::Utf8));
            cols.push(Arc::new(StringArray::from_iter_values(
                plan.cases.iter().map(|cs| match &cs.params[k] {
                    Value::Num(x) => x.to_string(),
                    Value::Text(t) => t.clone(),
                }),
            )));
        }
    }
    for c in &plan.metric_columns {
        fields.push(field(c, DataType::Float64));
        cols.push(Arc::new(Float64Array::from_iter(
            maps.iter().map(|m| m.get(c.name.as_str()).copied()),
        )));
    }
    let schema = Arc::new(
        Schema::new(fields)
            .with_metadata([("provenance".to_string(), plan.provenance.join("\n"))].into()),
    );
    let err = |e: arrow::error::ArrowError| Error::output(path, format!("arrow: {e}"));
    let batch = arrow::record_batch::RecordBatch::try_new(schema.clone(), cols).map_err(err)?;
    let f = std::fs::File::create(path).map_err(|e| Error::output(path, e))?;
    let mut w = arrow::ipc::writer::FileWriter::try_new(f, &schema).map_err(err)?;
    w.write(&batch).map_err(err)?;
    w.finish().map_err(err)?;
    Ok(())
}
