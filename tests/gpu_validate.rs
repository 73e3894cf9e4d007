//! `slosh validate NAME --backend gpu`: every validation that runs a tank runs it on the device
//! through the tank batch, measured by the same CPU code on the device's state, and its report
//! agrees with the CPU path's, number for number, within the parity tests' bounds. Coarse
//! settings here; the validations' own resolutions are `slosh validate`'s.
//!
//! The dry validations (oscillating-plate, baffle-bending) run the solid alone on the device
//! (`slosh::gpu::dry_solid`), the same sub-steps as the CPU's with the same samples.
//!
//! The fluid-only validations and the rigid ring-down agree to rounding (on lavapipe they are
//! bit for bit the same). A coupled elastic baffle's sub-steps are not bitwise on lavapipe
//! (tests/gpu_baffle_parity.rs), so the baffle tank's trajectories part slowly: after 1 s its
//! gauge amplitudes differ by 2e-5 m (measured), its baffle measures by about 1 %.
//!
//! Without an adapter the tests fail, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then they print that
//! they skipped.

use serde_json::Value;
use slosh::batch::Backend;
use slosh::case::Case;
use slosh::validate::{baffle_bending, oscillating_plate, run, ValidateError, ValidationReport};

mod common;
use common::runtime;

/// Relative gap allowed between the backends' dry solids: their sub-steps are not bitwise the
/// same on lavapipe (tests/gpu_baffle_parity.rs), and tens of thousands of them part slowly
/// (measured: 1.7e-4 for the dry baffle's frequency error, 1.3e-5 for the plate's figures); the
/// bound of the coupled ring-downs below.
const DRY_BOUND: f64 = 1e-3;

/// Both backends' reports of validation `name`.
fn both(
    name: &str,
    dp: f64,
    duration: Option<f64>,
) -> Option<(ValidationReport, ValidationReport)> {
    let rt = runtime("GPU validations")?;
    let cpu = run(name, Some(dp), duration, &Backend::Cpu, &mut |_| {}).unwrap();
    let gpu = run(name, Some(dp), duration, &Backend::gpu(rt), &mut |_| {}).unwrap();
    Some((cpu, gpu))
}

/// Every number of `cpu` beside `gpu`'s at the same place (arrays element by element): the
/// largest |gpu - cpu| / (|cpu| + floor) over the leaves whose path contains none of `skip`,
/// with its path. Non-numbers must be equal.
fn largest_gap(cpu: &Value, gpu: &Value, path: &str, floor: f64, skip: &[&str]) -> (f64, String) {
    if skip.iter().any(|s| path.contains(s)) {
        return (0.0, String::new());
    }
    match (cpu, gpu) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            ((b - a).abs() / (a.abs() + floor), path.to_string())
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{path}: lengths");
            let gaps = a
                .iter()
                .zip(b)
                .enumerate()
                .map(|(k, (x, y))| largest_gap(x, y, &format!("{path}[{k}]"), floor, skip));
            gaps.fold((0.0, String::new()), |m, g| if g.0 > m.0 { g } else { m })
        }
        (Value::Object(a), Value::Object(b)) => {
            let gaps = a
                .iter()
                .map(|(k, x)| largest_gap(x, &b[k.as_str()], &format!("{path}.{k}"), floor, skip));
            gaps.fold((0.0, String::new()), |m, g| if g.0 > m.0 { g } else { m })
        }
        (a, b) => {
            assert_eq!(a, b, "{path}");
            (0.0, String::new())
        }
    }
}

/// The reports agree: the same verdict, and every metric within `bound` (relative, above the
/// absolute `floor`) except those under `skip`.
fn agree(cpu: &ValidationReport, gpu: &ValidationReport, bound: f64, floor: f64, skip: &[&str]) {
    assert_eq!(cpu.pass, gpu.pass, "verdicts: CPU {:#} against GPU {:#}", cpu.metrics, gpu.metrics);
    assert_eq!(cpu.reference, gpu.reference);
    let (gap, at) = largest_gap(&cpu.metrics, &gpu.metrics, "metrics", floor, skip);
    eprintln!("{}: largest relative gap {gap:.2e} at {at}", cpu.case);
    assert!(gap <= bound, "{}: {at} differs by {gap:.2e} (relative)", cpu.case);
}

/// Hydrostatic at dp = 2 cm (500 particles, 3 s): the pressure profile, the energy windows and
/// the wall count agree.
#[test]
fn hydrostatic_on_the_gpu_reports_what_the_cpu_reports() {
    let Some((cpu, gpu)) = both("hydrostatic", 0.02, None) else { return };
    agree(&cpu, &gpu, 1e-4, 1e-9, &[]);
    assert_eq!(gpu.metrics["particles_through_walls"], 0);
}

#[test]
#[ignore = "slow tier (about 30 s on lavapipe): ./scripts/test runs it, or cargo test -- --ignored"]
fn dam_break_and_standing_wave_on_the_gpu_report_what_the_cpu_reports() {
    // The dam break at L/10 (and L/20 for its finer run), every step's front read back.
    let Some((cpu, gpu)) = both("dam-break", 0.0146, None) else { return };
    agree(&cpu, &gpu, 1e-4, 1e-9, &[]);
    let Some((cpu, gpu)) = both("standing-wave", 0.02, None) else { return };
    agree(&cpu, &gpu, 1e-4, 1e-9, &[]);
}

/// The ring-downs with the rigid and the elastic baffle (1 s each at dp = 1 cm), and the baffle
/// tank shaken for 1 s with its elastic baffle.
#[test]
#[ignore = "slow tier (about 85 s on lavapipe): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_baffle_validations_on_the_gpu_report_what_the_cpu_reports() {
    let Some((cpu, gpu)) = both("free-decay", 0.01, Some(1.0)) else { return };
    agree(&cpu, &gpu, 1e-3, 1e-6, &[]);
    let Some((cpu, gpu)) = both("baffle-tank", 0.01, Some(1.0)) else { return };
    // Heights (m) within 1e-4 m of the CPU's: the gauges' amplitudes and first harmonics.
    for key in
        ["period_amplitudes_m", "period_first_harmonic_left_m", "period_first_harmonic_right_m"]
    {
        let (c, g) = (&cpu.metrics[key], &gpu.metrics[key]);
        let (gap, at) = largest_gap(c, g, key, 1.0, &[]);
        assert!(gap <= 1e-4, "baffle-tank: {at} differs by {gap:.2e} m: {c} against {g}");
    }
    // The baffle's measures and the response within 3 % after 1 s (the spectrum of a 1 s record
    // is not compared: its small bins have no relative precision).
    agree(&cpu, &gpu, 0.03, 1e-3, &["spectrum"]);
}

/// The dry baffle of the default case at `baffle.dp` = 5 mm (2 particles across, as
/// tests/solid.rs runs it on the CPU), ringing and then loaded, on both backends: the solid
/// alone on the device is the coupled baffle's sub-cycle, so the frequency and the deflection
/// agree with the CPU's.
#[test]
#[ignore = "slow tier (25 s on lavapipe): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_dry_baffle_on_the_gpu_bends_as_on_the_cpu() {
    let Some(rt) = runtime("GPU validations") else { return };
    let mut case = Case::default_case();
    case.baffle.as_mut().unwrap().dp = Some(0.005);
    case.validate().unwrap();
    let cpu = baffle_bending::measure(&case, &Backend::Cpu, &mut |_| {}).unwrap();
    let gpu = baffle_bending::measure(&case, &Backend::gpu(rt), &mut |_| {}).unwrap();
    assert!(gpu.finite && gpu.half_periods == cpu.half_periods, "{}", gpu.metrics);
    let (gap, at) = largest_gap(&cpu.metrics, &gpu.metrics, "metrics", 1e-9, &[]);
    eprintln!("baffle-bending: largest relative gap {gap:.2e} at {at}");
    assert!(gap <= DRY_BOUND, "{at} differs by {gap:.2e}: {} against {}", cpu.metrics, gpu.metrics);
}

/// The oscillating plate at H/dp = 3 (102 particles, and 384 in its finer run, which fits a
/// workgroup of lavapipe's): the tip's period, amplitude and energies agree with the CPU's.
#[test]
#[ignore = "slow tier (36 s on lavapipe): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_oscillating_plate_on_the_gpu_rings_as_on_the_cpu() {
    let Some((cpu, gpu)) = both("oscillating-plate", oscillating_plate::THICKNESS / 3.0, None)
    else {
        return;
    };
    agree(&cpu, &gpu, DRY_BOUND, 1e-9, &[]);
}

/// A solid larger than one workgroup is refused with its count and the flag that coarsens it.
#[test]
fn a_plate_too_large_for_the_device_is_refused_naming_dp() {
    let Some(rt) = runtime("GPU validations") else { return };
    let err = run("oscillating-plate", None, None, &Backend::gpu(rt), &mut |_| {}).unwrap_err();
    assert!(matches!(err, ValidateError::SolidTooLarge { particles: 2016, .. }), "{err}");
    assert!(err.to_string().contains("--dp"), "{err}");
}
