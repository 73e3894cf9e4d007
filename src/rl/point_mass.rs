//! A tiny, cheap environment for testing the learner: `N` damped point masses on a line, each to
//! be driven to rest at the origin. `x'' = F a - c x'` with `F = 2 m/s²`, `c = 0.5 /s`, semi-implicit
//! Euler with `dt = 0.1 s`; observation `(x, v)`; reward `-(x² + 0.1 v²)`; an episode is
//! [`PointMassVecEnv::EPISODE_LEN`] steps (then *truncated*); leaving `|x| > 3` *terminates* it with
//! a reward of -10. Starts uniform in `x ∈ [-1, 1]`, `v ∈ [-0.5, 0.5]`, from the reset seed.
//! Its expert (for demonstrations) is the PD controller `a = clip(-1.5 x - 1.2 v, -1, 1)`.

use crate::env::{Step, StepInfo, VecEnv};

use super::rng::Rng;

#[derive(Debug, Clone)]
pub struct PointMassVecEnv {
    rng: Rng,
    x: Vec<f64>,
    v: Vec<f64>,
    t: Vec<usize>,
}

impl PointMassVecEnv {
    pub const EPISODE_LEN: usize = 50;
    const DT: f64 = 0.1;
    const FORCE: f64 = 2.0;
    const DAMPING: f64 = 0.5;
    const BOUND: f64 = 3.0;

    pub fn new(num_envs: usize) -> Self {
        Self {
            rng: Rng::new(0),
            x: vec![0.0; num_envs],
            v: vec![0.0; num_envs],
            t: vec![0; num_envs],
        }
    }

    fn start(&mut self, k: usize) {
        self.x[k] = self.rng.uniform_in(-1.0, 1.0);
        self.v[k] = self.rng.uniform_in(-0.5, 0.5);
        self.t[k] = 0;
    }

    fn obs(&self, k: usize) -> Vec<f32> {
        vec![self.x[k] as f32, self.v[k] as f32]
    }
}

impl VecEnv for PointMassVecEnv {
    fn num_envs(&self) -> usize {
        self.x.len()
    }

    fn observation_len(&self) -> usize {
        2
    }

    fn action_len(&self) -> usize {
        1
    }

    fn reset(&mut self, seed: u64) -> anyhow::Result<Vec<Vec<f32>>> {
        self.rng = Rng::new(seed);
        (0..self.num_envs()).for_each(|k| self.start(k));
        Ok((0..self.num_envs()).map(|k| self.obs(k)).collect())
    }

    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        let pd = |x: f64, v: f64| (-1.5 * x - 1.2 * v).clamp(-1.0, 1.0) as f32;
        Some(self.x.iter().zip(&self.v).map(|(&x, &v)| vec![pd(x, v)]).collect())
    }

    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<Step>> {
        anyhow::ensure!(
            actions.len() == self.num_envs(),
            "{} actions for {} envs",
            actions.len(),
            self.num_envs()
        );
        let mut out = Vec::with_capacity(actions.len());
        for (k, action) in actions.iter().enumerate() {
            anyhow::ensure!(
                action.len() == 1,
                "action {k} has {} values, expected 1",
                action.len()
            );
            let a = action[0].clamp(-1.0, 1.0) as f64;
            self.v[k] += (Self::FORCE * a - Self::DAMPING * self.v[k]) * Self::DT;
            self.x[k] += self.v[k] * Self::DT;
            self.t[k] += 1;
            let terminated = self.x[k].abs() > Self::BOUND;
            let truncated = !terminated && self.t[k] >= Self::EPISODE_LEN;
            let reward =
                if terminated { -10.0 } else { -(self.x[k].powi(2) + 0.1 * self.v[k].powi(2)) };
            let info = StepInfo {
                eta_l: self.x[k],
                command: a,
                action_clipped: action[0].abs() > 1.0,
                ..StepInfo::default()
            };
            let final_obs = (terminated || truncated).then(|| self.obs(k));
            if terminated || truncated {
                self.start(k);
            }
            out.push(Step {
                obs: self.obs(k),
                reward: reward as f32,
                terminated,
                truncated,
                final_obs,
                info,
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resets_reproducibly_truncates_and_terminates() {
        let mut env = PointMassVecEnv::new(3);
        let a = env.reset(5).unwrap();
        assert_eq!(a, env.reset(5).unwrap());
        assert_ne!(a, env.reset(6).unwrap());
        let mut ends = 0;
        for _ in 0..PointMassVecEnv::EPISODE_LEN {
            let steps = env.step(&vec![vec![0.0]; 3]).unwrap();
            ends += steps.iter().filter(|s| s.truncated && s.final_obs.is_some()).count();
        }
        assert_eq!(ends, 3, "every env truncates at the episode length");
        // Pushing hard one way leaves |x| > 3 and terminates.
        env.reset(1).unwrap();
        let terminated = (0..40).any(|_| env.step(&vec![vec![1.0]; 3]).unwrap()[0].terminated);
        assert!(terminated);
    }
}
