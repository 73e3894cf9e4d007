//! The deterministic evaluation round: every tank from the evaluation seed's reset, the
//! policy without noise (on the expert for a residual one), no learning.

use anyhow::{ensure, Result};

use crate::env::VecEnv;

use super::{eval_seed, EnvTiming, Learner};

/// Per-period amplitude mean of `eta_l` samples taken every `dt` (docs/method.md §4's η_mean over
/// the last 10 periods, or all complete ones when fewer).
fn eta_mean(eta: &[f64], timing: &EnvTiming) -> Option<f64> {
    let (dt, period) = (timing.action_interval_s?, timing.excitation_period_s?);
    let t: Vec<f64> = (0..eta.len()).map(|k| (k + 1) as f64 * dt).collect();
    let amps =
        crate::analysis::period_amplitudes(&t, eta, period, t.first().copied().unwrap_or(0.0));
    crate::analysis::eta_mean(&amps, amps.len().min(10))
}

/// What an evaluation round measured.
pub(super) struct Evaluation {
    /// Mean return over the environments (a tripped tank's up to its trip).
    pub mean_return: f64,
    /// Mean η_mean over the environments that have one.
    pub eta_mean: Option<f64>,
    /// The guard trips, as `(tank, message)`: the policy drove a tank past a guard, so this
    /// evaluation is no candidate for the best policy.
    pub blow_ups: Vec<(usize, String)>,
}

/// One deterministic evaluation round. A tank that trips a guard ends its episode there (the
/// environment reset it) and the round goes on; the trips are returned, not raised, so a
/// policy that blows a tank up loses its candidacy instead of the whole run.
pub(super) fn evaluate<E: VecEnv>(
    env: &mut E,
    learner: &Learner,
    timing: &EnvTiming,
) -> Result<Evaluation> {
    let n = env.num_envs();
    let mut obs = env.reset(eval_seed(learner.seed))?;
    let mut returns = vec![0.0f64; n];
    let mut done = vec![false; n];
    let mut eta: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut blow_ups = Vec::new();
    while done.iter().any(|d| !d) {
        let expert = learner.config.residual().then(|| env.expert_actions()).flatten();
        let actions = learner.executed(&learner.policy_actions(&obs), expert.as_deref());
        let results = env.step(&actions)?;
        ensure!(
            results.len() == n,
            "the environment returned {} steps for {n} envs",
            results.len()
        );
        for (k, s) in results.iter().enumerate() {
            if done[k] {
                continue;
            }
            if let Some(msg) = &s.info.blow_up {
                blow_ups.push((k, msg.clone()));
                done[k] = true;
                continue;
            }
            returns[k] += s.reward as f64;
            eta[k].push(s.info.eta_l);
            if s.terminated || s.truncated {
                done[k] = true;
            }
        }
        obs = results.into_iter().map(|s| s.obs).collect();
    }
    let mean_return = returns.iter().sum::<f64>() / n as f64;
    let etas: Vec<f64> = eta.iter().filter_map(|e| eta_mean(e, timing)).collect();
    let eta_mean = (!etas.is_empty()).then(|| etas.iter().sum::<f64>() / etas.len() as f64);
    Ok(Evaluation { mean_return, eta_mean, blow_ups })
}
