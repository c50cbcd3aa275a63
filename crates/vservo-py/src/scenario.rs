//! `vservo.Scenario`: scenario files (TOML text, a file, a Python dict or
//! a built-in name), runs with their trajectory as a dict of arrays, and
//! sweeps over initial poses.

use crate::arrays::out1;
use crate::errors::{Kind, err, scenario, sim};
use crate::geometry::PyPose;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use vservo_sim::runner::{RunOptions, RunResult, Simulation};
use vservo_sim::scenario::{Scenario, builtin};

/// A validated scenario (see `docs/scenarios.md` for the schema).
#[pyclass(name = "Scenario", module = "vservo", frozen)]
pub struct PyScenario(pub Scenario);

fn to_toml_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(obj.extract()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| err(Kind::Scenario, format!("{path}: keys must be strings")))?;
            let child = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            t.insert(key, to_toml_value(&v, &child)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(to_toml_value(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    if obj.hasattr("tolist")? {
        // numpy arrays and scalars: their Python equivalent (lists, int, float, bool)
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_toml_value(&plain, path);
        }
    }
    Err(err(Kind::Scenario, format!("{path}: unsupported value {}", obj.repr()?)))
}

fn from_toml_value<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let list = PyList::empty(py);
            for item in a {
                list.append(from_toml_value(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, item) in t {
                d.set_item(k, from_toml_value(py, item)?)?;
            }
            d.into_any()
        }
    })
}

#[pymethods]
impl PyScenario {
    /// Parses and validates TOML text; `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        Scenario::from_toml(text, origin).map(Self).map_err(scenario)
    }

    /// Reads, parses and validates a scenario file.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        Scenario::from_file(&path).map(Self).map_err(scenario)
    }

    /// From a dict with the structure of the TOML file (tables are dicts,
    /// arrays of tables are lists of dicts; numpy arrays are accepted).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let value = to_toml_value(d.as_any(), "")?;
        let text = toml::to_string(&value)
            .map_err(|e| err(Kind::Scenario, format!("dict is not representable as TOML: {e}")))?;
        Self::from_toml(&text, "<dict>")
    }

    /// A built-in scenario by name (see `builtin_names()`).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let b = builtin::get(name).ok_or_else(|| {
            err(
                Kind::Scenario,
                format!("no built-in scenario {name:?}; known: {}", builtin::names().collect::<Vec<_>>().join(", ")),
            )
        })?;
        Self::from_toml(b.text, b.name)
    }

    /// The scenario as TOML text (parses back to the same scenario).
    fn to_toml(&self) -> String {
        self.0.to_toml()
    }

    /// The scenario as a dict (the structure of the TOML file).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t: toml::Table = toml::from_str(&self.0.to_toml()).map_err(|e| err(Kind::Scenario, e.to_string()))?;
        from_toml_value(py, &toml::Value::Table(t))
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.0.name.clone()
    }

    /// The initial object pose `c_m_o`.
    #[getter]
    fn initial_pose(&self) -> PyPose {
        PyPose(self.0.initial_pose())
    }

    /// The desired object pose `cd_m_o`, when the goal is a pose (else None).
    #[getter]
    fn desired_pose(&self) -> Option<PyPose> {
        self.0.desired_pose().map(PyPose)
    }

    /// Runs the closed loop. `record=True` keeps the trajectory;
    /// `analysis=True` adds the stability margin of `L̂⁺L` per iteration;
    /// `initial_pose` replaces the scenario's `c_m_o`.
    #[pyo3(signature = (record = true, analysis = false, initial_pose = None))]
    fn run(
        &self,
        py: Python<'_>,
        record: bool,
        analysis: bool,
        initial_pose: Option<PyRef<'_, PyPose>>,
    ) -> PyResult<PyRunResult> {
        let start = initial_pose.map(|p| p.0);
        let scenario = &self.0;
        let result = py.detach(|| {
            let mut simulation = match start {
                Some(p) => Simulation::with_initial_pose(scenario, &p)?,
                None => Simulation::new(scenario)?,
            };
            simulation.run(RunOptions { record, analysis, frames_every: 0 })
        });
        Ok(PyRunResult(result.map_err(sim)?))
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.0.name)
    }
}

/// The names of the built-in scenarios.
#[pyfunction]
pub fn builtin_names() -> Vec<&'static str> {
    builtin::names().collect()
}

/// sweep(scenario, initial_poses) -> list[RunResult]: one unrecorded run
/// per initial pose `c_m_o`, run `i` with the noise of sample `i` (as
/// `vservo sweep`: each its own); the GIL is released while the runs
/// execute.
#[pyfunction]
pub fn sweep(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    initial_poses: Vec<PyRef<'_, PyPose>>,
) -> PyResult<Vec<PyRunResult>> {
    let poses: Vec<_> = initial_poses.iter().map(|p| p.0).collect();
    let s = &scenario.0;
    let results: Result<Vec<RunResult>, _> = py.detach(|| {
        poses
            .iter()
            .enumerate()
            .map(|(i, p)| {
                Simulation::builder(s)
                    .initial_pose(*p)
                    .noise_of_sample(i)
                    .build()
                    .and_then(|mut sim| sim.run(RunOptions::default()))
            })
            .collect()
    });
    Ok(results.map_err(sim)?.into_iter().map(PyRunResult).collect())
}

/// The result of a run: `outcome` (`"converged"`, `"local-minimum"`,
/// `"feature-left-image"`, `"diverged"`, `"joint-limit"`,
/// `"iteration-limit"`, `"pose-lost"`), iterations, final error and pose,
/// and the trajectory when recorded.
#[pyclass(name = "RunResult", module = "vservo", frozen)]
pub struct PyRunResult(RunResult);

#[pymethods]
impl PyRunResult {
    /// How the run ended.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.0.outcome.name()
    }
    /// True when the outcome is `"converged"`.
    #[getter]
    fn converged(&self) -> bool {
        self.0.outcome == vservo_sim::runner::Outcome::Converged
    }
    /// Number of iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.0.iterations
    }
    /// `‖e‖` at the last iteration (NaN when no iteration ran, e.g. a
    /// point behind the camera at the start: `outcome` says why).
    #[getter]
    fn final_error(&self) -> f64 {
        self.0.final_error
    }
    /// `c_m_o` (target 0) after the last motion.
    #[getter]
    fn final_c_m_o(&self) -> PyPose {
        PyPose(self.0.final_c_m_o)
    }
    /// Why the run stopped, in words.
    #[getter]
    fn message(&self) -> String {
        self.0.message.clone()
    }

    /// The recorded trajectory as a dict of arrays, one row per iteration
    /// (n rows): `iter` (n,) int64, `time` (n,), `e_norm` (n,),
    /// `commanded` and `applied` (n, 6) camera screws, `c_m_o` (n, 4, 4),
    /// `condition` (n,), `rank` (n,) int64, `stability_margin` (n,) (NaN
    /// when not analysed), `secondary_cost` (n,) (NaN without one), `s`
    /// and `e` (n, k), `q` (n, m) and `q_dot` (n, m') (0 columns for a free
    /// camera). None when not recorded.
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(rec) = &self.0.recording else { return Ok(None) };
        let n = rec.len();
        let (k, m, mi) = (rec.task_dim(), rec.joint_count(), rec.input_count());
        let mut it = Vec::with_capacity(n);
        let mut rank = Vec::with_capacity(n);
        let (mut time, mut en, mut cond, mut stab, mut sec) = (vec![], vec![], vec![], vec![], vec![]);
        let (mut cmd, mut app, mut pose): (Vec<f64>, Vec<f64>, Vec<f64>) = (vec![], vec![], vec![]);
        let (mut s, mut e, mut q, mut qd): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) = (vec![], vec![], vec![], vec![]);
        for r in rec.iter() {
            it.push(r.row.iter as i64);
            rank.push(r.row.rank as i64);
            time.push(r.row.time);
            en.push(r.row.e_norm);
            cond.push(r.row.condition);
            stab.push(r.row.stability_margin.unwrap_or(f64::NAN));
            sec.push(r.row.secondary_cost.unwrap_or(f64::NAN));
            cmd.extend(r.row.commanded.iter());
            app.extend(r.row.applied.iter());
            let h = r.row.c_m_o.to_homogeneous();
            for i in 0..4 {
                for j in 0..4 {
                    pose.push(h[(i, j)]);
                }
            }
            s.extend_from_slice(r.s);
            e.extend_from_slice(r.e);
            q.extend_from_slice(r.q);
            qd.extend_from_slice(r.q_dot);
        }
        let d = PyDict::new(py);
        d.set_item("iter", PyArray1::from_vec(py, it))?;
        d.set_item("time", out1(py, &time))?;
        d.set_item("e_norm", out1(py, &en))?;
        d.set_item("commanded", PyArray1::from_vec(py, cmd).reshape([n, 6])?)?;
        d.set_item("applied", PyArray1::from_vec(py, app).reshape([n, 6])?)?;
        d.set_item("c_m_o", PyArray1::from_vec(py, pose).reshape([n, 4, 4])?)?;
        d.set_item("condition", out1(py, &cond))?;
        d.set_item("rank", PyArray1::from_vec(py, rank))?;
        d.set_item("stability_margin", out1(py, &stab))?;
        d.set_item("secondary_cost", out1(py, &sec))?;
        d.set_item("s", PyArray1::from_vec(py, s).reshape([n, k])?)?;
        d.set_item("e", PyArray1::from_vec(py, e).reshape([n, k])?)?;
        d.set_item("q", PyArray1::from_vec(py, q).reshape([n, m])?)?;
        d.set_item("q_dot", PyArray1::from_vec(py, qd).reshape([n, mi])?)?;
        Ok(Some(d))
    }

    /// The trajectory CSV (the CLI's `trajectory.csv`), None when not recorded.
    fn trajectory_csv(&self) -> Option<String> {
        self.0.recording.as_ref().map(|r| r.trajectory_csv())
    }

    fn __repr__(&self) -> String {
        format!(
            "RunResult(outcome={:?}, iterations={}, final_error={:.3e})",
            self.0.outcome.name(),
            self.0.iterations,
            self.0.final_error
        )
    }
}
