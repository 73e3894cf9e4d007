//! The learner (issue 6): TD3 learns the point-mass test environment; stored policies act
//! identically after loading; a stopped-and-resumed run equals an uninterrupted one; corrupted
//! checkpoints are refused by name and reason; and an end-to-end run on the tiny tank.

mod common;

use std::path::Path;

use common::progress_without_time;
use slosh::env::VecEnv;
use slosh::rl::config::{TrainConfig, WarmupPolicy};
use slosh::rl::normalizer::Normalizer;
use slosh::rl::point_mass::PointMassVecEnv;
use slosh::rl::policy::{on_expert, PolicyMeta, TrainedPolicy};
use slosh::rl::rng::Rng;
use slosh::rl::td3::Td3;
use slosh::rl::train::{train, Counters, EnvTiming, TrainOptions, CHECKPOINT_FILE, PROGRESS_FILE};

fn options(out: &Path, seed: u64) -> TrainOptions {
    TrainOptions {
        out: out.to_path_buf(),
        resume: false,
        seed,
        episodes_override: None,
        max_rounds_this_call: None,
        timing: EnvTiming::default(),
        device: Some(tch::Device::Cpu),
        environment: None,
        final_evaluation_follows: false,
    }
}

/// Mean return of one round of `policy` on `n` point masses from reset seed `seed`.
fn round_return(n: usize, seed: u64, policy: impl Fn(&[f32]) -> f32) -> f64 {
    let mut env = PointMassVecEnv::new(n);
    let mut obs = env.reset(seed).unwrap();
    let mut total = 0.0;
    for _ in 0..PointMassVecEnv::EPISODE_LEN {
        let actions: Vec<Vec<f32>> = obs.iter().map(|o| vec![policy(o)]).collect();
        let steps = env.step(&actions).unwrap();
        total += steps.iter().map(|s| s.reward as f64).sum::<f64>();
        obs = steps.into_iter().map(|s| s.obs).collect();
    }
    total / n as f64
}

#[test]
#[ignore = "slow tier (43 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn td3_learns_to_bring_the_point_mass_to_rest() {
    let dir = tempfile::tempdir().unwrap();
    let n = 4;
    let config = TrainConfig {
        hidden: vec![64, 64],
        batch_size: 128,
        warmup_transitions: 1000,
        episodes: 4 * 60, // 60 rounds of 4 tanks: 12,000 transitions and about 11,000 updates
        eval_every_rounds: 5,
        checkpoint_every_rounds: 1000,
        torch_threads: 1,
        // The paper's TD3 alone: no demonstrations, one update per transition, plain critics.
        warmup_policy: WarmupPolicy::Random,
        updates_per_transition: 1,
        critic_layer_norm: false,
        residual_gain: 0.0,
        ..TrainConfig::default()
    };
    let summary =
        train(&mut PointMassVecEnv::new(n), &config, &options(dir.path(), 1), &mut |_| {}).unwrap();
    assert!(summary.finished);
    let c = &summary.counters;
    assert_eq!(c.episodes, 240);
    assert_eq!(c.transitions, 240 * PointMassVecEnv::EPISODE_LEN as u64);
    // One gradient step per transition after the warm-up.
    assert_eq!(c.gradient_steps, c.transitions - config.warmup_transitions);

    // References on fresh start states: doing nothing, and a hand-tuned PD controller.
    let policy = TrainedPolicy::load(&summary.best_policy).unwrap();
    let learned = round_return(16, 99, |o| policy.act(o)[0]);
    let idle = round_return(16, 99, |_| 0.0);
    let pd = round_return(16, 99, |o| (-1.5 * o[0] - 1.2 * o[1]).clamp(-1.0, 1.0));
    eprintln!(
        "returns: learned {learned:.3}, PD {pd:.3}, idle {idle:.3}, best eval {:?}",
        c.best_eval_return
    );
    assert!(pd > 0.5 * idle, "the PD reference works: {pd} vs {idle}");
    // Returns are negative: the learned policy must come within 25 % of the PD controller.
    assert!(learned > 1.25 * pd, "learned return {learned:.3}, PD {pd:.3}, idle {idle:.3}");
}

#[test]
fn a_stored_policy_acts_exactly_as_the_trained_actor() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng::new(3);
    let config = TrainConfig { hidden: vec![32, 16], ..TrainConfig::default() };
    let agent = Td3::new(5, 1, &config, tch::Device::Cpu, &mut rng);
    let mut normalizer = Normalizer::new(5, 10.0);
    let data: Vec<Vec<f32>> =
        (0..40).map(|_| (0..5).map(|k| (k as f64 + rng.normal()) as f32).collect()).collect();
    normalizer.update(&data);
    let meta = PolicyMeta {
        obs_len: 5,
        action_len: 1,
        sizes: agent.actor.sizes.clone(),
        normalizer: normalizer.clone(),
        episodes: 7,
        eval_return: Some(-1.5),
        residual_gain: 0.0,
    };
    TrainedPolicy::save(dir.path(), &agent.actor, &meta).unwrap();
    let loaded = TrainedPolicy::load(dir.path()).unwrap();
    assert_eq!(loaded.meta.normalizer, normalizer);
    for o in &data {
        let direct = agent.act(&normalizer.normalize(o), 1);
        assert_eq!(loaded.act(o), direct, "bit-identical actions");
    }
}

fn without_times(c: &Counters) -> Counters {
    Counters { wall_time_s: 0.0, env_time_s: 0.0, learner_time_s: 0.0, ..c.clone() }
}

fn small_config() -> TrainConfig {
    TrainConfig {
        hidden: vec![16, 16],
        batch_size: 32,
        warmup_transitions: 150,
        episodes: 3 * 6,
        eval_every_rounds: 2,
        replay_capacity: 500, // smaller than the run, so the ring wraps
        torch_threads: 1,
        pretrain_steps: 100,
        ..TrainConfig::default()
    }
}

#[test]
#[ignore = "slow tier (22 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_killed_and_resumed_run_continues_exactly_where_the_checkpoint_left_it() {
    let whole = tempfile::tempdir().unwrap();
    let config = small_config();
    let a = train(&mut PointMassVecEnv::new(3), &config, &options(whole.path(), 5), &mut |_| {})
        .unwrap();
    assert!(a.finished);
    assert_eq!(a.counters.rounds, 6);

    let parts = tempfile::tempdir().unwrap();
    let mut first = options(parts.path(), 5);
    first.max_rounds_this_call = Some(2);
    let b1 = train(&mut PointMassVecEnv::new(3), &config, &first, &mut |_| {}).unwrap();
    assert!(!b1.finished);
    assert_eq!((b1.counters.rounds, b1.counters.episodes), (2, 6));
    // As if killed later: rows written after the checkpoint, and a half-written checkpoint.
    let mut progress = std::fs::read_to_string(parts.path().join(PROGRESS_FILE)).unwrap();
    progress.push_str("7,2,0,999,1.0,-3.0,50,,,0,,\n8,2,1,99");
    std::fs::write(parts.path().join(PROGRESS_FILE), progress).unwrap();
    std::fs::write(parts.path().join(format!("{CHECKPOINT_FILE}.tmp")), b"SLOSHCKP\x01\x00")
        .unwrap();

    let mut resumed = options(parts.path(), 12345); // the stored seed wins
    resumed.resume = true;
    let mut start = None;
    let b2 = train(&mut PointMassVecEnv::new(3), &config, &resumed, &mut |e| {
        if let slosh::rl::train::TrainEvent::Start { counters, .. } = e {
            start = Some(counters);
        }
    })
    .unwrap();
    assert_eq!(without_times(&start.unwrap()), without_times(&b1.counters), "resumed counters");
    assert!(b2.finished);
    assert_eq!(without_times(&b2.counters), without_times(&a.counters));
    assert_eq!(progress_without_time(parts.path()), progress_without_time(whole.path()));
    assert_eq!(progress_without_time(whole.path()).len(), 1 + 18, "one row per episode");

    let pa = TrainedPolicy::load(&a.best_policy).unwrap();
    let pb = TrainedPolicy::load(&b2.best_policy).unwrap();
    let mut rng = Rng::new(0);
    for _ in 0..20 {
        let o = [rng.normal() as f32, rng.normal() as f32];
        assert_eq!(pa.act(&o), pb.act(&o));
    }
    assert!(whole.path().join("learning_curve.png").exists());
}

#[test]
fn corrupted_truncated_or_foreign_checkpoints_are_refused_by_file_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    let config = TrainConfig { episodes: 3 * 2, ..small_config() };
    train(&mut PointMassVecEnv::new(3), &config, &options(dir.path(), 1), &mut |_| {}).unwrap();
    let ckpt = dir.path().join(CHECKPOINT_FILE);
    let good = std::fs::read(&ckpt).unwrap();
    let resume = |bytes: &[u8]| {
        std::fs::write(&ckpt, bytes).unwrap();
        let mut o = options(dir.path(), 1);
        o.resume = true;
        o.episodes_override = Some(12);
        train(&mut PointMassVecEnv::new(3), &config, &o, &mut |_| {}).unwrap_err().to_string()
    };
    let mut flipped = good.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 1;
    let policy_bytes = std::fs::read(dir.path().join("best/policy.ckpt")).unwrap();
    for (bytes, reason) in [
        (good[..good.len() / 3].to_vec(), "truncated"),
        (flipped, "checksum mismatch"),
        (b"not a checkpoint at all".to_vec(), "bad magic"),
        (policy_bytes, "expected a \"slosh-train-checkpoint\""),
    ] {
        let e = resume(&bytes);
        assert!(e.contains(&ckpt.display().to_string()), "names the file: {e}");
        assert!(e.contains(reason), "expected {reason:?}: {e}");
    }
    // A resume into another environment shape is refused too.
    std::fs::write(&ckpt, &good).unwrap();
    let mut o = options(dir.path(), 1);
    o.resume = true;
    let e = train(&mut PointMassVecEnv::new(2), &config, &o, &mut |_| {}).unwrap_err().to_string();
    assert!(e.contains("trained with 3 envs"), "{e}");
    // The policy file is checked the same way.
    let policy = dir.path().join("best/policy.ckpt");
    let mut p = std::fs::read(&policy).unwrap();
    p.truncate(p.len() - 1);
    std::fs::write(&policy, &p).unwrap();
    let e = TrainedPolicy::load(&dir.path().join("best")).unwrap_err().to_string();
    assert!(e.contains("policy.ckpt") && e.contains("truncated"), "{e}");
}

/// Two tiny tanks (10-action episodes, a `warmup` s warm start cached in `cache`) and their case,
/// renamed `name` so each test has its own warm start.
fn tiny_tanks(
    name: &str,
    warmup: f64,
    cache: &Path,
) -> (slosh::case::Case, slosh::env::TankVecEnv) {
    use slosh::env::{EnvOptions, TankVecEnv};
    let case_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cases/test_tiny.toml");
    let mut case = slosh::case::Case::load(&case_path).unwrap();
    case.name = name.into();
    case.control.warmup_time = warmup;
    let env_options = EnvOptions {
        num_envs: 2,
        cache_dir: cache.into(),
        episode_actions: 10,
        show_progress: false,
        ..EnvOptions::default()
    };
    let env = TankVecEnv::new(&case, env_options).unwrap();
    (case, env)
}

#[test]
#[ignore = "slow tier (31 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn end_to_end_training_on_the_tiny_tank_then_eval_of_the_best_policy() {
    let cache = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let (case, mut env) = tiny_tanks("test_rl_quick", 2.0, cache.path());
    let config = TrainConfig {
        hidden: vec![32, 32],
        batch_size: 16,
        warmup_transitions: 20,
        pretrain_steps: 30,
        updates_per_transition: 2,
        episodes: 2 * 3,
        eval_every_rounds: 1,
        torch_threads: 1,
        ..TrainConfig::default()
    };
    let mut opts = options(out.path(), 2);
    opts.timing = EnvTiming {
        action_interval_s: Some(slosh::env::tank::ACTION_INTERVAL),
        excitation_period_s: Some(1.0 / case.excitation.frequency),
    };
    let mut evals = 0;
    let summary = train(&mut env, &config, &opts, &mut |e| {
        if let slosh::rl::train::TrainEvent::Eval { mean_return, .. } = e {
            assert!(mean_return.is_finite());
            evals += 1;
        }
    })
    .unwrap();
    assert!(summary.finished);
    assert_eq!((summary.counters.episodes, summary.counters.env_steps), (6, 60));
    assert_eq!(summary.counters.gradient_steps, 30 + 2 * (60 - 20));
    assert_eq!(evals, 3);
    let rows = progress_without_time(out.path());
    assert_eq!(rows.len(), 7);
    assert!(out.path().join("learning_curve.png").exists());

    // The stored policy drives the environment's own evaluation (`slosh eval --policy DIR/best`).
    let mut policy =
        slosh::env::policy::from_arg(summary.best_policy.to_str().unwrap(), &case, None);
    if policy.is_err() {
        slosh::rl::policy::register_loader();
        policy = slosh::env::policy::from_arg(summary.best_policy.to_str().unwrap(), &case, None);
    }
    let mut policy = policy.unwrap();
    let eval_options = slosh::env::eval::EvalOptions {
        actions: 20,
        periods: 1,
        cache_dir: cache.path().into(),
        show_progress: false,
        ..Default::default()
    };
    let report = slosh::env::eval::eval(&case, policy.as_mut(), &eval_options, |_, _| {}).unwrap();
    assert!(report.eta_mean_controlled.is_finite() && report.eta_mean_uncontrolled > 0.0);
}

/// The tiny tank's vector env with a blow-up planted in tank 1 at the `at`-th vector step: its
/// speed guard lowered far below the sloshing's speeds (the tank's reset from its warm start
/// restores it).
struct PlantedBlowUp {
    inner: slosh::env::TankVecEnv,
    steps: usize,
    at: usize,
}

impl VecEnv for PlantedBlowUp {
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    fn observation_len(&self) -> usize {
        self.inner.observation_len()
    }
    fn action_len(&self) -> usize {
        self.inner.action_len()
    }
    fn reset(&mut self, seed: u64) -> anyhow::Result<Vec<Vec<f32>>> {
        self.inner.reset(seed)
    }
    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<slosh::env::Step>> {
        self.steps += 1;
        if self.steps == self.at {
            let batch = self.inner.batch_mut();
            let mut sim = batch.read_state().unwrap()[1].clone();
            sim.params.u_ref = 1e-3;
            batch.write_state(1, &sim).unwrap();
        }
        self.inner.step(actions)
    }
    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        self.inner.expert_actions()
    }
}

#[test]
#[ignore = "slow tier (21 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_blow_up_in_training_is_logged_counted_and_the_tank_reset() {
    use slosh::rl::train::TrainEvent;
    let (cache, out) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (_, inner) = tiny_tanks("test_rl_blow_up", 0.5, cache.path());
    // Round 1 (vector steps 11..): tank 1 trips at its 5th step of the round.
    let mut env = PlantedBlowUp { inner, steps: 0, at: 15 };
    let config = TrainConfig {
        hidden: vec![16, 16],
        batch_size: 8,
        warmup_transitions: 8,
        episodes: 2 * 3,
        eval_every_rounds: 0,
        torch_threads: 1,
        ..TrainConfig::default()
    };
    let mut events = Vec::new();
    let summary = train(&mut env, &config, &options(out.path(), 4), &mut |e| {
        if let TrainEvent::BlowUp { env, round, message } = e {
            events.push((env, round, message));
        }
    })
    .unwrap();
    assert!(summary.finished, "the run carries on after the blow-up");
    assert_eq!(events.len(), 1, "{events:?}");
    let (tank, round, message) = &events[0];
    assert_eq!((*tank, *round), (1, 1));
    assert!(message.contains("tank 1") && message.contains("reference speed"), "{message}");
    let c = &summary.counters;
    assert_eq!((c.blow_ups, c.episodes), (1, 6));
    // Round 1 ran until tank 1 finished a whole episode after its reset: 4 + 10 vector steps
    // after the trip's, 15 in all; the tripped step's transition is dropped.
    assert_eq!(c.env_steps, 2 * (10 + 15 + 10));
    assert_eq!(c.transitions, c.env_steps - 1);

    // progress.csv counts it on round 1's last row; every episode is whole.
    let text = std::fs::read_to_string(out.path().join(PROGRESS_FILE)).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let blow_ups: Vec<&str> = rows.iter().map(|r| r[col("blow_ups")]).collect();
    assert_eq!(blow_ups, ["0", "0", "0", "1", "0", "0"], "{text}");
    assert!(rows.iter().all(|r| r[col("length")] == "10"), "{text}");
}

#[test]
#[ignore = "slow tier (9 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_blow_up_in_an_evaluation_round_is_counted_and_costs_that_policy_its_candidacy() {
    use slosh::rl::train::TrainEvent;
    let (cache, out) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (_, inner) = tiny_tanks("test_rl_eval_blow_up", 0.5, cache.path());
    // Round 0 is vector steps 1..=10, its evaluation 11..=20: tank 1 trips at the 5th.
    let mut env = PlantedBlowUp { inner, steps: 0, at: 15 };
    let config = TrainConfig {
        hidden: vec![16, 16],
        batch_size: 8,
        warmup_transitions: 8,
        pretrain_steps: 4,
        episodes: 2 * 2,
        eval_every_rounds: 1,
        torch_threads: 1,
        ..TrainConfig::default()
    };
    let (mut trips, mut evals) = (Vec::new(), Vec::new());
    let summary = train(&mut env, &config, &options(out.path(), 4), &mut |e| match e {
        TrainEvent::BlowUp { env, round, message } => trips.push((env, round, message)),
        TrainEvent::Eval { round, mean_return, best, .. } => evals.push((round, mean_return, best)),
        _ => {}
    })
    .unwrap();
    assert!(summary.finished, "the run carries on after the evaluation's blow-up");
    assert_eq!(trips.len(), 1, "{trips:?}");
    let (tank, round, message) = &trips[0];
    assert_eq!((*tank, *round), (1, 0));
    assert!(
        message.starts_with("evaluation: ") && message.contains("reference speed"),
        "{message}"
    );
    let c = &summary.counters;
    assert_eq!((c.blow_ups, c.eval_rounds, c.env_steps), (1, 2, 2 * 20), "{c:?}");
    // Round 0's policy lost its candidacy; round 1's is the best, whatever the two returns.
    assert_eq!((evals[0].0, evals[0].2, evals[1].0, evals[1].2), (0, false, 1, true), "{evals:?}");
    assert_eq!(c.best_eval_return, Some(evals[1].1));
    let stored = TrainedPolicy::load(&summary.best_policy).unwrap();
    assert_eq!(stored.meta.eval_return, Some(evals[1].1));
    // progress.csv counts the trip on round 0's last row.
    let text = std::fs::read_to_string(out.path().join(PROGRESS_FILE)).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "blow_ups").unwrap();
    let blow_ups: Vec<&str> =
        text.lines().skip(1).map(|l| l.split(',').nth(col).unwrap()).collect();
    assert_eq!(blow_ups, ["0", "1", "0", "0"], "{text}");
}

/// `warmup_policy = "random"` with one update per transition and plain critics (every later
/// addition at its neutral value) is the loop as it was before demonstrations, behaviour cloning,
/// layer normalisation and n-step returns existed: the figures below
/// were printed by that code (commit 1ceb2d3) with this same configuration. Counters must match
/// exactly; returns within 1e-4 (relative), which allows for another CPU's float kernels in torch
/// and nothing more.
#[test]
fn random_warmup_reproduces_the_loop_before_demonstrations() {
    let dir = tempfile::tempdir().unwrap();
    let config = TrainConfig {
        warmup_policy: WarmupPolicy::Random,
        updates_per_transition: 1,
        critic_layer_norm: false,
        residual_gain: 0.0,
        ..small_config()
    };
    let s =
        train(&mut PointMassVecEnv::new(3), &config, &options(dir.path(), 5), &mut |_| {}).unwrap();
    let c = &s.counters;
    let returns: Vec<f64> = progress_without_time(dir.path())
        .iter()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    let expected_returns = [
        -53.96941041946411,
        -3.5090285991318524,
        -23.23275786265731,
        -94.03110075742006,
        -88.78991380520165,
        -97.86575520131737,
        -170.15600806474686,
        -14.973151995800436,
        -31.597056180238724,
        -22.505336586385965,
        -111.96953529119492,
        -16.52371825836599,
        -74.96037956420332,
        -79.94458799809217,
        -82.37702089548111,
        -61.16900219023228,
        -61.71427517384291,
        -63.862830363214016,
    ];
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-4 * b.abs().max(1.0);
    assert_eq!(
        (c.rounds, c.episodes, c.env_steps, c.transitions, c.gradient_steps, c.eval_rounds),
        (6, 18, 801, 801, 651, 3),
        "{c:?}"
    );
    assert!(close(c.best_eval_return.unwrap(), -71.39032775660355), "{c:?}");
    assert_eq!(returns.len(), expected_returns.len());
    for (k, (got, want)) in returns.iter().zip(expected_returns).enumerate() {
        assert!(close(*got, want), "episode {}: return {got}, before {want}", k + 1);
    }
    let policy = TrainedPolicy::load(&s.best_policy).unwrap();
    for (o, want) in
        [([0.5f32, 0.0], -0.64936906), ([-1.0, 0.3], -0.56729096), ([0.2, -0.4], -0.49951804)]
    {
        let got = policy.act(&o)[0] as f64;
        assert!((got - want).abs() < 1e-4, "best actor at {o:?}: {got}, before {want}");
    }
}

/// With `warmup_policy = "expert"` and no noise the warm-up episodes are the expert's (the point
/// mass's PD controller) exactly; then pre-training clones it, so the first policy after the
/// warm-up already acts close to the expert, where the random warm-up's first policy does not.
/// Each point mass's return over one episode of the PD expert from the reset with `seed`.
fn pd_episode_returns(n: usize, seed: u64) -> Vec<f64> {
    let pd = |o: &[f32]| (-1.5 * o[0] - 1.2 * o[1]).clamp(-1.0, 1.0);
    let mut env = PointMassVecEnv::new(n);
    let mut obs = env.reset(seed).unwrap();
    let mut returns = vec![0.0f64; n];
    for _ in 0..PointMassVecEnv::EPISODE_LEN {
        let actions: Vec<Vec<f32>> = obs.iter().map(|o| vec![pd(o)]).collect();
        let steps = env.step(&actions).unwrap();
        steps.iter().enumerate().for_each(|(k, s)| returns[k] += s.reward as f64);
        obs = steps.into_iter().map(|s| s.obs).collect();
    }
    returns
}

#[test]
fn the_expert_warm_up_is_the_experts_episodes_and_pretraining_clones_it() {
    let n = 2;
    let pd = |o: &[f32]| (-1.5 * o[0] - 1.2 * o[1]).clamp(-1.0, 1.0);
    let config = TrainConfig {
        hidden: vec![32, 32],
        batch_size: 64,
        warmup_transitions: 2 * n as u64 * PointMassVecEnv::EPISODE_LEN as u64,
        warmup_noise: 0.0,
        pretrain_steps: 600,
        bc_weight: 0.4,
        updates_per_transition: 1,
        episodes: 3 * n as u64,
        eval_every_rounds: 1,
        torch_threads: 1,
        // The plain policy clones the expert itself.
        residual_gain: 0.0,
        ..TrainConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let s =
        train(&mut PointMassVecEnv::new(n), &config, &options(dir.path(), 3), &mut |_| {}).unwrap();
    let rows = progress_without_time(dir.path());
    let returns: Vec<f64> =
        rows.iter().skip(1).map(|l| l.split(',').nth(4).unwrap().parse().unwrap()).collect();
    // The warm-up rounds 0 and 1 reset with the loop's round seeds; the PD controller on the same
    // start states gives the same returns.
    assert_eq!(s.counters.pretrain_steps, 600);
    assert_eq!(
        s.counters.gradient_steps,
        600 + s.counters.transitions - config.warmup_transitions,
        "pre-training, then one step per transition"
    );
    let header: Vec<&str> = rows[0].split(',').collect();
    assert_eq!(&header[header.len() - 2..], ["gradient_steps", "bc_weight"]);
    for round in 0..2 {
        let expert = pd_episode_returns(n, slosh::rl::train::round_seed(3, round));
        for (k, want) in expert.iter().enumerate() {
            let got = returns[round as usize * n + k];
            // The env's expert reads its f64 state, `pd` here the f32 observation.
            let close = (got - want).abs() < 1e-5 * want.abs();
            assert!(close, "round {round}, env {k}: {got} vs expert {want}");
        }
    }
    // The best (evaluated) policy acts like the expert on fresh states.
    let policy = TrainedPolicy::load(&s.best_policy).unwrap();
    let mut rng = Rng::new(21);
    let mut worst = 0.0f32;
    for _ in 0..64 {
        let o = [rng.uniform_in(-1.0, 1.0) as f32, rng.uniform_in(-0.5, 0.5) as f32];
        worst = worst.max((policy.act(&o)[0] - pd(&o)).abs());
    }
    let learned = round_return(16, 99, |o| policy.act(o)[0]);
    let expert = round_return(16, 99, pd);
    eprintln!("largest gap to the expert's action {worst:.3}; returns {learned:.3} vs {expert:.3}");
    assert!(worst < 0.35, "the cloned policy is far from the expert: {worst}");
    assert!(learned > 1.25 * expert, "learned {learned:.3}, expert {expert:.3}");
}

#[test]
fn a_residual_policy_acts_on_top_of_the_expert_in_training_evaluation_and_when_stored() {
    let (n, seed, gain) = (2, 4, 0.5);
    let pd = |o: &[f32]| (-1.5 * o[0] - 1.2 * o[1]).clamp(-1.0, 1.0);
    let config = TrainConfig {
        hidden: vec![32, 32],
        batch_size: 64,
        warmup_transitions: n as u64 * PointMassVecEnv::EPISODE_LEN as u64,
        warmup_noise: 0.0,
        pretrain_steps: 300,
        updates_per_transition: 1,
        episodes: 2 * n as u64,
        eval_every_rounds: 1,
        residual_gain: gain,
        torch_threads: 1,
        ..TrainConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let s = train(&mut PointMassVecEnv::new(n), &config, &options(dir.path(), seed), &mut |_| {})
        .unwrap();
    // The warm-up's residual is 0 without noise: its round is the expert's own.
    let rows = progress_without_time(dir.path());
    let returns: Vec<f64> =
        rows.iter().skip(1).map(|l| l.split(',').nth(4).unwrap().parse().unwrap()).collect();
    let expert = pd_episode_returns(n, slosh::rl::train::round_seed(seed, 0));
    for (k, want) in expert.iter().enumerate() {
        let close = (returns[k] - want).abs() < 1e-5 * want.abs();
        assert!(close, "env {k}: warm-up return {} vs the expert's {want}", returns[k]);
    }
    // The stored policy knows it is a residual; its evaluation return is that of
    // `clip(expert + g π(s))` from the evaluation's start states, not of `π(s)` alone.
    let policy = TrainedPolicy::load(&s.best_policy).unwrap();
    assert_eq!(policy.meta.residual_gain, gain);
    let eval_seed = slosh::rl::train::eval_seed(seed);
    let composed = round_return(n, eval_seed, |o| on_expert(pd(o), gain, policy.act(o)[0]));
    let alone = round_return(n, eval_seed, |o| policy.act(o)[0]);
    let stored = policy.meta.eval_return.unwrap();
    eprintln!("evaluation {stored:.5}: composed {composed:.5}, the residual alone {alone:.5}");
    assert!((composed - stored).abs() < 1e-4 * stored.abs(), "{composed} vs {stored}");
    assert!((alone - stored).abs() > 1e-2 * stored.abs(), "{alone} vs {stored}");
    // Cloning the zero residual keeps the policy near the expert.
    let expert_return = round_return(16, 99, pd);
    let learned = round_return(16, 99, |o| on_expert(pd(o), gain, policy.act(o)[0]));
    assert!(learned > 1.25 * expert_return, "learned {learned:.3}, expert {expert_return:.3}");
}

#[test]
fn a_stored_residual_policy_acts_on_the_cases_expert_and_is_refused_without_one() {
    use slosh::env::policy::{Expert, Policy, PolicyContext};
    use slosh::env::tank::{Actuator, ObservationLayout};
    let case_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cases/test_tiny.toml");
    let case = slosh::case::Case::load(&case_path).unwrap();
    let obs_len = ObservationLayout::for_case(&case).len();
    let mut rng = Rng::new(8);
    let config = TrainConfig { hidden: vec![16], ..TrainConfig::default() };
    let agent = Td3::new(obs_len, 1, &config, tch::Device::Cpu, &mut rng);
    let meta = PolicyMeta {
        obs_len,
        action_len: 1,
        sizes: agent.actor.sizes.clone(),
        normalizer: Normalizer::new(obs_len, 10.0),
        episodes: 1,
        eval_return: None,
        residual_gain: 0.3,
    };
    let dir = tempfile::tempdir().unwrap();
    TrainedPolicy::save(dir.path(), &agent.actor, &meta).unwrap();
    let own = TrainedPolicy::load(dir.path()).unwrap();
    let mut stored = slosh::rl::policy::load_for_case(dir.path(), &case).unwrap();
    let mut expert = Expert::for_case(&case, None);
    let actuator = Actuator::for_case(&case);
    for k in 0..8 {
        let obs: Vec<f32> = (0..obs_len).map(|_| rng.normal() as f32).collect();
        let ctx = PolicyContext {
            time: 20.0 + 0.05 * k as f64,
            control_time: 0.05 * k as f64,
            command: 0.02 * k as f64 - 0.08,
            actuator,
        };
        let want = on_expert(expert.act(&obs, &ctx), 0.3, own.act(&obs)[0]);
        assert_eq!(stored.act(&obs, &ctx), want, "step {k}");
        assert_ne!(want, own.act(&obs)[0]);
    }
    let mut fixed = case.clone();
    fixed.baffle.as_mut().unwrap().mode = slosh::case::BaffleMode::Fixed;
    let err = slosh::rl::policy::load_for_case(dir.path(), &fixed).map(|_| ()).unwrap_err();
    assert!(err.to_string().contains("no expert"), "{err}");
    // Another observation layout is refused, naming what sets it.
    let mut phased = case.clone();
    phased.control.observe_phase = true;
    let err = slosh::rl::policy::load_for_case(dir.path(), &phased).map(|_| ()).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains(&format!("length {obs_len}")) && text.contains("observe_phase"),
        "{text}"
    );
}

/// With a final evaluation to follow (`slosh train`'s), a run's one evaluation round, after its
/// last round, is skipped and the final policy is stored as the best; an evaluation that has
/// something to choose between still runs, the one after the last round included.
#[test]
fn a_lone_evaluation_round_is_skipped_when_a_final_evaluation_follows() {
    use slosh::rl::train::TrainEvent;
    let run = |episodes: u64, every: u64| {
        let dir = tempfile::tempdir().unwrap();
        let config = TrainConfig {
            episodes,
            eval_every_rounds: every,
            warmup_transitions: 40,
            pretrain_steps: 10,
            ..small_config()
        };
        let opts = TrainOptions { final_evaluation_follows: true, ..options(dir.path(), 3) };
        let (mut skipped, mut evaluated) = (Vec::new(), Vec::new());
        let s = train(&mut PointMassVecEnv::new(3), &config, &opts, &mut |e| match e {
            TrainEvent::EvaluationSkipped { round } => skipped.push(round),
            TrainEvent::Evaluating { round } => evaluated.push(round),
            _ => {}
        })
        .unwrap();
        let stored = TrainedPolicy::load(&s.best_policy).unwrap();
        (s.counters, skipped, evaluated, stored.meta.eval_return, dir)
    };
    // One round: nothing to choose between.
    let (c, skipped, evaluated, stored, _dir) = run(3, 2);
    assert_eq!((c.eval_rounds, c.best_eval_return), (0, None), "{c:?}");
    assert_eq!((skipped, evaluated, stored), (vec![0], vec![], None));
    // Evaluated after round 0, so the one after the last round has a policy to beat.
    let (c, skipped, evaluated, stored, _dir) = run(6, 1);
    assert_eq!((c.eval_rounds, skipped, evaluated), (2, vec![], vec![0, 1]), "{c:?}");
    assert_eq!(stored, c.best_eval_return);
    // Every 2 rounds over 2: the only evaluation would be the last round's.
    let (c, skipped, evaluated, _, _dir) = run(6, 2);
    assert_eq!((c.eval_rounds, skipped, evaluated), (0, vec![1], vec![]), "{c:?}");
}
