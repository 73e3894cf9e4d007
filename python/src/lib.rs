//! `slosh._slosh`: the engine's vector environment, evaluation and environment benchmark for
//! Python. The Gymnasium classes around it live in `python/slosh/`; this module only moves
//! arrays across (whole numpy arrays, no per-element Python work) and releases the GIL while
//! the tanks step.
//!
//! Errors: bad input (a case that does not parse, an unknown case key, actions of the wrong
//! shape or not finite) raises `ValueError`; a failure of the engine (a warm-up that blows up,
//! no GPU adapter) raises `slosh.SloshError`. Both carry the message the CLI prints. A panic
//! inside the engine is caught here and raised as `SloshError`, never unwound into Python.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use slosh::batch::Backend;
use slosh::case::{Case, BUILTIN_CASES};
use slosh::env::eval::{comparison_table, eval_many_on, EvalOptions};
use slosh::env::policy::{Policy, PolicyContext};
use slosh::env::vec_env::check_actions;
use slosh::env::{EnvOptions, Step, TankVecEnv, VecEnv};
use slosh::gpu::GpuRuntime;

pyo3::create_exception!(
    _slosh,
    SloshError,
    PyRuntimeError,
    "A failure of the slosh engine: a warm-up or a run that blew up, no GPU adapter, ..."
);

/// The engine's error as `SloshError`, its causes joined as the CLI prints them.
fn engine_error(e: anyhow::Error) -> PyErr {
    SloshError::new_err(format!("{e:#}"))
}

/// Bad input as `ValueError`, with the engine's message.
fn input_error(e: impl Into<anyhow::Error>) -> PyErr {
    PyValueError::new_err(format!("{:#}", e.into()))
}

/// Runs `f`, turning a panic into `SloshError` (nothing unwinds into Python).
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| Err(panic_error(payload)))
}

fn panic_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("a panic");
    SloshError::new_err(format!("internal error in the slosh engine: {what}"))
}

/// The case: a file, the name of a shipped case, TOML text, or the built-in default.
fn load_case(case: Option<PathBuf>, case_toml: Option<&str>) -> PyResult<Case> {
    match (case, case_toml) {
        (Some(_), Some(_)) => Err(PyValueError::new_err("give `case` or `case_toml`, not both")),
        (Some(path), None) => Case::load_or_builtin(&path).map_err(input_error),
        (None, Some(text)) => Case::from_toml_str(text).map_err(input_error),
        (None, None) => Ok(Case::default_case()),
    }
}

/// The GPU runtime for `backend`, or `None` for the CPU.
fn runtime(backend: &str, adapter: Option<&str>) -> PyResult<Option<Arc<GpuRuntime>>> {
    match backend {
        "cpu" => {
            if adapter.is_some() {
                return Err(PyValueError::new_err("`adapter` needs backend=\"gpu\""));
            }
            Ok(None)
        }
        "gpu" => GpuRuntime::new(adapter).map(Some).map_err(|e| engine_error(e.into())),
        other => {
            Err(PyValueError::new_err(format!("unknown backend `{other}`: use \"cpu\" or \"gpu\"")))
        }
    }
}

/// Actions as a numpy array of shape `(n,)` or `(n, 1)`, one per tank, checked as the engine
/// checks them, and finite (values outside `[-1, 1]` are clipped and reported by the step).
fn actions_from(actions: &PyReadonlyArrayDyn<'_, f32>, n: usize) -> PyResult<Vec<Vec<f32>>> {
    let shape = actions.shape();
    let fits = matches!(shape, [m] if *m == n) || matches!(shape, [m, 1] if *m == n);
    if !fits {
        return Err(PyValueError::new_err(format!(
            "actions of shape {shape:?} for {n} tanks: expected shape ({n}, 1) or ({n},), one \
             value in [-1, 1] per tank"
        )));
    }
    let out: Vec<Vec<f32>> = actions.as_array().iter().map(|&a| vec![a]).collect();
    check_actions(&out, n).map_err(input_error)?;
    // The engine applies a NaN action as 0 and flags it clipped (a learner's slip must not stop
    // a training run); from Python it is refused: it is almost always a bug upstream.
    if let Some((k, a)) = out.iter().enumerate().find(|(_, a)| !a[0].is_finite()) {
        return Err(PyValueError::new_err(format!(
            "action {k} is {}: actions must be finite numbers in [-1, 1]",
            a[0]
        )));
    }
    Ok(out)
}

/// N tanks of one case on either backend: the engine's `VecEnv` (automatic reset in the same
/// step, blow-ups reset their tank), as numpy arrays.
#[pyclass(module = "slosh._slosh")]
struct RawVecEnv {
    env: Mutex<TankVecEnv>,
    #[pyo3(get)]
    num_envs: usize,
    #[pyo3(get)]
    observation_len: usize,
    /// "cpu" or "gpu".
    #[pyo3(get)]
    backend: String,
    /// `name (backend)` of the GPU adapter (GPU backend only).
    #[pyo3(get)]
    adapter: Option<String>,
    #[pyo3(get)]
    case_name: String,
    /// The baffle's mode as the case file writes it (`moving_elastic`, ...), or "none".
    #[pyo3(get)]
    baffle_mode: String,
    #[pyo3(get)]
    episode_actions: usize,
    /// Excitation frequency (Hz) and water depth (m) of the case.
    #[pyo3(get)]
    frequency: f64,
    #[pyo3(get)]
    depth: f64,
    #[pyo3(get)]
    fluid_particles: usize,
}

#[pymethods]
impl RawVecEnv {
    #[new]
    #[pyo3(signature = (case=None, case_toml=None, num_envs=1, backend="cpu", adapter=None,
        cache_dir=None, episode_actions=200, progress=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        case: Option<PathBuf>,
        case_toml: Option<&str>,
        num_envs: usize,
        backend: &str,
        adapter: Option<&str>,
        cache_dir: Option<PathBuf>,
        episode_actions: usize,
        progress: bool,
    ) -> PyResult<Self> {
        let case = load_case(case, case_toml)?;
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        if episode_actions == 0 {
            return Err(PyValueError::new_err("episode_actions must be at least 1"));
        }
        let gpu = runtime(backend, adapter)?;
        let adapter =
            gpu.as_ref().map(|r| format!("{} ({})", r.ctx.adapter.name, r.ctx.adapter.backend));
        let options = EnvOptions {
            num_envs,
            cache_dir: cache_dir.unwrap_or_else(|| PathBuf::from("cache")),
            episode_actions,
            show_progress: progress,
            ..EnvOptions::default()
        };
        // The warm start may be computed here (minutes on the coarse case).
        let (env, particles) = py.detach(|| {
            guarded(|| {
                let backend = gpu.map_or(Backend::Cpu, Backend::gpu);
                let env = TankVecEnv::on(&backend, &case, options).map_err(engine_error)?;
                let n = env.batch().describe().fluid_particles / num_envs;
                Ok((env, n))
            })
        })?;
        Ok(Self {
            num_envs: env.num_envs(),
            observation_len: env.observation_len(),
            env: Mutex::new(env),
            backend: backend.to_string(),
            adapter,
            case_name: case.name.clone(),
            baffle_mode: case.baffle.as_ref().map_or("none".into(), |b| b.mode.to_string()),
            episode_actions,
            frequency: case.excitation.frequency,
            depth: case.fluid.depth,
            fluid_particles: particles,
        })
    }

    /// Restarts every tank from its warm start; the first observations, shape `(n, obs_len)`.
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        let mut guard = self.env.lock().map_err(|_| poisoned())?;
        let env: &mut TankVecEnv = &mut guard;
        let obs = py.detach(|| guarded(|| env.reset(seed).map_err(engine_error)))?;
        shaped(py, obs.concat(), &[self.num_envs, self.observation_len])
    }

    /// One action interval of every tank. Returns `(obs, reward, terminated, truncated,
    /// final_obs, has_final_obs, info)`: `obs` after an automatic reset is the new episode's
    /// first; `final_obs[k]` is tank k's last observation where `has_final_obs[k]` (its episode
    /// ended with a valid state), NaN elsewhere; `info` holds arrays (see `python/slosh/env.py`).
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let actions = actions_from(&actions, self.num_envs)?;
        let mut guard = self.env.lock().map_err(|_| poisoned())?;
        let env: &mut TankVecEnv = &mut guard;
        let steps = py.detach(|| guarded(|| env.step(&actions).map_err(engine_error)))?;
        step_tuple(py, &steps, self.observation_len)
    }

    /// The expert's actions for the coming interval, shape `(n, 1)`, or `None` where the case's
    /// baffle has no expert (a fixed baffle, active strain).
    fn expert_actions<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArrayDyn<f32>>>> {
        let env = self.env.lock().map_err(|_| poisoned())?;
        let n = self.num_envs;
        env.expert_actions().map(|a| shaped(py, a.concat(), &[n, 1])).transpose()
    }

    /// For tests: plants a blow-up in CPU tank `k` (its speed guard far below the sloshing's
    /// speeds, as the engine's own test does), so that its next step trips the guard.
    fn _plant_blow_up(&self, k: usize) -> PyResult<()> {
        let mut env = self.env.lock().map_err(|_| poisoned())?;
        if self.backend != "cpu" {
            return Err(PyValueError::new_err("plants blow-ups on the CPU backend only"));
        }
        if k >= self.num_envs {
            return Err(PyValueError::new_err(format!("no tank {k}")));
        }
        let batch = env.batch_mut();
        let mut sim = batch.read_state().map_err(|e| engine_error(e.into()))?[k].clone();
        sim.params.u_ref = 1e-3;
        batch.write_state(k, &sim).map_err(|e| engine_error(e.into()))
    }
}

/// What [`rollout`] keeps: the first observations and every step of every tank.
struct Rollout {
    first: Vec<Vec<f32>>,
    steps: Vec<Vec<Step>>,
}

/// The engine's CPU env stepped through `actions` (row-major `(T, n)`) after `reset(seed)`.
fn rollout(
    case: &Case,
    options: EnvOptions,
    seed: u64,
    actions: &[f32],
    n: usize,
) -> anyhow::Result<Rollout> {
    let mut env = TankVecEnv::new(case, options)?;
    let first = env.reset(seed)?;
    let mut steps = Vec::new();
    for row in actions.chunks(n) {
        let a: Vec<Vec<f32>> = row.iter().map(|&x| vec![x]).collect();
        steps.push(env.step(&a)?);
    }
    Ok(Rollout { first, steps })
}

/// `values` as an array of shape `dims`.
fn shaped<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    dims: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    numpy::ndarray::ArrayD::from_shape_vec(dims, values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| SloshError::new_err(format!("internal error: {e}")))
}

/// The reference the parity test compares the Python env with: the engine's CPU `VecEnv`
/// stepped in Rust through `actions` (shape `(T, N)`) after `reset(seed)`, every result kept
/// in Rust and turned into arrays at the end. Returns a dict of `first_obs (N, L)`,
/// `obs (T, N, L)`, `reward (T, N)`, `terminated`, `truncated`, `has_final_obs (T, N)` and
/// `final_obs (T, N, L)` (NaN where none).
#[pyfunction]
#[pyo3(signature = (actions, seed, case=None, case_toml=None, cache_dir=None, episode_actions=200))]
fn reference_rollout<'py>(
    py: Python<'py>,
    actions: PyReadonlyArrayDyn<'py, f32>,
    seed: u64,
    case: Option<PathBuf>,
    case_toml: Option<&str>,
    cache_dir: Option<PathBuf>,
    episode_actions: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let case = load_case(case, case_toml)?;
    let shape = actions.shape().to_vec();
    let [t, n] = shape[..] else {
        return Err(PyValueError::new_err("actions of shape (T, N)"));
    };
    let actions: Vec<f32> = actions.as_array().iter().copied().collect();
    let options = EnvOptions {
        num_envs: n,
        cache_dir: cache_dir.unwrap_or_else(|| PathBuf::from("cache")),
        episode_actions,
        show_progress: false,
        ..EnvOptions::default()
    };
    let Rollout { first, steps } =
        py.detach(|| guarded(|| rollout(&case, options, seed, &actions, n).map_err(engine_error)))?;
    let l = first[0].len();
    let all = || steps.iter().flatten();
    let finals = all().flat_map(|s| s.final_obs.clone().unwrap_or_else(|| vec![f32::NAN; l]));
    let out = PyDict::new(py);
    out.set_item("first_obs", shaped(py, first.concat(), &[n, l])?)?;
    out.set_item("obs", shaped(py, all().flat_map(|s| s.obs.clone()).collect(), &[t, n, l])?)?;
    out.set_item("final_obs", shaped(py, finals.collect(), &[t, n, l])?)?;
    out.set_item("reward", shaped(py, all().map(|s| s.reward).collect(), &[t, n])?)?;
    out.set_item("terminated", shaped(py, all().map(|s| s.terminated).collect(), &[t, n])?)?;
    out.set_item("truncated", shaped(py, all().map(|s| s.truncated).collect(), &[t, n])?)?;
    let has_final = all().map(|s| s.final_obs.is_some()).collect();
    out.set_item("has_final_obs", shaped(py, has_final, &[t, n])?)?;
    Ok(out)
}

fn poisoned() -> PyErr {
    SloshError::new_err("the environment is unusable: an earlier call panicked while stepping it")
}

/// A step of all tanks as the tuple `RawVecEnv.step` returns.
fn step_tuple<'py>(py: Python<'py>, steps: &[Step], len: usize) -> PyResult<Bound<'py, PyTuple>> {
    let n = steps.len();
    let mut obs = Vec::with_capacity(n * len);
    let mut final_obs = vec![f32::NAN; n * len];
    let mut has_final = Vec::with_capacity(n);
    for (k, s) in steps.iter().enumerate() {
        obs.extend_from_slice(&s.obs);
        if let Some(f) = &s.final_obs {
            final_obs[k * len..(k + 1) * len].copy_from_slice(f);
        }
        has_final.push(s.final_obs.is_some());
    }
    let column = |f: &dyn Fn(&Step) -> f64| Array1::from_iter(steps.iter().map(f)).into_pyarray(py);
    let flag = |f: &dyn Fn(&Step) -> bool| Array1::from_iter(steps.iter().map(f)).into_pyarray(py);
    let info = PyDict::new(py);
    info.set_item("eta_l", column(&|s| s.info.eta_l))?;
    info.set_item("eta_r", column(&|s| s.info.eta_r))?;
    info.set_item("command", column(&|s| s.info.command))?;
    info.set_item("base_displacement", column(&|s| s.info.base_displacement))?;
    info.set_item("action_clipped", flag(&|s| s.info.action_clipped))?;
    info.set_item("command_clipped", flag(&|s| s.info.command_clipped))?;
    info.set_item("base_clipped", flag(&|s| s.info.base_clipped))?;
    info.set_item("blow_up", flag(&|s| s.info.blow_up.is_some()))?;
    let messages: Vec<Option<&str>> = steps.iter().map(|s| s.info.blow_up.as_deref()).collect();
    info.set_item("blow_up_message", messages)?;
    let items: Vec<Bound<'py, PyAny>> = vec![
        shaped(py, obs, &[n, len])?.into_any(),
        Array1::from_iter(steps.iter().map(|s| s.reward)).into_pyarray(py).into_any(),
        flag(&|s| s.terminated).into_any(),
        flag(&|s| s.truncated).into_any(),
        shaped(py, final_obs, &[n, len])?.into_any(),
        Array1::from_vec(has_final).into_pyarray(py).into_any(),
        info.into_any(),
    ];
    PyTuple::new(py, items)
}

/// A policy written in Python: `act(obs, ctx) -> float`, called with the GIL held. An exception
/// it raises is kept and the evaluation stopped (see [`evaluate`]).
struct PyPolicy {
    label: String,
    act: Py<PyAny>,
    failure: Arc<Mutex<Option<PyErr>>>,
}

/// The payload an evaluation unwinds with when a Python policy failed.
struct PolicyFailed;

impl Policy for PyPolicy {
    fn name(&self) -> &str {
        &self.label
    }

    fn act(&mut self, obs: &[f32], ctx: &PolicyContext) -> f32 {
        let outcome = Python::attach(|py| -> PyResult<f64> {
            let context = PyDict::new(py);
            context.set_item("time", ctx.time)?;
            context.set_item("control_time", ctx.control_time)?;
            context.set_item("command", ctx.command)?;
            let obs = PyArray1::from_slice(py, obs);
            let a: f64 = self.act.bind(py).call1((obs, context))?.extract()?;
            if !a.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "policy `{}` returned {a}: actions must be finite numbers in [-1, 1]",
                    self.label
                )));
            }
            Ok(a)
        });
        match outcome {
            Ok(a) => a as f32,
            Err(e) => {
                *self.failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                // Not a panic: no hook runs; `evaluate` catches it and raises the kept error.
                resume_unwind(Box::new(PolicyFailed))
            }
        }
    }
}

/// Evaluates policies as `slosh eval` does: every policy's run and one uncontrolled run from
/// the same warm start, `actions` actions each, compared by `η_mean` over the last `periods`
/// excitation periods. `policies` are `(label, policy)` with policy `"none"`, `"expert"` or a
/// Python callable `act(obs, ctx) -> float`. Returns `([(label, report as JSON)], table)`.
#[pyfunction]
#[pyo3(signature = (policies, case=None, case_toml=None, actions=400, periods=10, backend="cpu",
    adapter=None, cache_dir=None, progress=true))]
#[allow(clippy::too_many_arguments)]
fn evaluate(
    py: Python<'_>,
    policies: Vec<(String, Bound<'_, PyAny>)>,
    case: Option<PathBuf>,
    case_toml: Option<&str>,
    actions: usize,
    periods: usize,
    backend: &str,
    adapter: Option<&str>,
    cache_dir: Option<PathBuf>,
    progress: bool,
) -> PyResult<(Vec<(String, String)>, String)> {
    let case = load_case(case, case_toml)?;
    if policies.is_empty() {
        return Err(PyValueError::new_err("give at least one policy"));
    }
    let gpu = runtime(backend, adapter)?;
    let failure = Arc::new(Mutex::new(None));
    let mut boxed: Vec<Box<dyn Policy>> = Vec::new();
    for (label, p) in &policies {
        if let Ok(name) = p.extract::<String>() {
            boxed.push(slosh::env::policy::from_arg(&name, &case, None).map_err(input_error)?);
        } else if p.is_callable() {
            boxed.push(Box::new(PyPolicy {
                label: label.clone(),
                act: p.clone().unbind(),
                failure: failure.clone(),
            }));
        } else {
            return Err(PyValueError::new_err(format!(
                "policy `{label}`: give \"none\", \"expert\" or a callable act(obs, ctx) -> float"
            )));
        }
    }
    let options = EvalOptions {
        actions,
        periods,
        cache_dir: cache_dir.unwrap_or_else(|| PathBuf::from("cache")),
        show_progress: progress,
        ..EvalOptions::default()
    };
    let said = std::sync::atomic::AtomicUsize::new(0);
    let outcome = py.detach(|| {
        let mut list: Vec<(&mut dyn Policy, Option<PathBuf>)> =
            boxed.iter_mut().map(|p| (p.as_mut() as &mut dyn Policy, None)).collect();
        catch_unwind(AssertUnwindSafe(|| {
            eval_many_on(gpu.as_ref(), &case, &mut list, &options, |done, total| {
                // A line at every tenth of the work (the engine's bars are for terminals).
                let tenth = (10 * done).checked_div(total).unwrap_or(0);
                if progress && tenth > said.swap(tenth, std::sync::atomic::Ordering::Relaxed) {
                    eprintln!("evaluate {}: {done}/{total} actions", case.name);
                }
            })
        }))
    });
    let reports = match outcome {
        Ok(r) => r.map_err(engine_error)?,
        Err(payload) => {
            let kept = failure.lock().unwrap_or_else(|p| p.into_inner()).take();
            return Err(kept.unwrap_or_else(|| panic_error(payload)));
        }
    };
    let labelled: Vec<(&str, &slosh::env::eval::EvalReport)> =
        policies.iter().map(|(l, _)| l.as_str()).zip(&reports).collect();
    let table = comparison_table(&case.name, &labelled);
    let json = labelled
        .iter()
        .map(|(l, r)| serde_json::to_string(r).map(|j| (l.to_string(), j)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| engine_error(e.into()))?;
    Ok((json, table))
}

/// `slosh bench --env` for one batch size: the Rust env's throughput on these tanks, as JSON
/// (`env_steps_per_s`, `wall_time_s`, ...), timed exactly as the CLI times it (actions 0 after
/// one untimed step).
#[pyfunction]
#[pyo3(signature = (case=None, case_toml=None, num_envs=1, steps=20, backend="cpu", adapter=None,
    cache_dir=None))]
#[allow(clippy::too_many_arguments)]
fn bench_env(
    py: Python<'_>,
    case: Option<PathBuf>,
    case_toml: Option<&str>,
    num_envs: usize,
    steps: usize,
    backend: &str,
    adapter: Option<&str>,
    cache_dir: Option<PathBuf>,
) -> PyResult<String> {
    let case = load_case(case, case_toml)?;
    let gpu = runtime(backend, adapter)?;
    let options = EnvOptions {
        cache_dir: cache_dir.unwrap_or_else(|| PathBuf::from("cache")),
        ..EnvOptions::default()
    };
    let report = py.detach(|| {
        guarded(|| {
            slosh::env::bench::bench_env(&case, num_envs, steps, &options, gpu)
                .map_err(engine_error)
        })
    })?;
    serde_json::to_string(&report).map_err(|e| engine_error(e.into()))
}

/// The names of the shipped cases (`case="baseline_medium"`, ...).
#[pyfunction]
fn shipped_cases() -> Vec<&'static str> {
    BUILTIN_CASES.iter().map(|(name, _)| *name).collect()
}

#[pymodule]
fn _slosh(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RawVecEnv>()?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(bench_env, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_cases, m)?)?;
    m.add_function(wrap_pyfunction!(reference_rollout, m)?)?;
    m.add("SloshError", m.py().get_type::<SloshError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
