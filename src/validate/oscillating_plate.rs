//! Gray–Monaghan–Swift oscillating plate (Gray, Monaghan & Swift 2001; SPHinXsys
//! `test_2d_oscillating_beam`): a plate of length L = 0.2 m and thickness H = 0.02 m, clamped at
//! its left end, ρ = 1000 kg/m³, E = 2 MPa, ν = 0.4, no gravity, released with the first bending
//! mode's velocity profile
//! `v_y(x) = V_f c0 [M(cos kx - cosh kx) - N(sin kx - sinh kx)]/Q`, `kL = 1.875`,
//! `M = sin kL + sinh kL`, `N = cos kL + cosh kL`, `Q = 2(cos kL sinh kL - sin kL cosh kL)`,
//! `c0 = sqrt(K/ρ)`, `V_f = 0.01`. The tip's vertical displacement is compared with thin-plate
//! theory `ω² = E H² k⁴/(12 ρ (1 - ν²))` (period 0.2538 s), at the default resolution and at
//! twice it; the period must be within 5 % at the default and closer at the finer one.
//!
//! The clamp is [`CLAMP_LAYERS`] columns of particles left of x = 0 whose position and velocity
//! are held fixed (the constrained base of the solid).

use serde_json::json;

use super::dry::DrySolid;
use super::{interpolate, read_table, ValidateError, ValidationReport};
use crate::batch::Backend;
use crate::kernel::WendlandC2;
use crate::math::Vec2;
use crate::solid::{Solid, SolidGradient, SolidMaterial, SolidParams};

/// Analytical tip deflection (Euler–Bernoulli), time (s) against deflection (m).
pub const REFERENCE: &str =
    include_str!("../../assets/validation/oscillating_plate_analytical_Vf0.01.dat");

/// Plate length L (m).
pub const LENGTH: f64 = 0.2;
/// Plate thickness H (m).
pub const THICKNESS: f64 = 0.02;
/// Velocity factor V_f (-).
pub const VELOCITY_FACTOR: f64 = 0.01;
/// `kL` of the first clamped–free bending mode.
pub const KL: f64 = 1.875;
/// Default particle spacing (m): H/dp = 14, the coarsest plate within a margin of the 5 %
/// tolerance (measured: +14 % at H/dp = 6, +6.0 % at 10, +4.6 % at 12, +3.7 % at 14, +2.3 % at
/// 20; the error falls about as dp², towards the ~1 % by which a plate of H/L = 0.1 is
/// softer in shear than thin-plate theory).
pub const DEFAULT_DP: f64 = THICKNESS / 14.0;
/// Particle columns of the clamp, left of x = 0.
pub const CLAMP_LAYERS: usize = 4;
/// Smoothing length ratio h/dp.
pub const H_OVER_DP: f64 = 1.3;
/// Allowed relative period error at the default resolution.
pub const PERIOD_TOLERANCE: f64 = 0.05;
/// Simulated time in reference periods: the period is measured from the zero crossings (either
/// direction) after the first peak, near T/2, T, 3T/2 and 2T.
pub const PERIODS_SIMULATED: f64 = 2.3;

/// The plate material.
pub fn material() -> SolidMaterial {
    SolidMaterial { rho0: 1000.0, youngs_modulus: 2.0e6, poisson_ratio: 0.4 }
}

/// Thin-plate angular frequency `ω = sqrt(E H² k⁴/(12 ρ (1 - ν²)))` (rad/s).
pub fn analytic_omega() -> f64 {
    let m = material();
    let k = KL / LENGTH;
    let (e, nu, rho) = (m.youngs_modulus as f64, m.poisson_ratio as f64, m.rho0 as f64);
    (e * THICKNESS * THICKNESS * k.powi(4) / (12.0 * rho * (1.0 - nu * nu))).sqrt()
}

/// Analytic period `2π/ω` (s).
pub fn analytic_period() -> f64 {
    2.0 * std::f64::consts::PI / analytic_omega()
}

/// `c0 = sqrt(K/ρ)` (m/s).
pub fn c0() -> f64 {
    material().sound_speed() as f64
}

/// Initial vertical velocity of the first mode at `x` (m/s); `v_y(L) = V_f c0`.
pub fn initial_velocity(x: f64) -> f64 {
    VELOCITY_FACTOR * c0() * first_mode(x, LENGTH, KL)
}

/// The first clamped–free bending mode of a beam of `length` at `x` from the clamp, with
/// `k = kl/length`: `[M(cos kx - cosh kx) - N(sin kx - sinh kx)]/Q`, `M = sin kL + sinh kL`,
/// `N = cos kL + cosh kL`, `Q = 2(cos kL sinh kL - sin kL cosh kL)`; 1 at the free end.
pub fn first_mode(x: f64, length: f64, kl: f64) -> f64 {
    let m = kl.sin() + kl.sinh();
    let n = kl.cos() + kl.cosh();
    let q = 2.0 * (kl.cos() * kl.sinh() - kl.sin() * kl.cosh());
    let kx = kl / length * x;
    (m * (kx.cos() - kx.cosh()) - n * (kx.sin() - kx.sinh())) / q
}

/// Discretisation of the plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateSetup {
    /// Particle spacing dp (m) (default: [`DEFAULT_DP`]).
    pub dp: f64,
    /// Smoothing length ratio h/dp (default: [`H_OVER_DP`]).
    pub h_over_dp: f64,
    /// Artificial damping factor of the solid (default: 0.25).
    pub damping_factor: f32,
    /// Particle columns of the clamp (default: [`CLAMP_LAYERS`]).
    pub clamp_layers: usize,
    /// The solid's gradient operator (default: the quadratic one).
    pub gradient: SolidGradient,
}

impl Default for PlateSetup {
    fn default() -> Self {
        Self {
            dp: DEFAULT_DP,
            h_over_dp: H_OVER_DP,
            damping_factor: 0.25,
            clamp_layers: CLAMP_LAYERS,
            gradient: SolidGradient::default(),
        }
    }
}

impl PlateSetup {
    pub fn with_dp(dp: f64) -> Self {
        Self { dp, ..Self::default() }
    }
}

/// The plate at spacing `dp` (m): clamp columns at x < 0 (constrained), the beam on [0, L],
/// particles at cell centres, released with [`initial_velocity`]. Returns the solid and the
/// index of the tip particle (nearest to (L, H/2)).
pub fn build_plate(setup: &PlateSetup) -> Result<(Solid, usize), ValidateError> {
    let dp = setup.dp;
    let nx = (LENGTH / dp).round() as i64;
    let ny = (THICKNESS / dp).round() as i64;
    let mut pos = Vec::new();
    let mut constrained = Vec::new();
    for i in -(setup.clamp_layers as i64)..nx {
        for j in 0..ny {
            let x = (i as f64 + 0.5) * dp;
            let y = (j as f64 + 0.5) * dp;
            pos.push(Vec2::new(x as f32, y as f32));
            constrained.push(i < 0);
        }
    }
    let params = SolidParams {
        material: material(),
        kernel: WendlandC2::new((setup.h_over_dp * dp) as f32),
        damping_factor: setup.damping_factor,
        gradient: setup.gradient,
    };
    let n = pos.len();
    let volume = vec![(dp * dp) as f32; n];
    let mut solid = Solid::new(params, pos, volume, constrained)?;
    for i in 0..n {
        if !solid.reference.constrained[i] {
            let x = solid.reference.pos0[i].x as f64;
            solid.body.vel[i] = Vec2::new(0.0, initial_velocity(x) as f32);
        }
    }
    let target = Vec2::new(LENGTH as f32, (THICKNESS / 2.0) as f32);
    let tip = (0..n)
        .min_by(|&a, &b| {
            let da = (solid.reference.pos0[a] - target).norm();
            let db = (solid.reference.pos0[b] - target).norm();
            da.total_cmp(&db)
        })
        .unwrap_or(0);
    Ok((solid, tip))
}

/// A simulated tip history.
#[derive(Debug, Clone)]
pub struct PlateRun {
    pub dp: f64,
    pub particles: usize,
    /// The solid's gradient operator in use.
    pub gradient: SolidGradient,
    pub sub_steps: usize,
    pub dt_s: f64,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Tip vertical displacement (m).
    pub tip: Vec<f64>,
    /// Whether the state stayed finite.
    pub finite: bool,
    /// Kinetic and strain energy at the start and at the end (J/m).
    pub energy_start: f64,
    pub energy_end: f64,
}

impl PlateRun {
    /// Period and the number of half periods it is measured over, from the zero crossings of
    /// the tip displacement (either direction) after a quarter reference period.
    pub fn period(&self) -> Option<(f64, usize)> {
        let start = self.t.iter().position(|&t| t >= 0.25 * analytic_period())?;
        half_period_crossings(&self.t[start..], &self.tip[start..])
    }
}

/// Sub-steps between two progress reports and finite checks.
const BLOCK: usize = 1000;

/// Runs the plate on `backend` for `duration` (s), sampling the tip every sub-step.
pub fn simulate(
    setup: &PlateSetup,
    duration: f64,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<PlateRun, ValidateError> {
    let (solid, tip) = build_plate(setup)?;
    // The fixed sub-step for the fastest initial speed, the tip's V_f c0.
    let dt = solid.params.time_step((VELOCITY_FACTOR * c0()) as f32);
    let steps = (duration / dt as f64).ceil() as usize;
    let mut t = Vec::with_capacity(steps + 1);
    let mut disp = Vec::with_capacity(steps + 1);
    t.push(0.0);
    disp.push(0.0);
    let energy_start = solid.kinetic_energy() + solid.strain_energy();
    let particles = solid.len();
    let gradient = solid.params.gradient;
    let mut dry = DrySolid::new(solid, dt, backend)?;
    let (mut done, mut finite) = (0, true);
    while done < steps {
        let n = BLOCK.min(steps - done);
        let samples = dry.advance(&vec![Vec2::ZERO; n], &[tip], 1)?;
        for (k, u) in samples.iter().enumerate() {
            t.push((done + k + 1) as f64 * dt as f64);
            disp.push(u.y as f64);
        }
        done += n;
        progress(done as f64 / steps as f64);
        if !dry.is_finite()? {
            finite = false;
            break;
        }
    }
    let solid = dry.solid()?;
    Ok(PlateRun {
        dp: setup.dp,
        particles,
        gradient,
        sub_steps: steps,
        dt_s: dt as f64,
        t,
        tip: disp,
        finite,
        energy_start,
        energy_end: solid.kinetic_energy() + solid.strain_energy(),
    })
}

/// Period `2 (t_last - t_first)/(n - 1)` from the `n` zero crossings of `x` (either direction,
/// linearly interpolated), with the `n - 1` half periods it spans. Unlike
/// [`zero_crossing_period`](crate::analysis::zero_crossing_period) it uses both directions and
/// the raw signal (a deflection about zero), so two periods of signal give three half periods.
pub fn half_period_crossings(t: &[f64], x: &[f64]) -> Option<(f64, usize)> {
    let crossings: Vec<f64> = (1..t.len())
        .filter(|&i| (x[i - 1] < 0.0) != (x[i] < 0.0))
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * (x[i - 1] / (x[i - 1] - x[i])))
        .collect();
    let halves = crossings.len().checked_sub(1).filter(|&h| h > 0)?;
    Some((2.0 * (crossings[halves] - crossings[0]) / halves as f64, halves))
}

fn summary(run: &PlateRun, exact: f64) -> (serde_json::Value, f64, usize) {
    let (period, periods) = run.period().unwrap_or((f64::NAN, 0));
    let err = (period - exact) / exact;
    let first = run.t.iter().take_while(|&&t| t <= exact).count();
    let amplitude = run.tip[..first].iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let value = json!({
        "dp": run.dp,
        "thickness_over_dp": THICKNESS / run.dp,
        "particles": run.particles,
        "gradient": run.gradient.to_string(),
        "dt_s": run.dt_s,
        "sub_steps": run.sub_steps,
        "period_s": period,
        "half_periods_measured": periods,
        "period_error_rel": err,
        "tip_amplitude_m": amplitude,
        "energy_start_j_per_m": run.energy_start,
        "energy_end_j_per_m": run.energy_end,
        "finite": run.finite,
    });
    (value, err, periods)
}

/// Runs the plate at `dp` (default [`DEFAULT_DP`]) and at `dp/2` on `backend`.
pub fn run(
    dp: Option<f64>,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let dp = dp.unwrap_or(DEFAULT_DP);
    let exact = analytic_period();
    let duration = PERIODS_SIMULATED * exact;
    // The finer run costs about 8× the default (4× particles, ½ the sub-step).
    let coarse = simulate(&PlateSetup::with_dp(dp), duration, backend, &mut |f| progress(f / 9.0))?;
    let fine = simulate(&PlateSetup::with_dp(0.5 * dp), duration, backend, &mut |f| {
        progress((1.0 + 8.0 * f) / 9.0)
    })?;
    progress(1.0);
    let (mut metrics, err, periods) = summary(&coarse, exact);
    let (finer, err_fine, periods_fine) = summary(&fine, exact);

    // First-period deflection against the analytical curve (informational).
    let table = read_table(REFERENCE);
    let amplitude_ref = VELOCITY_FACTOR * c0() / analytic_omega();
    let deflection_error = |run: &PlateRun| {
        table
            .iter()
            .filter(|(t, _)| *t <= exact)
            .map(|&(t, d)| (interpolate(&run.t, &run.tip, t) - d).abs())
            .fold(0.0f64, f64::max)
            / amplitude_ref
    };
    metrics["first_period_deflection_max_error_rel"] = json!(deflection_error(&coarse));
    metrics["finer"] = finer;
    metrics["finer"]["first_period_deflection_max_error_rel"] = json!(deflection_error(&fine));

    let pass = coarse.finite
        && fine.finite
        && periods >= 3
        && periods_fine >= 3
        && err.abs() <= PERIOD_TOLERANCE
        && err_fine.abs() < err.abs();
    Ok(ValidationReport {
        case: "oscillating-plate".into(),
        metrics,
        reference: json!({
            "formula": "omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), kL = 1.875",
            "period_s": exact,
            "omega_rad_s": analytic_omega(),
            "tip_amplitude_m": amplitude_ref,
            "deflection_data": "assets/validation/oscillating_plate_analytical_Vf0.01.dat \
                                (SPHinXsys test_2d_oscillating_beam, Analytical.m)",
            "source": "Gray, Monaghan & Swift 2001",
        }),
        tolerance: json!({
            "period_error_rel": PERIOD_TOLERANCE,
            "finer": "|period_error_rel| smaller than at the default resolution",
        }),
        pass,
    })
}
