//! `slosh bench`: throughput of the whole schedule on a fixed case, with seconds per pass, for
//! N tanks on either backend (written once over [`TankBatch`]).

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

use crate::batch::{hold, BatchError, DeviceInfo, PassSeconds, TankBatch};
use crate::case::Case;

/// The bench case: the baseline tank at dp = 2 mm with the moving elastic baffle (base still).
pub const BENCH_CASE: &str = include_str!("../assets/cases/bench.toml");

/// `slosh bench --json`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// `cpu` or `gpu`.
    pub backend: String,
    /// The rayon pool, or the adapter's name.
    pub adapter: String,
    /// Tanks advanced together.
    pub envs: usize,
    pub case: String,
    /// Fluid particles of all tanks.
    pub fluid_particles: usize,
    /// Acoustic steps timed (each over all tanks), in each repeat.
    pub acoustic_steps: u64,
    /// The median of the repeats' wall times (s).
    pub wall_time_s: f64,
    /// Fluid particles (all tanks) × acoustic steps per wall-clock second, whole schedule.
    pub particle_steps_per_s: f64,
    /// Acoustic steps per advection step of the case (the fluid's, with the coupling's bound).
    pub acoustic_steps_per_advection_step: u32,
    /// Simulated time covered by the timed steps, each tank (s).
    pub simulated_s: f64,
    /// Wall seconds per simulated second of the batch (all `envs` tanks advance that far in
    /// that time), every pass and the solid included: what a run of the case costs, comparable
    /// with another code at the same dp.
    pub wall_s_per_simulated_s: f64,
    /// Mean seconds per call of each pass.
    pub passes: BTreeMap<String, f64>,
    /// How `passes` was timed.
    pub pass_timing: String,
    /// Host threads that advance the tanks.
    pub threads: usize,
    /// Baffle particles of one tank (0 with a fixed baffle).
    pub solid_particles: usize,
    /// Solid sub-steps per acoustic step.
    pub solid_sub_steps: u32,
    /// Mean seconds per solid sub-step (the sub-cycle's time over its sub-steps).
    pub solid_sub_step_s: Option<f64>,
    /// Fluid particle-acoustic-steps per second per tank.
    pub particle_steps_per_s_per_tank: f64,
    /// Timed repeats of the `acoustic_steps`; `wall_time_s` is their median, and
    /// `particle_steps_per_s` the throughput at it.
    pub repeats: usize,
    /// `particle_steps_per_s` of each repeat, in the order run.
    pub particle_steps_per_s_samples: Vec<f64>,
    /// (largest − smallest) / median of the samples.
    pub particle_steps_per_s_spread: f64,
    /// What only the device has (GPU backend).
    #[serde(flatten)]
    pub device: Option<DeviceInfo>,
}

pub fn bench_case() -> Case {
    Case::from_toml_str(BENCH_CASE).expect("the built-in bench case is valid (guarded by a test)")
}

/// Times `advection_steps` advection steps of `batch` (its tanks built from `case`),
/// `repeats` times, after `warmup` untimed ones, then its seconds per pass; `progress` gets
/// the steps done of all repeats. On the device the steps go in submissions of the batch's
/// size.
pub fn bench(
    batch: &mut dyn TankBatch,
    case: &Case,
    warmup: u64,
    advection_steps: u64,
    repeats: usize,
    mut progress: impl FnMut(u64),
) -> Result<BenchReport, BatchError> {
    let repeats = repeats.max(1);
    batch.advance(warmup, &mut hold)?;
    let info = batch.describe();
    let chunk = info.device.as_ref().map_or(1, |d| d.steps_per_submission as u64);
    let params = *batch.params();
    let acoustic_steps = advection_steps * params.acoustic_steps as u64;
    let particles = info.fluid_particles as f64;
    batch.time_passes();
    let mut walls = Vec::with_capacity(repeats);
    for r in 0..repeats as u64 {
        let start = Instant::now();
        let mut done = 0;
        while done < advection_steps {
            let n = (advection_steps - done).min(chunk);
            batch.advance(n, &mut hold)?;
            done += n;
            progress(r * advection_steps + done);
        }
        walls.push(start.elapsed().as_secs_f64());
    }
    let samples: Vec<f64> = walls.iter().map(|w| particles * acoustic_steps as f64 / w).collect();
    let wall = median(&walls);
    let throughput = particles * acoustic_steps as f64 / wall;
    let spread = {
        let (lo, hi) = samples.iter().fold((f64::MAX, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        (hi - lo) / median(&samples)
    };
    let simulated_s = advection_steps as f64 * params.advection_dt as f64;
    let PassSeconds { passes, timing } = batch.pass_seconds()?;
    let solid_sub_step_s = passes.get("solid_sub_cycle").map(|s| s / info.solid_sub_steps as f64);
    let envs = batch.tanks();
    Ok(BenchReport {
        backend: info.backend.into(),
        adapter: info.adapter,
        envs,
        case: case.name.clone(),
        fluid_particles: info.fluid_particles,
        acoustic_steps,
        wall_time_s: wall,
        particle_steps_per_s: throughput,
        acoustic_steps_per_advection_step: params.acoustic_steps,
        simulated_s,
        wall_s_per_simulated_s: wall / simulated_s,
        passes,
        pass_timing: timing,
        threads: info.threads,
        solid_particles: info.solid_particles,
        solid_sub_steps: info.solid_sub_steps,
        solid_sub_step_s,
        particle_steps_per_s_per_tank: throughput / envs as f64,
        repeats,
        particle_steps_per_s_samples: samples,
        particle_steps_per_s_spread: spread,
        device: info.device,
    })
}

/// The median of `x` (the mean of the middle two for an even count).
fn median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}
