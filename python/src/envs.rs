//! The environment classes: `Shared` (a built configuration), `Env` (one instance, its own
//! renderers) and `VecEnv` (n instances stepped on Rust worker threads with auto-reset, the GIL
//! released while they run).

use crate::convert::{self, value_error};
use crate::spec::{EnvSpec, Overrides};
use griplimit::env::{self as genv, Info, Observation};
use griplimit::render::{RenderConfig, Renderer};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use std::sync::Arc;

/// A Python object (dict of field → value) as overrides; values pass through JSON, so a field
/// gets exactly what TOML would give it, and unknown fields are errors of the Rust parser.
pub fn overrides(json: &str, what: &str) -> PyResult<Overrides> {
    let v: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| value_error(format!("{what}: not a JSON object: {e}")))?;
    let serde_json::Value::Object(m) = v else {
        return Err(value_error(format!("{what}: expected a dict of field -> value")));
    };
    m.into_iter()
        .map(|(k, v)| {
            let t = toml::Value::try_from(&v).map_err(|e| {
                value_error(format!("{what}: field `{k}`: {v} has no TOML value ({e})"))
            })?;
            Ok((k, t))
        })
        .collect()
}

/// A built configuration: track, car, stepping, `[env]` and `[reward]`, shared by the instances.
#[pyclass(frozen, module = "griplimit._griplimit")]
pub struct Shared {
    pub inner: Arc<genv::Shared>,
}

#[pymethods]
impl Shared {
    /// `run`: a run file's path or `bundled:configs/train/NAME.toml`; `env`, `reward`: JSON
    /// objects of `[env]` / `[reward]` fields to set; `car`: JSON object of dotted car-file keys.
    #[new]
    fn new(run: &str, env: &str, reward: &str, car: &str) -> PyResult<Self> {
        let spec = EnvSpec {
            run: run.to_string(),
            env: overrides(env, "env")?,
            reward: overrides(reward, "reward")?,
            car: overrides(car, "car")?,
        };
        Ok(Self { inner: spec.build().map_err(value_error)? })
    }

    /// Shape of one observation: `[frame_stack, height, width]` (pixels) or `[state_len]`.
    #[getter]
    fn observation_shape(&self) -> Vec<usize> {
        self.inner.observation_space().shape
    }

    /// `uint8` (pixels) or `float32` (state).
    #[getter]
    fn observation_dtype(&self) -> &'static str {
        match self.inner.observation_space().dtype {
            "u8" => "uint8",
            _ => "float32",
        }
    }

    #[getter]
    fn observation_bounds(&self) -> (f64, f64) {
        let s = self.inner.observation_space();
        (s.low, s.high)
    }

    /// Episodes are truncated after this many control steps.
    #[getter]
    fn max_steps(&self) -> u64 {
        self.inner.env.max_steps
    }

    /// The control step, s (1/20 s in the paper's setting).
    #[getter]
    fn control_dt_s(&self) -> f64 {
        self.inner.sim.control_dt_s()
    }

    #[getter]
    fn track_name(&self) -> String {
        self.inner.track.name.clone()
    }

    #[getter]
    fn track_length_m(&self) -> f64 {
        self.inner.track.length_m
    }

    /// The baseline driver's lap time, s (the time-difference reward's reference).
    #[getter]
    fn reference_lap_time_s(&self) -> f64 {
        self.inner.reference_lap_time_s()
    }

    /// Number of instances the `[env]` table asks for (a vector env's default size).
    #[getter]
    fn instances(&self) -> usize {
        self.inner.env.instances
    }

    /// Worker threads a vector env uses (`[env] threads`, 0 = one per core).
    #[getter]
    fn worker_threads(&self) -> usize {
        self.inner.env.worker_threads()
    }

    /// `pixels` or `state`.
    #[getter]
    fn observation(&self) -> &'static str {
        match self.inner.env.observation {
            genv::ObservationKind::Pixels => "pixels",
            genv::ObservationKind::State => "state",
        }
    }
}

/// An action from Python: two finite reals (clipped to [−1, 1] by the env, and penalised).
fn action(a: (f64, f64), index: Option<usize>) -> PyResult<[f64; 2]> {
    let a = [a.0, a.1];
    for (k, x) in a.iter().enumerate() {
        if !x.is_finite() {
            let at = index.map(|i| format!("instance {i}: ")).unwrap_or_default();
            return Err(value_error(format!(
                "{at}action[{k}] is {x}: expected finite values (throttle/brake, steering) in [-1, 1]"
            )));
        }
    }
    Ok(a)
}

/// One environment instance with its own camera (pixels) and, for `render`, a people's RGB camera.
#[pyclass(module = "griplimit._griplimit")]
pub struct Env {
    env: genv::Env,
    shape: Vec<usize>,
    people: Option<Renderer>,
}

#[pymethods]
impl Env {
    #[new]
    fn new(shared: &Shared) -> PyResult<Self> {
        let s = shared.inner.clone();
        let shape = s.observation_space().shape;
        Ok(Self { env: genv::Env::new(s, 0).map_err(value_error)?, shape, people: None })
    }

    /// Starts an episode (`seed`: reseeds the instance's generator; None continues it); returns
    /// (observation, info).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyTuple>> {
        let env = &mut self.env;
        let (obs, info) = py.detach(|| env.reset(seed)).map_err(value_error)?;
        let obs = convert::observation(py, obs, &self.shape)?;
        (obs, convert::info(py, &info)?).into_pyobject(py)
    }

    /// One control step; returns (observation, reward, terminated, truncated, info).
    fn step<'py>(&mut self, py: Python<'py>, a: (f64, f64)) -> PyResult<Bound<'py, PyTuple>> {
        let a = action(a, None)?;
        let env = &mut self.env;
        let r = py.detach(|| env.step(a)).map_err(value_error)?;
        let obs = convert::observation(py, r.observation, &self.shape)?;
        (obs, r.reward, r.terminated, r.truncated, convert::info(py, &r.info)?).into_pyobject(py)
    }

    /// The camera's view in colour, `height` x `width` x 3 bytes: what a person sees.
    #[pyo3(signature = (width=336, height=336))]
    fn render_rgb<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
            return Err(value_error(format!(
                "render size {width}x{height}: expected 16 to 4096 pixels a side"
            )));
        }
        let track = self.env.core.shared.track.clone();
        let stale = self
            .people
            .as_ref()
            .is_some_and(|r| r.config.width != width || r.config.height != height);
        if self.people.is_none() || stale {
            self.people = Some(
                Renderer::new(&track, RenderConfig::people(width, height)).map_err(value_error)?,
            );
        }
        let pose = self.env.core.camera_pose();
        let r = self.people.as_mut().expect("created above");
        let rgb = py.detach(|| r.render(&[pose])).map_err(value_error)?;
        convert::observation(py, Observation::Pixels(rgb), &[height as usize, width as usize, 3])
    }
}

/// `n` instances with auto-reset, stepped on Rust worker threads. Same-step autoreset: an instance
/// whose episode ended returns the next episode's first observation and reset info, and the ended
/// episode's last observation and info beside them; next-step: the next step resets it.
#[pyclass(module = "griplimit._griplimit")]
pub struct VecEnv {
    env: genv::VecEnv,
    shape: Vec<usize>,
}

#[pymethods]
impl VecEnv {
    /// `threads`: worker threads (None: the `[env]` table's setting); `autoreset`: `same_step` or
    /// `next_step` (Gymnasium's modes).
    #[new]
    #[pyo3(signature = (shared, n, threads=None, autoreset="same_step"))]
    fn new(shared: &Shared, n: usize, threads: Option<usize>, autoreset: &str) -> PyResult<Self> {
        if n == 0 {
            return Err(value_error("num_envs: expected at least 1"));
        }
        let mode = match autoreset {
            "same_step" => genv::AutoReset::SameStep,
            "next_step" => genv::AutoReset::NextStep,
            other => {
                return Err(value_error(format!(
                    "autoreset_mode `{other}`: expected same_step or next_step"
                )));
            }
        };
        let s = shared.inner.clone();
        let threads = threads.unwrap_or_else(|| s.env.worker_threads()).max(1);
        let shape = s.observation_space().shape;
        let mut env = genv::VecEnv::new(s, n, threads).map_err(value_error)?;
        env.set_autoreset(mode);
        Ok(Self { env, shape })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.env.len()
    }

    #[getter]
    fn workers(&self) -> usize {
        self.env.workers()
    }

    /// Resets every instance, instance i with `seed + i`; returns (observations, info columns).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyTuple>> {
        let env = &mut self.env;
        let (obs, infos): (Vec<Observation>, Vec<Info>) =
            py.detach(|| env.reset(seed)).map_err(value_error)?.into_iter().unzip();
        let cols = convert::info_columns(py, &infos.iter().collect::<Vec<_>>())?;
        let obs = convert::observations(py, obs.into_iter(), &self.shape)?;
        (obs, cols).into_pyobject(py)
    }

    /// Steps every instance with its row of `actions` (n x 2 float64); returns (observations,
    /// rewards, terminated, truncated, info columns, finals) where `finals` lists, for each
    /// instance whose episode ended, (index, final observation, final info dict).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.env.len();
        let view = actions.as_array();
        if view.shape() != [n, 2] {
            return Err(value_error(format!(
                "actions: expected shape ({n}, 2), got {:?}",
                view.shape()
            )));
        }
        let acts: Vec<[f64; 2]> = (0..n)
            .map(|i| action((view[[i, 0]], view[[i, 1]]), Some(i)))
            .collect::<PyResult<_>>()?;
        let env = &mut self.env;
        let mut results = py.detach(|| env.step(&acts)).map_err(value_error)?;
        let finals = PyList::empty(py);
        for (i, r) in results.iter_mut().enumerate() {
            if let Some(first) = r.info.reset_sample.take() {
                let last = r.info.final_observation.take().expect("an ended episode has one");
                let final_info = convert::info(py, &r.info)?;
                finals.append((i, convert::observation(py, last, &self.shape)?, final_info))?;
                r.info = Info::at_start(first);
            }
        }
        let infos: Vec<&Info> = results.iter().map(|r| &r.info).collect();
        let cols = convert::info_columns(py, &infos)?;
        let rewards: Vec<f64> = results.iter().map(|r| r.reward).collect();
        let terminated: Vec<bool> = results.iter().map(|r| r.terminated).collect();
        let truncated: Vec<bool> = results.iter().map(|r| r.truncated).collect();
        let obs =
            convert::observations(py, results.into_iter().map(|r| r.observation), &self.shape)?;
        let out: [Bound<'py, PyAny>; 6] = [
            obs,
            numpy::IntoPyArray::into_pyarray(rewards, py).into_any(),
            numpy::PyArray1::from_slice(py, &terminated).into_any(),
            numpy::PyArray1::from_slice(py, &truncated).into_any(),
            cols.into_any(),
            finals.into_any(),
        ];
        PyTuple::new(py, out)
    }
}
