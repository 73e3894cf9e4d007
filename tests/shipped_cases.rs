//! Every case file shipped in `assets/cases/` runs without a guard trip, on the CPU path and on
//! the GPU path: as the file has it and, where its baffle is not the elastic one, with the
//! moving elastic baffle too (the mode that loads the coupling most). Each case runs long enough
//! to show the blow-up that a coupling fault causes at its resolution and no longer: before the
//! coupling took the baffle's end-of-step velocity (`solid_sub_cycle`), the medium case tripped
//! at t = 0.109 s and the coarse case without the added-mass step bound at t = 0.068 s.
//!
//! The simulated times are sized for tests (the finest cases run a few hundredths of a second,
//! the GPU path's shorter, as lavapipe is several times slower than the CPU path): the CPU path's
//! runs reach past those trip times, the GPU path's check that every case builds, couples and
//! steps on the device (its passes are held to the CPU's by the parity tests). A case file added
//! to `assets/cases/` fails the tests until it is given its times here. The CPU test is in the
//! slow tier, the GPU test in the long tier.
//!
//! Without an adapter the GPU test fails, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then it prints that
//! it skipped.

use std::path::PathBuf;

use slosh::batch::{hold, Backend};
use slosh::case::{BaffleMode, Case};

mod common;
use common::runtime;

/// (case file stem, seconds on the CPU path, seconds on the GPU path).
const DURATIONS: [(&str, f64, f64); 6] = [
    ("test_tiny", 0.5, 0.2),
    ("baseline_coarse", 0.3, 0.05),
    ("baseline_coarse_rigid", 0.3, 0.05),
    ("baseline_medium", 0.15, 0.03),
    ("bench", 0.05, 0.01),
    ("baseline", 0.03, 0.005),
];

/// Every shipped case with its times, as the file has it and (for a baffle that is not the
/// moving elastic one) with the moving elastic baffle.
fn shipped_cases() -> Vec<(String, Case, f64, f64)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/cases");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert_eq!(files.len(), DURATIONS.len(), "case files in {}: {files:?}", dir.display());
    let mut cases = Vec::new();
    for path in files {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let Some(&(_, cpu_s, gpu_s)) = DURATIONS.iter().find(|d| d.0 == stem) else {
            panic!("{}: a shipped case without its times in DURATIONS", path.display());
        };
        let case = Case::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mode = case.baffle.as_ref().map(|b| b.mode);
        if mode.is_some_and(|m| m != BaffleMode::MovingElastic) {
            let mut elastic = case.clone();
            elastic.baffle.as_mut().unwrap().mode = BaffleMode::MovingElastic;
            cases.push((format!("{stem} (moving_elastic)"), elastic, cpu_s, gpu_s));
        }
        cases.push((stem, case, cpu_s, gpu_s));
    }
    cases
}

/// Runs `case` for `seconds` on `backend`: `None` when it ran clean (no trip, the baffle's state
/// finite), else what went wrong.
fn run_clean(backend: &Backend, name: &str, case: &Case, seconds: f64) -> Option<String> {
    let mut batch = backend.batch(case, 1).unwrap_or_else(|e| panic!("{name}: {e}"));
    let steps = (seconds / batch.params().advection_dt as f64).ceil() as u64;
    if let Err(e) = batch.advance(steps, &mut hold) {
        return Some(format!("{name}: {e}"));
    }
    let sim = &batch.read_state().unwrap_or_else(|e| panic!("{name}: {e}"))[0];
    let on = match backend {
        Backend::Cpu => "the CPU",
        Backend::Gpu { .. } => "the GPU",
    };
    println!("{name}: {steps} advection steps ({:.3} s) clean on {on}", sim.time());
    let baffle_ok = sim.baffle.as_ref().is_none_or(|b| b.solid.is_finite());
    (!baffle_ok).then(|| format!("{name}: the baffle's state on {on} is not finite"))
}

#[test]
#[ignore = "slow tier (229 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn every_shipped_case_runs_on_the_cpu_path_without_a_trip() {
    let cases = shipped_cases();
    // One case per thread: a CPU tank's passes do not fill two cores.
    let failures: Vec<String> = std::thread::scope(|s| {
        let runs: Vec<_> = cases
            .iter()
            .map(|(name, case, seconds, _)| {
                s.spawn(move || run_clean(&Backend::Cpu, name, case, *seconds))
            })
            .collect();
        runs.into_iter().filter_map(|r| r.join().unwrap()).collect()
    });
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Several minutes on lavapipe for the finest cases, so not in CI: `./scripts/test-long` runs it
/// (README "Tests"). CI's GPU runs of the shipped cases are the parity, environment and
/// validation tests' (the tiny and coarse cases).
mod long_tier {
    use super::*;

    #[test]
    #[ignore = "long tier (266 s measured): ./scripts/test-long runs it"]
    fn every_shipped_case_runs_on_the_gpu_path_without_a_trip() {
        let Some(rt) = runtime("shipped cases on the GPU path") else { return };
        let gpu = Backend::Gpu { runtime: rt, steps_per_submission: 64 };
        let failures: Vec<String> = shipped_cases()
            .iter()
            .filter_map(|(name, case, _, seconds)| run_clean(&gpu, name, case, *seconds))
            .collect();
        assert!(failures.is_empty(), "{failures:#?}");
    }
}
