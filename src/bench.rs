//! `slosh bench`: throughput of the whole schedule on a fixed case, with seconds per pass.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

use crate::case::{Case, CaseError};
use crate::sph::schedule::PassTimings;
use crate::sph::simulation::{GuardError, TankSimulation};

/// The bench case: the baseline tank at dp = 2 mm with the moving elastic baffle (base still).
pub const BENCH_CASE: &str = include_str!("../assets/cases/bench.toml");

/// `slosh bench --json`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub backend: String,
    pub adapter: String,
    pub envs: usize,
    pub case: String,
    pub fluid_particles: usize,
    pub acoustic_steps: u64,
    pub wall_time_s: f64,
    /// Fluid particles × acoustic steps per wall-clock second, whole schedule.
    pub particle_steps_per_s: f64,
    /// Acoustic steps per advection step of the case (the fluid's, with the coupling's bound).
    pub acoustic_steps_per_advection_step: u32,
    /// Simulated time covered by the timed steps (s).
    pub simulated_s: f64,
    /// Wall seconds per simulated second of the case, every pass and the solid included: what
    /// a run of the case costs, comparable with another code at the same dp.
    pub wall_s_per_simulated_s: f64,
    /// Mean seconds per call of each pass.
    pub passes: BTreeMap<String, f64>,
    pub threads: usize,
    /// Baffle particles (0 with a fixed baffle).
    pub solid_particles: usize,
    /// Solid sub-steps per acoustic step.
    pub solid_sub_steps: u32,
    /// Mean seconds per solid sub-step (the sub-cycle's time over its sub-steps).
    pub solid_sub_step_s: Option<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    Guard(#[from] GuardError),
}

pub fn bench_case() -> Case {
    Case::from_toml_str(BENCH_CASE).expect("the built-in bench case is valid (guarded by a test)")
}

/// Times `advection_steps` advection steps of `case` on the CPU after `warmup` untimed ones.
pub fn bench_cpu(
    case: &Case,
    warmup: u64,
    advection_steps: u64,
    mut progress: impl FnMut(u64),
) -> Result<BenchReport, BenchError> {
    let mut sim = TankSimulation::new(case);
    for _ in 0..warmup {
        sim.step(None)?;
    }
    let mut timings = PassTimings::new();
    let start = Instant::now();
    for k in 0..advection_steps {
        sim.step(Some(&mut timings))?;
        progress(k + 1);
    }
    let wall = start.elapsed().as_secs_f64();
    let acoustic_steps = advection_steps * sim.params.acoustic_steps as u64;
    let simulated_s = advection_steps as f64 * sim.params.advection_dt as f64;
    let passes: BTreeMap<String, f64> =
        timings.per_call().into_iter().map(|(n, s)| (n.to_string(), s)).collect();
    let solid_sub_steps = sim.baffle.as_ref().map_or(0, |b| b.sub_steps);
    let solid_sub_step_s = passes.get("solid_sub_cycle").map(|s| s / solid_sub_steps as f64);
    Ok(BenchReport {
        backend: "cpu".into(),
        adapter: format!("rayon ({} threads)", rayon::current_num_threads()),
        envs: 1,
        case: case.name.clone(),
        fluid_particles: sim.fluid.len(),
        acoustic_steps,
        wall_time_s: wall,
        particle_steps_per_s: sim.fluid.len() as f64 * acoustic_steps as f64 / wall,
        acoustic_steps_per_advection_step: sim.params.acoustic_steps,
        simulated_s,
        wall_s_per_simulated_s: wall / simulated_s,
        passes,
        threads: rayon::current_num_threads(),
        solid_particles: sim.baffle.as_ref().map_or(0, |b| b.solid.len()),
        solid_sub_steps,
        solid_sub_step_s,
    })
}
