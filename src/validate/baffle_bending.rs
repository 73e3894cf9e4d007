//! Dry bending of a case's baffle: the baffle exactly as the tank builds it (its particles, its
//! rigid base held fixed, its modelled thickness with the E and ρ_s that keep EI and mass per
//! height, its solid sub-step), with no fluid and no gravity, against clamped–free beam theory
//! in plane strain for the baffle as built:
//! - **first bending frequency**: released with the first mode's velocity profile,
//!   `ω₁ = (k₁L)²/L² sqrt(E' I / (ρ_s t))`, `k₁L = 1.8751`, `E' = E/(1 - ν²)`, `I = t³/12`,
//!   `L` the elastic length (height − base height), `t` the physical thickness;
//! - **tip deflection under a uniform load**: a horizontal body acceleration `a` on every free
//!   particle (a load `q = ρ_s t a` per metre of height), ramped in smoothly and then held;
//!   the mean of the top particle row's deflection over two of its measured periods against
//!   `w(s) = q s² (6L² − 4Ls + s²)/(24 E'I)` at the row's height `s` above the clamp
//!   (`q L⁴/(8 E'I)` at the tip, half a particle spacing higher).
//!
//! Both are run for the default case (or the case at `--dp`) and for the paper case
//! (`baseline.toml`, 4 particles across the 6 mm baffle); the check is both within
//! [`TOLERANCE`]. Gravity is left out: on the standing baffle it is an axial load, which beam
//! theory's frequency does not have (dry, it would lower it by about 3–4 %, estimated from the
//! ratio of its weight to its self-weight buckling load, 7.837 E'I/L³; in the tank, buoyancy
//! takes most of it).

use serde_json::json;

use super::dry::DrySolid;
use super::oscillating_plate::{first_mode, half_period_crossings};
use super::{ValidateError, ValidationReport};
use crate::batch::Backend;
use crate::case::{BaffleMode, Case};
use crate::gpu::dry_solid::sample_points;
use crate::math::Vec2;
use crate::scene::Scene;
use crate::solid::Solid;
use crate::sph::baffle::TankBaffle;
use crate::sph::params::SimParams;

/// The paper's case (dp = 1.5 mm): the second baffle checked.
pub const PAPER_CASE: &str = include_str!("../../assets/cases/baseline.toml");
/// `k₁L` of the first clamped–free bending mode (the first root of `1 + cos x cosh x = 0`).
pub const K1L: f64 = 1.875_104_068_711_961;
/// Allowed relative error of the frequency and of the tip deflection.
pub const TOLERANCE: f64 = 0.03;
/// Tip amplitude of the free vibration, relative to the elastic length (linear bending).
pub const AMPLITUDE_OVER_LENGTH: f64 = 1.0e-3;
/// Static tip deflection of the load case, relative to the elastic length.
pub const DEFLECTION_OVER_LENGTH: f64 = 2.0e-3;
/// Simulated time of the free vibration, in periods of beam theory: the zero crossings after a
/// quarter period give at least 5 half periods for a baffle up to 30 % softer than theory.
pub const FREE_PERIODS: f64 = 4.3;
/// Ramp of the load (a half cosine from 0 to `a`), in periods of beam theory.
pub const RAMP_PERIODS: f64 = 2.0;
/// Tip samples per period of beam theory.
const SAMPLES_PER_PERIOD: f64 = 400.0;

/// Beam theory for a case's baffle as built (its physical thickness, E, ρ_s and ν).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamTheory {
    /// Height of the clamp (m): the rigid base's top, from which `s` is measured.
    pub clamp_height: f64,
    /// Elastic length L = height − base height (m).
    pub length: f64,
    /// Physical thickness t (m).
    pub thickness: f64,
    /// Plane-strain modulus E' = E/(1 − ν²) (Pa).
    pub plane_strain_modulus: f64,
    /// Mass per area of the beam's side, ρ_s t (kg/m²).
    pub mass_per_length: f64,
}

impl BeamTheory {
    /// `None` without a baffle.
    pub fn of(case: &Case) -> Option<Self> {
        let b = case.baffle.as_ref()?;
        Some(Self {
            clamp_height: b.base_height,
            length: b.height - b.base_height,
            thickness: b.thickness,
            plane_strain_modulus: b.youngs_modulus / (1.0 - b.poisson_ratio * b.poisson_ratio),
            mass_per_length: b.density * b.thickness,
        })
    }

    /// Bending stiffness E' I per metre of depth (N m).
    pub fn stiffness(&self) -> f64 {
        self.plane_strain_modulus * self.thickness.powi(3) / 12.0
    }

    /// First bending angular frequency ω₁ (rad/s).
    pub fn omega(&self) -> f64 {
        (K1L / self.length).powi(2) * (self.stiffness() / self.mass_per_length).sqrt()
    }

    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega()
    }

    /// Tip deflection under a uniform load from a body acceleration `acc` (m/s²) (m).
    pub fn tip_deflection(&self, acc: f64) -> f64 {
        self.deflection(self.length, acc)
    }

    /// Deflection `w(s) = q s² (6L² − 4Ls + s²)/(24 E'I)` at `s` (m) above the clamp under the
    /// uniform load of a body acceleration `acc` (m/s²) (m); `q L⁴/(8 E'I)` at the tip.
    pub fn deflection(&self, s: f64, acc: f64) -> f64 {
        let (q, l) = (self.mass_per_length * acc, self.length);
        q * s * s * (6.0 * l * l - 4.0 * l * s + s * s) / (24.0 * self.stiffness())
    }
}

/// One dry run of a baffle: the tip's deflection over time.
#[derive(Debug, Clone)]
pub struct BendingRun {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Tip deflection (m): the top row's mean horizontal displacement.
    pub tip: Vec<f64>,
    pub finite: bool,
}

/// The case's baffle as the tank builds it, bending (base held fixed whatever the case's mode).
#[derive(Clone)]
pub struct DryBaffle {
    pub baffle: TankBaffle,
    pub theory: BeamTheory,
    /// Particles across the modelled thickness.
    pub across: usize,
    /// Free (not base) particles.
    pub free: usize,
    /// The top row's particles, whose mean deflection is the tip's, and its reference height (m).
    tip_row: Vec<usize>,
    tip_height: f64,
}

impl DryBaffle {
    pub fn new(case: &Case) -> Result<Self, ValidateError> {
        let mut case = case.clone();
        let b = case.baffle.as_mut().ok_or(ValidateError::NoBaffle)?;
        b.mode = BaffleMode::MovingElastic;
        let theory = BeamTheory::of(&case).ok_or(ValidateError::NoBaffle)?;
        let scene = Scene::from_case(&case);
        let params = SimParams::from_case(&case);
        let baffle = TankBaffle::new(&case, &scene, &params, 0)?.ok_or(ValidateError::NoBaffle)?;
        let across = baffle.deflection_row(0.0).len();
        let free = baffle.solid.reference.constrained.iter().filter(|c| !**c).count();
        let tip_row = baffle.deflection_row(baffle.height);
        let tip_height = tip_row.first().map_or(0.0, |&i| baffle.solid.reference.pos0[i].y) as f64;
        Ok(Self { baffle, theory, across, free, tip_row, tip_height })
    }

    /// Tip deflection (m): the top row's, from the displacement of each of its particles.
    fn tip(&self, displacement: impl Fn(usize) -> Vec2) -> f64 {
        let b = &self.baffle;
        b.deflection_of(&self.tip_row, displacement, b.actuator.drive.base_displacement) as f64
    }

    /// Where the discrete clamp ends (m): midway between the highest base row and the lowest
    /// free row.
    fn discrete_clamp(&self) -> f64 {
        let r = &self.baffle.solid.reference;
        let (mut base, mut free) = (f32::NEG_INFINITY, f32::INFINITY);
        for (p, c) in r.pos0.iter().zip(&r.constrained) {
            if *c {
                base = base.max(p.y);
            } else {
                free = free.min(p.y);
            }
        }
        0.5 * (base + free) as f64
    }

    /// Integrates `solid` (this baffle's, in some initial state) on `backend` for `duration`
    /// (s) with the free particles accelerated by `acc(t)` (m/s², horizontal), sampling the tip
    /// [`SAMPLES_PER_PERIOD`] times per theory period, reporting progress in [0, 1].
    fn run(
        &self,
        solid: Solid,
        duration: f64,
        acc: impl Fn(f64) -> f64,
        backend: &Backend,
        progress: &mut dyn FnMut(f64),
    ) -> Result<BendingRun, ValidateError> {
        let dt = self.baffle.sub_dt;
        let steps = (duration / dt as f64).ceil() as usize;
        let every =
            ((self.theory.period() / SAMPLES_PER_PERIOD / dt as f64).floor() as usize).max(1);
        let (mut t, mut tip) = (vec![0.0], vec![self.tip(|i| solid.body.displacement[i])]);
        let mut dry = DrySolid::new(solid, dt, backend)?;
        // Blocks of whole samples, about 20 of them: the progress and the finite check.
        let block = every * (steps / every / 20).max(1);
        let (mut done, mut finite) = (0, true);
        while done < steps {
            let n = block.min(steps - done);
            let loads: Vec<Vec2> = (done..done + n)
                .map(|k| Vec2::new(acc((k as f64 + 0.5) * dt as f64) as f32, 0.0))
                .collect();
            let samples = dry.advance(&loads, &self.tip_row, every)?;
            for (k, row) in sample_points(n, every).zip(samples.chunks(self.tip_row.len())) {
                t.push((done + k) as f64 * dt as f64);
                // The row's displacements, in the order of `tip_row`.
                let b = &self.baffle;
                let slots: Vec<usize> = (0..row.len()).collect();
                let base = b.actuator.drive.base_displacement;
                tip.push(b.deflection_of(&slots, |k| row[k], base) as f64);
            }
            done += n;
            progress(done as f64 / steps as f64);
            if !dry.is_finite()? {
                finite = false;
                break;
            }
        }
        Ok(BendingRun { t, tip, finite })
    }
}

/// The measured figures of one baffle.
#[derive(Debug, Clone)]
pub struct BendingResult {
    pub metrics: serde_json::Value,
    pub frequency_error: f64,
    pub deflection_error: f64,
    pub half_periods: usize,
    pub finite: bool,
}

/// Runs both checks on `case`'s baffle on `backend`, reporting progress in [0, 1].
pub fn measure(
    case: &Case,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<BendingResult, ValidateError> {
    let dry = DryBaffle::new(case)?;
    let theory = dry.theory;
    let period = theory.period();
    let clamp = theory.clamp_height;

    // Free vibration from the first mode's velocity profile.
    let speed = AMPLITUDE_OVER_LENGTH * theory.length * theory.omega();
    let mut released = dry.baffle.solid.clone();
    for i in 0..released.len() {
        if !released.reference.constrained[i] {
            let s = (released.reference.pos0[i].y as f64 - clamp).max(0.0);
            released.body.vel[i] =
                Vec2::new((speed * first_mode(s, theory.length, K1L)) as f32, 0.0);
        }
    }
    let free =
        dry.run(released, FREE_PERIODS * period, |_| 0.0, backend, &mut |f| progress(0.4 * f))?;
    let start = free.t.iter().position(|&t| t >= 0.25 * period).unwrap_or(free.t.len());
    let (measured, half_periods) =
        half_period_crossings(&free.t[start..], &free.tip[start..]).unwrap_or((f64::NAN, 0));
    let frequency = 1.0 / measured;
    let frequency_theory = 1.0 / period;
    let frequency_error = (frequency - frequency_theory) / frequency_theory;

    // The load, ramped in, then held for two measured periods.
    let acc = DEFLECTION_OVER_LENGTH * theory.length / theory.tip_deflection(1.0);
    let ramp = RAMP_PERIODS * period;
    let hold = if measured.is_finite() { 2.0 * measured } else { 2.0 * period };
    let load = |t: f64| {
        acc * if t < ramp { 0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos()) } else { 1.0 }
    };
    let at_rest = dry.baffle.solid.clone();
    let loaded = dry.run(at_rest, ramp + hold, load, backend, &mut |f| progress(0.4 + 0.6 * f))?;
    progress(1.0);
    let held: Vec<f64> =
        loaded.t.iter().zip(&loaded.tip).filter(|(t, _)| **t >= ramp).map(|(_, d)| *d).collect();
    let deflection = held.iter().sum::<f64>() / held.len().max(1) as f64;
    let tip_s = dry.tip_height - clamp;
    let deflection_theory = theory.deflection(tip_s, acc);
    let deflection_error = (deflection - deflection_theory) / deflection_theory;

    let b = case.baffle.as_ref().ok_or(ValidateError::NoBaffle)?;
    let finite = free.finite && loaded.finite;
    let metrics = json!({
        "case": case.name,
        "dp": case.resolution.dp,
        "solid_dp_m": b.solid_spacing(case.resolution.dp),
        "thickness_m": b.thickness,
        "model_thickness_m": b.effective().thickness,
        "particles_across": dry.across,
        "free_particles": dry.free,
        "elastic_length_m": theory.length,
        "clamp_height_m": clamp,
        "clamp_height_discrete_m": dry.discrete_clamp(),
        "tip_row_height_above_clamp_m": tip_s,
        "gradient": dry.baffle.solid.params.gradient.to_string(),
        "sub_dt_s": dry.baffle.sub_dt,
        "frequency_hz": frequency,
        "frequency_theory_hz": frequency_theory,
        "frequency_error_rel": frequency_error,
        "half_periods_measured": half_periods,
        "load_acceleration_m_s2": acc,
        "tip_deflection_m": deflection,
        "tip_deflection_theory_m": deflection_theory,
        "tip_deflection_theory_at_tip_m": theory.tip_deflection(acc),
        "tip_deflection_error_rel": deflection_error,
        "finite": finite,
    });
    Ok(BendingResult { metrics, frequency_error, deflection_error, half_periods, finite })
}

/// Runs the default case's baffle (`base`) and the paper case's on `backend`.
pub fn run(
    base: &Case,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let paper = Case::from_toml_str(PAPER_CASE)?;
    // The paper's baffle has about 4× the particles and a sub-step about ¼ as long.
    let first = measure(base, backend, &mut |f| progress(f / 17.0))?;
    let second = measure(&paper, backend, &mut |f| progress((1.0 + 16.0 * f) / 17.0))?;
    let ok = |r: &BendingResult| {
        r.finite
            && r.half_periods >= 5
            && r.frequency_error.abs() <= TOLERANCE
            && r.deflection_error.abs() <= TOLERANCE
    };
    let pass = ok(&first) && ok(&second);
    Ok(ValidationReport {
        case: "baffle-bending".into(),
        metrics: json!({ "default": first.metrics, "paper": second.metrics }),
        reference: json!({
            "frequency": "omega_1 = (k1 L)^2 / L^2 sqrt(E' I / (rho_s t)), k1 L = 1.8751, \
                          E' = E / (1 - nu^2), I = t^3 / 12 (clamped-free, plane strain)",
            "tip_deflection": "w(s) = q s^2 (6 L^2 - 4 L s + s^2) / (24 E' I), q = rho_s t a, at \
                               the top row's height s (q L^4 / (8 E' I) at s = L)",
            "length": "L = baffle height - base height; t, E, rho_s, nu as built",
            "source": "Euler-Bernoulli beam theory, clamped at the base's top",
        }),
        tolerance: json!({
            "frequency_error_rel": TOLERANCE,
            "tip_deflection_error_rel": TOLERANCE,
            "half_periods_measured": ">= 5",
        }),
        pass,
    })
}
