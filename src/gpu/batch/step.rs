//! Advancing a [`GpuBatch`]: whole advection steps in few submissions, each read back only as
//! its guard block (and, once per interval, the probe block).

use super::{map_read, GpuBatch, GpuPass, GUARD_PARTICLE_BITS, GUARD_WORDS};
use crate::batch::TankProbe;
use crate::gpu::GpuError;
use crate::math::Vec2;
use crate::probes::{BaffleSample, ProbeSample};
use crate::sph::passes::guards::Trip;
use crate::sph::simulation::GuardError;

/// Advection steps encoded into one command buffer before it is submitted: small enough that
/// the device starts early, large enough that a submission's overhead is spread.
const STEPS_PER_CHUNK: usize = 4;

impl GpuBatch {
    /// Clears the guard block (before a submission).
    pub fn reset_guards(&self) {
        let none = vec![u32::MAX; self.tanks.len() * GUARD_WORDS];
        self.runtime.ctx.queue.write_buffer(&self.scratch.guard, 0, bytemuck::cast_slice(&none));
    }

    /// The first trip recorded in the guard block, if any, for a submission that began at
    /// advection step `first_step`.
    pub fn check_guards(&self, first_step: u64) -> Result<(), GuardError> {
        let words: Vec<u32> = self.read(&self.scratch.guard);
        self.trip_from_words(&words, first_step)
    }

    pub(super) fn trip_from_words(&self, words: &[u32], first_step: u64) -> Result<(), GuardError> {
        /// The guards the device records, by their word in a tank's block.
        #[derive(Clone, Copy)]
        enum Word {
            NonFinite,
            Speed,
            LeftDomain,
            NeighborOverflow,
        }
        // Guard words in the order the schedule raises them within a step (binning, neighbour
        // search, guards), with their index in the tank's block.
        let kinds = [
            (2, Word::LeftDomain),
            (3, Word::NeighborOverflow),
            (0, Word::NonFinite),
            (1, Word::Speed),
        ];
        let mut first: Option<(u32, usize, Word)> = None;
        for t in 0..self.tanks.len() {
            for &(w, kind) in &kinds {
                let key = words[t * GUARD_WORDS + w];
                if key != u32::MAX
                    && first.is_none_or(|(k, _, _)| {
                        key >> GUARD_PARTICLE_BITS < k >> GUARD_PARTICLE_BITS
                    })
                {
                    first = Some((key, t, kind));
                }
            }
        }
        let Some((key, tank, kind)) = first else { return Ok(()) };
        let step = first_step + (key >> GUARD_PARTICLE_BITS) as u64 + 1;
        let dt = self.tank_params[0].advection_dt as f64;
        let particle = (key & ((1 << GUARD_PARTICLE_BITS) - 1)) as usize;
        // Indices past the tank's fluid are its baffle particles.
        let fluid = self.tanks[tank].fluid_count as usize;
        let baffle = particle.checked_sub(fluid);
        let trip = match (kind, baffle) {
            (Word::NonFinite, Some(i)) => Trip::BaffleNonFinite { particle: Some(i) },
            (Word::NeighborOverflow, Some(i)) => Trip::BaffleNeighborOverflow { particle: i },
            (Word::NonFinite, None) => Trip::NonFinite { particle, position: None, field: None },
            (Word::NeighborOverflow, None) => {
                Trip::NeighborOverflow { particle, count: None, capacity: None }
            }
            (Word::Speed, _) => Trip::Speed {
                particle,
                position: None,
                speed: None,
                limit: self.tank_params[0].u_ref,
            },
            (Word::LeftDomain, _) => Trip::LeftDomain { particle, position: None },
        };
        Err(GuardError { tank, time: step as f64 * dt, step, trip })
    }

    /// Advances every tank by `steps` advection steps, in submissions of at most
    /// `max_steps_per_submission` steps; the host reads only the guard block after each.
    pub fn advance(&mut self, steps: u64) -> Result<(), GpuError> {
        let mut left = steps;
        while left > 0 {
            let n = left.min(self.max_steps_per_submission as u64) as usize;
            self.submit_steps(n, false, None)?;
            left -= n as u64;
        }
        Ok(())
    }

    /// As [`GpuBatch::advance`], with tank t's command for the advection step starting at time
    /// s given by `command(t, s)` (as the CPU path's `set_command` before each step).
    pub fn advance_commanded(
        &mut self,
        steps: u64,
        command: &mut dyn FnMut(usize, f64) -> f64,
    ) -> Result<(), GpuError> {
        let mut left = steps;
        while left > 0 {
            let n = left.min(self.max_steps_per_submission as u64) as usize;
            self.submit_steps(n, false, Some(&mut *command))?;
            left -= n as u64;
        }
        Ok(())
    }

    /// Advances by `steps` (one submission, at most `max_steps_per_submission`) and reads the
    /// probe block of every tank with the guards, the only read-back of an interval.
    pub fn advance_and_probe(&mut self, steps: usize) -> Result<Vec<TankProbe>, GpuError> {
        assert!(steps <= self.max_steps_per_submission, "one submission per interval");
        Ok(self.submit_steps(steps, true, None)?.expect("probes were asked for"))
    }

    /// As [`GpuBatch::advance_and_probe`], with the commands of
    /// [`GpuBatch::advance_commanded`].
    pub fn advance_and_probe_commanded(
        &mut self,
        steps: usize,
        command: &mut dyn FnMut(usize, f64) -> f64,
    ) -> Result<Vec<TankProbe>, GpuError> {
        assert!(steps <= self.max_steps_per_submission, "one submission per interval");
        Ok(self.submit_steps(steps, true, Some(command))?.expect("probes were asked for"))
    }

    /// The probe block of every tank now, without stepping.
    pub fn probe(&mut self) -> Result<Vec<TankProbe>, GpuError> {
        self.advance_and_probe(0)
    }

    fn submit_steps(
        &mut self,
        n: usize,
        with_probes: bool,
        command: Option<&mut dyn FnMut(usize, f64) -> f64>,
    ) -> Result<Option<Vec<TankProbe>>, GpuError> {
        let (words, guard_words) = self.submit_and_read(n, with_probes, command)?;
        let first_step = self.steps;
        self.steps += n as u64;
        self.trip_from_words(&words[..guard_words], first_step)?;
        if !with_probes {
            return Ok(None);
        }
        let values: &[f32] = bytemuck::cast_slice(&words[guard_words..]);
        Ok(Some(self.probe_blocks(values)))
    }

    /// Writes the step tables of `n` advection steps (with `command`'s commands), submits
    /// them and reads back in one copy the guard block and, `with_probes`, the probe block:
    /// the words read and how many of them are the guard block's. The clock is the caller's
    /// to advance.
    pub(super) fn submit_and_read(
        &mut self,
        n: usize,
        with_probes: bool,
        command: Option<&mut dyn FnMut(usize, f64) -> f64>,
    ) -> Result<(Vec<u32>, usize), GpuError> {
        self.write_step_tables(n, command);
        let mut encoder = self.submit_advection_steps(n, with_probes);
        let ctx = &self.runtime.ctx;
        let guard_bytes = self.scratch.guard.size();
        let probe_bytes = if with_probes { self.scratch.probe.size() } else { 0 };
        let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("guard and probe read-back"),
            size: guard_bytes + probe_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        encoder.copy_buffer_to_buffer(&self.scratch.guard, 0, &staging, 0, guard_bytes);
        if with_probes {
            let probe = &self.scratch.probe;
            encoder.copy_buffer_to_buffer(probe, 0, &staging, guard_bytes, probe_bytes);
        }
        ctx.queue.submit([encoder.finish()]);
        Ok((map_read(ctx, &staging)?, guard_bytes as usize / 4))
    }

    /// Clears the guards and submits advection steps `0..n` of the step table (written before)
    /// in chunks, each as soon as it is encoded, so the host encodes the next chunk while the
    /// device runs this one (the guards accumulate over all of them). Returns the encoder for the
    /// read-back, holding the probe block's pass when `with_probes`, with the last step's
    /// parameters (the baffle's active strain).
    pub(super) fn submit_advection_steps(
        &mut self,
        n: usize,
        with_probes: bool,
    ) -> wgpu::CommandEncoder {
        let ctx = &self.runtime.ctx;
        self.reset_guards();
        let mut k = 0;
        while k < n {
            let chunk = (n - k).min(STEPS_PER_CHUNK);
            let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("advection steps"),
            });
            for slot in k..k + chunk {
                self.encode_advection_step(&mut encoder, slot);
            }
            ctx.queue.submit([encoder.finish()]);
            k += chunk;
        }
        if n > 0 {
            self.last_slot = n - 1;
        }
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("read-back") });
        if with_probes {
            self.encode_pass_at(&mut encoder, GpuPass::Probes, self.last_slot);
        }
        encoder
    }

    /// Every tank's measurements from the probe buffer's words as read back (per tank: the
    /// gauges, the velocity probes, kinetic and potential energy, then the baffle's part: the
    /// fluid force, BK, BE, each row's von Mises strain and each deformation probe's row
    /// displacement), at the batch's time.
    pub(super) fn probe_blocks(&self, values: &[f32]) -> Vec<TankProbe> {
        let n_gauges = self.probe_layout.gauges.len();
        let n_velocity = self.probe_layout.velocity.len();
        let fluid = n_gauges + 2 * n_velocity + 2;
        let stride = fluid + self.baffle.probe_words();
        let rows = self.baffle.reference.row_heights.len();
        let coupled = self.baffle.is_coupled();
        (0..self.tanks.len())
            .map(|t| {
                let b = &values[t * stride..(t + 1) * stride];
                let vel = &b[n_gauges..n_gauges + 2 * n_velocity];
                let w = &b[fluid..];
                TankProbe {
                    sample: ProbeSample {
                        t: self.tank_steps(t) as f64 * self.tank_params[t].advection_dt as f64,
                        eta: b[..n_gauges].to_vec(),
                        velocity: vel.chunks(2).map(|c| Vec2::new(c[0], c[1])).collect(),
                    },
                    kinetic_energy: b[fluid - 2] as f64,
                    // Σ m g (y - y_rest) + N m g y_rest - Σ m g y(0), the last two in f64.
                    potential_energy: b[fluid - 1] as f64 + self.rest_offset(t)
                        - self.potential_rest[t],
                    baffle: coupled.then(|| self.baffle_sample(t, w, rows)),
                    von_mises: if coupled {
                        w[4..4 + rows].iter().map(|&v| v as f64).collect()
                    } else {
                        Vec::new()
                    },
                }
            })
            .collect()
    }

    /// `N m g y_rest` of tank t in f64 (J per m of width), with the f32 y_rest the device uses.
    fn rest_offset(&self, t: usize) -> f64 {
        let p = &self.tank_params[t];
        let n = self.tanks[t].fluid_count as f64;
        n * p.mass as f64 * p.gravity as f64 * self.tanks[t].rest_height as f64
    }

    /// Tank t's baffle part `w` of its probe words (`rows` von Mises rows) as the CPU path's
    /// [`BaffleSample`]: the deflections are the rows' mean displacements minus the host's f64
    /// base displacement, as `TankBaffle::deflection_of` takes them.
    fn baffle_sample(&self, t: usize, w: &[f32], rows: usize) -> BaffleSample {
        let base = self.baffle.actuator.drives[t].base_displacement;
        BaffleSample {
            base_displacement: base,
            base_velocity: self.baffle.base_velocity(t),
            deflection: w[4 + rows..].iter().map(|&d| d - base as f32).collect(),
            force: Vec2::new(w[0], w[1]),
            kinetic_energy: w[2] as f64,
            elastic_energy: w[3] as f64,
        }
    }
}
