//! The baseline sloshing tank with its elastic baffle, the base held still (the uncontrolled
//! case), for `duration` of forcing (60 s by default): the coupled solver must stay stable, the
//! sloshing must settle, and the baffle's elastic energy must stay bounded. Reports `eta_mean`
//! and the tank's response frequency (the largest peak of η_l over the last 20 s).
//!
//! Settled means (on measures one droplet cannot sway): the coefficient of variation of the
//! last 10 first-harmonic amplitudes of η_l − d at most 10 %, and `η_mean` of the last two
//! consecutive 10-period windows within 5 % of each other. The default duration fits those 20
//! periods after a 20 s start-up, and η_l's spectrum over the last 40 s (0.025 Hz resolution:
//! the forcing at 1.1 Hz and each half-tank's first mode near 1.15 Hz are two bins apart).
//!
//! Beside the checks, it reports what shows whether an unsettled gauge is the water's own
//! irregularity: the other peaks of η_l's spectrum over the last 20 s next to the linear natural
//! frequencies of the open tank, the max−min amplitudes' period-to-period change (the old settle
//! check, which one spray particle at the gauge fails), and how much the fluid's potential energy
//! (a bulk measure, blind to a splash at one gauge) changes period to period.

use serde_json::json;

use super::{ValidateError, ValidationReport};
use crate::analysis::{
    coefficient_of_variation, dominant_frequency, eta_mean, period_amplitudes,
    period_first_harmonics, settled, settling, sloshing_frequency, spectral_peaks, spectrum,
    SETTLE_COEFFICIENT_OF_VARIATION, SETTLE_WINDOW_CHANGE,
};
use crate::batch::{run_sampled, Backend};
use crate::case::Case;
use crate::simulate::{ETA_MEAN_PERIODS, RESPONSE_RECORD_S};

/// Default forcing duration (s): the start-up, then the spectrum's record (which holds the two
/// 10-period windows of the settle check).
pub const DURATION: f64 = START_UP + SPECTRUM_RECORD;
/// The start-up left out of the spectrum (s): as long as the warm start before control
/// (docs/method.md §5).
pub const START_UP: f64 = 20.0;
/// The spectrum's record, the run's last seconds (s): 0.025 Hz resolution.
pub const SPECTRUM_RECORD: f64 = 40.0;
/// The spectrum is reported up to this frequency (Hz): past the open tank's 8th mode.
pub const SPECTRUM_MAX_HZ: f64 = 4.0;
/// The old settle check's bound on the period-to-period change of the max−min amplitude over the
/// last 10 periods (reported, no longer judged: one droplet over the gauge fails it).
pub const SETTLE_TOLERANCE: f64 = 0.10;
/// The elastic energy is bounded when its peak over the last third of the run is at most this
/// factor times its peak over the middle third (a growing instability fails it).
pub const ENERGY_GROWTH_LIMIT: f64 = 2.0;
/// Spectral peaks of η_l reported, largest first.
pub const PEAKS: usize = 6;
/// The smallest peak magnitude listed, relative to the largest: above the Hann window's side
/// lobes (< 0.03), so every listed peak is a component of the signal.
pub const PEAK_MIN_RELATIVE: f64 = 0.05;
/// Linear sloshing modes of the open tank reported (n = 1 ..= MODES).
pub const MODES: u32 = 8;

pub fn run(
    case: &Case,
    duration: f64,
    backend: &Backend,
    progress: &mut dyn FnMut(f64),
) -> Result<ValidationReport, ValidateError> {
    let mut batch = backend.batch(case, 1)?;
    let dt = batch.params().advection_dt as f64;
    let (mut t, mut eta_l, mut eta_r) = (Vec::new(), Vec::new(), Vec::new());
    let (mut elastic, mut tip) = (Vec::new(), Vec::new());
    let mut potential = Vec::new();
    let end = |t: f64| t + 0.5 * dt > duration;
    run_sampled(batch.as_mut(), case.output.interval, end, |now, mut probes, _| {
        let p = probes.swap_remove(0);
        t.push(p.sample.t);
        eta_l.push(p.sample.eta_left() as f64);
        eta_r.push(p.sample.eta_right() as f64);
        potential.push(p.potential_energy);
        if let Some(b) = p.baffle {
            elastic.push(b.elastic_energy);
            tip.push(b.deflection.last().copied().unwrap_or(0.0) as f64);
        }
        progress(now / duration);
        Ok::<_, ValidateError>(())
    })?;
    let sim = &batch.read_state()?[0];
    let period = 1.0 / case.excitation.frequency;
    let amplitudes = period_amplitudes(&t, &eta_l, period, 0.0);
    let (_, change) = settled(&amplitudes, ETA_MEAN_PERIODS, SETTLE_TOLERANCE);
    let d = case.fluid.depth;
    let first_l = period_first_harmonics(&t, &eta_l, period, 0.0, d);
    let first_r = period_first_harmonics(&t, &eta_r, period, 0.0, d);
    let settle = settling(&amplitudes, &first_l, ETA_MEAN_PERIODS);
    let last_first = first_l.len().checked_sub(ETA_MEAN_PERIODS).map(|k| &first_l[k..]);
    let record = t.iter().position(|&ti| ti >= t.last().unwrap_or(&0.0) - SPECTRUM_RECORD);
    let record = record.unwrap_or(0);
    let eta_l_spectrum = spectrum(&t[record..], &eta_l[record..], SPECTRUM_MAX_HZ);
    let end = t.last().copied().unwrap_or(0.0);
    let tail = t.iter().position(|&ti| ti >= end - RESPONSE_RECORD_S).unwrap_or(0);
    let response = dominant_frequency(&t[tail..], &eta_l[tail..]);
    let peaks = spectral_peaks(&t[tail..], &eta_l[tail..], PEAKS, PEAK_MIN_RELATIVE);
    let modes: Vec<f64> = (1..=MODES)
        .map(|n| sloshing_frequency(n, case.tank.length, case.fluid.depth, case.gravity.g))
        .collect();
    let potential_amplitudes = period_amplitudes(&t, &potential, period, 0.0);
    let (_, potential_change) = settled(&potential_amplitudes, ETA_MEAN_PERIODS, SETTLE_TOLERANCE);
    let third = |k: usize| {
        let (a, b) = (k * elastic.len() / 3, (k + 1) * elastic.len() / 3);
        elastic[a..b].iter().copied().fold(0.0f64, f64::max)
    };
    let (middle, last) = if elastic.is_empty() { (0.0, 0.0) } else { (third(1), third(2)) };
    let bounded = last.is_finite() && last <= ENERGY_GROWTH_LIMIT * middle;
    let max_tip = tip.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mean = eta_mean(&amplitudes, ETA_MEAN_PERIODS);
    Ok(ValidationReport {
        case: "baffle-tank".into(),
        metrics: json!({
            "dp_m": case.resolution.dp,
            "baffle_mode": case.baffle.as_ref().map(|b| format!("{:?}", b.mode)),
            "fluid_particles": sim.fluid.len(),
            "duration_s": sim.time(),
            "acoustic_dt_s": sim.params.acoustic_dt,
            "stable": true,
            "eta_mean_m": mean,
            "period_amplitudes_m": amplitudes,
            "eta_mean_first_harmonic_m": eta_mean(&first_l, ETA_MEAN_PERIODS),
            "eta_mean_first_harmonic_right_m": eta_mean(&first_r, ETA_MEAN_PERIODS),
            "period_first_harmonic_left_m": first_l,
            "period_first_harmonic_right_m": first_r,
            "first_harmonic_coefficient_of_variation": last_first.and_then(coefficient_of_variation),
            "settling": settle,
            "spectrum_eta_left": eta_l_spectrum,
            "amplitude_change_last_10_max_rel": change,
            "response_frequency_hz": response,
            "response_peaks": peaks,
            "potential_energy_change_last_10_max_rel": potential_change,
            "elastic_energy_peak_middle_third_j": middle,
            "elastic_energy_peak_last_third_j": last,
            "tip_deflection_max_abs_m": max_tip,
        }),
        reference: json!({
            "excitation_frequency_hz": case.excitation.frequency,
            "open_tank_modes_hz": modes,
            "modes_formula": "f_n = sqrt(g k tanh(k d)) / (2 pi), k = n pi / L, n = 1, 2, ...",
            "note": "no published series; the checks are stability, settling and bounded energy",
        }),
        tolerance: json!({
            "first_harmonic_coefficient_of_variation": SETTLE_COEFFICIENT_OF_VARIATION,
            "eta_mean_window_change_rel": SETTLE_WINDOW_CHANGE,
            "elastic_energy_growth_max": ENERGY_GROWTH_LIMIT,
            "information_only": {"amplitude_change_last_10_max_rel": SETTLE_TOLERANCE},
        }),
        pass: settle.settled && bounded && mean.is_some() && !elastic.is_empty(),
    })
}
