//! `slosh bench --env --soak`: a long run of a vector environment (issue 7: 16 tanks for 1,000
//! env-steps on the GPU backend) that reports whether any guard tripped and whether memory grew.
//! Not a timed test: a benchmark-style check a person runs and reads (`benches/soak.sh`).
//!
//! Actions are a seeded random walk in [-1, 1], so the base moves, episodes end and tanks are
//! reset automatically, and every path of a training run but the learner is exercised. Memory is
//! the process's resident set (Linux `/proc/self/status`) and, where the adapter reports it, the
//! device memory wgpu has allocated.

use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::case::Case;
use crate::gpu::GpuRuntime;

use super::bench::{open, Opened};
use super::EnvOptions;

/// Growth of the resident set, from the reference sample to the last, that counts as growing:
/// 8 MiB plus 2 % (allocator slack and buffered output stay below it; a leak of one tank state or
/// one read-back buffer per step over 1,000 steps is far above it).
pub const RSS_GROWTH_ALLOWED_BYTES: u64 = 8 << 20;
pub const RSS_GROWTH_ALLOWED_FRACTION: f64 = 0.02;

/// Memory after a vector step.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SoakSample {
    /// Vector steps done (each steps every tank once).
    pub step: usize,
    pub rss_bytes: Option<u64>,
    /// Device memory wgpu has allocated (GPU backend, where the adapter reports it).
    pub device_allocated_bytes: Option<u64>,
    pub wall_time_s: f64,
}

/// What a soak run saw.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SoakReport {
    pub case: String,
    pub backend: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adapter: Option<String>,
    pub tanks: usize,
    pub fluid_particles_per_tank: usize,
    /// Vector steps; env-steps are `tanks` times as many.
    pub steps: usize,
    pub env_steps: usize,
    /// Episodes that ended (truncated or terminated) and were reset automatically.
    pub episodes_finished: usize,
    /// Every guard trip, `tank k, step s: message`; empty when nothing tripped.
    pub blow_ups: Vec<String>,
    pub wall_time_s: f64,
    pub env_steps_per_s: f64,
    /// The sample growth is measured from: the first one after every tank has been reset
    /// automatically once (all code paths warm), else the first one.
    pub reference: SoakSample,
    pub last: SoakSample,
    pub peak_rss_bytes: Option<u64>,
    /// The resident set grew by more than [`RSS_GROWTH_ALLOWED_BYTES`] plus
    /// [`RSS_GROWTH_ALLOWED_FRACTION`] from `reference` to `last`, or device memory grew at all.
    pub memory_grew: bool,
    pub samples: Vec<SoakSample>,
}

/// The process's resident set in bytes (Linux; `None` elsewhere).
pub fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// How long a soak runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Soak {
    pub tanks: usize,
    /// Vector steps.
    pub steps: usize,
    /// Memory is sampled after the first step, every `sample_every` steps and after the last.
    pub sample_every: usize,
    /// Seed of the reset and of the random-walk actions.
    pub seed: u64,
}

/// Runs the soak `soak` of `case` from the warm start on the CPU backend or, with `gpu`, on its
/// device; `progress(sample, blow-ups so far)` after each memory sample.
pub fn soak_env(
    case: &Case,
    soak: &Soak,
    options: &EnvOptions,
    gpu: Option<Arc<GpuRuntime>>,
    progress: &mut dyn FnMut(&SoakSample, usize),
) -> anyhow::Result<SoakReport> {
    let &Soak { tanks, steps, sample_every, seed } = soak;
    anyhow::ensure!(tanks >= 1, "--envs must be at least 1");
    anyhow::ensure!(steps >= 1, "--env-steps must be at least 1");
    let options = EnvOptions { num_envs: tanks, ..options.clone() };
    let device = gpu.clone();
    let Opened { mut env, particles, backend, adapter } = open(case, options, gpu)?;
    let device_bytes = || {
        device
            .as_ref()
            .and_then(|r| r.ctx.device.generate_allocator_report())
            .map(|r| r.total_allocated_bytes)
    };
    let start = Instant::now();
    let sample = |step: usize| SoakSample {
        step,
        rss_bytes: resident_bytes(),
        device_allocated_bytes: device_bytes(),
        wall_time_s: start.elapsed().as_secs_f64(),
    };

    let mut rng = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut uniform = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut actions = vec![vec![0.0f32]; tanks];
    let mut reset_once = vec![false; tanks];
    let (mut episodes_finished, mut blow_ups, mut samples) = (0, Vec::new(), Vec::new());
    let mut reference: Option<SoakSample> = None;
    env.reset(seed)?;
    for step in 1..=steps {
        for a in actions.iter_mut() {
            a[0] = (0.8 * a[0] as f64 + 0.4 * uniform()).clamp(-1.0, 1.0) as f32;
        }
        for (k, s) in env.step(&actions)?.iter().enumerate() {
            if let Some(msg) = &s.info.blow_up {
                blow_ups.push(format!("tank {k}, step {step}: {msg}"));
                reset_once[k] = true;
            }
            if s.terminated || s.truncated {
                episodes_finished += 1;
                reset_once[k] = true;
            }
        }
        if step % sample_every.max(1) == 0 || step == steps || step == 1 {
            let s = sample(step);
            if reference.is_none() && reset_once.iter().all(|&r| r) {
                reference = Some(s.clone());
            }
            progress(&s, blow_ups.len());
            samples.push(s);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let reference = reference.unwrap_or_else(|| samples[0].clone());
    let last = samples.last().expect("the last step is sampled").clone();
    let rss_grew = match (reference.rss_bytes, last.rss_bytes) {
        (Some(a), Some(b)) => {
            b > a + RSS_GROWTH_ALLOWED_BYTES + (RSS_GROWTH_ALLOWED_FRACTION * a as f64) as u64
        }
        _ => false,
    };
    let device_grew = matches!(
        (reference.device_allocated_bytes, last.device_allocated_bytes),
        (Some(a), Some(b)) if b > a
    );
    Ok(SoakReport {
        case: case.name.clone(),
        backend,
        adapter,
        tanks,
        fluid_particles_per_tank: particles,
        steps,
        env_steps: tanks * steps,
        episodes_finished,
        blow_ups,
        wall_time_s: wall,
        env_steps_per_s: (tanks * steps) as f64 / wall,
        peak_rss_bytes: samples.iter().filter_map(|s| s.rss_bytes).max(),
        memory_grew: rss_grew || device_grew,
        reference,
        last,
        samples,
    })
}
