//! Free decay of the half-tanks' first mode: the default case with its baffle, not shaken, starts
//! at rest with a first-mode cosine surface in each half (up at the outer walls' side of the left
//! half and at the baffle's side of the right one: both halves slosh in phase, as the shaken tank
//! makes them) and rings down. At each gauge (32 mm from the outer walls, the antinodes) the
//! first mode's frequency and damping ratio ζ are fitted to the decay
//! ([`crate::analysis::fit_decay`]) and compared with linear theory for a rigid-walled half-tank,
//! `ω² = g k tanh(k d)`, `k = π / l` with `l` the half's water length. Run with the rigid baffle,
//! then the elastic one.
//!
//! The check is the rigid baffle's frequency at both gauges (linear theory is a rigid-walled
//! theory), and that both baffles' records decay; the elastic baffle's frequency shift and both
//! damping ratios are reported, with the time a transient of the shaken baseline takes to decay
//! to 5 % at that ζ, `ln 20 / (ζ ω_n)`. Linear theory has no damping ratio to compare with (the
//! viscous boundary layers of this tank give ζ of order 1e-3): the measured ζ is the scheme's.
//!
//! In the default case the baffle's top is at the still-water depth (both 0.2 m), so the crest at
//! the baffle washes over it by the initial amplitude: the halves are not fully separate.

use serde_json::json;

use super::{ValidateError, ValidationReport};
use crate::analysis::{fit_decay, sloshing_frequency, Decay};
use crate::batch::{run_sampled, Backend};
use crate::case::{BaffleMode, Case, WaterBlock};

/// Default duration of each ring-down (s): about 11 periods of the half-tank's first mode.
pub const DURATION: f64 = 10.0;
/// Initial amplitude of the cosine surface, relative to the depth (d/20, as the standing wave).
pub const AMPLITUDE_OVER_DEPTH: f64 = 0.05;
/// Allowed relative error of the rigid baffle's damped frequency against linear theory.
pub const FREQUENCY_TOLERANCE: f64 = 0.03;
/// Samples per second of the gauges.
const SAMPLE_RATE: f64 = 200.0;

/// The ring-down case of `base` with its baffle in `mode`: no forcing, gravity from t = 0, a
/// cosine surface of amplitude `AMPLITUDE_OVER_DEPTH · d` in each half. `None` without a baffle.
pub fn case_for(base: &Case, mode: BaffleMode) -> Option<Case> {
    let mut case = base.clone();
    let baffle = case.baffle.as_mut()?;
    baffle.mode = mode;
    let half = 0.5 * baffle.effective().thickness;
    let (x_left, x_right) = (baffle.x_center - half, baffle.x_center + half);
    let d = case.fluid.depth;
    let a = AMPLITUDE_OVER_DEPTH * d;
    // The cosine of a block is `+a` at its left end: up at the left wall and down at the baffle
    // in the left half, up at the baffle and down at the right wall in the right half.
    case.fluid.blocks = vec![
        WaterBlock { x: [0.0, x_left], y: [0.0, d], surface_amplitude: a },
        WaterBlock { x: [x_right, case.tank.length], y: [0.0, d], surface_amplitude: a },
    ];
    case.excitation.amplitude = 0.0;
    case.gravity.ramp_time = 0.0;
    case.name = format!("{}_free_decay_{mode}", base.name);
    Some(case)
}

/// One ring-down: the fits at the left and the right gauge, and the linear frequency of each half.
struct RingDown {
    left: Option<Decay>,
    right: Option<Decay>,
    theory_hz: [f64; 2],
    particles: usize,
}

fn ring_down(
    case: &Case,
    duration: f64,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<RingDown, ValidateError> {
    let mut batch = backend.batch(case, 1)?;
    let dt = batch.params().advection_dt as f64;
    let (mut t, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
    let end = |t: f64| t + 0.5 * dt > duration;
    run_sampled(batch.as_mut(), 1.0 / SAMPLE_RATE, end, |now, probes, _| {
        let s = &probes[0].sample;
        t.push(s.t);
        left.push(s.eta_left() as f64);
        right.push(s.eta_right() as f64);
        progress(now / duration);
        Ok::<_, ValidateError>(())
    })?;
    let particles = batch.read_state()?[0].fluid.len();
    let g = case.gravity.g;
    let d = case.fluid.depth;
    let theory = |b: &WaterBlock| sloshing_frequency(1, b.x[1] - b.x[0], d, g);
    Ok(RingDown {
        left: fit_decay(&t, &left),
        right: fit_decay(&t, &right),
        theory_hz: [theory(&case.fluid.blocks[0]), theory(&case.fluid.blocks[1])],
        particles,
    })
}

/// A gauge's fit as JSON, beside linear theory.
fn gauge_json(fit: &Option<Decay>, theory_hz: f64) -> serde_json::Value {
    match fit {
        Some(f) => {
            let omega_n = 2.0 * std::f64::consts::PI * f.natural_frequency_hz;
            let settle = (f.damping_ratio > 0.0).then(|| 20f64.ln() / (f.damping_ratio * omega_n));
            json!({
                "fit": f,
                "linear_theory_hz": theory_hz,
                "frequency_error_rel": f.damped_frequency_hz / theory_hz - 1.0,
                "transient_to_5_percent_s": settle,
            })
        }
        None => json!({"fit": null, "linear_theory_hz": theory_hz}),
    }
}

/// Runs the ring-down of `base` (the default case unless given) with the rigid and then the
/// elastic baffle, `duration` seconds each.
pub fn run(
    base: &Case,
    duration: f64,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let not_baffled = || {
        ValidateError::Case(crate::case::CaseError::Range {
            field: "baffle".into(),
            value: "none".into(),
            allowed: "free-decay needs a case with a baffle".into(),
        })
    };
    let rigid_case = case_for(base, BaffleMode::Fixed).ok_or_else(not_baffled)?;
    let elastic_case = case_for(base, BaffleMode::MovingElastic).ok_or_else(not_baffled)?;
    let rigid = ring_down(&rigid_case, duration, backend, &mut |f| progress(0.5 * f))?;
    let elastic = ring_down(&elastic_case, duration, backend, &mut |f| progress(0.5 + 0.5 * f))?;
    progress(1.0);

    let within = |fit: &Option<Decay>, theory: f64| {
        fit.is_some_and(|f| (f.damped_frequency_hz / theory - 1.0).abs() <= FREQUENCY_TOLERANCE)
    };
    let decays = |fit: &Option<Decay>| fit.is_some_and(|f| f.damping_ratio > 0.0);
    let shift = |e: &Option<Decay>, r: &Option<Decay>| match (e, r) {
        (Some(e), Some(r)) => Some(e.damped_frequency_hz / r.damped_frequency_hz - 1.0),
        _ => None,
    };
    let pass = within(&rigid.left, rigid.theory_hz[0])
        && within(&rigid.right, rigid.theory_hz[1])
        && [&rigid.left, &rigid.right, &elastic.left, &elastic.right].into_iter().all(decays);
    let report = |r: &RingDown| {
        json!({
            "fluid_particles": r.particles,
            "left_gauge": gauge_json(&r.left, r.theory_hz[0]),
            "right_gauge": gauge_json(&r.right, r.theory_hz[1]),
        })
    };
    Ok(ValidationReport {
        case: "free-decay".into(),
        metrics: json!({
            "dp_m": base.resolution.dp,
            "duration_s": duration,
            "initial_amplitude_m": AMPLITUDE_OVER_DEPTH * base.fluid.depth,
            "rigid": report(&rigid),
            "elastic": report(&elastic),
            "elastic_frequency_shift_vs_rigid_rel": {
                "left_gauge": shift(&elastic.left, &rigid.left),
                "right_gauge": shift(&elastic.right, &rigid.right),
            },
        }),
        reference: json!({
            "formula": "f = sqrt(g k tanh(k d)) / (2 pi), k = pi / l, l = the half's water length",
            "half_lengths_m": rigid_case.fluid.blocks.iter().map(|b| b.x[1] - b.x[0]).collect::<Vec<_>>(),
            "depth_m": base.fluid.depth,
            "note": "linear theory is for rigid walls and has no damping to compare with: the \
                     elastic baffle's frequency and both damping ratios are reported, not judged",
        }),
        tolerance: json!({
            "rigid_frequency_error_rel": FREQUENCY_TOLERANCE,
            "damping_ratio": "> 0 for every record (it decays)",
        }),
        pass,
    })
}
