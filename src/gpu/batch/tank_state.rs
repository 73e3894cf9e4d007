//! One tank of a batch at a time, for the vector environment (through
//! [`TankBatch::advance_each`](crate::batch::TankBatch::advance_each)): each tank's clock, one
//! tank's state uploaded from a CPU tank (a reset to the warm start), and an action interval
//! advanced with per-step commands in one submission whose only read-back is the guard words and
//! the probe block (docs/method.md §7).

use super::{shared_part, GpuBatch, GUARD_WORDS};
use crate::batch::TankProbe;
use crate::gpu::GpuError;
use crate::math::Vec2;
use crate::sph::simulation::GuardError;
use crate::sph::simulation::TankSimulation;

/// What one interval of [`GpuBatch::advance_interval`] read back.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalReadBack {
    /// The first guard trip of each tank in the interval (its probes are then meaningless).
    pub trips: Vec<Option<GuardError>>,
    /// Each tank's probe block at the end of the interval.
    pub probes: Vec<TankProbe>,
}

impl GpuBatch {
    /// Advection steps tank t has taken (its own clock: the batch's unless the tank was reset).
    pub fn tank_steps(&self, t: usize) -> u64 {
        (self.steps as i64 + self.step_offset[t]) as u64
    }

    /// Simulated time of tank t at the start of step slot `k` of the next submission (s).
    pub(super) fn tank_step_time(&self, t: usize, k: usize) -> f64 {
        (self.tank_steps(t) + k as u64) as f64 * self.tank_params[0].advection_dt as f64
    }

    /// Replaces tank t's whole state by the CPU tank `sim`'s (fluid, baffle, the host's baffle
    /// clocks, its excitation and its clock), as at a reset from a warm start. The other tanks
    /// are untouched. `sim` must fit the batch: the same particle count, resolution and time
    /// steps (its excitation may differ).
    pub fn write_tank(&mut self, t: usize, sim: &TankSimulation) -> Result<(), GpuError> {
        if t >= self.tanks.len() {
            return Err(GpuError::Batch(format!("no tank {t} in a batch of {}", self.tanks.len())));
        }
        if shared_part(&sim.params) != shared_part(&self.tank_params[0]) {
            return Err(GpuError::Batch(format!(
                "the state for tank {t} differs from the batch in more than the excitation"
            )));
        }
        if sim.fluid.len() != self.fluid_count(t) {
            return Err(GpuError::Batch(format!(
                "the state for tank {t} has {} fluid particles, the batch holds {}",
                sim.fluid.len(),
                self.fluid_count(t)
            )));
        }
        let coupled = self.baffle.is_coupled();
        if coupled != sim.baffle.is_some()
            || sim.baffle.as_ref().is_some_and(|b| b.solid.len() != self.baffle.n)
        {
            return Err(GpuError::Batch(format!(
                "the state for tank {t} has another baffle than the batch"
            )));
        }
        let q = &self.runtime.ctx.queue;
        let f = &sim.fluid;
        let first = self.tanks[t].fluid_offset as u64;
        let v2 = |v: &[Vec2]| -> Vec<[f32; 2]> { v.iter().map(|p| [p.x, p.y]).collect() };
        let fluid = &self.fluid;
        let fields = self.fluid_fields();
        for (buf, data) in [
            (fields.pos, v2(&f.pos)),
            (&fluid.pos_frozen, v2(&f.pos)),
            (fields.vel, v2(&f.vel)),
            (fields.force, v2(&f.force)),
            (&fluid.force_prior, v2(&f.force_prior)),
        ] {
            if !data.is_empty() {
                q.write_buffer(buf, first * 8, bytemuck::cast_slice(&data));
            }
        }
        for (buf, data) in [
            (fields.rho, &f.rho),
            (fields.p, &f.p),
            (fields.drho_dt, &f.drho_dt),
            (&fluid.volume, &f.volume),
        ] {
            if !data.is_empty() {
                q.write_buffer(buf, first * 4, bytemuck::cast_slice(data));
            }
        }
        let correction: Vec<[f32; 4]> =
            f.correction.iter().map(|m| [m.xx, m.yx, m.xy, m.yy]).collect();
        if !correction.is_empty() {
            q.write_buffer(&fluid.correction, first * 16, bytemuck::cast_slice(&correction));
        }
        if let Some(b) = sim.baffle.as_ref() {
            let g = &self.baffle.state;
            let at = (t * self.baffle.n) as u64;
            let range = b.boundary_offset..b.boundary_offset + b.solid.len();
            let body = &b.solid.body;
            for (buf, data) in [
                (&g.displacement, v2(&body.displacement)),
                (&g.vel, v2(&body.vel)),
                (&g.vel_ave, v2(&body.vel_ave)),
                (&g.wall_acc, v2(&sim.boundary.acc_ave[range.clone()])),
                (&g.wall_pos, v2(&sim.boundary.pos[range.clone()])),
                (&g.normal, v2(&sim.boundary.normal[range])),
                (&g.viscous_force, v2(&b.coupling.viscous_force)),
                (&g.pressure_force, v2(&b.coupling.pressure_force)),
                (&g.dissipation_force, v2(&b.coupling.dissipation_force)),
            ] {
                q.write_buffer(buf, at * 8, bytemuck::cast_slice(&data));
            }
            let m4 = |m: &[crate::math::Mat2]| -> Vec<[f32; 4]> {
                m.iter().map(|m| [m.xx, m.yx, m.xy, m.yy]).collect()
            };
            let h = m4(&body.displacement_gradient);
            q.write_buffer(&g.displacement_gradient, at * 16, bytemuck::cast_slice(&h));
            q.write_buffer(
                &g.deformation_rate,
                at * 16,
                bytemuck::cast_slice(&m4(&body.deformation_rate)),
            );
            self.baffle.actuator.drives[t] = b.actuator.drive;
            self.baffle.actuator.strain_time[t] = b.actuator.drive.control_time;
        }
        self.tank_params[t] = sim.params;
        self.step_offset[t] = sim.steps() as i64 - self.steps as i64;
        Ok(())
    }

    /// Advances every tank by `steps` advection steps (one submission, at most
    /// `max_steps_per_submission`), tank t's command for the step starting at its time s being
    /// `command(t, s)` (called in step order), then reads back in one copy each tank's guard
    /// words and its probe block. A trip in one tank is reported for that tank; the others'
    /// results stand (no pass reads another tank's particles).
    pub fn advance_interval(
        &mut self,
        steps: usize,
        command: &mut dyn FnMut(usize, f64) -> f64,
    ) -> Result<IntervalReadBack, GpuError> {
        assert!(steps <= self.max_steps_per_submission, "one submission per interval");
        let n_tanks = self.tanks.len();
        let (words, guard_words) = self.submit_and_read(steps, true, Some(command))?;
        let trips = (0..n_tanks)
            .map(|t| {
                let mut mine = vec![u32::MAX; guard_words];
                let r = t * GUARD_WORDS..(t + 1) * GUARD_WORDS;
                mine[r.clone()].copy_from_slice(&words[r]);
                self.trip_from_words(&mine, self.tank_steps(t)).err()
            })
            .collect();
        self.steps += steps as u64;
        let values: &[f32] = bytemuck::cast_slice(&words[guard_words..]);
        let probes = self.probe_blocks(values);
        Ok(IntervalReadBack { trips, probes })
    }
}
