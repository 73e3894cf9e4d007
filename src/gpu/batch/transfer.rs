//! Host transfers of a [`GpuBatch`]: the step and base tables, particle state up and down, and
//! the read-backs, which return a lost device as an error.

use bytemuck::Pod;

use super::{tank_slot_stride, GpuBatch};
use crate::gpu::device::{DeviceError, GpuContext};
use crate::gpu::layout::GpuTankParams;
use crate::math::{Mat2, Vec2};
use crate::schedule::{Runs, StageId, STAGES};
use crate::sph::state::{BoundaryParticles, FluidParticles};

impl GpuBatch {
    /// Writes the step table (`TankParams` of every tank for the next `n` advection steps) and
    /// the base table (and, in the active-strain mode, the layer strains) of a coupled baffle,
    /// advancing the host's baffle clocks by `n` steps;
    /// `command(t, s)`, if given, sets tank t's command for the step starting at time s. Single
    /// passes run with slot 0, the first step's parameters.
    pub fn write_step_tables(
        &mut self,
        n: usize,
        mut command: Option<&mut dyn FnMut(usize, f64) -> f64>,
    ) {
        let mut table: Vec<GpuTankParams> = Vec::with_capacity(n * self.tanks.len());
        let mut base: Vec<[f32; 2]> = Vec::new();
        let mut strains: Vec<[f32; 4]> = Vec::new();
        let p = self.tank_params[0];
        for k in 0..n {
            if let Some(c) = command.as_mut() {
                for t in 0..self.tanks.len() {
                    let t_step = self.tank_step_time(t, k);
                    self.set_command(t, c(t, t_step));
                }
            }
            table.extend(self.tank_step_params(k));
            if !self.baffle.is_coupled() {
                continue;
            }
            // The host stages of the step, in the declaration's order (the encoder skips them);
            // they run once per advection step, so the declaration is their sequence.
            for stage in STAGES.iter().filter(|s| s.runs == Runs::Host) {
                self.trace.visit(stage);
                match stage.id {
                    StageId::ActiveStrain if self.baffle.reference.active.is_some() => {
                        strains.extend((0..self.tanks.len()).map(|t| self.baffle.strain_row(t)));
                    }
                    StageId::ActiveStrain => {}
                    StageId::BaseClock => {
                        let acoustic = (p.acoustic_steps, p.acoustic_dt);
                        for t in 0..self.tanks.len() {
                            base.extend(self.baffle.step_table(t, acoustic, p.advection_dt));
                        }
                    }
                    other => unreachable!("the host stage {} has no GPU arm", other.name()),
                }
            }
        }
        let queue = &self.runtime.ctx.queue;
        if !table.is_empty() {
            let stride = tank_slot_stride(self.tanks.len());
            let mut bytes = vec![0u8; n * stride];
            for (k, slot) in table.chunks(self.tanks.len()).enumerate() {
                let b: &[u8] = bytemuck::cast_slice(slot);
                bytes[k * stride..k * stride + b.len()].copy_from_slice(b);
            }
            queue.write_buffer(&self.scratch.tank_table, 0, &bytes);
        }
        if !base.is_empty() {
            queue.write_buffer(&self.baffle.actuator.base_table, 0, bytemuck::cast_slice(&base));
        }
        if !strains.is_empty() {
            queue.write_buffer(
                &self.baffle.actuator.active_table,
                0,
                bytemuck::cast_slice(&strains),
            );
        }
    }

    /// Writes step slot 0 of the step table directly (single passes run with it).
    pub fn write_tank_params(&self, tanks: &[GpuTankParams]) {
        let q = &self.runtime.ctx.queue;
        q.write_buffer(&self.scratch.tank_table, 0, bytemuck::cast_slice(tanks));
    }

    /// Uploads the velocity and acceleration of the boundary particles (zero for walls).
    pub fn write_boundary_motion(&self, boundary: &BoundaryParticles) {
        let q = &self.runtime.ctx.queue;
        write_vec2(q, &self.boundary.vel, &boundary.vel);
        write_vec2(q, &self.boundary.acc_ave, &boundary.acc_ave);
    }

    /// Uploads every field of every tank's fluid; the frozen positions become the positions.
    pub fn write_fluid(&self, tanks: &[&FluidParticles]) {
        assert_eq!(tanks.len(), self.tanks.len(), "one state per tank");
        let q = &self.runtime.ctx.queue;
        let cat_vec2 = |f: &dyn Fn(&FluidParticles) -> &Vec<Vec2>| -> Vec<Vec2> {
            tanks.iter().flat_map(|s| f(s).iter().copied()).collect()
        };
        let cat_f32 = |f: &dyn Fn(&FluidParticles) -> &Vec<f32>| -> Vec<f32> {
            tanks.iter().flat_map(|s| f(s).iter().copied()).collect()
        };
        for (t, s) in tanks.iter().enumerate() {
            assert_eq!(s.len(), self.fluid_count(t), "tank {t} keeps its particle count");
        }
        let pos = cat_vec2(&|s| &s.pos);
        write_vec2(q, self.fluid_fields().pos, &pos);
        write_vec2(q, &self.fluid.pos_frozen, &pos);
        write_vec2(q, self.fluid_fields().vel, &cat_vec2(&|s| &s.vel));
        write_vec2(q, self.fluid_fields().force, &cat_vec2(&|s| &s.force));
        write_vec2(q, &self.fluid.force_prior, &cat_vec2(&|s| &s.force_prior));
        let f32_fields: [(&wgpu::Buffer, Vec<f32>); 4] = [
            (self.fluid_fields().rho, cat_f32(&|s| &s.rho)),
            (self.fluid_fields().p, cat_f32(&|s| &s.p)),
            (self.fluid_fields().drho_dt, cat_f32(&|s| &s.drho_dt)),
            (&self.fluid.volume, cat_f32(&|s| &s.volume)),
        ];
        for (buf, data) in f32_fields {
            q.write_buffer(buf, 0, bytemuck::cast_slice(&data));
        }
        let correction: Vec<[f32; 4]> = tanks
            .iter()
            .flat_map(|s| s.correction.iter().map(|m| [m.xx, m.yx, m.xy, m.yy]))
            .collect();
        q.write_buffer(&self.fluid.correction, 0, bytemuck::cast_slice(&correction));
    }

    /// Reads every tank's fluid back (for tests and tools); panics if the device fails, see
    /// [`GpuBatch::try_read_fluid`].
    pub fn read_fluid(&self) -> Vec<FluidParticles> {
        self.try_read_fluid().unwrap_or_else(|e| panic!("reading the fluid back: {e}"))
    }

    /// Every tank's fluid, read back (for measurements and snapshots); a lost device is
    /// returned as an error.
    pub fn try_read_fluid(&self) -> Result<Vec<FluidParticles>, DeviceError> {
        let pos: Vec<[f32; 2]> = self.try_read(self.fluid_fields().pos)?;
        let vel: Vec<[f32; 2]> = self.try_read(self.fluid_fields().vel)?;
        let rho: Vec<f32> = self.try_read(self.fluid_fields().rho)?;
        let p: Vec<f32> = self.try_read(self.fluid_fields().p)?;
        let drho_dt: Vec<f32> = self.try_read(self.fluid_fields().drho_dt)?;
        let force: Vec<[f32; 2]> = self.try_read(self.fluid_fields().force)?;
        let force_prior: Vec<[f32; 2]> = self.try_read(&self.fluid.force_prior)?;
        let correction: Vec<[f32; 4]> = self.try_read(&self.fluid.correction)?;
        let volume: Vec<f32> = self.try_read(&self.fluid.volume)?;
        let v2 = |a: &[[f32; 2]]| a.iter().map(|v| Vec2::new(v[0], v[1])).collect::<Vec<_>>();
        Ok(self
            .tanks
            .iter()
            .map(|t| {
                let r = t.fluid_offset as usize..(t.fluid_offset + t.fluid_count) as usize;
                FluidParticles {
                    pos: v2(&pos[r.clone()]),
                    vel: v2(&vel[r.clone()]),
                    rho: rho[r.clone()].to_vec(),
                    p: p[r.clone()].to_vec(),
                    drho_dt: drho_dt[r.clone()].to_vec(),
                    force: v2(&force[r.clone()]),
                    force_prior: v2(&force_prior[r.clone()]),
                    correction: correction[r.clone()]
                        .iter()
                        .map(|m| Mat2 { xx: m[0], yx: m[1], xy: m[2], yy: m[3] })
                        .collect(),
                    volume: volume[r].to_vec(),
                }
            })
            .collect())
    }

    /// The fluid cell list after `cell_binning`: `cell_start` of every cell of every tank
    /// (global particle indices) and the sort order (global indices before the reorder).
    pub fn read_cells(&self) -> (Vec<u32>, Vec<u32>) {
        let n = self.tanks.len() * self.grid.cells() + 1;
        let mut start: Vec<u32> = self.read(&self.scratch.cell_start);
        start.truncate(n);
        let mut sorted: Vec<u32> = self.read(&self.scratch.sorted);
        sorted.truncate(self.gpu_params.n_fluid as usize);
        (start, sorted)
    }

    /// Copies a whole buffer back to the host; panics if the device fails (tests and tools),
    /// see [`GpuBatch::try_read`].
    pub fn read<T: Pod>(&self, buffer: &wgpu::Buffer) -> Vec<T> {
        self.try_read(buffer).unwrap_or_else(|e| panic!("reading a buffer back: {e}"))
    }

    /// Copies a whole buffer back to the host; a lost device is returned as an error.
    pub fn try_read<T: Pod>(&self, buffer: &wgpu::Buffer) -> Result<Vec<T>, DeviceError> {
        read_buffer(&self.runtime.ctx, buffer, buffer.size())
    }
}

pub(super) fn write_vec2(queue: &wgpu::Queue, buffer: &wgpu::Buffer, data: &[Vec2]) {
    let flat: Vec<[f32; 2]> = data.iter().map(|v| [v.x, v.y]).collect();
    if !flat.is_empty() {
        queue.write_buffer(buffer, 0, bytemuck::cast_slice(&flat));
    }
}

/// Copies the first `bytes` of `buffer` back to the host.
pub(crate) fn read_buffer<T: Pod>(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    bytes: u64,
) -> Result<Vec<T>, DeviceError> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read-back"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes);
    ctx.queue.submit([encoder.finish()]);
    map_read(ctx, &staging)
}

/// Maps a `MAP_READ` buffer after the queue is done with it and copies it out. A lost device
/// (or an error it reported) is returned, not a panic.
pub(super) fn map_read<T: Pod>(
    ctx: &GpuContext,
    staging: &wgpu::Buffer,
) -> Result<Vec<T>, DeviceError> {
    let slice = staging.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    let mapped = rx
        .recv()
        .map_err(|_| "the map callback never ran".to_string())
        .and_then(|r| r.map_err(|e| format!("mapping a read-back buffer: {e}")));
    if let Err(message) = mapped {
        // A loss reported after the wait outranks the mapping error it caused.
        ctx.check()?;
        return Err(DeviceError::Reported { name: ctx.adapter.name.clone(), message });
    }
    let out = {
        let view = slice.get_mapped_range().expect("the buffer was just mapped");
        bytemuck::cast_slice::<u8, T>(&view).to_vec()
    };
    staging.unmap();
    Ok(out)
}
