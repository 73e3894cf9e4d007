//! N tank environments over one [`TankBatch`] of either backend (the CPU's tanks in parallel
//! with rayon, or the device's), behind [`VecEnv`]: the actions, the ramp inside each interval,
//! the base bound, the observation, the reward and the episode length (docs/method.md §5),
//! automatic reset, seeding, optional per-tank variation of excitation frequency and depth, and
//! blow-up recovery. Everything but the physics is this module's code on both backends; the
//! batch advances the tanks and measures them (the probe block, docs/method.md §7).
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
//! - **Clocks**: every tank keeps its own clock (its excitation phase). On the CPU each tank
//!   takes exactly its interval's advection steps. The device advances its tanks by one count
//!   per interval, the count most tanks want: while their episodes are in step (always, unless a
//!   blow-up restarted one mid-episode) that is exactly each tank's; a tank out of step may take
//!   one advection step more or fewer than on the CPU (it keeps its own clock and ramp).
//! - **Traces** (`record_trace`, for evaluation): the interval is then cut at every output
//!   interval of a tank's clock and measured there (on the device, one submission and read-back
//!   per cut), so every tank gets its [`TraceSample`]s; on the device only while the tanks are
//!   in step (the cuts are the ones most tanks want: a tank out of step misses its samples).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::case::Case;

use crate::batch::{probe_of, Backend, TankBatch, TankOutcome, TankProbe};
use crate::drive::BaffleDrive;
use crate::sph::simulation::GuardError;

use super::policy::PolicyContext;
use super::tank::{
    interval_steps, output_steps, reward, Actuator, ObservationLayout, TankPrototype, TraceSample,
    ACTION_INTERVAL, EPISODE_ACTIONS,
};
use super::warmup;
use super::{Step, StepInfo, TracedVecEnv, VecEnv};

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

/// Tank k's generator after `reset(seed)`.
fn tank_rng(seed: u64, k: usize) -> SplitMix64 {
    let mut seeder = SplitMix64(seed ^ (k as u64).wrapping_mul(0xa076_1d64_78bd_642f));
    SplitMix64(seeder.next_u64())
}

/// The prototype of a tank's next episode, drawn with its generator.
fn draw_prototype(rng: &mut SplitMix64, prototypes: &[Arc<TankPrototype>]) -> Arc<TankPrototype> {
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

/// What the environment keeps of one tank (its physics is the batch's).
#[derive(Debug, Clone)]
struct Tank {
    /// The warm start its current episode started from.
    prototype: Arc<TankPrototype>,
    /// The points of its observation (they follow the variant's depth).
    layout: ObservationLayout,
    /// Command at the end of the last interval (m/s or χ).
    command: f64,
    /// Command at the start of control (default: the actuator's first command).
    first_command: f64,
    /// Actions taken in this episode.
    actions: usize,
    rng: SplitMix64,
}

/// N tank environments over one [`TankBatch`] of either backend.
pub struct TankVecEnv {
    /// The tanks' physics.
    batch: Box<dyn TankBatch>,
    /// The warm starts, one per variant.
    prototypes: Vec<Arc<TankPrototype>>,
    tanks: Vec<Tank>,
    /// What an action changes (the case's baffle mode; the variants share it).
    actuator: Actuator,
    /// Actions per episode (default: 200).
    episode_actions: usize,
    /// Each tank's trace of its current episode (with `record_trace`).
    traces: Option<Vec<Vec<TraceSample>>>,
    /// Guard trips so far (each reset its tank).
    pub blow_ups: u64,
}

impl std::fmt::Debug for TankVecEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TankVecEnv")
            .field("backend", &self.batch.describe().backend)
            .field("tanks", &self.tanks)
            .field("blow_ups", &self.blow_ups)
            .finish_non_exhaustive()
    }
}

impl TankVecEnv {
    /// Builds `options.num_envs` tanks of `case` (and its variants) at their warm starts on the
    /// CPU, computing missing ones into `options.cache_dir` first.
    pub fn new(case: &Case, options: EnvOptions) -> anyhow::Result<Self> {
        Self::on(&Backend::Cpu, case, options)
    }

    /// As [`TankVecEnv::new`], on `backend`. The warm starts are computed or loaded on the CPU
    /// and written into a tank when it (re)starts. On the device an action interval is one
    /// submission (one per output interval while traces are recorded), and the tanks of a
    /// batch share their time steps, so depth variants are refused there.
    pub fn on(backend: &Backend, case: &Case, options: EnvOptions) -> anyhow::Result<Self> {
        anyhow::ensure!(options.num_envs >= 1, "the number of tanks (--envs) must be at least 1");
        anyhow::ensure!(options.episode_actions >= 1, "episodes must have at least 1 action");
        let prototypes = prototypes(case, &options)?;
        let p0 = prototypes[0].clone();
        let dt = p0.sim.params.advection_dt as f64;
        let backend = match backend {
            Backend::Cpu => Backend::Cpu,
            Backend::Gpu { runtime, .. } => {
                anyhow::ensure!(
                    options.variation.depths.len() <= 1,
                    "depth variants change the time steps, and the tanks of a GPU batch share \
                     theirs (use --backend cpu, or vary the frequency only)"
                );
                let steps_per_submission = (ACTION_INTERVAL / dt).ceil() as usize + 1;
                Backend::Gpu { runtime: runtime.clone(), steps_per_submission }
            }
        };
        let probes = ObservationLayout::for_case(&p0.case).probe_layout();
        let batch = backend.batch_of(vec![p0.sim.clone(); options.num_envs], &probes)?;
        let actuator = Actuator::for_case(&p0.case);
        let first_command = options.first_command.unwrap_or(actuator.first);
        let tanks = (0..options.num_envs)
            .map(|k| Tank {
                layout: ObservationLayout::for_case(&p0.case),
                prototype: p0.clone(),
                command: first_command,
                first_command,
                actions: 0,
                rng: SplitMix64(k as u64),
            })
            .collect();
        let traces = options.record_trace.then(|| vec![Vec::new(); options.num_envs]);
        let mut env = Self {
            batch,
            prototypes,
            tanks,
            actuator,
            episode_actions: options.episode_actions,
            traces,
            blow_ups: 0,
        };
        for k in 0..options.num_envs {
            env.start_episode(k, p0.clone())?;
        }
        Ok(env)
    }

    /// The batch that holds the tanks' physics.
    pub fn batch(&self) -> &dyn TankBatch {
        self.batch.as_ref()
    }

    /// The batch, to read a tank's state or plant one in tests.
    pub fn batch_mut(&mut self) -> &mut dyn TankBatch {
        self.batch.as_mut()
    }

    /// The warm-start prototypes, one per variant.
    pub fn prototypes(&self) -> &[Arc<TankPrototype>] {
        &self.prototypes
    }

    /// The prototype tank k's current episode started from.
    pub fn tank_prototype(&self, k: usize) -> &Arc<TankPrototype> {
        &self.tanks[k].prototype
    }

    /// The case of tank k's current episode (its variant).
    pub fn tank_case(&self, k: usize) -> &Case {
        &self.tanks[k].prototype.case
    }

    /// Actions tank k has taken in its current episode.
    pub fn tank_actions(&self, k: usize) -> usize {
        self.tanks[k].actions
    }

    /// Starts tank k's episode from the warm start `p`: its state written into the batch with
    /// the first command, and its first observation (and trace sample) measured on the host
    /// from the warm start, by the CPU path's code on both backends.
    fn start_episode(&mut self, k: usize, p: Arc<TankPrototype>) -> anyhow::Result<Vec<f32>> {
        let tank = &mut self.tanks[k];
        tank.layout = ObservationLayout::for_case(&p.case);
        let probes = tank.layout.probe_layout();
        let mut sim = p.sim.clone();
        sim.set_command(tank.first_command);
        self.batch.write_tank(k, &sim, &probes)?;
        let probe = probe_of(&probes, &sim);
        tank.prototype = p;
        tank.command = tank.first_command;
        tank.actions = 0;
        if let Some(traces) = self.traces.as_mut() {
            traces[k] = vec![TraceSample::of(sim.time(), tank.command, &probe)];
        }
        Ok(tank.layout.observe(&self.actuator, tank.command, &probe))
    }

    /// Restarts tank k from a warm start drawn with its generator; its first observation.
    fn reset_tank(&mut self, k: usize) -> anyhow::Result<Vec<f32>> {
        let p = draw_prototype(&mut self.tanks[k].rng, &self.prototypes);
        self.start_episode(k, p)
    }

    /// Tank k's advection step (s).
    fn dt(&self, k: usize) -> f64 {
        self.batch.tank_params(k).advection_dt as f64
    }

    /// Advection steps tank k has taken in its current episode (0 for a state planted before
    /// the warm start's clock).
    fn episode_steps(&self, k: usize) -> u64 {
        self.batch.tank_steps(k).saturating_sub(self.tanks[k].prototype.sim.steps())
    }
}

/// Checks that there is one action of one value per tank.
pub fn check_actions(actions: &[Vec<f32>], tanks: usize) -> anyhow::Result<()> {
    anyhow::ensure!(actions.len() == tanks, "got {} actions for {tanks} tanks", actions.len());
    for (k, a) in actions.iter().enumerate() {
        anyhow::ensure!(a.len() == 1, "action {k} has {} values, expected 1", a.len());
    }
    Ok(())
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
        (0..self.tanks.len())
            .map(|k| {
                self.tanks[k].rng = tank_rng(seed, k);
                self.reset_tank(k)
            })
            .collect()
    }

    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        (0..self.tanks.len())
            .map(|k| {
                let case = &self.tanks[k].prototype.case;
                super::policy::expert_action(case, &self.context(k)).map(|a| vec![a])
            })
            .collect()
    }

    /// One action interval of every tank: the whole advection steps that cover it
    /// ([`interval_steps`], each tank's own on the CPU, the count most tanks want on the
    /// device), the command ramping over them with the base bound ([`Actuator::applied`]), cut
    /// at every output interval of a tank's clock while traces are recorded.
    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<Step>> {
        let n_tanks = self.tanks.len();
        check_actions(actions, n_tanks)?;
        let mut infos = vec![StepInfo::default(); n_tanks];
        let ramps: Vec<(f64, f64)> = (0..n_tanks)
            .map(|k| {
                let previous = self.tanks[k].command;
                (previous, self.actuator.target(previous, actions[k][0], &mut infos[k]))
            })
            .collect();
        let outcomes = self.advance_interval(&ramps, &mut infos)?;
        let mut steps = Vec::with_capacity(n_tanks);
        for (k, (outcome, info)) in outcomes.into_iter().zip(infos).enumerate() {
            steps.push(match outcome {
                Ok(probe) => self.end_interval(k, ramps[k].1, &probe, info)?,
                Err(trip) => self.blow_up(k, &trip)?,
            });
        }
        Ok(steps)
    }
}

impl TankVecEnv {
    /// Advances every tank through its action interval, ramping from `ramps[k].0` to
    /// `ramps[k].1` (flags into `infos[k]`): each tank's measurements at the end, or its first
    /// guard trip.
    fn advance_interval(
        &mut self,
        ramps: &[(f64, f64)],
        infos: &mut [StepInfo],
    ) -> anyhow::Result<Vec<TankOutcome>> {
        let n_tanks = self.tanks.len();
        let dt: Vec<f64> = (0..n_tanks).map(|k| self.dt(k)).collect();
        let wanted: Vec<u64> = (0..n_tanks)
            .map(|k| {
                let tank = &self.tanks[k];
                let (_, last) = interval_steps(tank.prototype.sim.steps(), tank.actions, dt[k]);
                last.saturating_sub(self.batch.tank_steps(k))
            })
            .collect();
        let totals = self.batch.step_counts(&wanted);
        // The base bound needs the base before each step: a copy of each tank's actuator,
        // advanced as the batch advances it.
        let mut drives: Vec<Option<BaffleDrive>> =
            (0..n_tanks).map(|k| self.batch.drive(k)).collect();
        let mut ramp_step = vec![0u64; n_tanks];
        let mut applied: Vec<f64> = ramps.iter().map(|r| r.0).collect();
        let mut done = vec![0u64; n_tanks];
        loop {
            // This round: to each tank's next trace sample, or to its interval's end.
            let chunk: Vec<u64> = (0..n_tanks)
                .map(|k| self.steps_to_sample(k).min(totals[k].saturating_sub(done[k])))
                .collect();
            let counts = self.batch.step_counts(&chunk);
            let mut command = |t: usize, _time: f64| -> Option<f64> {
                let base = drives[t].map(|d| d.base_displacement);
                let ramp = (ramp_step[t], totals[t]);
                let a = self.actuator.applied(ramps[t], ramp, base, dt[t], &mut infos[t]);
                ramp_step[t] += 1;
                if let Some(d) = drives[t].as_mut() {
                    d.command = a;
                    d.advance(dt[t]);
                }
                applied[t] = a;
                Some(a)
            };
            let outcomes = self.batch.advance_each(&counts, &mut command)?;
            // A tripped tank's outcome stays its first trip (both backends keep it).
            for (k, outcome) in outcomes.iter().enumerate() {
                done[k] += counts[k];
                if let (Ok(probe), true) = (outcome, counts[k] > 0) {
                    self.sample_trace(k, applied[k], probe);
                }
            }
            if (0..n_tanks).all(|k| done[k] >= totals[k]) {
                return Ok(outcomes);
            }
            anyhow::ensure!(
                counts.iter().any(|&c| c > 0),
                "the batch took no step of an unfinished interval (counts {counts:?})"
            );
        }
    }

    /// Advection steps from tank k's clock to its next trace sample (unbounded without
    /// traces).
    fn steps_to_sample(&self, k: usize) -> u64 {
        if self.traces.is_none() {
            return u64::MAX;
        }
        let p = &self.tanks[k].prototype;
        let every = output_steps(&p.case, self.dt(k));
        every - self.episode_steps(k) % every
    }

    /// Appends tank k's trace sample, measured as `probe`, where its clock is at one
    /// (`applied`: its command over the last step).
    fn sample_trace(&mut self, k: usize, applied: f64, probe: &TankProbe) {
        let (dt, since) = (self.dt(k), self.episode_steps(k));
        let every = output_steps(&self.tanks[k].prototype.case, dt);
        let t = self.batch.tank_steps(k) as f64 * dt;
        if let (Some(traces), true) = (self.traces.as_mut(), since.is_multiple_of(every)) {
            traces[k].push(TraceSample::of(t, applied, probe));
        }
    }

    /// Tank k's step at the end of an interval that ramped to `target`, measured as `probe`:
    /// its observation and reward, and a reset after the episode's last action.
    fn end_interval(
        &mut self,
        k: usize,
        target: f64,
        probe: &TankProbe,
        mut info: StepInfo,
    ) -> anyhow::Result<Step> {
        let base = probe.baffle.as_ref().map_or(0.0, |b| b.base_displacement);
        let command = self.actuator.end_of_interval(target, base, &mut info);
        let tank = &mut self.tanks[k];
        let obs = tank.layout.observe(&self.actuator, command, probe);
        let (eta_l, eta_r) = (probe.sample.eta_left() as f64, probe.sample.eta_right() as f64);
        let d = tank.prototype.case.fluid.depth;
        let r = reward(tank.prototype.eta_b, d, eta_l, eta_r) as f32;
        tank.command = command;
        tank.actions += 1;
        info.eta_l = eta_l;
        info.eta_r = eta_r;
        info.command = command;
        info.base_displacement = base;
        Ok(if tank.actions >= self.episode_actions {
            let first = self.reset_tank(k)?;
            Step::of_episode(first, r, Some(obs), info)
        } else {
            Step::of_episode(obs, r, None, info)
        })
    }

    /// Tank k tripped `trip`: it restarts from a warm start, and its step says why.
    fn blow_up(&mut self, k: usize, trip: &GuardError) -> anyhow::Result<Step> {
        let tank = &self.tanks[k];
        let message =
            format!("{trip} (case {}, action {})", tank.prototype.case.name, tank.actions);
        tracing::warn!("blow-up, tank reset from its warm start: {message}");
        let obs = self.reset_tank(k)?;
        self.blow_ups += 1;
        Ok(Step::blow_up(obs, message))
    }
}

impl TracedVecEnv for TankVecEnv {
    fn context(&self, k: usize) -> PolicyContext {
        let tank = &self.tanks[k];
        let time = self.batch.tank_steps(k) as f64 * self.dt(k);
        PolicyContext {
            time,
            control_time: time - tank.prototype.control_start,
            command: tank.command,
            actuator: self.actuator,
        }
    }

    fn set_first_command(&mut self, k: usize, command: f64) {
        self.tanks[k].first_command = command;
    }

    fn take_traces(&mut self) -> Vec<Vec<TraceSample>> {
        let traces = self.traces.iter_mut().flatten();
        traces.map(std::mem::take).collect()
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
