//! The training loop, generic over any [`VecEnv`] (docs/method.md §6, issue 6).
//!
//! Work is done in *rounds*: every round resets all `N` environments (with a seed derived from
//! the run seed and the round number), steps them until each has finished one episode, and counts
//! those `N` episodes. Within a round every vector step collects `N` transitions into the replay
//! buffer and then does one gradient step per transition collected (after the warm-up, whose
//! actions are the expert's with exploration noise, or uniformly random with
//! `warmup_policy = "random"`). Every `eval_every_rounds` rounds a deterministic
//! evaluation round follows (no noise, no learning, a fixed seed); the best policy by evaluation
//! return is stored at `DIR/best/policy.ckpt`.
//!
//! After every `checkpoint_every_rounds` rounds the whole learner state (networks, targets,
//! optimiser moments, normaliser, replay buffer, random-number state, counters) is written
//! atomically to `DIR/checkpoint.ckpt`. Since a round starts from a reset, a run killed at any
//! moment resumes from its last checkpoint and produces the same rounds it would have produced
//! uninterrupted: `progress.csv` is cut back to the rows the checkpoint had written.
//!
//! Outputs in `DIR`: `progress.csv` (one row per training episode), `learning_curve.png`,
//! `checkpoint.ckpt`, `best/policy.ckpt`, `config.toml` (the `[train]` section used).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{ensure, Context, Result};
use serde::{Deserialize, Serialize};

use crate::env::VecEnv;

use super::checkpoint;
use super::config::TrainConfig;
use super::normalizer::Normalizer;
use super::policy::{on_expert, PolicyMeta, TrainedPolicy};
use super::replay::{Batch, ReplayBuffer};
use super::rng::Rng;
use super::td3::{ActorObjective, BatchTensors, Td3};

use super::progress::truncate_progress;

mod evaluate;
mod snapshot;
mod steps;
pub use super::progress::{
    read_progress, write_learning_curve, EpisodeRecord, CURVE_FILE, FINAL_FILE, PROGRESS_FILE,
    PROGRESS_HEADER,
};
use evaluate::evaluate;
use steps::{LossSums, NStep};

/// Archive kind of a training checkpoint.
pub const CHECKPOINT_KIND: &str = "slosh-train-checkpoint";
pub const CHECKPOINT_FILE: &str = "checkpoint.ckpt";

static STOP: AtomicBool = AtomicBool::new(false);

/// Asks a running [`train`] to stop after its current round, writing a checkpoint (SIGINT).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

/// What the loop needs to know about the environment beyond [`VecEnv`].
#[derive(Debug, Clone, Default)]
pub struct EnvTiming {
    /// Seconds per action (docs/method.md §5: 0.05 s), to time `eta_l` samples; with
    /// `excitation_period_s`, enables `eval_eta_mean_m`.
    pub action_interval_s: Option<f64>,
    /// Excitation period (s) for the per-period amplitudes of `eta_l` (docs/method.md §4).
    pub excitation_period_s: Option<f64>,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    pub out: PathBuf,
    /// Resume from `out/checkpoint.ckpt` (its config is used; `episodes_override` may extend it).
    pub resume: bool,
    pub seed: u64,
    /// On resume, a new total number of episodes.
    pub episodes_override: Option<u64>,
    /// Stop (after the checkpoint) once this many rounds ran in this call, as if killed; for tests.
    pub max_rounds_this_call: Option<u64>,
    pub timing: EnvTiming,
    /// Device for the networks (default: CUDA when available).
    pub device: Option<tch::Device>,
    /// What the environment is (case and episode settings, as text), stored in the checkpoint;
    /// a resume whose environment differs from the stored one is refused (default: unchecked).
    pub environment: Option<String>,
    /// The caller measures the best policy after the run (`slosh train`'s final evaluation), so
    /// an evaluation round with nothing to choose between, the run's first after its last
    /// round, is skipped and the final policy is the best (the default runs one round).
    pub final_evaluation_follows: bool,
}

/// Counters and running figures, all in the checkpoint.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    pub rounds: u64,
    pub episodes: u64,
    pub env_steps: u64,
    pub transitions: u64,
    pub gradient_steps: u64,
    /// Of `gradient_steps`, those of the pre-training on the demonstrations.
    #[serde(default)]
    pub pretrain_steps: u64,
    pub blow_ups: u64,
    pub eval_rounds: u64,
    pub best_eval_return: Option<f64>,
    pub last_eval_return: Option<f64>,
    pub last_eval_eta_mean: Option<f64>,
    /// Rows of `progress.csv` written (= episodes).
    pub progress_rows: u64,
    pub wall_time_s: f64,
    /// Seconds spent stepping environments and in the learner (sampling + updates).
    pub env_time_s: f64,
    pub learner_time_s: f64,
}

/// What the loop reports as it goes.
#[derive(Debug, Clone)]
pub enum TrainEvent {
    /// A run starts (or resumes) with these counters.
    Start {
        counters: Counters,
        total_episodes: u64,
        resumed: bool,
    },
    /// One vector step was taken.
    Step {
        env_steps: u64,
    },
    Episode(EpisodeRecord),
    /// The deterministic evaluation round after round `round` begins.
    Evaluating {
        round: u64,
    },
    /// The evaluation round after round `round`, the run's last, is skipped: its policy is the
    /// only one of the run and the caller's final evaluation measures it.
    EvaluationSkipped {
        round: u64,
    },
    Eval {
        round: u64,
        mean_return: f64,
        eta_mean: Option<f64>,
        best: bool,
    },
    Checkpoint {
        path: PathBuf,
        round: u64,
    },
    BlowUp {
        env: usize,
        round: u64,
        message: String,
    },
}

/// How a run ended.
#[derive(Debug, Clone)]
pub struct TrainSummary {
    pub counters: Counters,
    /// False when it stopped early (SIGINT or `max_rounds_this_call`).
    pub finished: bool,
    pub best_policy: PathBuf,
    pub out: PathBuf,
}

/// The learner's state.
struct Learner {
    config: TrainConfig,
    seed: u64,
    agent: Td3,
    replay: ReplayBuffer,
    normalizer: Normalizer,
    rng: Rng,
    counters: Counters,
    environment: Option<String>,
    batch: Batch,
    norm_obs: Vec<f32>,
    norm_next: Vec<f32>,
}

/// The reset seed of training round `round` of a run seeded `seed`.
pub fn round_seed(seed: u64, round: u64) -> u64 {
    let mut r = Rng::new(seed ^ round.wrapping_mul(0xA24B_AED4_963E_E407));
    r.next_u64()
}

/// The reset seed of every evaluation round of a run with seed `seed`.
pub fn eval_seed(seed: u64) -> u64 {
    round_seed(seed ^ 0x5EED_E7A1, u64::MAX)
}

impl Learner {
    fn new(
        config: TrainConfig,
        seed: u64,
        obs_len: usize,
        action_len: usize,
        device: tch::Device,
    ) -> Self {
        let mut rng = Rng::new(seed);
        let agent = Td3::new(obs_len, action_len, &config, device, &mut rng);
        let replay =
            ReplayBuffer::new(config.replay_kind(), config.replay_capacity, obs_len, action_len);
        let normalizer = Normalizer::new(obs_len, config.obs_clip);
        Self {
            config,
            seed,
            agent,
            replay,
            normalizer,
            rng,
            counters: Counters::default(),
            environment: None,
            batch: Batch::default(),
            norm_obs: Vec::new(),
            norm_next: Vec::new(),
        }
    }

    fn normalize_rows(&self, rows: &[f32], out: &mut Vec<f32>) {
        out.resize(rows.len(), 0.0);
        let n = self.normalizer.len();
        for (src, dst) in rows.chunks(n).zip(out.chunks_mut(n)) {
            self.normalizer.normalize_into(src, dst);
        }
    }

    /// Deterministic actions `π(normalise(o))` for every environment.
    fn policy_actions(&self, obs: &[Vec<f32>]) -> Vec<Vec<f32>> {
        let flat: Vec<f32> = obs.iter().flat_map(|o| self.normalizer.normalize(o)).collect();
        let a = self.agent.act(&flat, obs.len());
        a.chunks(self.agent.action_len).map(|c| c.to_vec()).collect()
    }

    /// Whether the coming transitions are warm-up ones.
    fn warming_up(&self) -> bool {
        self.counters.transitions < self.config.warmup_transitions
    }

    /// Training actions (the actor's, which a residual policy adds to the expert's): during
    /// warm-up `clip(expert + N(0, σ_w²), -1, 1)` from the environment's expert actions
    /// `expert` (demonstrations; a residual policy's expert is the residual 0) or uniform ones
    /// (random warm-up), else `clip(π(s) + N(0, σ²), -1, 1)`.
    fn explore_actions(&mut self, obs: &[Vec<f32>], expert: Option<&[Vec<f32>]>) -> Vec<Vec<f32>> {
        let action_len = self.agent.action_len;
        if let (true, Some(expert)) = (self.config.demonstrations() && self.warming_up(), expert) {
            let mut actions = match self.config.residual() {
                true => vec![vec![0.0; action_len]; obs.len()],
                false => expert.to_vec(),
            };
            let sigma = self.config.warmup_noise;
            for a in actions.iter_mut().flatten() {
                *a = (*a as f64 + sigma * self.rng.normal()).clamp(-1.0, 1.0) as f32;
            }
            return actions;
        }
        if self.warming_up() {
            return obs
                .iter()
                .map(|_| (0..action_len).map(|_| self.rng.uniform_in(-1.0, 1.0) as f32).collect())
                .collect();
        }
        let sigma = self.config.exploration_noise;
        let mut actions = self.policy_actions(obs);
        for a in actions.iter_mut().flatten() {
            *a = (*a as f64 + sigma * self.rng.normal()).clamp(-1.0, 1.0) as f32;
        }
        actions
    }

    /// What the environment takes for the actor's actions `own`: themselves, or for a residual
    /// policy [`on_expert`] of the environment's expert actions.
    fn executed(&self, own: &[Vec<f32>], expert: Option<&[Vec<f32>]>) -> Vec<Vec<f32>> {
        match expert {
            Some(expert) if self.config.residual() => own
                .iter()
                .zip(expert)
                .map(|(r, e)| {
                    r.iter()
                        .zip(e)
                        .map(|(&r, &e)| on_expert(e, self.config.residual_gain, r))
                        .collect()
                })
                .collect(),
            _ => own.to_vec(),
        }
    }

    /// The environment's expert actions where this step needs them: a residual policy's every
    /// step, the demonstrations' warm-up.
    fn expert_for<E: VecEnv>(&self, env: &E) -> Option<Vec<Vec<f32>>> {
        let needed = self.config.residual() || (self.config.demonstrations() && self.warming_up());
        needed.then(|| env.expert_actions()).flatten()
    }

    /// The actor's objective for the next update after the warm-up (TD3, or TD3+BC while β > 0).
    fn objective(&self) -> ActorObjective {
        match self.config.bc_weight_at(self.counters.transitions) {
            beta if beta > 0.0 => ActorObjective::Td3Bc { beta },
            _ => ActorObjective::Td3,
        }
    }

    /// Pre-training on the demonstrations once the warm-up is complete: the `pretrain_steps`
    /// not yet done (a round that resumes from a checkpoint redoes them).
    /// Returns the sums and counts of the critic and the (cloning) actor losses.
    fn pretrain(&mut self) -> LossSums {
        let mut sums = LossSums::default();
        let todo = self.config.pretrain_steps.saturating_sub(self.counters.pretrain_steps);
        for _ in 0..todo {
            sums.add(self.gradient_step(ActorObjective::Clone));
            self.counters.pretrain_steps += 1;
        }
        sums
    }

    /// One gradient step on a sampled mini-batch; returns (critic loss, actor loss).
    fn gradient_step(&mut self, objective: ActorObjective) -> (f64, Option<f64>) {
        let b = self.config.batch_size;
        let mut batch = std::mem::take(&mut self.batch);
        self.replay.sample_into(b, &mut self.rng, &mut batch);
        let (sigma, clip) = (self.config.target_noise, self.config.target_noise_clip);
        let noise: Vec<f32> = (0..b * self.agent.action_len)
            .map(|_| (sigma * self.rng.normal()).clamp(-clip, clip) as f32)
            .collect();
        let (mut norm_obs, mut norm_next) =
            (std::mem::take(&mut self.norm_obs), std::mem::take(&mut self.norm_next));
        self.normalize_rows(&batch.obs, &mut norm_obs);
        self.normalize_rows(&batch.next_obs, &mut norm_next);
        let tensors = BatchTensors::from_host(
            b,
            &norm_obs,
            &batch.actions,
            &batch.rewards,
            &norm_next,
            &batch.terminated,
            &batch.weights,
            &noise,
            self.agent.device,
        );
        let stats = self.agent.update_with(&tensors, objective);
        self.replay.update_priorities(&batch.indices, &stats.td_errors);
        self.counters.gradient_steps += 1;
        self.batch = batch;
        self.norm_obs = norm_obs;
        self.norm_next = norm_next;
        (stats.critic_loss, stats.actor_loss)
    }

    fn policy_meta(&self) -> PolicyMeta {
        PolicyMeta {
            obs_len: self.agent.obs_len,
            action_len: self.agent.action_len,
            sizes: self.agent.actor.sizes.clone(),
            normalizer: self.normalizer.clone(),
            episodes: self.counters.episodes,
            eval_return: self.counters.last_eval_return,
            residual_gain: self.config.residual_gain,
        }
    }
}

/// Trains on `env` as configured; see the module documentation.
pub fn train<E: VecEnv>(
    env: &mut E,
    config: &TrainConfig,
    opts: &TrainOptions,
    on_event: &mut dyn FnMut(TrainEvent),
) -> Result<TrainSummary> {
    STOP.store(false, Ordering::SeqCst);
    let n = env.num_envs();
    ensure!(n > 0, "the vector environment has no environments");
    let (obs_len, action_len) = (env.observation_len(), env.action_len());
    let device = opts.device.unwrap_or_else(super::torch::device);
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let ckpt_path = opts.out.join(CHECKPOINT_FILE);
    let progress_path = opts.out.join(PROGRESS_FILE);
    let best_dir = opts.out.join("best");

    let mut learner = if opts.resume {
        let (mut l, stored_envs) = Learner::from_checkpoint(&ckpt_path, device)?;
        if let (Some(stored), Some(now)) = (&l.environment, &opts.environment) {
            ensure!(
                stored == now,
                "{}: written for {stored}; this run is {now}: resume with the same case file and \
                 episode settings",
                ckpt_path.display()
            );
        }
        ensure!(
            l.agent.obs_len == obs_len && l.agent.action_len == action_len && stored_envs == n,
            "{}: trained with {stored_envs} envs, obs {} and action {}; this environment has {n}, {obs_len} and {action_len}",
            ckpt_path.display(),
            l.agent.obs_len,
            l.agent.action_len
        );
        if let Some(e) = opts.episodes_override {
            l.config.episodes = e;
        }
        truncate_progress(&progress_path, l.counters.progress_rows)?;
        l
    } else {
        config.validate().map_err(anyhow::Error::msg)?;
        ensure!(
            !ckpt_path.exists(),
            "{} exists: resume it with --resume, or choose another --out",
            ckpt_path.display()
        );
        let mut l = Learner::new(config.clone(), opts.seed, obs_len, action_len, device);
        l.environment = opts.environment.clone();
        let mut f = std::fs::File::create(&progress_path)
            .with_context(|| format!("creating {}", progress_path.display()))?;
        writeln!(f, "{PROGRESS_HEADER}")?;
        std::fs::write(
            opts.out.join("config.toml"),
            toml::to_string(&TrainSection { train: l.config.clone() })?,
        )?;
        l
    };
    let c = &learner.config;
    ensure!(
        !(c.demonstrations() || c.residual()) || env.expert_actions().is_some(),
        "this environment has no expert (the tank's expert moves the baffle's base: a fixed or \
         active-strain baffle has none), and the [train] settings use it (warmup_policy = \"{}\", \
         residual_gain = {}); set warmup_policy = \"random\" and residual_gain = 0",
        if c.demonstrations() { "expert" } else { "random" },
        c.residual_gain
    );
    if learner.config.torch_threads > 0 {
        tch::set_num_threads(learner.config.torch_threads as i32);
    }
    on_event(TrainEvent::Start {
        counters: learner.counters.clone(),
        total_episodes: learner.config.episodes,
        resumed: opts.resume,
    });

    let mut progress = std::fs::OpenOptions::new()
        .append(true)
        .open(&progress_path)
        .with_context(|| format!("opening {}", progress_path.display()))?;
    let start = Instant::now();
    let wall_before = learner.counters.wall_time_s;
    let mut rounds_this_call = 0u64;
    let mut stopped_early = false;
    // The last checkpoint on disk (rounds, episodes), for the message of a failed environment.
    let mut saved = opts.resume.then_some((learner.counters.rounds, learner.counters.episodes));
    let failed = |saved: Option<(u64, u64)>| failure_note(&opts.out, &ckpt_path, saved);

    while learner.counters.episodes < learner.config.episodes {
        let round = learner.counters.rounds;
        let mut obs = env.reset(round_seed(learner.seed, round)).with_context(|| failed(saved))?;
        ensure!(
            obs.len() == n && obs.iter().all(|o| o.len() == obs_len),
            "reset returned malformed observations"
        );
        learner.normalizer.update(&obs);
        let mut returns = vec![0.0f64; n];
        let mut lengths = vec![0u64; n];
        let mut finished: Vec<Option<(f64, u64)>> = vec![None; n];
        let mut losses = LossSums::default();
        let mut blow_ups_round = 0u64;
        let mut n_step: Vec<NStep> = (0..n).map(|_| NStep::default()).collect();
        let (steps_n, gamma) = (learner.config.n_step as usize, learner.config.gamma);

        while finished.iter().any(|f| f.is_none()) {
            let expert = learner.expert_for(env);
            let actions = learner.explore_actions(&obs, expert.as_deref());
            let t_env = Instant::now();
            let steps = env
                .step(&learner.executed(&actions, expert.as_deref()))
                .with_context(|| failed(saved))?;
            learner.counters.env_time_s += t_env.elapsed().as_secs_f64();
            ensure!(
                steps.len() == n,
                "the environment returned {} steps for {n} envs",
                steps.len()
            );
            let mut collected = 0u64;
            for (k, s) in steps.iter().enumerate() {
                learner.counters.env_steps += 1;
                if let Some(msg) = &s.info.blow_up {
                    // The tank was reset from its warm start: drop the transition and the
                    // unfinished episode; count the event.
                    learner.counters.blow_ups += 1;
                    blow_ups_round += 1;
                    tracing::warn!("round {round}, tank {k}: blow-up, tank reset: {msg}");
                    on_event(TrainEvent::BlowUp { env: k, round, message: msg.clone() });
                    returns[k] = 0.0;
                    lengths[k] = 0;
                    // What came before the failed step ends in the state it started from.
                    n_step[k].flush(&mut learner.replay, gamma, &obs[k], false);
                    continue;
                }
                let next = s.final_obs.as_ref().unwrap_or(&s.obs);
                ensure!(next.len() == obs_len, "tank {k}: observation of length {}", next.len());
                n_step[k].add(
                    &mut learner.replay,
                    steps_n,
                    gamma,
                    (&obs[k], &actions[k], s.reward),
                    next,
                    s.terminated,
                    s.terminated || s.truncated,
                );
                learner.counters.transitions += 1;
                collected += 1;
                returns[k] += s.reward as f64;
                lengths[k] += 1;
                if s.terminated || s.truncated {
                    if finished[k].is_none() {
                        finished[k] = Some((returns[k], lengths[k]));
                    }
                    returns[k] = 0.0;
                    lengths[k] = 0;
                }
            }
            let next_obs: Vec<Vec<f32>> = steps.into_iter().map(|s| s.obs).collect();
            learner.normalizer.update(&next_obs);
            obs = next_obs;

            // Pre-training once the demonstrations are in, then `updates_per_transition`
            // gradient steps per transition collected after the warm-up ones.
            let t_learn = Instant::now();
            let after = learner.counters.transitions;
            if learner.config.demonstrations()
                && after >= learner.config.warmup_transitions
                && learner.counters.pretrain_steps < learner.config.pretrain_steps
                && learner.replay.len() >= learner.config.batch_size.min(learner.replay.capacity)
            {
                losses.merge(&learner.pretrain());
            }
            let learned =
                after.saturating_sub((after - collected).max(learner.config.warmup_transitions));
            if learned > 0
                && learner.replay.len() >= learner.config.batch_size.min(learner.replay.capacity)
            {
                for _ in 0..learned * learner.config.updates_per_transition {
                    let objective = learner.objective();
                    losses.add(learner.gradient_step(objective));
                }
            }
            learner.counters.learner_time_s += t_learn.elapsed().as_secs_f64();
            on_event(TrainEvent::Step { env_steps: learner.counters.env_steps });
        }
        // Tanks that began another episode end this one's n-step transitions where they stand.
        for (k, pending) in n_step.iter_mut().enumerate() {
            pending.flush(&mut learner.replay, gamma, &obs[k], false);
        }
        learner.counters.rounds += 1;
        rounds_this_call += 1;

        // Evaluation after this round?
        let every = learner.config.eval_every_rounds;
        let last_round = learner.counters.episodes + n as u64 >= learner.config.episodes;
        let mut eval_now = None;
        let due = every > 0 && (learner.counters.rounds.is_multiple_of(every) || last_round);
        let lone = last_round && learner.counters.eval_rounds == 0 && opts.final_evaluation_follows;
        if due && lone {
            on_event(TrainEvent::EvaluationSkipped { round });
        } else if due {
            on_event(TrainEvent::Evaluating { round });
            let evaluation =
                evaluate(env, &learner, &opts.timing).with_context(|| failed(saved))?;
            let (ret, eta) = (evaluation.mean_return, evaluation.eta_mean);
            for (k, msg) in &evaluation.blow_ups {
                // Counted with the round's; the next round resets every tank anyway.
                learner.counters.blow_ups += 1;
                blow_ups_round += 1;
                tracing::warn!("round {round}, evaluation, tank {k}: blow-up: {msg}");
                on_event(TrainEvent::BlowUp {
                    env: *k,
                    round,
                    message: format!("evaluation: {msg}"),
                });
            }
            learner.counters.eval_rounds += 1;
            learner.counters.last_eval_return = Some(ret);
            learner.counters.last_eval_eta_mean = eta;
            // A policy that blew a tank up in its evaluation is no candidate.
            let best = evaluation.blow_ups.is_empty()
                && learner.counters.best_eval_return.is_none_or(|b| ret > b);
            if best {
                learner.counters.best_eval_return = Some(ret);
                TrainedPolicy::save(&best_dir, &learner.agent.actor, &learner.policy_meta())
                    .with_context(|| format!("writing {}", best_dir.display()))?;
            }
            on_event(TrainEvent::Eval { round, mean_return: ret, eta_mean: eta, best });
            eval_now = Some((ret, eta));
        }

        // The round's episodes, in env order.
        let wall = wall_before + start.elapsed().as_secs_f64();
        let mut rows = String::new();
        for (k, f) in finished.iter().enumerate() {
            let (ret, len) = f.expect("every env finished");
            learner.counters.episodes += 1;
            learner.counters.progress_rows += 1;
            let is_last = k == n - 1;
            let rec = EpisodeRecord {
                episode: learner.counters.episodes,
                round,
                env: k,
                env_steps: learner.counters.env_steps,
                wall_time_s: wall,
                episode_return: ret,
                length: len,
                critic_loss: losses.mean_critic(),
                actor_loss: losses.mean_actor(),
                blow_ups: if is_last { blow_ups_round } else { 0 },
                eval_return: if is_last { eval_now.map(|e| e.0) } else { None },
                eval_eta_mean: if is_last { eval_now.and_then(|e| e.1) } else { None },
                gradient_steps: learner.counters.gradient_steps,
                bc_weight: learner.config.bc_weight_at(learner.counters.transitions),
            };
            rows.push_str(&rec.csv_row());
            rows.push('\n');
            on_event(TrainEvent::Episode(rec));
        }
        progress.write_all(rows.as_bytes())?;
        progress.sync_data()?;
        learner.counters.wall_time_s = wall;

        let done = learner.counters.episodes >= learner.config.episodes;
        let stop = STOP.load(Ordering::SeqCst)
            || opts.max_rounds_this_call.is_some_and(|m| rounds_this_call >= m);
        if done
            || stop
            || learner.counters.rounds.is_multiple_of(learner.config.checkpoint_every_rounds)
        {
            let bytes = learner.checkpoint_bytes(n);
            checkpoint::write_atomic(&ckpt_path, &bytes)
                .with_context(|| format!("writing {}", ckpt_path.display()))?;
            saved = Some((learner.counters.rounds, learner.counters.episodes));
            on_event(TrainEvent::Checkpoint { path: ckpt_path.clone(), round });
        }
        if stop && !done {
            stopped_early = true;
            break;
        }
    }

    if !best_dir.join(super::policy::POLICY_FILE).exists() {
        // No evaluation ran (eval_every_rounds = 0, or the run's one evaluation was skipped for
        // the caller's final one) or every one blew a tank up: the final policy is the best known.
        TrainedPolicy::save(&best_dir, &learner.agent.actor, &learner.policy_meta())?;
    }
    if let Err(e) = write_learning_curve(&opts.out) {
        tracing::warn!("learning curve not written: {e:#}");
    }
    Ok(TrainSummary {
        counters: learner.counters,
        finished: !stopped_early,
        best_policy: best_dir,
        out: opts.out.clone(),
    })
}

/// The context of an environment failure in [`train`] (a lost GPU device, an I/O error): what
/// is safe on disk and how to go on. Nothing is written after the failure, so the last
/// checkpoint, and the `progress.csv` rows it covers, stand.
fn failure_note(out: &Path, ckpt_path: &Path, saved: Option<(u64, u64)>) -> String {
    match saved {
        Some((rounds, episodes)) => format!(
            "training stopped: the environment failed. The last checkpoint, {} (after {rounds} \
             rounds, {episodes} episodes), is intact; `slosh train --resume {}` continues from it",
            ckpt_path.display(),
            out.display()
        ),
        None => "training stopped: the environment failed before the first checkpoint was \
                 written, so there is nothing to resume; start the run again"
            .to_string(),
    }
}

#[derive(Serialize)]
struct TrainSection {
    train: TrainConfig,
}
