//! `slosh bench --env`: environment throughput, env-steps per second (one env-step = one action
//! interval of 0.05 s simulated for one tank), for N tanks on the CPU or the GPU backend.

use serde::Serialize;

use std::sync::Arc;

use crate::case::Case;
use crate::gpu::GpuRuntime;

use super::{EnvOptions, TankVecEnv, VecEnv};
use crate::batch::Backend;

/// One measured batch size.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EnvBench {
    pub case: String,
    pub backend: String,
    pub tanks: usize,
    /// Vector steps timed (each steps every tank once).
    pub steps: usize,
    pub fluid_particles_per_tank: usize,
    pub wall_time_s: f64,
    /// `tanks · steps / wall time`.
    pub env_steps_per_s: f64,
    /// Simulated seconds per wall second, all tanks together.
    pub simulated_per_wall: f64,
    /// Rayon worker threads (the CPU backend's; the GPU backend's host uses one).
    pub threads: usize,
    /// The GPU adapter (GPU backend only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adapter: Option<String>,
}

/// Times `steps` vector steps of `tanks` tanks of `case` from the warm start (actions 0, after
/// one untimed step), the warm start read from or computed into `options.cache_dir`, on the CPU
/// backend or, with `gpu`, on its device.
pub fn bench_env(
    case: &Case,
    tanks: usize,
    steps: usize,
    options: &EnvOptions,
    gpu: Option<Arc<GpuRuntime>>,
) -> anyhow::Result<EnvBench> {
    anyhow::ensure!(steps >= 1, "--steps must be at least 1");
    let options = EnvOptions { num_envs: tanks, ..options.clone() };
    let Opened { mut env, particles, backend, adapter } = open(case, options, gpu)?;
    env.reset(0)?;
    let actions = vec![vec![0.0f32]; tanks];
    env.step(&actions)?;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        env.step(&actions)?;
    }
    let wall = start.elapsed().as_secs_f64();
    let env_steps = (tanks * steps) as f64;
    Ok(EnvBench {
        case: case.name.clone(),
        backend,
        tanks,
        steps,
        fluid_particles_per_tank: particles,
        wall_time_s: wall,
        env_steps_per_s: env_steps / wall,
        simulated_per_wall: env_steps * super::tank::ACTION_INTERVAL / wall,
        threads: if adapter.is_some() { 1 } else { rayon::current_num_threads() },
        adapter,
    })
}

/// A vector environment of either backend, with what a report says about it.
pub(super) struct Opened {
    pub env: Box<dyn VecEnv>,
    pub particles: usize,
    pub backend: String,
    /// `name (backend)` of the GPU adapter (GPU backend only).
    pub adapter: Option<String>,
}

/// Opens `options.num_envs` tanks of `case` on the CPU backend or, with `gpu`, on its device.
pub(super) fn open(
    case: &Case,
    options: EnvOptions,
    gpu: Option<Arc<GpuRuntime>>,
) -> anyhow::Result<Opened> {
    let adapter =
        gpu.as_ref().map(|r| format!("{} ({})", r.ctx.adapter.name, r.ctx.adapter.backend));
    let backend = gpu.map_or(Backend::Cpu, Backend::gpu);
    let env = TankVecEnv::on(&backend, case, options)?;
    let info = env.batch().describe();
    let particles = info.fluid_particles / env.num_envs();
    Ok(Opened { env: Box::new(env), particles, backend: info.backend.into(), adapter })
}
