//! What a round does with each step's results: the loss sums for `progress.csv`, and the
//! folding of one tank's transitions into n-step ones before they reach the replay buffer.

use crate::rl::replay::ReplayBuffer;

/// Running sums of the losses of a round's gradient steps, for `progress.csv`.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct LossSums {
    critic: f64,
    critic_count: u64,
    actor: f64,
    actor_count: u64,
}

impl LossSums {
    pub(super) fn add(&mut self, (critic, actor): (f64, Option<f64>)) {
        self.critic += critic;
        self.critic_count += 1;
        if let Some(a) = actor {
            self.actor += a;
            self.actor_count += 1;
        }
    }

    pub(super) fn merge(&mut self, other: &LossSums) {
        self.critic += other.critic;
        self.critic_count += other.critic_count;
        self.actor += other.actor;
        self.actor_count += other.actor_count;
    }

    pub(super) fn mean_critic(&self) -> Option<f64> {
        (self.critic_count > 0).then(|| self.critic / self.critic_count as f64)
    }

    pub(super) fn mean_actor(&self) -> Option<f64> {
        (self.actor_count > 0).then(|| self.actor / self.actor_count as f64)
    }
}

/// One tank's transitions not yet stored, folded into n-step ones (`n_step`): the oldest is
/// stored once n are pending, all of them when the episode ends (or the round does, or a
/// blow-up drops the step that would follow), each bootstrapping from the last state reached.
#[derive(Default)]
pub(super) struct NStep {
    pending: std::collections::VecDeque<(Vec<f32>, Vec<f32>, f32)>,
}

impl NStep {
    /// Stores the oldest pending transition as an m-step one (m = pending) ending in `next`.
    fn store_oldest(&mut self, replay: &mut ReplayBuffer, gamma: f64, next: &[f32], done: bool) {
        let m = self.pending.len();
        let ret: f64 =
            self.pending.iter().enumerate().map(|(i, p)| gamma.powi(i as i32) * p.2 as f64).sum();
        let (obs, action, _) = self.pending.pop_front().expect("a pending transition");
        let weight = if done { 1.0 } else { 1.0 - gamma.powi(m as i32 - 1) };
        replay.push_weighted(&obs, &action, ret as f32, next, weight as f32);
    }

    /// Adds a transition; stores what is complete. `end`: the episode ended with this one.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add(
        &mut self,
        replay: &mut ReplayBuffer,
        n: usize,
        gamma: f64,
        (obs, action, reward): (&[f32], &[f32], f32),
        next: &[f32],
        terminated: bool,
        end: bool,
    ) {
        self.pending.push_back((obs.to_vec(), action.to_vec(), reward));
        if self.pending.len() == n {
            self.store_oldest(replay, gamma, next, terminated);
        }
        if end {
            self.flush(replay, gamma, next, terminated);
        }
    }

    /// Stores every pending transition, bootstrapping from `next` (terminal when `done`).
    pub(super) fn flush(
        &mut self,
        replay: &mut ReplayBuffer,
        gamma: f64,
        next: &[f32],
        done: bool,
    ) {
        while !self.pending.is_empty() {
            self.store_oldest(replay, gamma, next, done);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::replay::ReplayKind;

    #[test]
    fn n_step_transitions_sum_discounted_rewards_and_bootstrap_from_n_later() {
        let mut replay = ReplayBuffer::new(ReplayKind::Uniform, 16, 1, 1);
        let mut pending = NStep::default();
        let gamma = 0.5;
        // States 0, 1, ..., 5; rewards 1, 2, 4, 8, 16; the episode is truncated after 5 steps.
        for t in 0..5 {
            let (s, a, r) = ([t as f32], [0.1 * t as f32], (1u32 << t) as f32);
            pending.add(&mut replay, 3, gamma, (&s, &a, r), &[t as f32 + 1.0], false, t == 4);
        }
        assert_eq!(replay.len(), 5);
        assert!(pending.pending.is_empty());
        // Transition t: R = r_t + γ r_{t+1} + γ² r_{t+2} (fewer at the end), next = s_{t+m},
        // bootstrap γ^m, stored as done = 1 - γ^(m-1).
        let want = [
            (1.0 + 1.0 + 1.0, 3.0, 0.75),
            (2.0 + 2.0 + 2.0, 4.0, 0.75),
            (4.0 + 4.0 + 4.0, 5.0, 0.75),
            (8.0 + 8.0, 5.0, 0.5),
            (16.0, 5.0, 0.0),
        ];
        for (i, (r, next, done)) in want.iter().enumerate() {
            assert_eq!(replay.obs[i], i as f32);
            assert_eq!(replay.actions[i], 0.1 * i as f32);
            assert_eq!(replay.rewards[i], *r, "reward of {i}");
            assert_eq!(replay.next_obs[i], *next, "next state of {i}");
            assert_eq!(replay.terminated[i], *done, "done weight of {i}");
        }
        // A terminated episode bootstraps from nothing.
        let mut replay = ReplayBuffer::new(ReplayKind::Uniform, 16, 1, 1);
        pending.add(&mut replay, 3, gamma, (&[0.0], &[0.0], 1.0), &[1.0], false, false);
        pending.add(&mut replay, 3, gamma, (&[1.0], &[0.0], 2.0), &[2.0], true, true);
        assert_eq!((replay.rewards[0], replay.terminated[0]), (2.0, 1.0));
        assert_eq!((replay.rewards[1], replay.terminated[1]), (2.0, 1.0));
        // n = 1 is TD3's transition, stored at once.
        let mut replay = ReplayBuffer::new(ReplayKind::Uniform, 16, 1, 1);
        pending.add(&mut replay, 1, gamma, (&[0.0], &[0.0], 3.0), &[1.0], false, false);
        assert_eq!((replay.len(), replay.rewards[0], replay.terminated[0]), (1, 3.0, 0.0));
    }
}
