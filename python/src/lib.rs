//! Python bindings of emvib (`import emvib`): load descriptions with
//! overrides, check, run, modal, FRF, linearize, and read recordings, with
//! numpy arrays in and out. Every number comes from the `emvib` crate through
//! the same functions the CLI calls; this crate only converts.
//!
//! Errors become Python exceptions carrying the CLI's message and exit-code
//! class: `InputError` (2), `SimulationError` (1), `OutputError` (1), all
//! subclasses of `EmvibError`. Runs, modal analyses and FRFs release the GIL;
//! a run polls Python's signal handlers every 50 ms and stops cleanly on
//! Ctrl-C (raising `KeyboardInterrupt`).

// `!(x > 0.0)` is the NaN-rejecting form of a positivity check; Python
// keyword arguments are function parameters.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::too_many_arguments)]

mod recording;

use emvib::error::Error;
use emvib::linear::{frf, linearize, modal, ss};
use emvib::model::{BodyParent, Model};
use emvib::sim::{self, RunOptions};
use numpy::{Complex64, PyArray1, PyArray2, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

create_exception!(
    emvib,
    EmvibError,
    PyException,
    "An emvib error (has `exit_code`)."
);
create_exception!(
    emvib,
    InputError,
    EmvibError,
    "Bad input: a file, key or value to change (CLI exit code 2)."
);
create_exception!(
    emvib,
    SimulationError,
    EmvibError,
    "The simulation failed (CLI exit code 1)."
);
create_exception!(
    emvib,
    OutputError,
    EmvibError,
    "Writing or reading an output failed (CLI exit code 1)."
);

/// The Python exception of an emvib error (same message as the CLI prints).
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Input { .. } => InputError::new_err(msg),
        Error::Simulation { .. } => SimulationError::new_err(msg),
        Error::Output { .. } => OutputError::new_err(msg),
    }
}

/// A Python value as a TOML value (for `--set` overrides).
fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for x in v.try_iter()? {
            out.push(to_toml(&x?, key)?);
        }
        return Ok(toml::Value::Array(out));
    }
    // numpy scalars and other numbers.
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(InputError::new_err(format!(
        "--set: {key}: a {} cannot be a description value (use bool, int, float, str or a list)",
        v.get_type().name()?
    )))
}

/// `{path: value}` as `PATH=VALUE` strings, in the dict's order.
fn set_strings(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut sets = Vec::new();
    if let Some(d) = overrides {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            sets.push(format!("{k}={}", to_toml(&v, &k)?));
        }
    }
    Ok(sets)
}

/// Runs `f` without the GIL on a worker thread; polls Python signals every
/// 50 ms and sets `stop` on Ctrl-C (then waits for `f` to end and re-raises).
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    f: impl FnOnce(Arc<AtomicBool>) -> T + Send + 'static,
) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    let s2 = stop.clone();
    std::thread::Builder::new()
        .name("emvib-run".into())
        .spawn(move || {
            let _ = tx.send(f(s2));
        })
        .map_err(|e| EmvibError::new_err(format!("cannot start the run thread: {e}")))?;
    let mut rx = rx;
    loop {
        // The receiver moves into the GIL-free closure and back (it is not Sync).
        let (r, back) = py.detach(move || {
            let r = rx.recv_timeout(std::time::Duration::from_millis(50));
            (r, rx)
        });
        rx = back;
        match r {
            Ok(v) => return Ok(v),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(SimulationError::new_err(
                    "the run thread ended without a result (internal error)",
                ));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    let _ = py.detach(move || rx.recv());
                    return Err(e);
                }
            }
        }
    }
}

fn arr1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

fn arr2<'py>(py: Python<'py>, m: &rapier3d_f64::na::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let (r, c) = (m.nrows(), m.ncols());
    let flat: Vec<f64> = (0..r)
        .flat_map(|i| (0..c).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect();
    PyArray1::from_vec(py, flat)
        .reshape([r, c])
        .expect("size matches")
}

/// A loaded description (the constant model) with its overrides.
#[pyclass(name = "Model", module = "emvib._native", frozen)]
struct PyModel {
    model: Arc<Model>,
    path: PathBuf,
    sets: Vec<String>,
}

/// Loads a description with `--set` overrides given as a dict.
#[pyfunction]
#[pyo3(signature = (path, overrides=None))]
fn load(py: Python<'_>, path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<PyModel> {
    let sets = set_strings(overrides)?;
    let (p, s) = (path.clone(), sets.clone());
    let m = py
        .detach(move || emvib::model::load(&p, &s))
        .map_err(to_py)?;
    Ok(PyModel {
        model: Arc::new(m),
        path,
        sets,
    })
}

impl PyModel {
    fn with(&self, extra: &[String]) -> Result<Arc<Model>, Error> {
        if extra.is_empty() {
            return Ok(self.model.clone());
        }
        let mut s = self.sets.clone();
        s.extend_from_slice(extra);
        Ok(Arc::new(emvib::model::load(&self.path, &s)?))
    }
}

#[pymethods]
impl PyModel {
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.sets.clone()
    }
    #[getter]
    fn provenance(&self) -> Vec<String> {
        self.model.provenance.lines()
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model.warnings.clone()
    }
    #[getter]
    fn urdf(&self) -> PathBuf {
        self.model.urdf.path.clone()
    }

    /// Structure of the model (what `emvib check` prints) as a dict.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let model = &self.model;
        let w = emvib::world::World::new(model.clone()).map_err(to_py)?;
        let sensors = emvib::sensor::SensorSet::new(&w).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("name", &model.name)?;
        d.set_item("urdf", model.urdf.path.display().to_string())?;
        let bodies = PyList::empty(py);
        for body in &model.bodies {
            let b = PyDict::new(py);
            b.set_item("name", &body.name)?;
            b.set_item("mass_kg", body.mass)?;
            let parent = match body.parent {
                BodyParent::Ground => "ground".to_string(),
                BodyParent::Welded => "welded".to_string(),
                BodyParent::Free => "free".to_string(),
                BodyParent::Joint(j) => format!("joint:{}", model.joints[j].name),
            };
            b.set_item("parent", parent)?;
            let links: Vec<String> = body
                .links
                .iter()
                .map(|&l| model.urdf.links[l].name.clone())
                .collect();
            b.set_item("links", links)?;
            bodies.append(b)?;
        }
        d.set_item("bodies", bodies)?;
        let joints = PyList::empty(py);
        for j in &model.joints {
            let x = PyDict::new(py);
            x.set_item("name", &j.name)?;
            x.set_item("kind", j.kind.name())?;
            x.set_item("dof", j.ndofs)?;
            x.set_item("parent", &model.bodies[j.parent_body].name)?;
            x.set_item("child", &model.bodies[j.child_body].name)?;
            joints.append(x)?;
        }
        d.set_item("joints", joints)?;
        let loops: Vec<String> = w.loops.iter().map(|l| l.name.clone()).collect();
        d.set_item("loops", loops)?;
        let nc = w.n_constraints();
        let tree = model.tree_dofs();
        d.set_item("tree_dof", tree)?;
        d.set_item("loop_constraints", nc)?;
        d.set_item("dof", tree as isize - nc as isize)?;
        d.set_item("total_mass_kg", model.total_mass())?;
        let elements = PyList::empty(py);
        for (e, on) in w.elements.iter().zip(&w.enabled) {
            let x = PyDict::new(py);
            x.set_item("name", e.name())?;
            x.set_item("type", e.type_name())?;
            let bodies: Vec<String> = e
                .bodies()
                .iter()
                .map(|&b| model.bodies[b].name.clone())
                .collect();
            x.set_item("bodies", bodies)?;
            x.set_item("enabled", *on)?;
            elements.append(x)?;
        }
        d.set_item("elements", elements)?;
        let channels = PyList::empty(py);
        for c in &sensors.channels {
            let x = PyDict::new(py);
            x.set_item("name", &c.name)?;
            x.set_item("sensor", &c.sensor)?;
            x.set_item("unit", c.unit)?;
            x.set_item("rate_hz", c.rate_hz)?;
            channels.append(x)?;
        }
        d.set_item("channels", channels)?;
        let inputs: Vec<(String, String)> = w
            .inputs
            .iter()
            .map(|i| (i.name.clone(), format!("{:?}", i.kind)))
            .collect();
        d.set_item("inputs", inputs)?;
        let s = &model.desc.scenario;
        d.set_item("duration_s", s.duration)?;
        d.set_item("dt_s", s.dt)?;
        d.set_item("output_rate_hz", s.output_rate_hz)?;
        d.set_item("warnings", model.warnings.clone())?;
        Ok(d)
    }

    /// Runs the scenario (`emvib run`); returns the recorded channels.
    #[pyo3(signature = (duration=None, dt=None, outputs=None, rrd=None, csv=None, equilibrium=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        duration: Option<f64>,
        dt: Option<f64>,
        outputs: Option<Vec<String>>,
        rrd: Option<PathBuf>,
        csv: Option<PathBuf>,
        equilibrium: Option<bool>,
    ) -> PyResult<Bound<'py, PyDict>> {
        // The same checks and overrides as `emvib run --duration --dt`.
        let extra = emvib::cli::checks::run_flags(duration, dt).map_err(to_py)?;
        let model = self.with(&extra).map_err(to_py)?;
        let opts = RunOptions {
            rrd,
            csv,
            equilibrium,
            quiet: true,
            keep_channels: true,
            ..Default::default()
        };
        let m2 = model.clone();
        let r = interruptible(py, move |stop| sim::run(m2, &opts, Some(stop)))?;
        let s = r.map_err(to_py)?;
        let rec = s.recorded.unwrap_or_default();
        let keep: Option<Vec<usize>> = match &outputs {
            None => None,
            Some(names) => {
                let mut v = Vec::new();
                for n in names {
                    let hits: Vec<usize> = (0..rec.channels.len())
                        .filter(|&c| &rec.channels[c].name == n || &rec.channels[c].sensor == n)
                        .collect();
                    if hits.is_empty() {
                        let all: Vec<String> =
                            rec.channels.iter().map(|c| c.name.clone()).collect();
                        return Err(to_py(Error::input(
                            &model.path,
                            format!(
                                "outputs: '{n}' is no sensor channel{}",
                                emvib::model::overrides::suggest(n, &all, "sensors")
                            ),
                        )));
                    }
                    v.extend(hits);
                }
                Some(v)
            }
        };
        let d = PyDict::new(py);
        let chans = PyList::empty(py);
        for (c, ch) in rec.channels.iter().enumerate() {
            if let Some(k) = &keep {
                if !k.contains(&c) {
                    continue;
                }
            }
            chans.append(recording::channel_dict(
                py,
                &ch.name,
                &ch.sensor,
                Some(ch.unit),
                ch.rate_hz,
                rec.t[c].clone(),
                rec.v[c].clone(),
            )?)?;
        }
        d.set_item("channels", chans)?;
        d.set_item("provenance", rec.provenance)?;
        d.set_item("steps", s.steps)?;
        d.set_item("sim_time", s.sim_time)?;
        d.set_item("wall_s", s.wall_s)?;
        d.set_item("interrupted", s.interrupted)?;
        let outs: Vec<String> = s.outputs.iter().map(|p| p.display().to_string()).collect();
        d.set_item("outputs", outs)?;
        match s.failure {
            Some(e) => {
                let code = e.exit_code();
                d.set_item("failure", (e.to_string(), code))?;
            }
            None => d.set_item("failure", py.None())?,
        }
        if let Some(eq) = &s.equilibrium {
            d.set_item("equilibrium_iterations", eq.iterations)?;
            d.set_item("equilibrium_residual", eq.residual)?;
        }
        Ok(d)
    }

    /// Modal analysis at static equilibrium (`emvib modal`).
    #[pyo3(signature = (equilibrium=true))]
    fn modal<'py>(&self, py: Python<'py>, equilibrium: bool) -> PyResult<Bound<'py, PyDict>> {
        let m = self.model.clone();
        let (res, dof_names) = py
            .detach(move || -> Result<_, Error> {
                let (mut w, _, _) = sim::prepare(m, equilibrium)?;
                let lm = linearize(&mut w, &[], &[])?;
                Ok((modal::modal(&w, &lm), w.dof_names()))
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        let modes = &res.modes;
        d.set_item(
            "frequencies_hz",
            arr1(py, modes.iter().map(|m| m.frequency_hz).collect()),
        )?;
        d.set_item(
            "damping_ratios",
            arr1(py, modes.iter().map(|m| m.damping_ratio).collect()),
        )?;
        d.set_item(
            "damped_frequencies_hz",
            arr1(py, modes.iter().map(|m| m.damped_frequency_hz).collect()),
        )?;
        let desc: Vec<String> = modes.iter().map(|m| m.description.clone()).collect();
        d.set_item("descriptions", desc)?;
        // Energy shares as a (modes × bodies) array over the bodies named anywhere.
        let mut bodies: Vec<String> = Vec::new();
        for m in modes {
            for (b, _) in &m.energy_by_body {
                if !bodies.contains(b) {
                    bodies.push(b.clone());
                }
            }
        }
        let mut shares = vec![0.0; modes.len() * bodies.len()];
        for (i, m) in modes.iter().enumerate() {
            for (b, s) in &m.energy_by_body {
                let j = bodies.iter().position(|x| x == b).expect("listed");
                shares[i * bodies.len() + j] = *s;
            }
        }
        d.set_item("energy_bodies", bodies.clone())?;
        d.set_item(
            "energy_shares",
            PyArray1::from_vec(py, shares).reshape([modes.len(), bodies.len()])?,
        )?;
        let energy: Vec<Vec<(String, f64)>> =
            modes.iter().map(|m| m.energy_by_body.clone()).collect();
        d.set_item("energy_by_body", energy)?;
        let n = dof_names.len();
        let mut shapes = vec![Complex64::new(0.0, 0.0); n * modes.len()];
        for (k, m) in modes.iter().enumerate() {
            for (i, c) in m.shape.iter().enumerate() {
                shapes[i * modes.len() + k] = Complex64::new(c.re, c.im);
            }
        }
        d.set_item(
            "shapes",
            PyArray1::from_vec(py, shapes).reshape([n, modes.len()])?,
        )?;
        d.set_item("dof_names", dof_names)?;
        let rigid: Vec<String> = res
            .rigid_body_modes
            .iter()
            .map(|m| m.description.clone())
            .collect();
        d.set_item("rigid_body_modes", rigid)?;
        Ok(d)
    }

    /// Frequency response from `input` to `outputs` at `freqs_hz` (`emvib frf`).
    #[pyo3(signature = (input, outputs, freqs_hz, equilibrium=true))]
    fn frf<'py>(
        &self,
        py: Python<'py>,
        input: String,
        outputs: Vec<String>,
        freqs_hz: Vec<f64>,
        equilibrium: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        if freqs_hz.is_empty() || freqs_hz.iter().any(|f| !(*f > 0.0 && f.is_finite())) {
            return Err(to_py(Error::input(
                "freqs_hz",
                "needs at least one frequency, each finite and > 0",
            )));
        }
        if outputs.is_empty() {
            return Err(to_py(Error::input(
                "outputs",
                "name at least one output channel",
            )));
        }
        let m = self.model.clone();
        let inp = input.clone();
        let res = py
            .detach(move || -> Result<_, Error> {
                let (mut w, _, _) = sim::prepare(m, equilibrium)?;
                let lm = linearize(&mut w, std::slice::from_ref(&inp), &outputs)?;
                Ok(frf::frf_fast(&lm, &inp, &freqs_hz))
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("freqs_hz", arr1(py, res.freqs_hz.clone()))?;
        d.set_item("input", &res.input)?;
        d.set_item(
            "quantity",
            match res.quantity {
                emvib::linear::InputQuantity::Force => "force",
                emvib::linear::InputQuantity::Displacement => "displacement",
                emvib::linear::InputQuantity::Acceleration => "acceleration",
            },
        )?;
        d.set_item("outputs", res.outputs.clone())?;
        let h = PyDict::new(py);
        let db = PyDict::new(py);
        let ph = PyDict::new(py);
        for (o, name) in res.outputs.iter().enumerate() {
            let v: Vec<Complex64> = res.h[o]
                .iter()
                .map(|c| Complex64::new(c.re, c.im))
                .collect();
            h.set_item(name, PyArray1::from_vec(py, v))?;
            db.set_item(name, arr1(py, res.db(o)))?;
            ph.set_item(name, arr1(py, res.phase_deg(o)))?;
        }
        d.set_item("h", h)?;
        d.set_item("db", db)?;
        d.set_item("phase_deg", ph)?;
        Ok(d)
    }

    /// State space (A, B, C, D) with names (`emvib linearize`).
    #[pyo3(signature = (inputs=Vec::new(), outputs=Vec::new(), equilibrium=true))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        inputs: Vec<String>,
        outputs: Vec<String>,
        equilibrium: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = self.model.clone();
        let (s, op) = py
            .detach(move || -> Result<_, Error> {
                let (mut w, _, _) = sim::prepare(m, equilibrium)?;
                let lm = linearize(&mut w, &inputs, &outputs)?;
                let s = ss::state_space(&lm);
                let op: Vec<(String, f64)> = w
                    .model
                    .joints
                    .iter()
                    .enumerate()
                    .map(|(k, j)| (j.name.clone(), w.joint_states()[k].q[0]))
                    .collect();
                Ok((s, op))
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("A", arr2(py, &s.a))?;
        d.set_item("B", arr2(py, &s.b))?;
        d.set_item("C", arr2(py, &s.c))?;
        d.set_item("D", arr2(py, &s.d))?;
        d.set_item("state_names", s.state_names.clone())?;
        d.set_item("input_names", s.input_names.clone())?;
        d.set_item("input_quantities", s.input_quantities.clone())?;
        d.set_item("output_names", s.output_names.clone())?;
        d.set_item("operating_point", op)?;
        Ok(d)
    }
}

/// Reads a `.rrd` or CSV recording: channels with time and values, provenance.
#[pyfunction]
fn read_recording<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let p = path.clone();
    let rec = py.detach(move || recording::read(&p)).map_err(to_py)?;
    recording::to_dict(py, rec)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("EmvibError", py.get_type::<EmvibError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
