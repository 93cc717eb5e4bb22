//! Parameter sweeps (`emvib sweep`): one description, many cases, run in
//! parallel or as a Slurm job array, reduced to one results table.
//!
//! A sweep file ([`spec`]) names a base description, the parameters (any
//! `--set` path or a description variant; lists, ranges, grids, zips or an
//! explicit case table; a seed per case) and what to evaluate per case
//! ([`eval`]: run metrics, named modes, FRF peaks and values). [`plan`]
//! expands and validates every case before anything runs. Each case is
//! deterministic: it depends only on its overrides, never on which thread
//! or Slurm task ran it, so a table collected from per-task results equals
//! the local parallel run's bit for bit. Per-case results live in
//! `<out>/cases/<case>.json` (values stored as their f64 bit patterns);
//! [`table`] merges them into `<out>/<sweep>.csv` (units in the header) and
//! `<out>/<sweep>.arrow` (Arrow IPC file, units in the field metadata).

pub mod eval;
pub mod slurm;
pub mod spec;
pub mod table;

use crate::error::{Error, Result};
use crate::model;
use sha2::{Digest, Sha256};
use spec::{Combine, SweepFile};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A parameter value in the table.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Num(f64),
    Text(String),
}

impl Value {
    fn of_toml(v: &toml::Value) -> Value {
        match v {
            toml::Value::Float(f) => Value::Num(*f),
            toml::Value::Integer(i) => Value::Num(*i as f64),
            toml::Value::String(s) => Value::Text(s.clone()),
            other => Value::Text(other.to_string()),
        }
    }
}

/// A column of the results table.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit: Option<String>,
}

/// One expanded case.
#[derive(Clone, Debug)]
pub struct Case {
    pub index: usize,
    pub name: String,
    /// Description file of this case.
    pub description: PathBuf,
    /// `--set` overrides (sweep-wide, then the case's, then the seed).
    pub sets: Vec<String>,
    /// One value per parameter column.
    pub params: Vec<Value>,
    /// Fingerprint of everything the case's result depends on.
    pub key: String,
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    pub path: PathBuf,
    pub file: SweepFile,
    pub name: String,
    pub cases: Vec<Case>,
    pub param_columns: Vec<Column>,
    /// Metric columns, in evaluation order.
    pub metric_columns: Vec<Column>,
    /// Results folder.
    pub out: PathBuf,
    /// Recordings folder (`recordings/<sweep>`), when `record = true`.
    pub recordings: Option<PathBuf>,
    /// Header lines of the table (sweep file, its hash, emvib version).
    pub provenance: Vec<String>,
}

fn sha_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn set_string(path: &str, v: &toml::Value) -> String {
    format!("{path}={v}")
}

fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.')
}

/// Parameter columns, one case description per case and its column values.
type Expanded = (Vec<Column>, Vec<spec::CaseDesc>, Vec<Vec<Value>>);

/// One value of a parameter: (description?, sets, value).
type Choice = (Option<String>, Vec<(String, toml::Value)>, Value);

/// Expands parameters into (description, sets, values) per case.
fn expand(path: &Path, f: &SweepFile) -> Result<Expanded> {
    let err = |m: String| Error::input(path, m);
    if !f.case.is_empty() && !f.parameter.is_empty() {
        return Err(err(
            "give either [[parameter]] tables or a [[case]] table, not both".into(),
        ));
    }
    if !f.case.is_empty() {
        return Ok(expand_case_table(f));
    }
    // Parameters: each gives a list of (description?, sets, value).
    let mut lists: Vec<Vec<Choice>> = Vec::new();
    let mut columns = Vec::new();
    for (k, p) in f.parameter.iter().enumerate() {
        let what = format!("[[parameter]] {} ('{}')", k + 1, p.name);
        if !valid_name(&p.name) {
            return Err(err(format!(
                "{what}: name must be letters, digits, '_', '-' or '.'"
            )));
        }
        if columns.iter().any(|c: &Column| c.name == p.name) {
            return Err(err(format!("{what}: a second parameter of that name")));
        }
        lists.push(parameter_choices(path, &what, p)?);
        columns.push(Column {
            name: p.name.clone(),
            unit: p.unit.clone(),
        });
    }
    let combos = combine(path, f, &lists)?;
    let (cases, values) = combined_cases(&lists, combos);
    Ok((columns, cases, values))
}

/// Explicit case table: one column per set path, plus `description`.
fn expand_case_table(f: &SweepFile) -> Expanded {
    let mut cols: Vec<String> = Vec::new();
    for c in &f.case {
        for k in c.set.keys() {
            if !cols.contains(k) {
                cols.push(k.clone());
            }
        }
    }
    let with_desc = f.case.iter().any(|c| c.description.is_some());
    let mut columns: Vec<Column> = cols
        .iter()
        .map(|c| Column {
            name: c.clone(),
            unit: None,
        })
        .collect();
    if with_desc {
        columns.push(Column {
            name: "description".into(),
            unit: None,
        });
    }
    let mut values = Vec::new();
    for c in &f.case {
        let mut v: Vec<Value> = cols
            .iter()
            .map(|k| {
                c.set
                    .get(k)
                    .map(Value::of_toml)
                    .unwrap_or(Value::Text(String::new()))
            })
            .collect();
        if with_desc {
            v.push(Value::Text(
                c.description
                    .clone()
                    .unwrap_or_else(|| f.sweep.base.clone()),
            ));
        }
        values.push(v);
    }
    (columns, f.case.clone(), values)
}

/// The checked list of values of one `[[parameter]]` (`what` names it in errors).
fn parameter_choices(path: &Path, what: &str, p: &spec::ParameterDesc) -> Result<Vec<Choice>> {
    let err = |m: String| Error::input(path, m);
    let given = [p.values.is_some(), p.range.is_some(), p.variants.is_some()]
        .iter()
        .filter(|b| **b)
        .count();
    if given != 1 {
        return Err(err(format!(
            "{what}: give exactly one of `values`, `range` or `variants`"
        )));
    }
    let mut list: Vec<Choice> = Vec::new();
    if let Some(vs) = &p.variants {
        if !p.paths.is_empty() {
            return Err(err(format!(
                "{what}: `variants` replace the description; `paths` do not apply"
            )));
        }
        for v in vs {
            list.push((Some(v.clone()), vec![], Value::Text(v.clone())));
        }
    } else {
        if p.paths.is_empty() {
            return Err(err(format!(
                "{what}: `paths` is empty; name the --set paths the value goes to (e.g. paths = [\"elements.spring.stiffness\"])"
            )));
        }
        let vals: Vec<toml::Value> = match (&p.values, &p.range) {
            (Some(v), _) => v.clone(),
            (None, Some(r)) => range_values(path, what, r)?,
            _ => unreachable!("checked above"),
        };
        for v in vals {
            let sets = p.paths.iter().map(|q| (q.clone(), v.clone())).collect();
            list.push((None, sets, Value::of_toml(&v)));
        }
    }
    if list.is_empty() {
        return Err(err(format!("{what}: no values (an empty list)")));
    }
    Ok(list)
}

/// The checked values of a linear or logarithmic `range`.
fn range_values(path: &Path, what: &str, r: &spec::RangeDesc) -> Result<Vec<toml::Value>> {
    let err = |m: String| Error::input(path, m);
    if r.steps == 0 {
        return Err(err(format!("{what}: range has steps = 0 (an empty range)")));
    }
    if !(r.from.is_finite() && r.to.is_finite()) {
        return Err(err(format!("{what}: range bounds must be finite")));
    }
    if r.log && !(r.from > 0.0 && r.to > 0.0) {
        return Err(err(format!(
            "{what}: a log range needs from > 0 and to > 0"
        )));
    }
    Ok((0..r.steps)
        .map(|i| {
            let s = if r.steps == 1 {
                0.0
            } else {
                i as f64 / (r.steps - 1) as f64
            };
            let x = if r.log {
                (r.from.ln() + (r.to.ln() - r.from.ln()) * s).exp()
            } else {
                r.from + (r.to - r.from) * s
            };
            toml::Value::Float(x)
        })
        .collect())
}

/// Index combinations (one choice per parameter) of the grid or zip.
fn combine(path: &Path, f: &SweepFile, lists: &[Vec<Choice>]) -> Result<Vec<Vec<usize>>> {
    let err = |m: String| Error::input(path, m);
    let mut combos: Vec<Vec<usize>> = vec![vec![]];
    match f.sweep.combine {
        Combine::Grid => {
            for l in lists {
                let mut next = Vec::new();
                for c in &combos {
                    for i in 0..l.len() {
                        let mut c2 = c.clone();
                        c2.push(i);
                        next.push(c2);
                    }
                    if next.len() > spec::CASE_LIMIT {
                        return Err(err(format!(
                            "the grid has more than {} cases (the limit)",
                            spec::CASE_LIMIT
                        )));
                    }
                }
                combos = next;
            }
        }
        Combine::Zip => {
            let n = lists.first().map(|l| l.len()).unwrap_or(1);
            if let Some((k, l)) = lists.iter().enumerate().find(|(_, l)| l.len() != n) {
                return Err(err(format!(
                    "combine = \"zip\": parameter '{}' has {} values, '{}' has {n}; all need the same count",
                    f.parameter[k].name,
                    l.len(),
                    f.parameter[0].name
                )));
            }
            combos = (0..n).map(|i| vec![i; lists.len()]).collect();
        }
    }
    Ok(combos)
}

/// Case descriptions and column values of the combinations.
fn combined_cases(
    lists: &[Vec<Choice>],
    combos: Vec<Vec<usize>>,
) -> (Vec<spec::CaseDesc>, Vec<Vec<Value>>) {
    let mut cases = Vec::new();
    let mut values = Vec::new();
    for c in combos {
        let mut desc = None;
        let mut set = indexmap::IndexMap::new();
        let mut vals = Vec::new();
        for (p, &i) in c.iter().enumerate() {
            let (d, s, v) = &lists[p][i];
            if d.is_some() {
                desc = d.clone();
            }
            for (q, x) in s {
                set.insert(q.clone(), x.clone());
            }
            vals.push(v.clone());
        }
        cases.push(spec::CaseDesc {
            name: None,
            description: desc,
            set,
        });
        values.push(vals);
    }
    (cases, values)
}

/// Reads, expands and validates a sweep file: every case's description and
/// overrides load, evaluation names exist, the case count is within the
/// limit. `out` overrides the results folder (default `results/<sweep>`).
pub fn plan(path: &Path, out: Option<&Path>) -> Result<Plan> {
    // Canonical paths: the same case keys whatever the working directory
    // or the spelling of the path (a Slurm task gets an absolute one).
    let canonical = std::fs::canonicalize(path)
        .map_err(|e| Error::input(path, format!("cannot read sweep file: {e}")))?;
    let path = canonical.as_path();
    let file = spec::read(path)?;
    let err = |m: String| Error::input(path, m);
    let name = file.sweep.name.clone();
    let (base, max) = check_sweep_section(path, &file)?;
    let (mut param_columns, descs, values) = expand(path, &file)?;
    if descs.len() > max {
        return Err(err(format!(
            "{} cases exceed max_cases = {max}; raise [sweep] max_cases (at most {}) or sweep fewer values",
            descs.len(),
            spec::CASE_LIMIT
        )));
    }
    if descs.is_empty() {
        return Err(err("the sweep has no cases".into()));
    }
    if let Some(s) = &file.sweep.seeds {
        if s.paths.is_empty() {
            return Err(err("[sweep] seeds: `paths` is empty".into()));
        }
        param_columns.push(Column {
            name: "seed".into(),
            unit: None,
        });
    }
    let evals = serde_json::to_string(&(&file.run, &file.modal, &file.frf, &file.sweep.record))
        .expect("serializable");
    let sweep_text = std::fs::read(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let mut cases = named_cases(path, &file, &base, descs, values)?;
    let metric_columns = load_cases(path, &file, &evals, &mut cases)?;
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("results").join(&name));
    let recordings = file
        .sweep
        .record
        .then(|| PathBuf::from("recordings").join(&name));
    let provenance = vec![
        format!("emvib {} sweep '{name}'", env!("CARGO_PKG_VERSION")),
        format!(
            "sweep file {} sha256 {}",
            path.file_name().unwrap_or_default().to_string_lossy(),
            sha_hex(&sweep_text)
        ),
        format!("{} cases", cases.len()),
    ];
    Ok(Plan {
        path: path.to_path_buf(),
        name,
        cases,
        param_columns,
        metric_columns: metric_columns.unwrap_or_default(),
        out,
        recordings,
        provenance,
        file,
    })
}

/// Checks the `[sweep]` table and returns the canonical base description and the case limit.
fn check_sweep_section(path: &Path, file: &SweepFile) -> Result<(PathBuf, usize)> {
    let err = |m: String| Error::input(path, m);
    let name = &file.sweep.name;
    if !valid_name(name) {
        return Err(err(format!(
            "[sweep] name = '{name}': use letters, digits, '_', '-' or '.' (it names folders)"
        )));
    }
    let base = spec::relative(path, &file.sweep.base);
    if !base.is_file() {
        return Err(err(format!(
            "[sweep] base = '{}': no such file ({})",
            file.sweep.base,
            base.display()
        )));
    }
    let base = std::fs::canonicalize(&base).map_err(|e| err(format!("[sweep] base: {e}")))?;
    let max = file.sweep.max_cases.unwrap_or(spec::DEFAULT_MAX_CASES);
    if max > spec::CASE_LIMIT {
        return Err(err(format!(
            "[sweep] max_cases = {max} is above the limit of {}",
            spec::CASE_LIMIT
        )));
    }
    if file.run.is_none() && file.modal.is_none() && file.frf.is_empty() {
        return Err(err(
            "nothing to evaluate: add a [run], [modal] or [[frf]] table".into(),
        ));
    }
    Ok((base, max))
}

/// Names the expanded cases, resolves their descriptions and builds their
/// `--set` lists and seeds (keys are filled in by [`load_cases`]).
fn named_cases(
    path: &Path,
    file: &SweepFile,
    base: &Path,
    descs: Vec<spec::CaseDesc>,
    values: Vec<Vec<Value>>,
) -> Result<Vec<Case>> {
    let err = |m: String| Error::input(path, m);
    let mut cases = Vec::new();
    let mut names = std::collections::HashSet::new();
    for (i, (d, mut vals)) in descs.into_iter().zip(values).enumerate() {
        let cname = file
            .case
            .get(i)
            .and_then(|c| c.name.clone())
            .unwrap_or_else(|| format!("case_{i:04}"));
        if !valid_name(&cname) {
            return Err(err(format!(
                "[[case]] {}: name '{cname}' must be letters, digits, '_', '-' or '.'",
                i + 1
            )));
        }
        if !names.insert(cname.clone()) {
            return Err(err(format!(
                "[[case]] {}: a second case named '{cname}'",
                i + 1
            )));
        }
        let description = match &d.description {
            Some(p) => {
                let q = spec::relative(path, p);
                if !q.is_file() {
                    return Err(err(format!(
                        "case {cname}: description '{p}': no such file ({})",
                        q.display()
                    )));
                }
                std::fs::canonicalize(&q).map_err(|e| err(format!("case {cname}: {e}")))?
            }
            None => base.to_path_buf(),
        };
        let mut sets: Vec<String> = file
            .sweep
            .set
            .iter()
            .map(|(k, v)| set_string(k, v))
            .collect();
        sets.extend(d.set.iter().map(|(k, v)| set_string(k, v)));
        if let Some(s) = &file.sweep.seeds {
            let seed = s.base + i as u64;
            for p in &s.paths {
                sets.push(format!("{p}={seed}"));
            }
            vals.push(Value::Num(seed as f64));
        }
        cases.push(Case {
            index: i,
            name: cname,
            description,
            sets,
            params: vals,
            key: String::new(),
        });
    }
    Ok(cases)
}

/// Loads every case (overrides checked), sets its key from `evals` and its
/// model's provenance, and checks every evaluation name with one world per
/// distinct description variant; returns the metric columns.
fn load_cases(
    path: &Path,
    file: &SweepFile,
    evals: &str,
    cases: &mut [Case],
) -> Result<Option<Vec<Column>>> {
    let err = |m: String| Error::input(path, m);
    let mut metric_columns: Option<Vec<Column>> = None;
    let mut checked: Vec<PathBuf> = Vec::new();
    for c in cases.iter_mut() {
        let sets = eval::sets_with_run(file, &c.sets);
        let m = model::load(&c.description, &sets).map_err(|e| in_case(path, &c.name, e))?;
        let mut h = Vec::new();
        h.extend_from_slice(evals.as_bytes());
        for l in m.provenance.lines() {
            h.extend_from_slice(l.as_bytes());
            h.push(b'\n');
        }
        c.key = sha_hex(&h);
        if !checked.contains(&c.description) {
            checked.push(c.description.clone());
            let cols = eval::columns(file, Arc::new(m)).map_err(|e| in_case(path, &c.name, e))?;
            match &metric_columns {
                None => metric_columns = Some(cols),
                Some(prev) if *prev != cols => {
                    return Err(err(format!(
                        "case {}: its description gives other result columns than the first case's (a variant lacks or adds a channel); sweep variants with the same sensors",
                        c.name
                    )));
                }
                _ => {}
            }
        }
    }
    Ok(metric_columns)
}

/// An input error of case `name` restated against the sweep file.
fn in_case(path: &Path, name: &str, e: Error) -> Error {
    match e {
        Error::Input { origin, msg } => Error::input(path, format!("case {name}: {origin}: {msg}")),
        other => other,
    }
}

/// Per-case result file.
pub fn case_path(plan: &Plan, case: &Case) -> PathBuf {
    plan.out.join("cases").join(format!("{}.json", case.name))
}

/// Whether a finished result with the case's current key exists.
pub fn is_done(plan: &Plan, case: &Case) -> bool {
    table::read_case(&case_path(plan, case))
        .map(|r| r.key == case.key)
        .unwrap_or(false)
}

/// Outcome of running a set of cases.
#[derive(Debug, Default)]
pub struct RunReport {
    pub ran: usize,
    pub skipped: usize,
    pub failed: Vec<(String, String)>,
    pub interrupted: bool,
    pub wall_s: f64,
}

/// Runs the cases `which` (indices into `plan.cases`) on `jobs` threads,
/// skipping finished ones unless `force`; each result is written to its
/// case file as soon as it is known. A failing case is recorded with its
/// error and does not stop the others. `stop` interrupts: cases not
/// finished stay unrecorded.
pub fn run_cases(
    plan: &Plan,
    which: &[usize],
    jobs: usize,
    force: bool,
    progress: bool,
    stop: Arc<AtomicBool>,
) -> Result<RunReport> {
    let t0 = std::time::Instant::now();
    let mut todo = Vec::new();
    let mut rep = RunReport::default();
    for &i in which {
        let c = plan.cases.get(i).ok_or_else(|| {
            Error::input(
                "--case",
                format!(
                    "case {i} does not exist: the sweep has {} cases (0..{})",
                    plan.cases.len(),
                    plan.cases.len().saturating_sub(1)
                ),
            )
        })?;
        if !force && is_done(plan, c) {
            rep.skipped += 1;
        } else {
            todo.push(i);
        }
    }
    std::fs::create_dir_all(plan.out.join("cases")).map_err(|e| Error::output(&plan.out, e))?;
    if let Some(r) = &plan.recordings {
        std::fs::create_dir_all(r).map_err(|e| Error::output(r, e))?;
    }
    let bar = if progress && !todo.is_empty() {
        let b = indicatif::ProgressBar::new(todo.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} cases, {elapsed} elapsed, eta {eta} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let next = AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    let jobs = jobs.max(1).min(todo.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                loop {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = todo.get(k) else { break };
                    let case = &plan.cases[i];
                    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        eval::evaluate(plan, case, &stop)
                    }))
                    .unwrap_or_else(|p| {
                        let msg = p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_else(|| "unknown panic".into());
                        Some(table::CaseResult::failed(
                            case,
                            &Error::simulation(0.0, format!("internal error (panic): {msg}")),
                        ))
                    });
                    let w = r.map(|res| {
                        let w = table::write_case(&case_path(plan, case), &res);
                        (res, w)
                    });
                    if let Some(b) = &bar {
                        b.inc(1);
                    }
                    results.lock().expect("not poisoned").push((i, w));
                }
            });
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut results = results.into_inner().expect("not poisoned");
    results.sort_by_key(|(i, _)| *i);
    let mut first_err = None;
    for (i, r) in results {
        match r {
            None => rep.interrupted = true,
            Some((res, w)) => {
                if let Err(e) = w {
                    first_err.get_or_insert(e);
                }
                rep.ran += 1;
                if let Some(e) = &res.error {
                    rep.failed.push((plan.cases[i].name.clone(), e.clone()));
                }
            }
        }
    }
    if stop.load(Ordering::Relaxed) {
        rep.interrupted = true;
    }
    if let Some(e) = first_err {
        return Err(e);
    }
    rep.wall_s = t0.elapsed().as_secs_f64();
    Ok(rep)
}

/// The cases of Slurm task `task` when each task runs `chunk` cases.
pub fn task_cases(plan: &Plan, task: usize, chunk: usize) -> Result<Vec<usize>> {
    let chunk = chunk.max(1);
    let n = plan.cases.len();
    let tasks = n.div_ceil(chunk);
    if task >= tasks {
        return Err(Error::input(
            "--case",
            format!(
                "task {task} does not exist: {n} cases in chunks of {chunk} make tasks 0..{}",
                tasks - 1
            ),
        ));
    }
    Ok((task * chunk..((task + 1) * chunk).min(n)).collect())
}
