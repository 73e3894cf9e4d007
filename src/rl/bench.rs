//! Learner throughput: TD3 updates per second on random mini-batches (no environment), with the
//! configured networks and batch size, on the learner's device.

use std::time::Instant;

use serde::Serialize;

use super::config::TrainConfig;
use super::replay::{Batch, ReplayBuffer};
use super::rng::Rng;
use super::td3::{BatchTensors, Td3};

#[derive(Debug, Clone, Serialize)]
pub struct LearnerBench {
    pub device: String,
    pub torch_threads: i32,
    pub obs_len: usize,
    pub batch_size: usize,
    pub hidden: Vec<usize>,
    pub replay: String,
    pub updates: u64,
    pub seconds: f64,
    /// Full updates (replay sampling, host→device copy, critic step, every 2nd actor + targets).
    pub updates_per_s: f64,
}

/// Times `updates` updates after a few warm-up ones, on a buffer of random transitions.
pub fn bench_learner(config: &TrainConfig, obs_len: usize, updates: u64) -> LearnerBench {
    if config.torch_threads > 0 {
        tch::set_num_threads(config.torch_threads as i32);
    }
    let device = super::torch::device();
    let mut rng = Rng::new(1);
    let mut agent = Td3::new(obs_len, 1, config, device, &mut rng);
    let mut replay = ReplayBuffer::new(config.replay_kind(), 20_000, obs_len, 1);
    for _ in 0..20_000 {
        let o: Vec<f32> = (0..obs_len).map(|_| rng.normal() as f32).collect();
        let n: Vec<f32> = (0..obs_len).map(|_| rng.normal() as f32).collect();
        replay.push(&o, &[rng.uniform_in(-1.0, 1.0) as f32], rng.normal() as f32, &n, false);
    }
    let b = config.batch_size;
    let mut batch = Batch::default();
    let mut step = |rng: &mut Rng, agent: &mut Td3, replay: &mut ReplayBuffer| {
        replay.sample_into(b, rng, &mut batch);
        let noise: Vec<f32> =
            (0..b).map(|_| (0.2 * rng.normal()).clamp(-0.5, 0.5) as f32).collect();
        let t = BatchTensors::from_host(
            b,
            &batch.obs,
            &batch.actions,
            &batch.rewards,
            &batch.next_obs,
            &batch.terminated,
            &batch.weights,
            &noise,
            device,
        );
        let stats = agent.update(&t);
        replay.update_priorities(&batch.indices, &stats.td_errors);
    };
    for _ in 0..10 {
        step(&mut rng, &mut agent, &mut replay);
    }
    let start = Instant::now();
    for _ in 0..updates {
        step(&mut rng, &mut agent, &mut replay);
    }
    let seconds = start.elapsed().as_secs_f64();
    LearnerBench {
        device: format!("{device:?}"),
        torch_threads: tch::get_num_threads(),
        obs_len,
        batch_size: b,
        hidden: config.hidden.clone(),
        replay: format!("{:?}", config.replay),
        updates,
        seconds,
        updates_per_s: updates as f64 / seconds,
    }
}
