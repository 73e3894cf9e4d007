//! Free first-mode sloshing from a small cosine surface; the period of `η_l - η_r` (which cancels
//! the even modes) is compared with linear theory `ω² = g k tanh(k d)`, `k = π/L`.

use serde_json::json;

use super::{ValidateError, ValidationReport};
use crate::analysis::{sloshing_frequency, zero_crossing_period};
use crate::batch::{run_sampled, Backend};
use crate::case::Case;

pub const CASE: &str = include_str!("../../assets/cases/validation/standing_wave.toml");

/// Allowed relative period error.
pub const PERIOD_TOLERANCE: f64 = 0.02;

/// First-mode period of linear sloshing in a tank of length `length` and depth `depth` (s).
pub fn first_mode_period(length: f64, depth: f64, g: f64) -> f64 {
    1.0 / sloshing_frequency(1, length, depth, g)
}

pub fn run(
    case: &Case,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let duration = case.output.duration;
    let mut batch = backend.batch(case, 1)?;
    let (mut t, mut signal) = (Vec::new(), Vec::new());
    run_sampled(
        batch.as_mut(),
        case.output.interval,
        |t| t >= duration,
        |now, probes, _| {
            let s = &probes[0].sample;
            t.push(s.t);
            signal.push((s.eta_left() - s.eta_right()) as f64);
            progress(now / duration);
            Ok::<_, ValidateError>(())
        },
    )?;
    let sim = &batch.read_state()?[0];
    let exact = first_mode_period(case.tank.length, case.fluid.depth, case.gravity.g);
    let measured = zero_crossing_period(&t, &signal);
    let (period, periods) = measured.unwrap_or((f64::NAN, 0));
    let err = (period - exact) / exact;
    let amplitude0 = case.fluid.blocks.first().map(|b| b.surface_amplitude).unwrap_or(0.0);
    Ok(ValidationReport {
        case: "standing-wave".into(),
        metrics: json!({
            "dp_m": case.resolution.dp,
            "fluid_particles": sim.fluid.len(),
            "duration_s": sim.time(),
            "period_s": period,
            "periods_measured": periods,
            "period_error_rel": err,
        }),
        reference: json!({
            "formula": "T = 2 pi / sqrt(g k tanh(k d)), k = pi/L",
            "period_s": exact,
            "initial_amplitude_m": amplitude0,
        }),
        tolerance: json!({"period_error_rel": PERIOD_TOLERANCE}),
        pass: err.abs() <= PERIOD_TOLERANCE && periods >= 2,
    })
}
