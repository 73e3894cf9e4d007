//! `slosh bench --backend gpu --envs N`: throughput of N tanks advanced together, with seconds
//! per pass (submit-and-wait around repeated dispatches of one pass).

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::case::Case;
use crate::gpu::batch::encode::CommandCount;
use crate::gpu::{GpuBatch, GpuError, GpuPass, GpuRuntime};
use crate::probes::ProbeLayout;

/// The fields of the CPU bench (`crate::bench::BenchReport`, same names and meaning) plus what
/// only the GPU path has. Its own struct, so that fields the CPU bench gains for the baffle do
/// not have to be invented here.
#[derive(Debug, Clone, Serialize)]
pub struct GpuBenchReport {
    /// `gpu`.
    pub backend: String,
    /// The adapter's name.
    pub adapter: String,
    /// The adapter's kind: `discrete_gpu`, `integrated_gpu`, `cpu`, ...
    pub device_type: String,
    /// Tanks advanced together.
    pub envs: usize,
    pub case: String,
    /// Fluid particles of all tanks.
    pub fluid_particles: usize,
    /// Acoustic steps timed (each over all tanks).
    pub acoustic_steps: u64,
    pub wall_time_s: f64,
    /// Fluid particles (all tanks) × acoustic steps per wall-clock second, whole schedule.
    pub particle_steps_per_s: f64,
    /// Acoustic steps per advection step of the case.
    pub acoustic_steps_per_advection_step: u32,
    /// Simulated time covered by the timed steps, each tank (s).
    pub simulated_s: f64,
    /// Wall seconds per simulated second of the batch (all `envs` tanks advance that far in
    /// that time), every pass and the solid included.
    pub wall_s_per_simulated_s: f64,
    /// Mean seconds per call of each pass, over all tanks.
    pub passes: BTreeMap<String, f64>,
    /// Host threads driving the device.
    pub threads: usize,
    /// Device memory of the batch's buffers per tank (bytes).
    pub device_memory_per_tank_bytes: u64,
    /// Fluid particle-acoustic-steps per second per tank.
    pub particle_steps_per_s_per_tank: f64,
    /// How `passes` was timed.
    pub pass_timing: String,
    /// Advection steps per submission.
    pub steps_per_submission: usize,
    /// Timed repeats of the `acoustic_steps`; `wall_time_s` and `particle_steps_per_s` are
    /// their median.
    pub repeats: usize,
    /// `particle_steps_per_s` of each repeat, in the order run.
    pub particle_steps_per_s_samples: Vec<f64>,
    /// (largest − smallest) / median of the samples.
    pub particle_steps_per_s_spread: f64,
    /// Dispatches + compute passes + copies that one advection step records, over its acoustic
    /// steps (counted by the encoder).
    pub commands_per_acoustic_step: f64,
    /// The commands of one advection step by kind.
    pub commands_per_advection_step: CommandCount,
}

/// Times `advection_steps` advection steps of `envs` copies of `case`, `repeats` times, after
/// `warmup` untimed ones; `progress` gets the steps done of all repeats.
pub fn bench_gpu(
    runtime: Arc<GpuRuntime>,
    case: &Case,
    envs: usize,
    warmup: u64,
    advection_steps: u64,
    repeats: usize,
    mut progress: impl FnMut(u64),
) -> Result<GpuBenchReport, GpuError> {
    let repeats = repeats.max(1);
    let layout = ProbeLayout::from_case(case);
    let steps_per_submission = advection_steps.clamp(1, 64) as usize;
    let sims =
        crate::gpu::limits::build_batch_tanks(&runtime, case, envs, &layout, steps_per_submission)?;
    let mut batch = GpuBatch::new(runtime.clone(), &sims, &layout, steps_per_submission)?;
    batch.advance(warmup)?;
    let acoustic_steps = advection_steps * sims[0].params.acoustic_steps as u64;
    let particles: usize = sims.iter().map(|s| s.fluid.len()).sum();
    let mut walls = Vec::with_capacity(repeats);
    for r in 0..repeats as u64 {
        let start = Instant::now();
        let mut done = 0;
        while done < advection_steps {
            let n = (advection_steps - done).min(steps_per_submission as u64);
            batch.advance(n)?;
            done += n;
            progress(r * advection_steps + done);
        }
        walls.push(start.elapsed().as_secs_f64());
    }
    let samples: Vec<f64> =
        walls.iter().map(|w| particles as f64 * acoustic_steps as f64 / w).collect();
    let wall = median(&walls);
    let simulated_s = advection_steps as f64 * sims[0].params.advection_dt as f64;
    let throughput = particles as f64 * acoustic_steps as f64 / wall;
    let spread = {
        let (lo, hi) = samples.iter().fold((f64::MAX, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        (hi - lo) / median(&samples)
    };
    let commands = batch.commands_per_advection_step();

    let reps = 10u32;
    let (passes, pass_timing) = if runtime.ctx.timestamps {
        (pass_seconds_by_timestamps(&batch, reps)?, format!(
            "timestamp queries around each of {reps} dispatches of the pass (compute pass only), all tanks"
        ))
    } else {
        (
            pass_seconds_by_waiting(&batch, reps)?,
            format!("submit-and-wait around {reps} dispatches of the pass, all tanks"),
        )
    };
    Ok(GpuBenchReport {
        backend: "gpu".into(),
        adapter: runtime.ctx.adapter.name.clone(),
        device_type: runtime.ctx.adapter.device_type.clone(),
        envs,
        case: case.name.clone(),
        fluid_particles: particles,
        acoustic_steps,
        wall_time_s: wall,
        particle_steps_per_s: throughput,
        acoustic_steps_per_advection_step: sims[0].params.acoustic_steps,
        simulated_s,
        wall_s_per_simulated_s: wall / simulated_s,
        passes,
        threads: 1,
        device_memory_per_tank_bytes: batch.device_memory_per_tank(),
        particle_steps_per_s_per_tank: throughput / envs as f64,
        pass_timing,
        steps_per_submission,
        repeats,
        particle_steps_per_s_samples: samples,
        particle_steps_per_s_spread: spread,
        commands_per_acoustic_step: commands.total() as f64 / sims[0].params.acoustic_steps as f64,
        commands_per_advection_step: commands,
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

/// Mean seconds per call of every pass: `reps` dispatches of one pass in one submission, waited
/// for (includes the submission's overhead).
fn pass_seconds_by_waiting(batch: &GpuBatch, reps: u32) -> Result<BTreeMap<String, f64>, GpuError> {
    let ctx = &batch.runtime().ctx;
    let mut passes = BTreeMap::new();
    for pass in GpuPass::ALL {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        for _ in 0..reps {
            batch.encode_pass(&mut encoder, pass);
        }
        let t0 = Instant::now();
        ctx.queue.submit([encoder.finish()]);
        ctx.wait()?;
        passes.insert(pass.name().to_string(), t0.elapsed().as_secs_f64() / reps as f64);
    }
    Ok(passes)
}

/// Mean seconds per call of every pass from device timestamps written at the beginning and end of
/// each of `reps` compute passes (one submission for all).
fn pass_seconds_by_timestamps(
    batch: &GpuBatch,
    reps: u32,
) -> Result<BTreeMap<String, f64>, GpuError> {
    let ctx = &batch.runtime().ctx;
    let count = 2 * reps * GpuPass::ALL.len() as u32;
    let queries = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
        label: Some("pass_timestamps"),
        ty: wgpu::QueryType::Timestamp,
        count,
    });
    let resolved = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("pass_timestamps_resolved"),
        size: count as u64 * 8,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut index = 0;
    for pass in GpuPass::ALL {
        for _ in 0..reps {
            let writes = wgpu::ComputePassTimestampWrites {
                query_set: &queries,
                beginning_of_pass_write_index: Some(index),
                end_of_pass_write_index: Some(index + 1),
            };
            batch.encode_pass_timed(&mut encoder, pass, Some(writes));
            index += 2;
        }
    }
    encoder.resolve_query_set(&queries, 0..count, &resolved, 0);
    ctx.queue.submit([encoder.finish()]);
    ctx.wait()?;
    let ticks: Vec<u64> = batch.try_read(&resolved)?;
    let seconds_per_tick = ctx.queue.get_timestamp_period() as f64 * 1e-9;
    let mut passes = BTreeMap::new();
    for (k, pass) in GpuPass::ALL.iter().enumerate() {
        let span = |r: usize| {
            let i = 2 * (k * reps as usize + r);
            ticks[i + 1].saturating_sub(ticks[i])
        };
        let total: u64 = (0..reps as usize).map(span).sum();
        passes.insert(pass.name().to_string(), total as f64 * seconds_per_tick / reps as f64);
    }
    Ok(passes)
}
