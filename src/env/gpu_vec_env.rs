//! N tank environments in one [`GpuBatch`] (docs/method.md §5, §7), behind [`VecEnv`]: the GPU twin
//! of [`TankVecEnv`](super::TankVecEnv), tank for tank the same environment.
//!
//! Everything but the physics is the CPU env's code: the actuator's clipping, ramp and base
//! bound ([`Actuator`]), the interval's advection steps ([`interval_steps`]), the observation's
//! order ([`ObservationLayout::assemble`]), the reward, the warm starts, the seeding and the
//! variant draws. The warm start is computed or loaded on the CPU and uploaded into a tank
//! when it (re)starts; the first observation of an episode is the CPU's observation of the
//! warm start. An action interval is one submission; the host then reads back only the guard
//! words, the probe block (η at the 11 gauges, velocity at the 24 probes) and, with an elastic
//! baffle, the positions of the baffle rows the deformation probes average (docs/method.md §7).
//!
//! - **Episodes** end after `episode_actions` actions as truncated, with `final_obs`, and the
//!   tank restarts from its warm start, as on the CPU.
//! - **Blow-ups**: a device guard trip in one tank resets that tank alone and reports it in
//!   `info.blow_up` (truncated, no `final_obs`, reward 0), as on the CPU.
//! - **Clocks**: every tank keeps its own clock (its excitation phase). The tanks of a batch
//!   advance by the same number of advection steps per interval; while their episodes are in
//!   step (always, unless a blow-up restarted one mid-episode) that is exactly each tank's
//!   `interval_steps`. A tank out of step takes the batch's count, so its interval may be one
//!   advection step longer or shorter than on the CPU (it keeps its own clock and ramp).
//! - **Traces** (`record_trace`, for evaluation): the interval is then cut into submissions at
//!   every output interval of tank 0's clock, each read back (probe block, and the baffle state
//!   for BK and BE), so every tank gets the CPU env's [`TraceSample`]s when the tanks are in step.
//! - Not on the device: depth variants (the tanks of a batch share their time steps).

use std::cell::Cell;
use std::sync::Arc;

use crate::case::Case;
use crate::drive::BaffleDrive;
use crate::gpu::batch::tank_state::IntervalReadBack;
use crate::gpu::{GpuBatch, GpuRuntime};
use crate::math::Vec2;
use crate::probes::ProbeLayout;

use super::policy::PolicyContext;
use super::tank::{
    interval_steps, output_steps, reward, Actuator, ObservationLayout, TankEnv, TankPrototype,
    TraceSample,
};
use super::vec_env::{check_actions, draw_prototype, prototypes, tank_rng, SplitMix64};
use super::{EnvOptions, Step, StepInfo, TracedVecEnv, VecEnv};

/// What the host keeps of one tank.
#[derive(Debug, Clone)]
struct GpuTank {
    prototype: Arc<TankPrototype>,
    /// Command at the end of the last interval (m/s).
    command: f64,
    /// Actions taken in this episode.
    actions: usize,
    rng: SplitMix64,
}

/// N tanks on the GPU backend.
#[derive(Debug)]
pub struct GpuVecEnv {
    batch: GpuBatch,
    prototypes: Vec<Arc<TankPrototype>>,
    /// The first observation of an episode from each prototype (the CPU's, of the warm start).
    first_obs: Vec<Vec<f32>>,
    tanks: Vec<GpuTank>,
    layout: ObservationLayout,
    actuator: Actuator,
    first_command: f64,
    /// Each tank's command at the start of control (default `first_command`).
    first_commands: Vec<f64>,
    episode_actions: usize,
    /// Each tank's trace of its current episode (with `record_trace`).
    traces: Option<Vec<Vec<TraceSample>>>,
    /// The baffle particles of each deformation probe's row (indices within a baffle) and all
    /// of them in that order (what the host reads back).
    rows: Vec<Vec<usize>>,
    points: Vec<usize>,
    /// Guard trips so far (each reset its tank).
    pub blow_ups: u64,
}

impl GpuVecEnv {
    /// Builds `options.num_envs` tanks of `case` (and its frequency variants) at their warm
    /// starts on `runtime`'s device, computing missing warm starts on the CPU first.
    pub fn new(runtime: Arc<GpuRuntime>, case: &Case, options: EnvOptions) -> anyhow::Result<Self> {
        anyhow::ensure!(options.num_envs >= 1, "the number of tanks (--envs) must be at least 1");
        anyhow::ensure!(options.episode_actions >= 1, "episodes must have at least 1 action");
        anyhow::ensure!(
            options.variation.depths.len() <= 1,
            "depth variants change the time steps, and the tanks of a GPU batch share theirs \
             (use --backend cpu, or vary the frequency only)"
        );
        let prototypes = prototypes(case, &options)?;
        let p0 = prototypes[0].clone();
        let actuator = Actuator::for_case(&p0.case);
        let first_command = options.first_command.unwrap_or(actuator.first);
        let layout = ObservationLayout::for_case(&p0.case);
        let first_obs = prototypes
            .iter()
            .map(|p| {
                let mut t = TankEnv::new(p.clone());
                t.first_command = first_command;
                t.reset(None)
            })
            .collect();
        let probe_layout = ProbeLayout {
            gauges: layout.gauges.clone(),
            velocity: layout.velocity.clone(),
            deformation: layout.deflection.clone(),
        };
        let dt = p0.sim.params.advection_dt as f64;
        let max_steps = (super::tank::ACTION_INTERVAL / dt).ceil() as usize + 1;
        let sims: Vec<_> = (0..options.num_envs).map(|_| p0.sim.clone()).collect();
        let batch = GpuBatch::new(runtime, &sims, &probe_layout, max_steps)?;
        let rows: Vec<Vec<usize>> = match p0.sim.baffle.as_ref() {
            Some(b) => layout.deflection.iter().map(|&y| b.deflection_row(y)).collect(),
            None => Vec::new(),
        };
        let points = rows.concat();
        let tanks = (0..options.num_envs)
            .map(|k| GpuTank {
                prototype: p0.clone(),
                command: first_command,
                actions: 0,
                rng: SplitMix64(k as u64),
            })
            .collect();
        let traces = options.record_trace.then(|| vec![Vec::new(); options.num_envs]);
        Ok(Self {
            batch,
            prototypes,
            first_obs,
            tanks,
            layout,
            actuator,
            first_command,
            first_commands: vec![first_command; options.num_envs],
            episode_actions: options.episode_actions,
            traces,
            rows,
            points,
            blow_ups: 0,
        })
    }

    /// The batch on the device (for tests and measurements).
    pub fn batch(&self) -> &GpuBatch {
        &self.batch
    }

    /// The batch, to plant states in tests.
    pub fn batch_mut(&mut self) -> &mut GpuBatch {
        &mut self.batch
    }

    /// The warm-start prototypes, one per variant.
    pub fn prototypes(&self) -> &[Arc<TankPrototype>] {
        &self.prototypes
    }

    /// The prototype tank k's current episode started from.
    pub fn tank_prototype(&self, k: usize) -> &Arc<TankPrototype> {
        &self.tanks[k].prototype
    }

    /// Actions tank k has taken in its current episode.
    pub fn tank_actions(&self, k: usize) -> usize {
        self.tanks[k].actions
    }

    /// Restarts tank k from a warm start drawn with its generator; its first observation.
    fn reset_tank(&mut self, k: usize) -> anyhow::Result<Vec<f32>> {
        let first = self.first_commands[k];
        let tank = &mut self.tanks[k];
        let p = draw_prototype(&mut tank.rng, &self.prototypes);
        let which = self.prototypes.iter().position(|q| Arc::ptr_eq(q, &p)).unwrap_or(0);
        self.batch.write_tank(k, &p.sim)?;
        self.batch.set_command(k, first);
        tank.prototype = p.clone();
        tank.command = first;
        tank.actions = 0;
        if self.traces.is_none() && first == self.first_command {
            return Ok(self.first_obs[which].clone());
        }
        // The CPU env's first observation and trace sample of the warm start.
        let mut cpu = TankEnv::new(p);
        cpu.first_command = first;
        cpu.trace = self.traces.is_some().then(Vec::new);
        let obs = cpu.reset(None);
        if let Some(traces) = self.traces.as_mut() {
            traces[k] = cpu.trace.take().unwrap_or_default();
        }
        Ok(obs)
    }

    /// Advances every tank by `n` advection steps with `command`, as one submission, or, while
    /// recording traces, one per output interval of tank 0's clock, each followed by a trace
    /// sample of every tank (`applied[t]`: tank t's command over its last step). The read-back
    /// is the last submission's, with each tank's first trip.
    fn advance(
        &mut self,
        n: usize,
        command: &mut dyn FnMut(usize, f64) -> f64,
        applied: &[Cell<f64>],
    ) -> anyhow::Result<IntervalReadBack> {
        if self.traces.is_none() {
            return Ok(self.batch.advance_interval(n, command, &self.points)?);
        }
        let dt = self.batch.params(0).advection_dt as f64;
        let every = output_steps(&self.tanks[0].prototype.case, dt);
        let since = self.batch.tank_steps(0) - self.tanks[0].prototype.sim.steps();
        let (mut done, mut trips) = (0u64, vec![None; self.tanks.len()]);
        loop {
            let len = (n as u64 - done).min(every - (since + done) % every);
            let mut rb = self.batch.advance_interval(len as usize, command, &self.points)?;
            done += len;
            for (first, trip) in trips.iter_mut().zip(&rb.trips) {
                if first.is_none() {
                    first.clone_from(trip);
                }
            }
            if (since + done).is_multiple_of(every) {
                self.sample_traces(&rb, applied)?;
            }
            if done == n as u64 {
                rb.trips = trips;
                return Ok(rb);
            }
        }
    }

    /// Appends every tank's trace sample after a submission read back as `rb`.
    fn sample_traces(
        &mut self,
        rb: &IntervalReadBack,
        applied: &[Cell<f64>],
    ) -> anyhow::Result<()> {
        let dt = self.batch.params(0).advection_dt as f64;
        let coupled = self.batch.baffle.is_coupled();
        let Some(traces) = self.traces.as_mut() else { return Ok(()) };
        for (k, trace) in traces.iter_mut().enumerate() {
            let probes = &rb.probes[k];
            let (bk, be) =
                probes.baffle.as_ref().map_or((0.0, 0.0), |b| (b.kinetic_energy, b.elastic_energy));
            let s = &probes.sample;
            trace.push(TraceSample {
                t: self.batch.tank_steps(k) as f64 * dt,
                eta_l: s.eta_left() as f64,
                eta_r: s.eta_right() as f64,
                applied: applied[k].get(),
                base_displacement: if coupled {
                    self.batch.baffle.actuator.drives[k].base_displacement
                } else {
                    0.0
                },
                fluid_kinetic: probes.kinetic_energy,
                fluid_potential: probes.potential_energy,
                baffle_kinetic: bk,
                baffle_elastic: be,
            });
        }
        Ok(())
    }
}

/// The value most tanks want (the first of the most frequent, in tank order).
fn most_common(values: &[u64]) -> u64 {
    let mut best = (0usize, values[0]);
    for &v in values {
        let count = values.iter().filter(|&&w| w == v).count();
        if count > best.0 {
            best = (count, v);
        }
    }
    best.1
}

impl VecEnv for GpuVecEnv {
    fn num_envs(&self) -> usize {
        self.tanks.len()
    }

    fn observation_len(&self) -> usize {
        self.layout.len()
    }

    fn action_len(&self) -> usize {
        1
    }

    fn reset(&mut self, seed: u64) -> anyhow::Result<Vec<Vec<f32>>> {
        (0..self.tanks.len())
            .map(|k| {
                self.tanks[k].rng = tank_rng(seed, k);
                self.reset_tank(k)
            })
            .collect()
    }

    fn expert_actions(&self) -> Option<Vec<Vec<f32>>> {
        (0..self.tanks.len())
            .map(|k| {
                let case = &self.tanks[k].prototype.case;
                super::policy::expert_action(case, &self.context(k)).map(|a| vec![a])
            })
            .collect()
    }

    fn step(&mut self, actions: &[Vec<f32>]) -> anyhow::Result<Vec<Step>> {
        let n_tanks = self.tanks.len();
        check_actions(actions, n_tanks)?;
        let act = self.actuator;
        let dt = self.batch.params(0).advection_dt as f64;
        let coupled = self.batch.baffle.is_coupled();
        let mut infos = vec![StepInfo::default(); n_tanks];
        let mut ramps = Vec::with_capacity(n_tanks);
        let mut wanted = Vec::with_capacity(n_tanks);
        for (k, tank) in self.tanks.iter().enumerate() {
            let target = act.target(tank.command, actions[k][0], &mut infos[k]);
            ramps.push((tank.command, target));
            let (_, last) = interval_steps(tank.prototype.sim.steps(), tank.actions, dt);
            wanted.push(last.saturating_sub(self.batch.tank_steps(k)));
        }
        // One submission holds at most `max_steps_per_submission` steps (a whole interval).
        let n = most_common(&wanted).min(self.batch.max_steps_per_submission as u64);
        // The ramp and the base bound of every tank, step by step, with the host's f64 base
        // displacement advanced as the device's host clock advances it (a copy of its drive).
        let mut x: Vec<BaffleDrive> = self.batch.baffle.actuator.drives.clone();
        let mut j = vec![0u64; n_tanks];
        let last: Vec<Cell<f64>> = self.tanks.iter().map(|t| Cell::new(t.command)).collect();
        let readback = {
            let infos = &mut infos;
            let mut command = |t: usize, _time: f64| -> f64 {
                let base = coupled.then_some(x[t].base_displacement);
                let applied = act.applied(ramps[t], (j[t], n), base, dt, &mut infos[t]);
                j[t] += 1;
                x[t].command = applied;
                x[t].advance(dt);
                last[t].set(applied);
                applied
            };
            self.advance(n as usize, &mut command, &last)?
        };
        let mut steps = Vec::with_capacity(n_tanks);
        for k in 0..n_tanks {
            if let Some(trip) = &readback.trips[k] {
                let tank = &self.tanks[k];
                let message =
                    format!("{trip} (case {}, action {})", tank.prototype.case.name, tank.actions);
                tracing::warn!("blow-up, tank reset from its warm start: {message}");
                let obs = self.reset_tank(k)?;
                self.blow_ups += 1;
                steps.push(Step::blow_up(obs, message));
                continue;
            }
            let mut info = std::mem::take(&mut infos[k]);
            let base =
                if coupled { self.batch.baffle.actuator.drives[k].base_displacement } else { 0.0 };
            let command = act.end_of_interval(ramps[k].1, base, &mut info);
            let probes = &readback.probes[k];
            let deflection: Vec<f32> = match self.tanks[k].prototype.sim.baffle.as_ref() {
                Some(b) => {
                    let read = &readback.baffle_displacement[k];
                    let mut at = 0;
                    self.rows
                        .iter()
                        .map(|row| {
                            let u: &[Vec2] = &read[at..at + row.len()];
                            at += row.len();
                            let index = |i: usize| row.iter().position(|&r| r == i).unwrap_or(0);
                            b.deflection_of(row, |i| u[index(i)], base)
                        })
                        .collect()
                }
                None => Vec::new(),
            };
            let obs = self.layout.assemble(
                &probes.sample.velocity,
                &probes.sample.eta,
                &act,
                command,
                base,
                &deflection,
            );
            let (eta_l, eta_r) =
                (probes.sample.eta_left() as f64, probes.sample.eta_right() as f64);
            let tank = &mut self.tanks[k];
            let d = tank.prototype.case.fluid.depth;
            let r = reward(tank.prototype.eta_b, d, eta_l, eta_r) as f32;
            tank.command = command;
            tank.actions += 1;
            info.eta_l = eta_l;
            info.eta_r = eta_r;
            info.command = command;
            info.base_displacement = base;
            if tank.actions >= self.episode_actions {
                let first = self.reset_tank(k)?;
                steps.push(Step::of_episode(first, r, Some(obs), info));
            } else {
                steps.push(Step::of_episode(obs, r, None, info));
            }
        }
        Ok(steps)
    }
}

impl TracedVecEnv for GpuVecEnv {
    fn context(&self, k: usize) -> PolicyContext {
        let tank = &self.tanks[k];
        let time = self.batch.tank_steps(k) as f64 * self.batch.params(k).advection_dt as f64;
        PolicyContext {
            time,
            control_time: time - tank.prototype.control_start,
            command: tank.command,
            actuator: self.actuator,
        }
    }

    fn take_traces(&mut self) -> Vec<Vec<TraceSample>> {
        self.traces.as_mut().map(std::mem::take).unwrap_or_default()
    }

    fn set_first_command(&mut self, k: usize, command: f64) {
        self.first_commands[k] = command;
    }
}

#[cfg(test)]
mod tests {
    use super::most_common;

    #[test]
    fn the_batch_takes_the_step_count_most_tanks_want() {
        assert_eq!(most_common(&[36, 35, 36]), 36);
        assert_eq!(most_common(&[35, 36]), 35);
        assert_eq!(most_common(&[7]), 7);
    }
}
