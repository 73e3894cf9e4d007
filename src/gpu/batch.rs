//! `GpuBatch`: N tanks in one buffer set, advanced by whole advection steps on the device.
//!
//! State (`GpuFluid`, the particle fields) is kept apart from the per-step scratch
//! (`GpuScratch`: cells, reorder targets, step table, guard and probe blocks) and from the
//! pipelines (`WgPasses`). The tanks of a batch share the geometry (walls stored once, one cell
//! grid per tank), the baffle's reference configuration and the time steps; they may differ by
//! fluid layout, excitation, baffle state and command (`GpuBaffle`, one set per tank).
//!
//! This file builds a batch; `encode` records its passes, `step` advances it and checks its
//! guards, `transfer` moves state between host and device, `tank_state` steps tanks one interval
//! each with their own commands.

use std::cell::Cell;
use std::collections::HashMap;
use std::sync::Arc;

use crate::gpu::baffle::{GpuBaffle, GpuBaffleState};
use crate::gpu::device::{DeviceError, GpuContext};
use crate::gpu::layout::{GpuParams, GpuTankParams};
use crate::gpu::limits::baffle_too_large;
use crate::gpu::pipelines::{WgEntry, WgPasses};
use crate::gpu::shaders::solid_workgroup_size;
use crate::gpu::GpuError;
use crate::math::Vec2;
use crate::neighbors::{CellGrid, CellList};
use crate::probes::ProbeLayout;
use crate::schedule::StageTrace;
use crate::sph::params::SimParams;
use crate::sph::passes::cell_binning::cell_binning;
use crate::sph::simulation::{TankSimulation, FLUID_NEIGHBOR_CAPACITY};
use crate::sph::state::{BoundaryParticles, FluidParticles};

mod bindings;
pub mod encode;
pub(crate) use bindings::entry_bind_group;
use bindings::{bind_groups, bound_buffers, pair_buffers};
mod pass;
mod step;
pub mod tank_state;
mod transfer;

pub use pass::GpuPass;
pub(crate) use transfer::read_buffer;
use transfer::{map_read, write_vec2};

/// Threads per workgroup of the per-particle passes (`WORKGROUP_SIZE` in common.wgsl).
pub const WORKGROUP_SIZE: u32 = 128;
/// Cells per workgroup of `cell_binning_scan` (`SCAN_BLOCK` in `shaders/passes/cell_binning.wgsl`).
pub const SCAN_BLOCK: usize = 1024;

/// Words of `cell_count`: every tank's cell counts, the end entry, then each tank's counts per
/// scan block of [`SCAN_BLOCK`] cells.
pub fn cell_count_words(n_tanks: usize, cells_per_tank: usize) -> usize {
    n_tanks * cells_per_tank + 1 + n_tanks * cells_per_tank.div_ceil(SCAN_BLOCK)
}
/// Guard words per tank (`GUARD_WORDS`).
pub(crate) const GUARD_WORDS: usize = 4;
/// Bits of the particle index in a guard word (`GUARD_PARTICLE_BITS`).
const GUARD_PARTICLE_BITS: u32 = 20;
/// Advection steps encoded in one submission at most (the guard word keeps 12 bits of step).
pub const MAX_STEPS_PER_SUBMISSION: usize = 1 << (32 - GUARD_PARTICLE_BITS);

/// The device's compiled passes on one device, shared by every batch on it.
#[derive(Debug)]
pub struct GpuRuntime {
    pub ctx: GpuContext,
    pub passes: WgPasses,
}

impl GpuRuntime {
    /// Opens the adapter (`--adapter NAME` substring) and compiles every shader.
    pub fn new(adapter: Option<&str>) -> Result<Arc<Self>, GpuError> {
        let ctx = GpuContext::new(adapter)?;
        let passes = WgPasses::new(&ctx.device)?;
        Ok(Arc::new(Self { ctx, passes }))
    }
}

/// Alignment of a step slot in the step table: 256 bytes, the largest
/// `min_storage_buffer_offset_alignment` an adapter may ask for, so every adapter takes it.
pub const TANK_SLOT_ALIGNMENT: usize = 256;

/// Bytes of one step slot of the step table for `n_tanks` tanks.
pub fn tank_slot_stride(n_tanks: usize) -> usize {
    (n_tanks * std::mem::size_of::<GpuTankParams>()).next_multiple_of(TANK_SLOT_ALIGNMENT)
}

pub(crate) fn storage_buffer(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        // A binding must not be empty.
        size: bytes.max(16).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

/// Particle state of every tank on the device (one buffer per field).
#[derive(Debug)]
pub struct GpuFluid {
    pub particle_tank: wgpu::Buffer,
    pub pos: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub rho: wgpu::Buffer,
    pub p: wgpu::Buffer,
    pub drho_dt: wgpu::Buffer,
    pub force: wgpu::Buffer,
    pub force_prior: wgpu::Buffer,
    pub correction: wgpu::Buffer,
    pub volume: wgpu::Buffer,
    pub pos_frozen: wgpu::Buffer,
}

/// Wall particles shared by all tanks, with their static cell list (a coupled baffle is in
/// `GpuBaffle`, per tank).
#[derive(Debug)]
pub struct GpuBoundary {
    pub pos: wgpu::Buffer,
    pub normal: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub acc_ave: wgpu::Buffer,
    pub volume: wgpu::Buffer,
    pub cell_start: wgpu::Buffer,
    pub sorted: wgpu::Buffer,
}

/// Per-step buffers that can be rebuilt from the state at any time.
#[derive(Debug)]
pub struct GpuScratch {
    pub params: wgpu::Buffer,
    /// `TankParams` of every tank for every step of a submission, one slot of
    /// [`TANK_SLOT_ALIGNMENT`]-aligned bytes per step, bound as `tanks` at the step's offset.
    pub tank_table: wgpu::Buffer,
    pub cell_of: wgpu::Buffer,
    pub cell_start: wgpu::Buffer,
    pub cell_count: wgpu::Buffer,
    pub sorted: wgpu::Buffer,
    pub spare_pos: wgpu::Buffer,
    pub spare_vel: wgpu::Buffer,
    pub spare_rho: wgpu::Buffer,
    pub spare_p: wgpu::Buffer,
    pub spare_drho_dt: wgpu::Buffer,
    pub spare_force: wgpu::Buffer,
    pub guard: wgpu::Buffer,
    pub probe: wgpu::Buffer,
    pub probe_points: wgpu::Buffer,
    /// The advection step's frozen pairs (slot-major; see `shaders/common.wgsl`) and their
    /// counts per fluid particle.
    pub inner_pairs: wgpu::Buffer,
    pub contact_pairs: wgpu::Buffer,
    pub pair_count: wgpu::Buffer,
}

/// N tanks on one device.
#[derive(Debug)]
pub struct GpuBatch {
    runtime: Arc<GpuRuntime>,
    pub fluid: GpuFluid,
    pub boundary: GpuBoundary,
    pub baffle: GpuBaffle,
    pub scratch: GpuScratch,
    /// One bind group per entry point, with the buffers it uses, for each of the two sets of
    /// the reordered fields (`bind_groups[set]`: the fields at `set` are the ones a pass reads).
    bind_groups: [HashMap<&'static str, wgpu::BindGroup>; 2],
    /// Which set of the reordered fields (pos, vel, ρ, p, Dρ, force) holds the state: 0 the
    /// `fluid` buffers, 1 the `scratch.spare_*` ones. The cell binning's reorder gathers them
    /// from this set into the other and the rest of the step reads that one (ping-pong: no copy
    /// back), so the set flips with every binning encoded.
    fluid_set: Cell<usize>,
    /// The solid sub-cycle compiled for this batch's baffle (one thread per particle), with a
    /// coupled baffle.
    solid_sub_cycle: Option<Arc<WgEntry>>,
    /// Parameters of each tank (they agree on everything but the excitation).
    tank_params: Vec<SimParams>,
    pub grid: CellGrid,
    gpu_params: GpuParams,
    /// Static part of each tank's `TankParams`.
    tanks: Vec<GpuTankParams>,
    /// Σ m g y at t = 0 per tank (J per m of width).
    potential_rest: Vec<f64>,
    probe_layout: ProbeLayout,
    steps: u64,
    /// Each tank's clock relative to `steps` (advection steps; 0 unless a tank was reset to
    /// another time, as an environment's tank is at the end of its episode).
    step_offset: Vec<i64>,
    /// Steps each submission holds at most (the size of the step table).
    pub max_steps_per_submission: usize,
    /// What the encoder functions recorded so far.
    commands: encode::CommandCounter,
    /// The stages the executor visited, while recorded (the schedule's sequence test).
    pub trace: StageTrace,
    /// Workgroups per row of a one-dimensional pass (the adapter's per-dimension limit).
    workgroup_row_max: u32,
    /// The step slot of the last advection step submitted (the probes read its parameters).
    last_slot: usize,
}

/// `SimParams` with the per-tank fields (excitation) cleared, to compare tanks of a batch.
fn shared_part(p: &SimParams) -> SimParams {
    SimParams { excitation_amplitude: 0.0, excitation_omega: 0.0, excitation_ramp: 0.0, ..*p }
}

impl GpuBatch {
    /// Uploads the tanks of `sims` (built by the CPU path's scene, so both start alike).
    pub fn new(
        runtime: Arc<GpuRuntime>,
        sims: &[TankSimulation],
        probe_layout: &ProbeLayout,
        max_steps_per_submission: usize,
    ) -> Result<Self, GpuError> {
        let first = sims.first().ok_or_else(|| GpuError::Batch("a batch needs a tank".into()))?;
        let max_steps = max_steps_per_submission.clamp(1, MAX_STEPS_PER_SUBMISSION);
        for (t, s) in sims.iter().enumerate() {
            if shared_part(&s.params) != shared_part(&first.params) {
                return Err(GpuError::Batch(format!(
                    "tank {t} differs from tank 0 in more than the excitation (resolution, \
                     fluid or time steps); the tanks of a batch share their time steps"
                )));
            }
            // Walls only: a coupled baffle (the end of the boundary arrays) differs per tank.
            let walls = |sim: &TankSimulation| {
                let n = sim.baffle.as_ref().map_or(sim.boundary.len(), |b| b.boundary_offset);
                sim.boundary.pos[..n].to_vec()
            };
            if s.grid != first.grid || walls(s) != walls(first) {
                return Err(GpuError::Batch(format!(
                    "tank {t} has other walls than tank 0; the tanks of a batch share walls"
                )));
            }
            // Guard words number a tank's fluid particles, then its baffle particles.
            let baffle = s.baffle.as_ref().map_or(0, |b| b.solid.len());
            if s.fluid.len() + baffle >= 1 << GUARD_PARTICLE_BITS {
                return Err(GpuError::Batch(format!(
                    "tank {t} has {} fluid particles, more than the {} a batch holds per tank",
                    s.fluid.len(),
                    1u32 << GUARD_PARTICLE_BITS
                )));
            }
        }
        let ctx = &runtime.ctx;
        let device = &ctx.device;
        let workgroup_row_max = device.limits().max_compute_workgroups_per_dimension;
        let n_tanks = sims.len();
        let n_fluid: usize = sims.iter().map(|s| s.fluid.len()).sum();
        let grid = first.grid;
        let cells = grid.cells();
        // Every tank of a batch is one case, so one contact capacity.
        let contact_capacity = first.scratch.contact.capacity;
        // Walls only: a coupled baffle's particles (the end of the CPU's boundary arrays) live
        // in `GpuBaffle`, one set per tank.
        let n_walls = first.baffle.as_ref().map_or(first.boundary.len(), |b| b.boundary_offset);
        let walls = BoundaryParticles {
            pos: first.boundary.pos[..n_walls].to_vec(),
            normal: first.boundary.normal[..n_walls].to_vec(),
            vel: first.boundary.vel[..n_walls].to_vec(),
            acc_ave: first.boundary.acc_ave[..n_walls].to_vec(),
            volume: first.boundary.volume[..n_walls].to_vec(),
        };
        let boundary = &walls;
        super::limits::BatchShape::of(sims, probe_layout, max_steps).check(&device.limits())?;

        let f32s = |n: usize| (n * 4) as u64;
        let vec2s = |n: usize| (n * 8) as u64;
        let fluid = GpuFluid {
            particle_tank: storage_buffer(device, "particle_tank", f32s(n_fluid)),
            pos: storage_buffer(device, "pos", vec2s(n_fluid)),
            vel: storage_buffer(device, "vel", vec2s(n_fluid)),
            rho: storage_buffer(device, "rho", f32s(n_fluid)),
            p: storage_buffer(device, "p", f32s(n_fluid)),
            drho_dt: storage_buffer(device, "drho_dt", f32s(n_fluid)),
            force: storage_buffer(device, "force", vec2s(n_fluid)),
            force_prior: storage_buffer(device, "force_prior", vec2s(n_fluid)),
            correction: storage_buffer(device, "correction", 2 * vec2s(n_fluid)),
            volume: storage_buffer(device, "volume", f32s(n_fluid)),
            pos_frozen: storage_buffer(device, "pos_frozen", vec2s(n_fluid)),
        };
        let nb = boundary.len();
        let mut boundary_cells = CellList::default();
        cell_binning(&grid, &boundary.pos, &mut boundary_cells);
        let gpu_boundary = GpuBoundary {
            pos: storage_buffer(device, "boundary_pos", vec2s(nb)),
            normal: storage_buffer(device, "boundary_normal", vec2s(nb)),
            vel: storage_buffer(device, "boundary_vel", vec2s(nb)),
            acc_ave: storage_buffer(device, "boundary_acc_ave", vec2s(nb)),
            volume: storage_buffer(device, "boundary_volume", f32s(nb)),
            cell_start: storage_buffer(device, "boundary_cell_start", f32s(cells + 1)),
            sorted: storage_buffer(device, "boundary_sorted", f32s(nb)),
        };
        let n_gauges = probe_layout.gauges.len();
        let n_velocity = probe_layout.velocity.len();
        let acoustic_steps = first.params.acoustic_steps;
        let baffle = GpuBaffle::new(
            device,
            sims,
            cells,
            max_steps,
            acoustic_steps,
            &probe_layout.deformation,
        )?;
        let probe_words = n_gauges + 2 * n_velocity + 2 + baffle.probe_words();
        let scratch = GpuScratch {
            params: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("params"),
                size: std::mem::size_of::<GpuParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            tank_table: storage_buffer(
                device,
                "tank_table",
                (max_steps * tank_slot_stride(n_tanks)) as u64,
            ),
            cell_of: storage_buffer(device, "cell_of", f32s(n_fluid)),
            cell_start: storage_buffer(device, "cell_start", f32s(n_tanks * cells + 1)),
            cell_count: storage_buffer(
                device,
                "cell_count",
                f32s(cell_count_words(n_tanks, cells)),
            ),
            sorted: storage_buffer(device, "sorted", f32s(n_fluid)),
            spare_pos: storage_buffer(device, "spare_pos", vec2s(n_fluid)),
            spare_vel: storage_buffer(device, "spare_vel", vec2s(n_fluid)),
            spare_rho: storage_buffer(device, "spare_rho", f32s(n_fluid)),
            spare_p: storage_buffer(device, "spare_p", f32s(n_fluid)),
            spare_drho_dt: storage_buffer(device, "spare_drho_dt", f32s(n_fluid)),
            spare_force: storage_buffer(device, "spare_force", vec2s(n_fluid)),
            guard: storage_buffer(device, "guard", f32s(n_tanks * GUARD_WORDS)),
            probe: storage_buffer(device, "probe", f32s(n_tanks * probe_words)),
            probe_points: storage_buffer(device, "probe_points", vec2s(n_gauges + n_velocity)),
            inner_pairs: storage_buffer(
                device,
                "inner_pairs",
                f32s(n_fluid * FLUID_NEIGHBOR_CAPACITY),
            ),
            contact_pairs: storage_buffer(
                device,
                "contact_pairs",
                f32s(n_fluid * contact_capacity),
            ),
            pair_count: storage_buffer(device, "pair_count", vec2s(n_fluid)),
        };
        let solid_sub_cycle = match baffle.is_coupled() {
            false => None,
            true => {
                let limits = runtime.ctx.device.limits();
                let size = solid_workgroup_size(baffle.n, &limits)
                    .ok_or_else(|| baffle_too_large(baffle.n, &limits))?;
                Some(runtime.passes.solid_sub_cycle(&runtime.ctx.device, size)?)
            }
        };
        let bind_groups = [0, 1].map(|set| {
            let buffers = (&fluid, &gpu_boundary, &baffle, &scratch);
            bind_groups(&runtime, buffers, n_tanks, set, solid_sub_cycle.as_deref())
        });

        let mut tanks = Vec::with_capacity(n_tanks);
        let mut offset = 0u32;
        for (t, s) in sims.iter().enumerate() {
            let weight = s.params.mass as f64 * s.params.gravity as f64;
            let rest_height = if s.fluid.is_empty() || weight == 0.0 {
                0.0
            } else {
                (s.potential_rest / (weight * s.fluid.len() as f64)) as f32
            };
            tanks.push(GpuTankParams {
                rest_height,
                fluid_offset: offset,
                fluid_count: s.fluid.len() as u32,
                cell_offset: (t * cells) as u32,
                ..Default::default()
            });
            offset += s.fluid.len() as u32;
        }
        let mut gpu_params = GpuParams::new(
            &first.params,
            &grid,
            n_tanks,
            n_fluid,
            nb,
            (FLUID_NEIGHBOR_CAPACITY, contact_capacity),
            (n_gauges, n_velocity),
        );
        if let Some(b) = first.baffle.as_ref() {
            gpu_params = gpu_params.with_baffle(b);
            gpu_params.baffle_probe_words = baffle.probe_words() as u32;
            baffle.write_reference(&ctx.queue, b);
        }
        let queue = &ctx.queue;
        queue.write_buffer(&scratch.params, 0, bytemuck::bytes_of(&gpu_params));
        let tank_of: Vec<u32> = sims
            .iter()
            .enumerate()
            .flat_map(|(t, s)| std::iter::repeat_n(t as u32, s.fluid.len()))
            .collect();
        queue.write_buffer(&fluid.particle_tank, 0, bytemuck::cast_slice(&tank_of));
        let mut points: Vec<Vec2> =
            probe_layout.gauges.iter().map(|&x| Vec2::new(x, 0.0)).collect();
        points.extend_from_slice(&probe_layout.velocity);
        write_vec2(queue, &scratch.probe_points, &points);
        write_vec2(queue, &gpu_boundary.pos, &boundary.pos);
        write_vec2(queue, &gpu_boundary.normal, &boundary.normal);
        queue.write_buffer(&gpu_boundary.volume, 0, bytemuck::cast_slice(&boundary.volume));
        queue.write_buffer(
            &gpu_boundary.cell_start,
            0,
            bytemuck::cast_slice(&boundary_cells.cell_start),
        );
        queue.write_buffer(&gpu_boundary.sorted, 0, bytemuck::cast_slice(&boundary_cells.sorted));

        let mut batch = Self {
            runtime,
            fluid,
            boundary: gpu_boundary,
            baffle,
            scratch,
            bind_groups,
            fluid_set: Cell::new(0),
            solid_sub_cycle,
            tank_params: sims.iter().map(|s| s.params).collect(),
            grid,
            gpu_params,
            tanks,
            potential_rest: sims.iter().map(|s| s.potential_rest).collect(),
            probe_layout: probe_layout.clone(),
            steps: first.steps(),
            step_offset: sims.iter().map(|s| s.steps() as i64 - first.steps() as i64).collect(),
            max_steps_per_submission: max_steps,
            commands: Default::default(),
            trace: StageTrace::default(),
            workgroup_row_max,
            last_slot: 0,
        };
        batch.reset_guards();
        batch.write_boundary_motion(boundary);
        let states: Vec<&FluidParticles> = sims.iter().map(|s| &s.fluid).collect();
        batch.write_fluid(&states);
        let all: Vec<&TankSimulation> = sims.iter().collect();
        batch.write_baffle(&all);
        batch.write_tank_params(&batch.tank_step_params(0));
        Ok(batch)
    }

    pub fn runtime(&self) -> &Arc<GpuRuntime> {
        &self.runtime
    }

    pub fn tanks(&self) -> usize {
        self.tanks.len()
    }

    /// Fluid particles of tank `t`.
    pub fn fluid_count(&self, t: usize) -> usize {
        self.tanks[t].fluid_count as usize
    }

    /// Parameters of tank `t`.
    pub fn params(&self, t: usize) -> &SimParams {
        &self.tank_params[t]
    }

    /// The points every tank is measured at.
    pub fn probe_layout(&self) -> &ProbeLayout {
        &self.probe_layout
    }

    /// Advection steps taken (the same for every tank).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (s), counted in f64 as on the CPU path.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.tank_params[0].advection_dt as f64
    }

    /// Device memory of the batch's buffers divided by its tanks (bytes).
    pub fn device_memory_per_tank(&self) -> u64 {
        self.device_bytes() / self.tanks.len() as u64
    }

    /// Device memory of all the batch's buffers (bytes).
    pub fn device_bytes(&self) -> u64 {
        let bound = bound_buffers(&self.fluid, &self.boundary, &self.scratch);
        let bound: u64 = bound.iter().map(|b| b.size()).sum();
        let pairs: u64 = pair_buffers(&self.scratch).iter().map(|(_, b)| b.size()).sum();
        bound + pairs + self.baffle.bytes()
    }

    /// The dynamic offset of step slot `slot` in the step table.
    pub(super) fn tank_slot_offset(&self, slot: usize) -> u32 {
        (slot * tank_slot_stride(self.tanks.len())) as u32
    }

    /// `TankParams` of every tank for the advection step `steps + k`, step slot `k`.
    fn tank_step_params(&self, k: usize) -> Vec<GpuTankParams> {
        self.tanks
            .iter()
            .zip(&self.tank_params)
            .enumerate()
            .map(|(t, (tank, params))| {
                let a = params.body_acceleration(self.tank_step_time(t, k));
                let base_velocity = self.baffle.base_velocity(t) as f32;
                GpuTankParams {
                    body_acceleration: [a.x, a.y],
                    step: k as u32,
                    base_velocity,
                    ..*tank
                }
            })
            .collect()
    }

    /// Sets the actuator command (base velocity u_x, m/s) of tank t for the next advection
    /// steps, as `TankSimulation::set_command`. No effect without a coupled baffle.
    pub fn set_command(&mut self, t: usize, command: f64) {
        if let Some(a) = self.baffle.actuator.drives.get_mut(t) {
            a.command = command;
        }
    }

    /// Uploads every tank's baffle state from CPU tanks (no effect without a coupled baffle).
    pub fn write_baffle(&mut self, sims: &[&TankSimulation]) {
        assert_eq!(sims.len(), self.tanks.len(), "one state per tank");
        self.baffle.write_state(&self.runtime.ctx.queue, sims);
    }

    /// Reads every tank's baffle state back (empty without a coupled baffle); panics if the
    /// device fails (tests and tools), see [`GpuBatch::try_read_baffle`].
    pub fn read_baffle(&self) -> Vec<GpuBaffleState> {
        self.try_read_baffle().unwrap_or_else(|e| panic!("reading the baffle back: {e}"))
    }

    /// As [`GpuBatch::read_baffle`], with a lost device returned as an error.
    pub fn try_read_baffle(&self) -> Result<Vec<GpuBaffleState>, DeviceError> {
        self.baffle.read_state(&|b| self.try_read::<f32>(b))
    }

    /// Copies the device's fluid and baffle state of every tank into CPU tanks (for
    /// measurements taken with the CPU path's code and for snapshots); panics if the device
    /// fails, see [`GpuBatch::try_store_into`].
    pub fn store_into(&self, sims: &mut [TankSimulation]) {
        self.try_store_into(sims).unwrap_or_else(|e| panic!("reading the tanks back: {e}"))
    }

    /// As [`GpuBatch::store_into`], with a lost device returned as an error.
    pub fn try_store_into(&self, sims: &mut [TankSimulation]) -> Result<(), DeviceError> {
        let fluid = self.try_read_fluid()?;
        let baffle = self.try_read_baffle()?;
        for (t, sim) in sims.iter_mut().enumerate() {
            sim.fluid = fluid[t].clone();
            if let Some(state) = baffle.get(t) {
                self.baffle.store_into(t, state, sim);
            }
        }
        Ok(())
    }
}
