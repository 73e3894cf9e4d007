//! N tank environments stepped together on the CPU (one rayon task per tank), behind
//! [`VecEnv`]: automatic reset, seeding, optional per-tank variation of excitation frequency and
//! depth, and blow-up recovery.
//!
//! - **Episodes** end after `episode_actions` (200) actions as *truncated* (never terminated):
//!   the step's `final_obs` is the episode's last observation, `obs` the first of the next one,
//!   started from the warm start.
//! - **Seeding**: `reset(seed)` seeds one generator per tank from `(seed, tank index)`; it draws
//!   the variant of every episode. The physics is deterministic, so the same seed and actions
//!   give the same trajectories; with a single variant the seed changes nothing.
//! - **Blow-ups**: a guard trip in a tank (speed above U_ref, a non-finite value, ...) resets
//!   that tank from its warm start; the step reports `info.blow_up` (what, where, when, which
//!   tank), `truncated = true`, `final_obs = None` (no valid last state: do not store the
//!   transition) and reward 0. `blow_ups` counts them.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::case::Case;

use super::policy::PolicyContext;
use super::tank::{TankEnv, TankPrototype, TraceSample, EPISODE_ACTIONS};
use super::warmup;
use super::{Step, TracedVecEnv, VecEnv};

/// Per-episode variation of the tanks (docs/method.md §1 variants). Each episode of each tank draws
/// one combination `(frequency, depth)` uniformly with the tank's seeded generator; an empty list
/// keeps the case's own value. Every combination gets its own warm start.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Variation {
    /// Excitation frequencies f_e (Hz), e.g. `[0.9, 1.1, 1.3]`.
    pub frequencies: Vec<f64>,
    /// Water depths d (m), e.g. `[0.15, 0.2, 0.25]`.
    pub depths: Vec<f64>,
}

/// How a [`TankVecEnv`] is built.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvOptions {
    /// Number of tanks N (default: 1).
    pub num_envs: usize,
    /// Folder of the warm-start cache (default: `cache`).
    pub cache_dir: PathBuf,
    /// Per-episode variation of frequency and depth (default: none).
    pub variation: Variation,
    /// Actions per episode (default: 200, docs/method.md §5).
    pub episode_actions: usize,
    /// Command at the start of control (default: none = docs/method.md §5, 0.15 m/s or χ = 0.03).
    pub first_command: Option<f64>,
    /// Show a progress bar while a missing warm start is computed (default: true).
    pub show_progress: bool,
    /// Record each tank's [`TraceSample`](super::tank::TraceSample)s (default: false).
    pub record_trace: bool,
}

impl Default for EnvOptions {
    fn default() -> Self {
        Self {
            num_envs: 1,
            cache_dir: PathBuf::from("cache"),
            variation: Variation::default(),
            episode_actions: EPISODE_ACTIONS,
            first_command: None,
            show_progress: true,
            record_trace: false,
        }
    }
}

/// The case of one variant: `case` at excitation frequency `f` (Hz) and depth `d` (m), named
/// after both. A case with explicit water blocks cannot change its depth.
pub fn variant_case(case: &Case, frequency: f64, depth: f64) -> anyhow::Result<Case> {
    let mut c = case.clone();
    if (depth - case.fluid.depth).abs() > 1e-12 {
        anyhow::ensure!(
            case.fluid.blocks.is_empty(),
            "case {} sets fluid.blocks, so its depth cannot be varied",
            case.name
        );
        c.fluid.depth = depth;
    }
    c.excitation.frequency = frequency;
    if frequency != case.excitation.frequency || depth != case.fluid.depth {
        c.name = format!("{}_f{frequency}_d{depth}", case.name);
    }
    c.validate().with_context(|| format!("variant f = {frequency} Hz, d = {depth} m"))?;
    Ok(c)
}

/// Every `(frequency, depth)` combination of `variation` for `case`, in order (frequency outer).
pub fn variant_cases(case: &Case, variation: &Variation) -> anyhow::Result<Vec<Case>> {
    let fs = if variation.frequencies.is_empty() {
        vec![case.excitation.frequency]
    } else {
        variation.frequencies.clone()
    };
    let ds =
        if variation.depths.is_empty() { vec![case.fluid.depth] } else { variation.depths.clone() };
    let mut out = Vec::new();
    for &f in &fs {
        for &d in &ds {
            out.push(variant_case(case, f, d)?);
        }
    }
    Ok(out)
}

/// The tank of `case` at its warm start, read from `cache_dir` or computed (with a progress bar
/// when `show_progress`).
pub fn prototype(
    case: &Case,
    cache_dir: &std::path::Path,
    show_progress: bool,
) -> anyhow::Result<TankPrototype> {
    prototype_in(case, cache_dir, show_progress, None)
}

/// The warm-start prototypes of `cases`, in order; those missing from `cache_dir` are computed
/// in parallel, one rayon task each. A tank's fluid passes run on one core, so two warm-ups on
/// two cores take about the time of one. On a terminal each gets its own bar.
pub fn warm_starts(
    cases: &[Case],
    cache_dir: &std::path::Path,
    show_progress: bool,
) -> anyhow::Result<Vec<Arc<TankPrototype>>> {
    warm_starts_each(cases, cache_dir, show_progress).into_iter().collect()
}

/// As [`warm_starts`], each case's outcome on its own: a warm-up that blows up does not stop
/// the others.
pub fn warm_starts_each(
    cases: &[Case],
    cache_dir: &std::path::Path,
    show_progress: bool,
) -> Vec<anyhow::Result<Arc<TankPrototype>>> {
    let bars = MultiProgress::new();
    cases
        .par_iter()
        .map(|c| prototype_in(c, cache_dir, show_progress, Some(&bars)).map(Arc::new))
        .collect()
}

/// [`prototype`], its bar drawn in `bars` when given (bars of parallel warm-ups).
fn prototype_in(
    case: &Case,
    cache_dir: &std::path::Path,
    show_progress: bool,
    bars: Option<&MultiProgress>,
) -> anyhow::Result<TankPrototype> {
    let t_end = case.control.warmup_time;
    let bar = if show_progress {
        let bar = ProgressBar::new((t_end * 100.0).round() as u64);
        match bars {
            Some(bars) => bars.add(bar),
            None => bar,
        }
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "warm-up {prefix} [{bar:40}] {msg}, {elapsed_precise} elapsed, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(case.name.clone());
    // Without a terminal (a log file, CI) the bar draws nothing: a line per simulated second.
    let lines = show_progress && bar.is_hidden();
    let started = std::time::Instant::now();
    let (mut said, mut computed) = (0u64, false);
    let (warm, path) = warmup::load_or_compute(case, cache_dir, |t| {
        bar.set_position((t * 100.0).round() as u64);
        bar.set_message(format!("{t:.2} of {t_end} s simulated"));
        computed = true;
        if lines && t.floor() as u64 > said {
            said = t.floor() as u64;
            let elapsed = started.elapsed().as_secs_f64();
            eprintln!(
                "warm-up {}: {said} of {t_end} s simulated, {elapsed:.0} s elapsed",
                case.name
            );
        }
    })?;
    if lines && computed {
        let (t, elapsed) = (warm.time, started.elapsed().as_secs_f64());
        eprintln!("warm-up {}: done, {t:.2} s simulated in {elapsed:.0} s", case.name);
    }
    bar.finish_and_clear();
    tracing::info!("warm start of {} from {}", case.name, path.display());
    Ok(TankPrototype::new(case, &warm))
}

/// The warm-start prototypes of `case` and its variants (`options.variation`), in order, read
/// from or computed into `options.cache_dir`; they must agree on the observation length.
pub fn prototypes(case: &Case, options: &EnvOptions) -> anyhow::Result<Vec<Arc<TankPrototype>>> {
    let cases = variant_cases(case, &options.variation)?;
    let out = warm_starts(&cases, &options.cache_dir, options.show_progress)?;
    let lens: Vec<usize> =
        out.iter().map(|p| super::tank::ObservationLayout::for_case(&p.case).len()).collect();
    anyhow::ensure!(lens.iter().all(|&l| l == lens[0]), "variants differ in observation length");
    Ok(out)
}

/// Tank k's generator after `reset(seed)` (both backends).
pub fn tank_rng(seed: u64, k: usize) -> SplitMix64 {
    let mut seeder = SplitMix64(seed ^ (k as u64).wrapping_mul(0xa076_1d64_78bd_642f));
    SplitMix64(seeder.next_u64())
}

/// The prototype of a tank's next episode, drawn with its generator (both backends).
pub fn draw_prototype(
    rng: &mut SplitMix64,
    prototypes: &[Arc<TankPrototype>],
) -> Arc<TankPrototype> {
    prototypes[rng.below(prototypes.len())].clone()
}

/// A small seeded generator (SplitMix64) for the per-tank draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform index below `n` (n ≥ 1).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// N tanks on the CPU backend.
#[derive(Debug)]
pub struct TankVecEnv {
    prototypes: Vec<Arc<TankPrototype>>,
    tanks: Vec<TankEnv>,
    rngs: Vec<SplitMix64>,
    /// Guard trips so far (each reset its tank).
    pub blow_ups: u64,
}

impl TankVecEnv {
    /// Builds `options.num_envs` tanks of `case` (and its variants) at their warm starts,
    /// computing missing ones into `options.cache_dir` first.
    pub fn new(case: &Case, options: EnvOptions) -> anyhow::Result<Self> {
        anyhow::ensure!(options.num_envs >= 1, "the number of tanks (--envs) must be at least 1");
        anyhow::ensure!(options.episode_actions >= 1, "episodes must have at least 1 action");
        let prototypes = prototypes(case, &options)?;
        let tanks = (0..options.num_envs)
            .map(|k| {
                let mut t = TankEnv::new(prototypes[0].clone());
                t.episode_actions = options.episode_actions;
                if let Some(c) = options.first_command {
                    t.first_command = c;
                }
                if options.record_trace {
                    t.trace = Some(Vec::new());
                }
                t.reset(None);
                t.sim.tank = k;
                t
            })
            .collect();
        let rngs = (0..options.num_envs).map(|k| SplitMix64(k as u64)).collect();
        Ok(Self { prototypes, tanks, rngs, blow_ups: 0 })
    }

    /// The tanks (for traces, the current cases, and tests).
    pub fn tanks(&self) -> &[TankEnv] {
        &self.tanks
    }

    pub fn tanks_mut(&mut self) -> &mut [TankEnv] {
        &mut self.tanks
    }

    /// The warm-start prototypes, one per variant.
    pub fn prototypes(&self) -> &[Arc<TankPrototype>] {
        &self.prototypes
    }
}

/// Checks that there is one action of one value per tank (both backends).
pub fn check_actions(actions: &[Vec<f32>], tanks: usize) -> anyhow::Result<()> {
    anyhow::ensure!(actions.len() == tanks, "got {} actions for {tanks} tanks", actions.len());
    for (k, a) in actions.iter().enumerate() {
        anyhow::ensure!(a.len() == 1, "action {k} has {} values, expected 1", a.len());
    }
    Ok(())
}

/// Resets tank `k` to a variant drawn with its generator.
fn reset_tank(
    k: usize,
    tank: &mut TankEnv,
    rng: &mut SplitMix64,
    prototypes: &[Arc<TankPrototype>],
) -> Vec<f32> {
    let obs = tank.reset(Some(draw_prototype(rng, prototypes)));
    tank.sim.tank = k;
    obs
}

impl VecEnv for TankVecEnv {
    fn num_envs(&self) -> usize {
        self.tanks.len()
    }

    fn observation_len(&self) -> usize {
        self.tanks[0].layout.len()
    }

    fn action_len(&self) -> usize {
        1
    }

    fn reset(&mut self, seed: u64) -> anyhow::Result<Vec<Vec<f32>>> {
        let protos = &self.prototypes;
        let out = self
            .tanks
            .par_iter_mut()
            .zip(self.rngs.par_iter_mut())
            .enumerate()
            .map(|(k, (tank, rng))| {
                *rng = tank_rng(seed, k);
                reset_tank(k, tank, rng, protos)
            })
            .collect();
        Ok(out)
    }

    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        self.tanks
            .iter()
            .map(|t| super::policy::expert_action(t.case(), &t.context()).map(|a| vec![a]))
            .collect()
    }

    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<Step>> {
        check_actions(actions, self.tanks.len())?;
        let protos = &self.prototypes;
        let steps: Vec<Step> = self
            .tanks
            .par_iter_mut()
            .zip(self.rngs.par_iter_mut())
            .zip(actions.par_iter())
            .enumerate()
            .map(|(k, ((tank, rng), action))| match tank.step(action[0]) {
                Ok(s) if s.truncated => {
                    let obs = reset_tank(k, tank, rng, protos);
                    Step::of_episode(obs, s.reward, Some(s.obs), s.info)
                }
                Ok(s) => Step::of_episode(s.obs, s.reward, None, s.info),
                Err(e) => {
                    let message =
                        format!("{e} (case {}, action {})", tank.case().name, tank.actions);
                    tracing::warn!("blow-up, tank reset from its warm start: {message}");
                    Step::blow_up(reset_tank(k, tank, rng, protos), message)
                }
            })
            .collect();
        self.blow_ups += steps.iter().filter(|s| s.info.blow_up.is_some()).count() as u64;
        Ok(steps)
    }
}

impl TracedVecEnv for TankVecEnv {
    fn context(&self, k: usize) -> PolicyContext {
        self.tanks[k].context()
    }

    fn set_first_command(&mut self, k: usize, command: f64) {
        self.tanks[k].first_command = command;
    }

    fn take_traces(&mut self) -> Vec<Vec<TraceSample>> {
        self.tanks
            .iter_mut()
            .map(|t| t.trace.as_mut().map(std::mem::take).unwrap_or_default())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::check_actions;

    #[test]
    fn actions_must_be_one_value_per_tank() {
        assert!(check_actions(&[vec![0.5], vec![-2.0]], 2).is_ok(), "out of range is clipped");
        let count = check_actions(&[vec![0.5]], 2).unwrap_err().to_string();
        assert_eq!(count, "got 1 actions for 2 tanks");
        let width = check_actions(&[vec![0.5, 0.1]], 1).unwrap_err().to_string();
        assert_eq!(width, "action 0 has 2 values, expected 1");
        // A NaN is the env's to apply (as 0, flagged clipped; tests/env.rs), not refused here.
        assert!(check_actions(&[vec![f32::NAN]], 1).is_ok());
    }
}
