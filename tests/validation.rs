//! The validation cases: each must pass and report its numbers in the JSON contract
//! `{"case", "metrics", "reference", "tolerance", "pass"}`. The slow tier runs hydrostatic at its
//! resolution and the timed ones coarser or shorter; the long tier (`mod long_tier`) the others
//! at their own resolutions.

use slosh::batch::Backend;
use slosh::validate::{run, run_at, Spacing, ValidationReport};

fn check(report: &ValidationReport) {
    let json = serde_json::to_value(report).unwrap();
    for key in ["case", "metrics", "reference", "tolerance", "pass"] {
        assert!(json.get(key).is_some(), "missing {key} in {json}");
    }
    assert!(report.pass, "validation failed: {json:#}");
}

#[test]
#[ignore = "slow tier (78 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn hydrostatic_passes() {
    let report = run("hydrostatic", None, None, &Backend::Cpu, &mut |_| {}).unwrap();
    check(&report);
    assert_eq!(report.metrics["particles_through_walls"], 0);
}

/// The dam break's report: it passes (`check`), its front advances within 5 % of the MPS curve at
/// each of the twelve points in T ∈ [1, 3], the experiment's five points are reported (the front
/// ahead of them), and the finer run (at L/dp = `finer_column_over_dp`) against the same curve.
fn check_dam_break(report: &ValidationReport, finer_column_over_dp: f64) {
    check(report);
    let m = &report.metrics;
    let points = m["points"].as_array().unwrap();
    assert_eq!(points.len(), 12, "twelve MPS points in T ∈ [1, 3]: {m:#}");
    let mut last = 0.0;
    for p in points {
        let z = p["Z_sim"].as_f64().unwrap();
        assert!(z > last, "front advances: {m:#}");
        assert!(p["error_rel"].as_f64().unwrap().abs() <= 0.05, "{p}");
        last = z;
    }
    // The experiment is information: its five points in the window, the front ahead of them.
    let experiment = m["experiment"]["points"].as_array().unwrap();
    assert_eq!(experiment.len(), 5, "{m:#}");
    assert!(experiment.iter().all(|p| p["error_rel"].as_f64().unwrap() > 0.0), "{m:#}");
    // The finer run is reported against the same reference, at half the spacing.
    let finer = m["finer"]["column_over_dp"].as_f64().unwrap();
    assert!((finer - finer_column_over_dp).abs() < 1e-9, "{m:#}");
    assert_eq!(m["finer"]["points"].as_array().unwrap().len(), 12);
    assert!(m["max_front_change_rel_finer"].as_f64().unwrap().is_finite(), "{m:#}");
}

/// The dam break at L/20 (dp = 7.3 mm; its finer run at L/40, the default's spacing) passes
/// against the MPS front as the default L/40 does (`slosh validate dam-break`, the long tier).
#[test]
#[ignore = "slow tier (12 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn dam_break_at_l20_passes_against_the_mps_front() {
    let report = run("dam-break", Some(0.0073), None, &Backend::Cpu, &mut |_| {}).unwrap();
    check_dam_break(&report, 40.0);
}

/// The standing wave at twice the default spacing (dp = 10 mm, 2,000 particles): its first
/// mode's period within the validation's 2 % of linear theory, as at the default 5 mm (the long
/// tier).
#[test]
#[ignore = "slow tier (23 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn standing_wave_at_twice_the_spacing_passes() {
    check_standing_wave(Some(0.01));
}

/// The standing wave at spacing `dp` (default: the case's) passes over at least two periods.
fn check_standing_wave(dp: Option<f64>) {
    let report = run("standing-wave", dp, None, &Backend::Cpu, &mut |_| {}).unwrap();
    check(&report);
    assert!(report.metrics["periods_measured"].as_u64().unwrap() >= 2);
}

#[test]
fn duration_is_for_the_timed_validations_only_and_must_be_positive() {
    let err =
        run("hydrostatic", None, Some(5.0), &Backend::Cpu, &mut |_| {}).unwrap_err().to_string();
    assert!(
        err.contains("free-decay and baffle-tank only") && err.contains("hydrostatic"),
        "{err}"
    );
    let err =
        run("baffle-tank", None, Some(-1.0), &Backend::Cpu, &mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("positive"), "{err}");
    let err =
        run("baffle-tnak", None, Some(5.0), &Backend::Cpu, &mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("unknown validation"), "{err}");
}

#[test]
fn baffle_dp_is_for_the_validations_with_a_baffle_and_is_checked() {
    let at = |baffle_dp| Spacing { dp: None, baffle_dp: Some(baffle_dp) };
    let err = run_at("hydrostatic", at(0.0025), None, &Backend::Cpu, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("--baffle-dp") && err.contains("`hydrostatic` has no baffle"), "{err}");
    // 3 mm does not divide the default case's 10 mm model thickness: the case's own error.
    let err = run_at("baffle-bending", at(0.003), None, &Backend::Cpu, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("baffle.dp") && err.contains("whole number"), "{err}");
}

#[test]
fn unknown_validation_names_the_known_ones() {
    let err = run("dam-brake", None, None, &Backend::Cpu, &mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("dam-break") && err.contains("hydrostatic"), "{err}");
}

/// The half-tanks' first mode rings down at linear theory's frequency with the rigid baffle, and
/// decays with either baffle; 6 s each (about 7 periods) at twice the default spacing here
/// (dp = 10 mm, a minute of CPU), 10 s each at the default 5 mm in `slosh validate free-decay`.
#[test]
#[ignore = "slow tier (95 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn free_decay_passes_and_reports_the_elastic_baffle_beside_the_rigid_one() {
    let case = slosh::case::Case::default_case().with_dp(0.01);
    let report = slosh::validate::free_decay::run(&case, 6.0, &Backend::Cpu, &mut |_| {}).unwrap();
    check(&report);
    let m = &report.metrics;
    for baffle in ["rigid", "elastic"] {
        for gauge in ["left_gauge", "right_gauge"] {
            let g = &m[baffle][gauge];
            assert!(g["fit"]["cycles"].as_u64().unwrap() >= 5, "{baffle} {gauge}: {m:#}");
            let zeta = g["fit"]["damping_ratio"].as_f64().unwrap();
            assert!(zeta > 0.0 && zeta < 1.0, "{baffle} {gauge}: {m:#}");
            assert!(g["transient_to_5_percent_s"].as_f64().unwrap() > 0.0, "{m:#}");
        }
        let shift = m["elastic_frequency_shift_vs_rigid_rel"]["left_gauge"].as_f64().unwrap();
        assert!(shift.is_finite(), "{m:#}");
    }
}

/// The baffle-tank validation's diagnostics on a 10 s run of the tiny tank (the full 30 s run of
/// the coarse baseline is `slosh validate baffle-tank`): the spectral peaks of η_l, largest first
/// with the largest the reported response frequency, the open tank's linear modes, and the
/// potential energy's period-to-period change.
#[test]
#[ignore = "slow tier (106 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn baffle_tank_reports_its_spectrum_and_the_tank_modes() {
    let case =
        slosh::case::Case::from_toml_str(include_str!("../assets/cases/test_tiny.toml")).unwrap();
    let report =
        slosh::validate::baffle_tank::run(&case, 10.0, &Backend::Cpu, &mut |_| {}).unwrap();
    let m = &report.metrics;
    let peaks = m["response_peaks"].as_array().unwrap();
    assert!(!peaks.is_empty(), "{m:#}");
    let amplitude = |p: &serde_json::Value| p["relative_amplitude"].as_f64().unwrap();
    assert_eq!(amplitude(&peaks[0]), 1.0);
    assert_eq!(peaks[0]["frequency_hz"], m["response_frequency_hz"]);
    assert!(peaks.windows(2).all(|w| amplitude(&w[0]) >= amplitude(&w[1])), "{peaks:?}");
    assert!(peaks.iter().all(|p| amplitude(p) >= slosh::validate::baffle_tank::PEAK_MIN_RELATIVE));

    let modes: Vec<f64> = report.reference["open_tank_modes_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect();
    assert_eq!(modes.len(), slosh::validate::baffle_tank::MODES as usize);
    // The first mode is the standing-wave validation's linear period.
    let first = slosh::validate::standing_wave::first_mode_period(
        case.tank.length,
        case.fluid.depth,
        case.gravity.g,
    );
    assert!((modes[0] * first - 1.0).abs() < 1e-12, "{modes:?}");
    assert!(modes.windows(2).all(|w| w[1] > w[0]), "{modes:?}");
    // The spray-proof measures beside the max−min ones: a first harmonic per period at each
    // gauge; 10 s holds the 10 periods of the coefficient of variation but not the two 10-period
    // windows, so the run is not called settled.
    let amplitudes = m["period_amplitudes_m"].as_array().unwrap();
    for key in ["period_first_harmonic_left_m", "period_first_harmonic_right_m"] {
        let first = m[key].as_array().unwrap();
        assert_eq!(first.len(), amplitudes.len(), "{key}: {m:#}");
        assert!(first.iter().all(|a| a.as_f64().unwrap() >= 0.0), "{key}: {m:#}");
    }
    let cv = m["first_harmonic_coefficient_of_variation"].as_f64().unwrap();
    assert!(cv.is_finite() && cv >= 0.0, "{m:#}");
    assert_eq!(m["settling"]["first_harmonic_coefficient_of_variation"].as_f64(), Some(cv));
    assert!(m["settling"]["eta_mean_window_change_rel"].is_null(), "{m:#}");
    assert_eq!(m["settling"]["settled"], false);
    assert!(!report.pass, "a run too short to judge settling does not pass");
    // The spectrum covers the record it had (here all 10 s: 0.1 Hz bins).
    let spectrum = &m["spectrum_eta_left"];
    let resolution = spectrum["resolution_hz"].as_f64().unwrap();
    assert!((resolution * spectrum["record_s"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!(resolution > 0.09 && resolution < 0.11, "{spectrum}");
    // 10 s holds the 10 period amplitudes both changes are taken over.
    for key in ["potential_energy_change_last_10_max_rel", "amplitude_change_last_10_max_rel"] {
        let change = m[key].as_f64().unwrap_or_else(|| panic!("{key}: {m:#}"));
        assert!(change.is_finite() && change >= 0.0, "{key}: {m:#}");
    }
}

/// The validations at their own resolutions, as `slosh validate NAME` runs them: minutes each,
/// so not in CI (`./scripts/test-long` runs them; README "Tests").
mod long_tier {
    use super::*;

    #[test]
    #[ignore = "long tier (197 s measured): ./scripts/test-long runs it"]
    fn standing_wave_passes() {
        check_standing_wave(None);
    }

    /// The dam break passes against Koshizuka & Oka's MPS simulation (a converged particle method)
    /// at L/40, and reports the experiment (which both simulations run ahead of) and the run at L/80
    /// beside it.
    #[test]
    #[ignore = "long tier (95 s measured): ./scripts/test-long runs it"]
    fn dam_break_passes_against_the_mps_front() {
        let report = run("dam-break", None, None, &Backend::Cpu, &mut |_| {}).unwrap();
        check_dam_break(&report, 80.0);
    }

    #[test]
    #[ignore = "long tier (230 s measured): ./scripts/test-long runs it"]
    fn oscillating_plate_passes() {
        let report = run("oscillating-plate", None, None, &Backend::Cpu, &mut |_| {}).unwrap();
        check(&report);
        let fine = report.metrics["finer"]["period_error_rel"].as_f64().unwrap();
        let coarse = report.metrics["period_error_rel"].as_f64().unwrap();
        assert!(fine.abs() < coarse.abs());
    }
}
