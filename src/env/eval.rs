//! `slosh eval`: the uncontrolled and the controlled run from the same warm start, 400 actions
//! each, compared by `η_mean` (docs/method.md §4) as the sloshing-control literature reports it;
//! the time series as CSV and PNG plots; and the frequency/depth sweep.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use serde::Serialize;

use crate::analysis::{
    coefficient_of_variation, eta_mean, period_amplitudes, period_first_harmonics,
};
use crate::case::Case;
use crate::output::csv::CsvWriter;
use crate::output::plot::{line_chart, Series};

mod cache;
mod sweep;
use cache::{load_run, run_cache_path, store_run, Run};
pub use sweep::{sweep_table, sweep_variants, SweepRow};

use super::policy::{NoPolicy, Policy};
use super::tank::{TraceSample, ACTION_INTERVAL, EVAL_ACTIONS};
use super::vec_env::prototype;
use super::{EnvOptions, TankVecEnv, TracedVecEnv, VecEnv};
use crate::batch::Backend;
use crate::gpu::GpuRuntime;

/// How an evaluation runs.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalOptions {
    /// Actions per run (default: 400 = 20 s).
    pub actions: usize,
    /// Excitation periods averaged in `η_mean`, the last ones of the run (default: 10).
    pub periods: usize,
    /// Warm-start cache folder (default: `cache`).
    pub cache_dir: PathBuf,
    /// Where CSV series, plots and the summary go (default: none written).
    pub out: Option<PathBuf>,
    /// Show progress bars (default: true).
    pub show_progress: bool,
    /// Actions of a training episode (default: 200, docs/method.md §5), for the reports' episode
    /// returns.
    pub episode_actions: usize,
}

impl Default for EvalOptions {
    fn default() -> Self {
        Self {
            actions: EVAL_ACTIONS,
            periods: 10,
            cache_dir: PathBuf::from("cache"),
            out: None,
            show_progress: true,
            episode_actions: super::tank::EPISODE_ACTIONS,
        }
    }
}

/// The printed result of one evaluation.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EvalReport {
    /// `η_mean` of the left gauge (m) without and with control over the last `periods` periods.
    pub eta_mean_uncontrolled: f64,
    pub eta_mean_controlled: f64,
    /// `1 - η_mean,controlled / η_mean,uncontrolled`.
    pub reduction: f64,
    /// The mean of the left gauge's first-harmonic amplitudes of `η_l - d` over the same periods
    /// (m; spray-proof, see `analysis::period_first_harmonics`), without and with control.
    pub eta_mean_first_harmonic_uncontrolled: f64,
    pub eta_mean_first_harmonic_controlled: f64,
    /// Coefficient of variation of those first-harmonic amplitudes.
    pub first_harmonic_coefficient_of_variation_uncontrolled: Option<f64>,
    pub first_harmonic_coefficient_of_variation_controlled: Option<f64>,
    pub case: String,
    pub policy: String,
    pub backend: String,
    /// Excitation frequency (Hz), depth (m) and particle spacing (m) of the case.
    pub frequency_hz: f64,
    pub depth_m: f64,
    pub dp_m: f64,
    /// `η_mean` of the warm-up run's last 10 periods (m), stored with the warm start.
    pub eta_mean_warmup: Option<f64>,
    /// Reward offset η_b (m).
    pub eta_b: f64,
    pub actions: usize,
    pub periods: usize,
    /// Mean reward per action of each run.
    pub mean_reward_uncontrolled: f64,
    pub mean_reward_controlled: f64,
    /// Whether the case drives its baffle (false for a fixed baffle or none).
    pub baffle_driven: bool,
    /// The return (sum of rewards) of each run's first `episode_actions` actions: a training
    /// episode's return from the same warm start; `None` for a shorter run.
    pub episode_return_uncontrolled: Option<f64>,
    pub episode_return_controlled: Option<f64>,
    /// Whether the run was read from the evaluation cache instead of being simulated (the
    /// deterministic `none` and expert runs are stored there, keyed like the warm start).
    pub cached_uncontrolled: bool,
    pub cached_controlled: bool,
    pub wall_time_s: f64,
}

/// The runs of `policies` (the uncontrolled one first) as the tanks of one vector env, all from
/// the warm start of `case`, on the CPU (the tanks in parallel) or on `gpu`'s device (one
/// batch, its traces read back every output interval); `progress(k)` after every action k of
/// all of them.
fn runs(
    gpu: Option<&Arc<GpuRuntime>>,
    case: &Case,
    options: &EvalOptions,
    policies: &mut [&mut dyn Policy],
    progress: impl Fn(usize),
) -> anyhow::Result<Vec<Run>> {
    let env_options = EnvOptions {
        num_envs: policies.len(),
        cache_dir: options.cache_dir.clone(),
        // One episode covers the run: no automatic reset at its end.
        episode_actions: options.actions + 1,
        show_progress: options.show_progress,
        record_trace: true,
        ..EnvOptions::default()
    };
    let backend = gpu.map_or(Backend::Cpu, |runtime| Backend::gpu(runtime.clone()));
    let mut env = TankVecEnv::on(&backend, case, env_options)?;
    for (k, policy) in policies.iter().enumerate() {
        if let Some(c) = policy.first_command(&env.context(k)) {
            env.set_first_command(k, c);
        }
    }
    let mut obs = env.reset(0)?;
    policies.iter_mut().for_each(|p| p.reset());
    let mut rewards = vec![Vec::with_capacity(options.actions); policies.len()];
    for a in 0..options.actions {
        let actions: Vec<Vec<f32>> = policies
            .iter_mut()
            .enumerate()
            .map(|(k, p)| vec![p.act(&obs[k], &env.context(k))])
            .collect();
        let steps = env.step(&actions)?;
        for (k, step) in steps.iter().enumerate() {
            if let Some(why) = &step.info.blow_up {
                anyhow::bail!(
                    "{} run of case {} blew up at action {a}: {why}",
                    policies[k].name(),
                    case.name
                );
            }
            rewards[k].push(step.reward);
        }
        obs = steps.into_iter().map(|s| s.obs).collect();
        progress(a + 1);
    }
    let runs = env.take_traces().into_iter().zip(rewards);
    Ok(runs.map(|(trace, rewards)| Run { trace, rewards, cached: false }).collect())
}

/// The left gauge's measures over the last `periods` excitation periods after `t0`.
struct GaugeMeans {
    /// `η_mean` (m).
    eta_mean: f64,
    /// The mean first-harmonic amplitude of `η_l - depth` (m) and its coefficient of variation.
    first_harmonic: f64,
    first_harmonic_cv: Option<f64>,
}

/// [`GaugeMeans`] of `trace`; `None` with fewer than `periods` complete periods after `t0`.
fn gauge_means(
    trace: &[TraceSample],
    t0: f64,
    frequency: f64,
    periods: usize,
    depth: f64,
) -> Option<GaugeMeans> {
    let t: Vec<f64> = trace.iter().map(|s| s.t).collect();
    let eta: Vec<f64> = trace.iter().map(|s| s.eta_l).collect();
    let first = period_first_harmonics(&t, &eta, 1.0 / frequency, t0, depth);
    let last = first.len().checked_sub(periods).map(|k| &first[k..]);
    Some(GaugeMeans {
        eta_mean: eta_mean(&period_amplitudes(&t, &eta, 1.0 / frequency, t0), periods)?,
        first_harmonic: eta_mean(&first, periods)?,
        first_harmonic_cv: last.and_then(coefficient_of_variation),
    })
}

/// Evaluates `policy` on `case`: the uncontrolled run (`none`) and the controlled one, from the
/// same warm start, in parallel. `progress(done, total)` counts actions of both runs.
pub fn eval(
    case: &Case,
    policy: &mut dyn Policy,
    options: &EvalOptions,
    progress: impl Fn(usize, usize) + Sync,
) -> anyhow::Result<EvalReport> {
    eval_on(None, case, policy, options, progress)
}

/// [`eval`] on `gpu`'s device when given (see [`eval_many_on`]).
pub fn eval_on(
    gpu: Option<&Arc<GpuRuntime>>,
    case: &Case,
    policy: &mut dyn Policy,
    options: &EvalOptions,
    progress: impl Fn(usize, usize) + Sync,
) -> anyhow::Result<EvalReport> {
    let out = options.out.clone();
    let mut reports = eval_many_on(gpu, case, &mut [(policy, out)], options, progress)?;
    Ok(reports.remove(0))
}

/// Evaluates several policies on `case` against one uncontrolled run: the uncontrolled run and
/// every controlled one start from the same warm start and run in parallel, so `k` policies cost
/// `k + 1` runs instead of `2k`. Each policy's report and outputs (CSV, plots, summary) go to its
/// own folder (`options.out` is not used). `progress(done, total)` counts actions of all runs.
pub fn eval_many(
    case: &Case,
    policies: &mut [(&mut dyn Policy, Option<PathBuf>)],
    options: &EvalOptions,
    progress: impl Fn(usize, usize) + Sync,
) -> anyhow::Result<Vec<EvalReport>> {
    eval_many_on(None, case, policies, options, progress)
}

/// [`eval_many`] on `gpu`'s device when given: the runs are the tanks of one batch, stepped
/// together (their traces read back every output interval).
pub fn eval_many_on(
    gpu: Option<&Arc<GpuRuntime>>,
    case: &Case,
    policies: &mut [(&mut dyn Policy, Option<PathBuf>)],
    options: &EvalOptions,
    progress: impl Fn(usize, usize) + Sync,
) -> anyhow::Result<Vec<EvalReport>> {
    anyhow::ensure!(options.actions >= 1, "--actions must be at least 1");
    anyhow::ensure!(options.periods >= 1, "--periods must be at least 1");
    let started = std::time::Instant::now();
    let proto = std::sync::Arc::new(prototype(case, &options.cache_dir, options.show_progress)?);
    let window = options.actions as f64 * ACTION_INTERVAL;
    let needed = options.periods as f64 / case.excitation.frequency;
    anyhow::ensure!(
        window + 1e-9 >= needed,
        "{} actions ({window} s) cover fewer than the {} periods ({needed:.2} s) of η_mean",
        options.actions,
        options.periods
    );
    // Run 0 is the uncontrolled one, run i + 1 the i-th policy's. The deterministic ones
    // (`none`, the expert) are read from the cache when stored there.
    let mut none = NoPolicy;
    let all: Vec<&mut dyn Policy> = std::iter::once(&mut none as &mut dyn Policy)
        .chain(policies.iter_mut().map(|(p, _)| &mut **p as &mut dyn Policy))
        .collect();
    let backend = match gpu {
        Some(runtime) => format!("gpu {}", runtime.ctx.adapter.name),
        None => "cpu".to_string(),
    };
    let cache_paths: Vec<Option<PathBuf>> = all
        .iter()
        .map(|p| {
            let key = p.cache_key()?;
            Some(run_cache_path(&options.cache_dir, case, &key, options.actions, &backend))
        })
        .collect();
    let mut stored: Vec<Option<Run>> =
        cache_paths.iter().map(|p| p.as_ref().and_then(|p| load_run(p, options.actions))).collect();
    let (mut todo, mut pending): (Vec<usize>, Vec<&mut dyn Policy>) =
        all.into_iter().enumerate().filter(|(i, _)| stored[*i].is_none()).unzip();
    let total = todo.len() * options.actions;
    let fresh: Vec<Run> = if pending.is_empty() {
        Vec::new()
    } else {
        // The runs step together: after action k, k actions of each.
        runs(gpu, case, options, &mut pending, |k| progress(k * todo.len(), total))?
    };
    for (i, run) in todo.drain(..).zip(fresh) {
        if let Some(path) = &cache_paths[i] {
            store_run(path, &run);
        }
        stored[i] = Some(run);
    }
    let results: Vec<Run> =
        stored.into_iter().map(|r| r.expect("every run ran or was stored")).collect();
    let mut results = results.into_iter();
    let uncontrolled = results.next().expect("the uncontrolled run");
    let t0 = proto.control_start;
    let f = case.excitation.frequency;
    let depth = case.fluid.depth;
    let mean = |r: &Run, which: &str| {
        gauge_means(&r.trace, t0, f, options.periods, depth).ok_or_else(|| {
            anyhow::anyhow!("the {which} run has fewer than {} complete periods", options.periods)
        })
    };
    let eu = mean(&uncontrolled, "uncontrolled")?;
    let mut reports = Vec::with_capacity(policies.len());
    for ((policy, out), controlled) in policies.iter().zip(results) {
        let ec = mean(&controlled, "controlled")?;
        let report = EvalReport {
            eta_mean_uncontrolled: eu.eta_mean,
            eta_mean_controlled: ec.eta_mean,
            reduction: 1.0 - ec.eta_mean / eu.eta_mean,
            eta_mean_first_harmonic_uncontrolled: eu.first_harmonic,
            eta_mean_first_harmonic_controlled: ec.first_harmonic,
            first_harmonic_coefficient_of_variation_uncontrolled: eu.first_harmonic_cv,
            first_harmonic_coefficient_of_variation_controlled: ec.first_harmonic_cv,
            case: case.name.clone(),
            policy: policy.name().to_string(),
            backend: if gpu.is_some() { "gpu" } else { "cpu" }.into(),
            frequency_hz: f,
            depth_m: case.fluid.depth,
            dp_m: case.resolution.dp,
            eta_mean_warmup: proto.eta_mean_warmup,
            eta_b: proto.eta_b,
            actions: options.actions,
            periods: options.periods,
            mean_reward_uncontrolled: uncontrolled.mean_reward(),
            mean_reward_controlled: controlled.mean_reward(),
            baffle_driven: proto.sim.baffle.is_some(),
            episode_return_uncontrolled: uncontrolled.episode_return(options.episode_actions),
            episode_return_controlled: controlled.episode_return(options.episode_actions),
            cached_uncontrolled: uncontrolled.cached,
            cached_controlled: controlled.cached,
            wall_time_s: started.elapsed().as_secs_f64(),
        };
        if let Some(out) = out {
            write_outputs(out, &report, t0, depth, &uncontrolled.trace, &controlled.trace)?;
        }
        reports.push(report);
    }
    Ok(reports)
}

/// `eta.csv`, `baffle.csv`, `energies.csv`, `summary.json` and the plots `eta_l.png`,
/// `baffle.png`, `energies.png` in `out`.
fn write_outputs(
    out: &Path,
    report: &EvalReport,
    t0: f64,
    depth: f64,
    uncontrolled: &[TraceSample],
    controlled: &[TraceSample],
) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let csv = |name: &str,
               header: &[&str],
               rows: &mut dyn FnMut(&mut CsvWriter) -> std::io::Result<()>| {
        let path = out.join(name);
        let mut write = || -> std::io::Result<()> {
            let mut w = CsvWriter::create(&path, &names(header))?;
            rows(&mut w)?;
            w.finish()
        };
        write().with_context(|| format!("cannot write {}", path.display()))
    };
    let pairs = uncontrolled.iter().zip(controlled);
    csv(
        "eta.csv",
        &[
            "t_s",
            "t_control_s",
            "eta_l_uncontrolled_m",
            "eta_l_controlled_m",
            "eta_r_uncontrolled_m",
            "eta_r_controlled_m",
        ],
        &mut |w| {
            for (u, c) in pairs.clone() {
                w.row(&[u.t, u.t - t0, u.eta_l, c.eta_l, u.eta_r, c.eta_r])?;
            }
            Ok(())
        },
    )?;
    csv(
        "baffle.csv",
        &["t_s", "t_control_s", "base_velocity_mps", "base_displacement_m"],
        &mut |w| {
            for c in controlled {
                w.row(&[c.t, c.t - t0, c.applied, c.base_displacement])?;
            }
            Ok(())
        },
    )?;
    csv(
        "energies.csv",
        &[
            "t_s",
            "FK_uncontrolled_J",
            "FP_uncontrolled_J",
            "BK_uncontrolled_J",
            "BE_uncontrolled_J",
            "FK_controlled_J",
            "FP_controlled_J",
            "BK_controlled_J",
            "BE_controlled_J",
        ],
        &mut |w| {
            for (u, c) in pairs.clone() {
                w.row(&[
                    u.t,
                    u.fluid_kinetic,
                    u.fluid_potential,
                    u.baffle_kinetic,
                    u.baffle_elastic,
                    c.fluid_kinetic,
                    c.fluid_potential,
                    c.baffle_kinetic,
                    c.baffle_elastic,
                ])?;
            }
            Ok(())
        },
    )?;
    let summary = out.join("summary.json");
    std::fs::write(&summary, serde_json::to_string_pretty(report)? + "\n")
        .with_context(|| format!("cannot write {}", summary.display()))?;

    let series = |trace: &[TraceSample], f: &dyn Fn(&TraceSample) -> f64| -> Vec<(f64, f64)> {
        trace.iter().map(|s| (s.t - t0, f(s))).collect()
    };
    let eu = series(uncontrolled, &|s| s.eta_l - depth);
    let ec = series(controlled, &|s| s.eta_l - depth);
    let title = format!("{}: left gauge, {} vs none", report.case, report.policy);
    line_chart(
        &out.join("eta_l.png"),
        &title,
        "time since control started (s)",
        "eta_l - d (m)",
        &[
            Series { label: "uncontrolled", points: &eu },
            Series { label: &report.policy, points: &ec },
        ],
    )?;
    let u = series(controlled, &|s| s.applied);
    let x = series(controlled, &|s| s.base_displacement);
    line_chart(
        &out.join("baffle.png"),
        &format!("{}: baffle base, policy {}", report.case, report.policy),
        "time since control started (s)",
        "u_x (m/s), X_b (m)",
        &[
            Series { label: "base velocity u_x (m/s)", points: &u },
            Series { label: "base displacement X_b (m)", points: &x },
        ],
    )?;
    let total = |s: &TraceSample| s.fluid_kinetic + s.fluid_potential;
    let fu = series(uncontrolled, &total);
    let fc = series(controlled, &total);
    let bu = series(uncontrolled, &|s| s.baffle_kinetic + s.baffle_elastic);
    let bc = series(controlled, &|s| s.baffle_kinetic + s.baffle_elastic);
    let fluid_c = format!("fluid FK+FP, {}", report.policy);
    let baffle_c = format!("baffle BK+BE, {}", report.policy);
    line_chart(
        &out.join("energies.png"),
        &format!("{}: energies per metre of width", report.case),
        "time since control started (s)",
        "energy (J/m)",
        &[
            Series { label: "fluid FK+FP, uncontrolled", points: &fu },
            Series { label: &fluid_c, points: &fc },
            Series { label: "baffle BK+BE, uncontrolled", points: &bu },
            Series { label: &baffle_c, points: &bc },
        ],
    )?;
    Ok(())
}

/// The evaluation table `slosh train` ends with (and `slosh.evaluate` in Python prints): one
/// row per labelled report, each policy's `η_mean` against the shared uncontrolled run, in mm.
/// The reports must come from one evaluation (same case, actions and periods).
pub fn comparison_table(case: &str, rows: &[(&str, &EvalReport)]) -> String {
    let mut s = String::new();
    if let Some((_, first)) = rows.first() {
        s.push_str(&format!(
            "evaluation on {case} ({} actions, eta_mean over the last {} periods):\n",
            first.actions, first.periods
        ));
    }
    s.push_str(&format!(
        "{:<16} {:>22} {:>20} {:>10}\n",
        "policy", "eta_mean none (mm)", "eta_mean ctrl (mm)", "reduction"
    ));
    for (label, r) in rows {
        s.push_str(&format!(
            "{:<16} {:>22.3} {:>20.3} {:>9.1}%{}\n",
            label,
            r.eta_mean_uncontrolled * 1e3,
            r.eta_mean_controlled * 1e3,
            r.reduction * 100.0,
            if r.cached_controlled { " (cached run)" } else { "" }
        ));
    }
    s
}

/// A report of `case` with these η_mean (m), the rest neutral (for the tables' tests).
#[cfg(test)]
pub(crate) fn sample_report(
    case: &Case,
    uncontrolled: f64,
    controlled: f64,
) -> anyhow::Result<EvalReport> {
    Ok(EvalReport {
        eta_mean_uncontrolled: uncontrolled,
        eta_mean_controlled: controlled,
        reduction: 1.0 - controlled / uncontrolled,
        eta_mean_first_harmonic_uncontrolled: uncontrolled,
        eta_mean_first_harmonic_controlled: controlled,
        first_harmonic_coefficient_of_variation_uncontrolled: None,
        first_harmonic_coefficient_of_variation_controlled: None,
        case: case.name.clone(),
        policy: "expert".into(),
        backend: "cpu".into(),
        frequency_hz: case.excitation.frequency,
        depth_m: case.fluid.depth,
        dp_m: case.resolution.dp,
        eta_mean_warmup: None,
        eta_b: 0.0,
        actions: 400,
        periods: 10,
        mean_reward_uncontrolled: 0.0,
        mean_reward_controlled: 0.0,
        baffle_driven: true,
        episode_return_uncontrolled: None,
        episode_return_controlled: None,
        cached_uncontrolled: false,
        cached_controlled: false,
        wall_time_s: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_comparison_table_has_a_row_per_report_in_mm() {
        let case = Case::default_case();
        let trained = sample_report(&case, 0.05, 0.0125).unwrap();
        let expert =
            EvalReport { cached_controlled: true, ..sample_report(&case, 0.05, 0.01).unwrap() };
        let table =
            comparison_table("baseline_coarse", &[("trained", &trained), ("expert", &expert)]);
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(
            lines[0],
            "evaluation on baseline_coarse (400 actions, eta_mean over the last 10 periods):"
        );
        let cells = |l: &str| l.split_whitespace().map(String::from).collect::<Vec<_>>();
        assert_eq!(cells(lines[2]), ["trained", "50.000", "12.500", "75.0%"]);
        assert_eq!(cells(lines[3]), ["expert", "50.000", "10.000", "80.0%", "(cached", "run)"]);
        assert_eq!(lines.len(), 4);
    }
}
