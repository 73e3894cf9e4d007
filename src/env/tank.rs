//! One tank's environment (docs/method.md §5): the actions and the ramp inside each interval, the
//! base bound, the observation, the reward and the episode length, which the vector environment
//! ([`TankVecEnv`](super::TankVecEnv)) applies to the tanks of a batch.
//!
//! # Observation (fixed order)
//! | index  | values | what |
//! |--------|--------|------|
//! | 0..48  | 24 × (u, v) | Shepard velocity (m/s) at the probes, pairs in this order: the 4 × 5
//! grid `x ∈ {0.2, 0.4, 0.6, 0.8} L` (outer loop), `y = d·{0.1, 0.3, 0.5, 0.7, 0.9}` (inner loop),
//! then `(0.45 L, 0.5 d)`, `(0.55 L, 0.5 d)`, `(0.45 L, 0.9 d)`, `(0.55 L, 0.9 d)` | | 48..59 | 11
//! | free-surface height η (m) at `x = ` the left gauge (0.032), `0.1, 0.2, …, 0.9 L`, the right
//! gauge (0.968) | | 59     | 1  | base velocity `u_x` (m/s) commanded at the end of the interval
//! (active strain: χ) | | 60     | 1  | base displacement `X_b` (m) (active strain: 0) | | 61..65 |
//! 4  | moving elastic baffle only: deflection of the centre line relative to the base (m) at
//! heights `0.05, 0.10, 0.15, 0.195` m above the bottom | | last 2 | 2 | only with
//! `control.observe_phase`: the excitation's phase `cos ω_e t`, `sin ω_e t` (t on its clock) |
//!
//! The probe heights follow the tank's own depth `d`, so tanks of another depth keep the layout.
//!
//! # Actions
//! `a ∈ [-1, 1]` (clipped, flagged): moving baffle `u_x ← clamp(u_x + 0.1 a, ±0.2 m/s)`, first
//! command `0.15 m/s`; active strain `χ ← clamp(χ + 0.01 a, 0, 0.06)`, first `0.03`. Within the
//! 0.05 s interval (the whole advection steps that cover it, `round(t_a/Dt)` of them on average)
//! the applied value ramps linearly from the previous command to the new one: step `j` of `n`
//! holds the ramp's value at its midpoint, `s = (j + ½)/n`, so the base travels exactly the
//! ramp's integral. A step that would carry the base past `|X_b| = 0.2 m` stops it at the bound; a
//! base at the bound whose new command still points outward has its command set to zero (it stays
//! stopped until commanded back), and the step reports `base_clipped`.

use crate::batch::TankProbe;
use crate::case::{BaffleMode, Case};
use crate::control::NEUTRAL_CHI;
use crate::math::Vec2;
use crate::probes::{ProbeLayout, ProbeSample};
use crate::sph::simulation::TankSimulation;

use super::warmup::WarmStart;
use super::StepInfo;

/// Action interval t_a (s).
pub const ACTION_INTERVAL: f64 = 0.05;
/// Actions per training episode (10 s).
pub const EPISODE_ACTIONS: usize = 200;
/// Actions of an evaluation run (20 s).
pub const EVAL_ACTIONS: usize = 400;
/// Largest base displacement |X_b| (m).
pub const BASE_BOUND: f64 = 0.2;
/// Heights of the deformation probes above the tank bottom (m).
pub const DEFLECTION_HEIGHTS: [f32; 4] = [0.05, 0.10, 0.15, 0.195];
/// Observation length of a moving elastic baffle, and of the other modes (2 more with
/// `control.observe_phase`).
pub const OBS_LEN_ELASTIC: usize = 65;
pub const OBS_LEN_RIGID: usize = 61;

/// The actuator of a mode: what an action changes and within which limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    pub mode: BaffleMode,
    /// Change of the command per unit action (m/s, or χ).
    pub step: f64,
    /// Limits of the command.
    pub min: f64,
    pub max: f64,
    /// Command at the start of control.
    pub first: f64,
}

impl Actuator {
    /// docs/method.md §5 for the case's baffle mode (a case without a baffle acts like a fixed
    /// one).
    pub fn for_case(case: &Case) -> Self {
        let mode = case.baffle.as_ref().map(|b| b.mode).unwrap_or(BaffleMode::Fixed);
        match mode {
            BaffleMode::ActiveStrain => {
                Self { mode, step: 0.01, min: 0.0, max: 2.0 * NEUTRAL_CHI, first: NEUTRAL_CHI }
            }
            _ => Self { mode, step: 0.1, min: -0.2, max: 0.2, first: 0.15 },
        }
    }

    /// Whether the command is a base velocity (the base translates).
    pub fn moves_base(&self) -> bool {
        matches!(self.mode, BaffleMode::MovingElastic | BaffleMode::MovingRigid)
    }

    /// The command an interval ramps to after `previous` for `action` (clipped to `[-1, 1]`, a
    /// non-finite action counting as 0), setting `info`'s action and command clipping flags.
    pub fn target(&self, previous: f64, action: f32, info: &mut StepInfo) -> f64 {
        let a = if action.is_finite() { action.clamp(-1.0, 1.0) } else { 0.0 };
        info.action_clipped = a != action;
        let wanted = previous + self.step * a as f64;
        let target = wanted.clamp(self.min, self.max);
        info.command_clipped = target != wanted;
        target
    }

    /// The command held over advection step `j` of the `n` of an interval ramping from
    /// `previous` to `target`: the ramp's value at the step's midpoint, stopped at the base
    /// bound for a base now at `base_displacement` (`Some` for a driven baffle), which sets
    /// `info.base_clipped`. `dt` is the advection step (s).
    pub fn applied(
        &self,
        (previous, target): (f64, f64),
        (j, n): (u64, u64),
        base_displacement: Option<f64>,
        dt: f64,
        info: &mut StepInfo,
    ) -> f64 {
        let s = (j as f64 + 0.5) / n.max(1) as f64;
        let mut applied = previous + (target - previous) * s;
        if let (true, Some(x)) = (self.moves_base(), base_displacement) {
            let (lo, hi) = ((-BASE_BOUND - x) / dt, (BASE_BOUND - x) / dt);
            if applied > hi || applied < lo {
                applied = applied.clamp(lo, hi);
                info.base_clipped = true;
            }
        }
        applied
    }

    /// The command at the end of an interval that ramped to `target`, the base now at
    /// `base_displacement`: a base at the bound whose command still points outward is stopped
    /// (command 0, `info.base_clipped`).
    pub fn end_of_interval(&self, target: f64, base_displacement: f64, info: &mut StepInfo) -> f64 {
        let at_bound = base_displacement.abs() >= BASE_BOUND * (1.0 - 1e-9);
        if self.moves_base() && at_bound && target * base_displacement > 0.0 {
            info.base_clipped = true;
            0.0
        } else {
            target
        }
    }

    /// The command with no control (base at rest, or the straight baffle).
    pub fn neutral(&self) -> f64 {
        if self.mode == BaffleMode::ActiveStrain {
            NEUTRAL_CHI
        } else {
            0.0
        }
    }
}

/// Probe points of the observation for one tank (docs/method.md §5).
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationLayout {
    pub velocity: Vec<Vec2>,
    pub gauges: Vec<f32>,
    /// Deformation probe heights (empty unless the baffle is moving elastic).
    pub deflection: Vec<f32>,
    /// The excitation's angular frequency ω_e (rad/s) when the observation ends with its phase
    /// (`control.observe_phase`).
    pub phase_omega: Option<f64>,
}

impl ObservationLayout {
    pub fn for_case(case: &Case) -> Self {
        let (l, d) = (case.tank.length as f32, case.fluid.depth as f32);
        let mut velocity = Vec::with_capacity(24);
        for x in [0.2, 0.4, 0.6, 0.8] {
            for y in [0.1, 0.3, 0.5, 0.7, 0.9] {
                velocity.push(Vec2::new(x * l, y * d));
            }
        }
        for (x, y) in [(0.45, 0.5), (0.55, 0.5), (0.45, 0.9), (0.55, 0.9)] {
            velocity.push(Vec2::new(x * l, y * d));
        }
        let mut gauges = vec![case.probes.left_gauge as f32];
        gauges.extend((1..=9).map(|k| 0.1 * k as f32 * l));
        gauges.push(case.probes.right_gauge as f32);
        let elastic = case.baffle.as_ref().is_some_and(|b| b.mode == BaffleMode::MovingElastic);
        let deflection = if elastic { DEFLECTION_HEIGHTS.to_vec() } else { Vec::new() };
        let omega = 2.0 * std::f64::consts::PI * case.excitation.frequency;
        let phase_omega = case.control.observe_phase.then_some(omega);
        Self { velocity, gauges, deflection, phase_omega }
    }

    pub fn len(&self) -> usize {
        let phase = if self.phase_omega.is_some() { 2 } else { 0 };
        2 * self.velocity.len() + self.gauges.len() + 2 + self.deflection.len() + phase
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The observation in the documented order from its measured parts: the velocity at
    /// `self.velocity` and η at `self.gauges` (`sample`), the command, the base displacement, the
    /// deflections at `self.deflection`, and with `phase_omega` the excitation's phase
    /// `cos ω_e t`, `sin ω_e t` at the sample's time (s, on the excitation's clock).
    pub fn assemble(
        &self,
        sample: &ProbeSample,
        actuator: &Actuator,
        command: f64,
        base_displacement: f64,
        deflection: &[f32],
    ) -> Vec<f32> {
        let mut obs = Vec::with_capacity(self.len());
        for v in &sample.velocity {
            obs.extend([v.x, v.y]);
        }
        obs.extend_from_slice(&sample.eta);
        let x = if actuator.moves_base() { base_displacement as f32 } else { 0.0 };
        obs.extend([command as f32, x]);
        obs.extend_from_slice(deflection);
        if let Some(omega) = self.phase_omega {
            let (sin, cos) = (omega * sample.t).sin_cos();
            obs.extend([cos as f32, sin as f32]);
        }
        debug_assert_eq!(obs.len(), self.len());
        obs
    }

    /// The probe layout that measures this observation's points (a batch's measurements).
    pub fn probe_layout(&self) -> ProbeLayout {
        ProbeLayout {
            gauges: self.gauges.clone(),
            velocity: self.velocity.clone(),
            deformation: self.deflection.clone(),
        }
    }

    /// The observation of a tank measured as `probe` at this layout's points
    /// ([`ObservationLayout::probe_layout`]), its command now `command`. Without a baffle the
    /// base displacement and the deflections read 0.
    pub fn observe(&self, actuator: &Actuator, command: f64, probe: &TankProbe) -> Vec<f32> {
        let (base, deflection) = match probe.baffle.as_ref() {
            Some(b) => (b.base_displacement, b.deflection.clone()),
            None => (0.0, vec![0.0; self.deflection.len()]),
        };
        self.assemble(&probe.sample, actuator, command, base, &deflection)
    }

    /// Names of the observation's values, in order (for CSV headers and documentation).
    pub fn names(&self) -> Vec<String> {
        let mut n = Vec::with_capacity(self.len());
        for p in &self.velocity {
            n.push(format!("u_x{:.3}_y{:.3}", p.x, p.y));
            n.push(format!("v_x{:.3}_y{:.3}", p.x, p.y));
        }
        n.extend(self.gauges.iter().map(|x| format!("eta_x{x:.3}")));
        n.push("base_velocity_or_chi".into());
        n.push("base_displacement".into());
        n.extend(self.deflection.iter().map(|y| format!("deflection_y{y:.3}")));
        if self.phase_omega.is_some() {
            n.extend(["excitation_cos".into(), "excitation_sin".into()]);
        }
        n
    }
}

/// Advection steps of `dt` (s) per output interval of `case`: a trace samples every this many.
pub fn output_steps(case: &Case, dt: f64) -> u64 {
    ((case.output.interval / dt).round() as u64).max(1)
}

/// Advection steps `[first, last)` of action `k` of an episode that started at step `start`,
/// `dt` the advection step (s): the whole steps that cover `[k t_a, (k + 1) t_a)`.
pub fn interval_steps(start: u64, k: usize, dt: f64) -> (u64, u64) {
    let k = k as f64;
    let first = start + (k * ACTION_INTERVAL / dt).round() as u64;
    let last = start + ((k + 1.0) * ACTION_INTERVAL / dt).round() as u64;
    (first, last)
}

/// The reward of docs/method.md §5: `r = η_b - max(|η_l - d|, |η_r - d|)` (m).
pub fn reward(eta_b: f64, depth: f64, eta_l: f64, eta_r: f64) -> f64 {
    eta_b - (eta_l - depth).abs().max((eta_r - depth).abs())
}

/// A tank at its warm-start state, ready to be cloned into a new episode.
#[derive(Debug, Clone)]
pub struct TankPrototype {
    /// The case of this tank (its frequency and depth).
    pub case: Case,
    /// The simulation at the warm-start time, its baffle as the case drives it.
    pub sim: TankSimulation,
    /// Reward offset η_b and the warm-up's η_mean (m).
    pub eta_b: f64,
    pub eta_mean_warmup: Option<f64>,
    /// Simulated time at which control starts (s).
    pub control_start: f64,
}

impl TankPrototype {
    /// The tank of `case` at the stored warm start `warm` (which must be for this case).
    pub fn new(case: &Case, warm: &WarmStart) -> Self {
        let mut sim = TankSimulation::new(case);
        sim.fluid = warm.fluid.clone();
        // The same clock: the warm-up (baffle fixed) and the driven tank share Dt, but count from
        // the stored time in case a mode ever changes it.
        let dt = sim.params.advection_dt as f64;
        sim.restore_steps((warm.time / dt).round() as u64);
        Self {
            case: case.clone(),
            control_start: sim.time(),
            sim,
            eta_b: warm.eta_b,
            eta_mean_warmup: warm.eta_mean,
        }
    }
}

/// One sample of a tank's trace (for evaluation outputs), every `output.interval`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TraceSample {
    /// Simulated time (s).
    pub t: f64,
    pub eta_l: f64,
    pub eta_r: f64,
    /// Applied base velocity (m/s) or χ over the last advection step.
    pub applied: f64,
    /// Base displacement X_b (m).
    pub base_displacement: f64,
    /// Fluid kinetic and potential energy, baffle kinetic and elastic energy (J per m).
    pub fluid_kinetic: f64,
    pub fluid_potential: f64,
    pub baffle_kinetic: f64,
    pub baffle_elastic: f64,
}

impl TraceSample {
    /// The sample at time `t` (s) of a tank measured as `probe`, `applied` held over its last
    /// advection step.
    pub fn of(t: f64, applied: f64, probe: &TankProbe) -> Self {
        let baffle = probe.baffle.as_ref();
        TraceSample {
            t,
            eta_l: probe.sample.eta_left() as f64,
            eta_r: probe.sample.eta_right() as f64,
            applied,
            base_displacement: baffle.map_or(0.0, |b| b.base_displacement),
            fluid_kinetic: probe.kinetic_energy,
            fluid_potential: probe.potential_energy,
            baffle_kinetic: baffle.map_or(0.0, |b| b.kinetic_energy),
            baffle_elastic: baffle.map_or(0.0, |b| b.elastic_energy),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reward_is_eta_b_minus_the_larger_gauge_elevation() {
        // η_b = 50 mm, d = 200 mm: left 30 mm up, right 20 mm down → 50 - 30 = 20 mm.
        assert!((reward(0.05, 0.2, 0.23, 0.18) - 0.02).abs() < 1e-12);
        // The right gauge's 40 mm trough dominates the left's 10 mm crest → 10 mm.
        assert!((reward(0.05, 0.2, 0.21, 0.16) - 0.01).abs() < 1e-12);
        // Calm water earns η_b; a wave above η_b earns a negative reward.
        assert_eq!(reward(0.05, 0.2, 0.2, 0.2), 0.05);
        assert!((reward(0.05, 0.2, 0.27, 0.2) + 0.02).abs() < 1e-12);
    }

    #[test]
    fn actuators_follow_spec_limits() {
        let mut case = Case::default_case();
        let a = Actuator::for_case(&case);
        assert_eq!((a.step, a.min, a.max, a.first), (0.1, -0.2, 0.2, 0.15));
        assert!(a.moves_base());
        case.baffle.as_mut().unwrap().mode = BaffleMode::ActiveStrain;
        let s = Actuator::for_case(&case);
        assert_eq!((s.step, s.min, s.max, s.first), (0.01, 0.0, 0.06, 0.03));
        assert!(!s.moves_base());
    }

    #[test]
    fn observation_layout_follows_spec_and_depth() {
        let mut case = Case::default_case();
        let l = ObservationLayout::for_case(&case);
        assert_eq!(l.len(), OBS_LEN_ELASTIC);
        assert_eq!(l.names().len(), OBS_LEN_ELASTIC);
        // The coarse baseline lists the 24 points of docs/method.md §5 for d = 0.2 m in the same
        // order.
        assert_eq!(case.probes.velocity.len(), 24);
        for (p, q) in l.velocity.iter().zip(&case.probes.velocity) {
            assert!((p.x as f64 - q[0]).abs() < 1e-6 && (p.y as f64 - q[1]).abs() < 1e-6);
        }
        assert_eq!(l.gauges.len(), 11);
        assert_eq!((l.gauges[0], l.gauges[10]), (0.032, 0.968));
        assert!((l.gauges[5] - 0.5).abs() < 1e-6);
        case.fluid.depth = 0.25;
        case.baffle.as_mut().unwrap().mode = BaffleMode::MovingRigid;
        let r = ObservationLayout::for_case(&case);
        assert_eq!(r.len(), OBS_LEN_RIGID);
        assert!((r.velocity[4].y - 0.225).abs() < 1e-6);
    }

    #[test]
    fn the_excitation_phase_ends_the_observation_only_when_asked() {
        let mut case = Case::default_case();
        let plain = ObservationLayout::for_case(&case);
        assert_eq!(plain.phase_omega, None);
        case.control.observe_phase = true;
        let l = ObservationLayout::for_case(&case);
        assert_eq!((l.len(), l.names().len()), (OBS_LEN_ELASTIC + 2, OBS_LEN_ELASTIC + 2));
        assert_eq!(l.names()[OBS_LEN_ELASTIC..], ["excitation_cos", "excitation_sin"]);
        let a = Actuator::for_case(&case);
        // A quarter period after 20 s (22 whole periods at 1.1 Hz): cos 0, sin 1.
        let sample = ProbeSample {
            t: 20.0 + 0.25 / 1.1,
            eta: vec![0.2; 11],
            velocity: vec![Vec2::ZERO; 24],
        };
        let deflection = [0.0; 4];
        let obs = l.assemble(&sample, &a, 0.15, 0.0, &deflection);
        let without = plain.assemble(&sample, &a, 0.15, 0.0, &deflection);
        assert_eq!(obs[..OBS_LEN_ELASTIC], without[..]);
        assert!(obs[OBS_LEN_ELASTIC].abs() < 1e-5 && (obs[OBS_LEN_ELASTIC + 1] - 1.0).abs() < 1e-5);
        // The warm start does not see it.
        let mut other = case.clone();
        other.control.observe_phase = false;
        use crate::env::warmup::warmup_key;
        assert_eq!(warmup_key(&case), warmup_key(&other));
        // A case without it serializes as before the field existed.
        assert!(!toml::to_string(&other.control).unwrap().contains("observe_phase"));
    }
}
