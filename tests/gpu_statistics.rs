//! The 20 s statistics check of the GPU path (docs/method.md §7): the tiny baffle tank
//! (`assets/cases/test_tiny.toml`: dp = 12 mm, 1,360 fluid particles, the moving rigid baffle
//! coupled with its base still, shaken at 1.1 Hz) simulated for 20 s from rest on both paths;
//! `η_mean` of the left gauge over the last 10 periods agrees within 3 %. On a device that rounds
//! a product its own way the trajectories part within seconds (sloshing amplifies any
//! difference) and only such statistics can agree; on lavapipe this tank's runs are the same
//! bit for bit (measured: every period amplitude equal, η_mean 44.989 mm on both).
//!
//! Cost: about 1.5 min on the CPU and 5 to 10 min on lavapipe for this tank. The coarse
//! baseline's 20 s would take about 50 min on lavapipe, and this tank with its elastic baffle
//! about as long (2 s simulated took 325 s on one lavapipe thread), so the check takes the rigid
//! one.
//!
//! Without an adapter the test fails, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then it prints that it
//! skipped.

use slosh::batch::Backend;
use slosh::case::Case;
use slosh::simulate::{simulate, SimulateOptions};

mod common;
use common::runtime;

/// Minutes on lavapipe, so not in CI: `./scripts/test-long` runs it (README "Tests").
mod long_tier {
    use super::*;

    #[test]
    #[ignore = "long tier (461 s measured): ./scripts/test-long runs it"]
    fn twenty_seconds_give_the_same_eta_mean_on_both_paths() {
        let Some(rt) = runtime("the 20 s statistics check") else { return };
        let text = include_str!("../assets/cases/test_tiny.toml");
        let case = Case::from_toml_str(text).expect("the tiny case is valid");
        let dir = tempfile::tempdir().unwrap();
        let (cpu_out, gpu_out) = (dir.path().join("cpu"), dir.path().join("gpu"));
        let run = |backend: Backend, out| {
            let mut batch = backend.batch(&case, 1).expect("one tank fits");
            simulate(batch.as_mut(), &case, &SimulateOptions::new(20.0, out), |_| {})
        };
        let (cpu, gpu) = std::thread::scope(|s| {
            let cpu = s.spawn(|| run(Backend::Cpu, cpu_out));
            let gpu = run(Backend::gpu(rt), gpu_out);
            (cpu.join().expect("the CPU run"), gpu)
        });
        let cpu = cpu.expect("the CPU run completes").remove(0);
        let gpu = gpu.expect("the GPU run completes").remove(0);
        assert_eq!(cpu.advection_steps, gpu.advection_steps);
        let (c, g) = (cpu.eta_mean.expect("22 periods"), gpu.eta_mean.expect("22 periods"));
        let gap = (g - c).abs() / c;
        println!(
            "η_mean over the last 10 periods: CPU {:.3} mm, GPU {:.3} mm ({:.2} %)",
            1e3 * c,
            1e3 * g,
            100.0 * gap
        );
        assert!(gap <= 0.03, "η_mean: CPU {c} m, GPU {g} m ({:.2} % apart)", 100.0 * gap);
    }
}
