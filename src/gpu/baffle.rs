//! `GpuBaffle`: the coupled baffle of every tank of a batch on the device (docs/method.md §3.3–3.4,
//! §7).
//!
//! Every tank has the same baffle (one reference configuration, stored once, like the walls);
//! its state differs per tank (tank t's particles at `t · n`). The host keeps what the CPU path
//! keeps in f64 (base displacement, command, control clock) and writes, per submission, the
//! base's displacement at the middle and end of every solid sub-step, computed exactly as
//! `TankBaffle::base_motion` computes them. In the active-strain mode the base stays put and
//! the host writes instead, per tank and step, the three layer strains of
//! `sph::active_strain::layer_strains`; the device multiplies them by each particle's height
//! profile as the CPU does.

use crate::case::BaffleMode;
use crate::drive::BaffleDrive;
use crate::gpu::batch::storage_buffer;
use crate::gpu::layout::GpuSolidNeighbor;
use crate::gpu::GpuError;
use crate::math::{Mat2, Vec2};
use crate::solid::passes::solid_reference::SOLID_NEIGHBOR_CAPACITY;
use crate::solid::{Solid, SolidBody, SolidReference};
use crate::sph::active_strain::ActiveStrainProfile;
use crate::sph::baffle::{TankBaffle, FSI_NEIGHBOR_CAPACITY};
use crate::sph::simulation::TankSimulation;

/// Baffle buffers of a batch (empty buffers for a batch without a coupled baffle), in the four
/// parts a tank's baffle has on either backend: its state, its reference configuration, the
/// scratch of a step and its actuator.
#[derive(Debug)]
pub struct GpuBaffle {
    /// Baffle particles per tank (0: none).
    pub n: usize,
    pub n_tanks: usize,
    pub state: GpuBaffleBuffers,
    pub reference: GpuBaffleReference,
    pub scratch: GpuBaffleScratch,
    pub actuator: GpuActuator,
    /// Solid sub-steps per acoustic step and dt_s (s).
    pub sub_steps: u32,
    pub sub_dt: f32,
}

/// Every tank's baffle state (the CPU's `SolidBody`, the fluid's view of the baffle and the
/// fluid forces, which carry into the next acoustic step): what a reset uploads and
/// [`GpuBaffleState`] reads back.
#[derive(Debug)]
pub struct GpuBaffleBuffers {
    /// Displacement `u = r - r0` and displacement gradient `H = F - I`, the integrated state
    /// (see `SolidBody`).
    pub displacement: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub displacement_gradient: wgpu::Buffer,
    pub deformation_rate: wgpu::Buffer,
    pub vel_ave: wgpu::Buffer,
    pub wall_acc: wgpu::Buffer,
    pub wall_pos: wgpu::Buffer,
    pub normal: wgpu::Buffer,
    pub viscous_force: wgpu::Buffer,
    pub pressure_force: wgpu::Buffer,
    pub dissipation_force: wgpu::Buffer,
}

/// The reference configuration, one for all tanks (the CPU's `SolidReference`, the active
/// strain's profile and the probe block's row table), written once.
#[derive(Debug)]
pub struct GpuBaffleReference {
    pub pos0: wgpu::Buffer,
    pub normal0: wgpu::Buffer,
    pub gradient0: wgpu::Buffer,
    pub constrained: wgpu::Buffer,
    pub neighbors: wgpu::Buffer,
    pub neighbor_count: wgpu::Buffer,
    /// Per reference particle, `(layer, (b² - y0²)/b²)` of the active strain (zeros without).
    pub active_profile: wgpu::Buffer,
    /// The row table of the probe block's baffle part (`baffle_row` in WGSL): rows,
    /// deformation probes, each particle's row, each probe's row.
    pub row: wgpu::Buffer,
    /// What `row` holds, kept to upload it with the reference.
    pub row_table: Vec<u32>,
    /// Reference height (m) of every particle row, ascending.
    pub row_heights: Vec<f32>,
    /// Deformation probes (rows read for a deflection).
    pub deformation_probes: usize,
    /// The active strain's profile (active-strain mode only); the base is then fixed.
    pub active: Option<ActiveStrainProfile>,
}

/// What an advection step rebuilds from the state: the baffle's cells and its fluid pairs.
#[derive(Debug)]
pub struct GpuBaffleScratch {
    /// Per cell of every tank, the range of `sorted` holding its baffle particles.
    pub cell_range: wgpu::Buffer,
    pub sorted: wgpu::Buffer,
    pub cell_of: wgpu::Buffer,
    /// The fluid pairs of every baffle particle for the advection step (slot-major, see
    /// `shaders/common.wgsl`) and their counts.
    pub fsi_pairs: wgpu::Buffer,
    pub fsi_count: wgpu::Buffer,
}

/// The actuator: each tank's drive on the host and the tables the host writes from it for a
/// submission.
#[derive(Debug)]
pub struct GpuActuator {
    pub clock: wgpu::Buffer,
    pub base_table: wgpu::Buffer,
    /// Per submission step and tank, the layer strains (left, right, centre, 0).
    pub active_table: wgpu::Buffer,
    /// Per tank, the control time (s) of the last step's active strain (as the CPU's
    /// `update_active_strain` at the start of the step).
    pub strain_time: Vec<f64>,
    /// Host side, per tank, as `TankBaffle`'s: the command, the base displacement X_b and the
    /// control clock, all f64.
    pub drives: Vec<BaffleDrive>,
}

/// One tank's baffle state as read back from the device.
#[derive(Debug, Clone, PartialEq)]
pub struct GpuBaffleState {
    /// `u = r - r0` (m).
    pub displacement: Vec<Vec2>,
    pub vel: Vec<Vec2>,
    /// `H = F - I`.
    pub displacement_gradient: Vec<Mat2>,
    pub deformation_rate: Vec<Mat2>,
    pub vel_ave: Vec<Vec2>,
    /// The acceleration the fluid sees (the CPU's `boundary.acc_ave` of the baffle).
    pub wall_acc: Vec<Vec2>,
    pub wall_pos: Vec<Vec2>,
    pub normal: Vec<Vec2>,
    pub viscous_force: Vec<Vec2>,
    pub pressure_force: Vec<Vec2>,
    pub dissipation_force: Vec<Vec2>,
}

fn mat4(m: &Mat2) -> [f32; 4] {
    [m.xx, m.yx, m.xy, m.yy]
}

fn flat(v: &[Vec2]) -> Vec<[f32; 2]> {
    v.iter().map(|p| [p.x, p.y]).collect()
}

/// The probe block's row table of a baffle (see [`GpuBaffleReference::row`]).
struct Rows {
    table: Vec<u32>,
    heights: Vec<f32>,
    deformation_probes: usize,
}

impl GpuBaffleBuffers {
    /// Zeroed state of `all` particles (every tank's).
    fn new(device: &wgpu::Device, all: usize) -> Self {
        let buf = |label: &str, bytes: usize| storage_buffer(device, label, bytes as u64);
        let (vec2s, mat2s) = (all * 8, all * 16);
        Self {
            displacement: buf("baffle_displacement", vec2s),
            vel: buf("baffle_vel", vec2s),
            displacement_gradient: buf("baffle_displacement_gradient", mat2s),
            deformation_rate: buf("baffle_deformation_rate", mat2s),
            vel_ave: buf("baffle_vel_ave", vec2s),
            wall_acc: buf("baffle_wall_acc", vec2s),
            wall_pos: buf("baffle_wall_pos", vec2s),
            normal: buf("baffle_normal", vec2s),
            viscous_force: buf("baffle_viscous_force", vec2s),
            pressure_force: buf("baffle_pressure_force", vec2s),
            dissipation_force: buf("baffle_dissipation_force", vec2s),
        }
    }
}

impl GpuBaffleReference {
    /// Buffers for a reference configuration of `n` particles, its rows and its active strain.
    fn new(
        device: &wgpu::Device,
        n: usize,
        rows: Rows,
        active: Option<ActiveStrainProfile>,
    ) -> Self {
        let buf = |label: &str, bytes: usize| storage_buffer(device, label, bytes as u64);
        let neighbor_bytes = n * SOLID_NEIGHBOR_CAPACITY * std::mem::size_of::<GpuSolidNeighbor>();
        Self {
            pos0: buf("baffle_pos0", n * 8),
            normal0: buf("baffle_normal0", n * 8),
            gradient0: buf("baffle_gradient0", n * SOLID_NEIGHBOR_CAPACITY * 16),
            constrained: buf("baffle_constrained", n * 4),
            neighbors: buf("baffle_neighbors", neighbor_bytes),
            neighbor_count: buf("baffle_neighbor_count", n * 4),
            active_profile: buf("baffle_active_profile", n * 8),
            row: buf("baffle_row", rows.table.len() * 4),
            row_table: rows.table,
            row_heights: rows.heights,
            deformation_probes: rows.deformation_probes,
            active,
        }
    }
}

impl GpuBaffleScratch {
    fn new(device: &wgpu::Device, n_tanks: usize, cells_per_tank: usize, all: usize) -> Self {
        let buf = |label: &str, bytes: usize| storage_buffer(device, label, bytes as u64);
        Self {
            cell_range: buf("baffle_cell_range", n_tanks * cells_per_tank * 8),
            sorted: buf("baffle_sorted", all * 4),
            cell_of: buf("baffle_cell_of", all * 4),
            fsi_pairs: buf("fsi_pairs", all * FSI_NEIGHBOR_CAPACITY * 4),
            fsi_count: buf("fsi_count", all * 4),
        }
    }
}

impl GpuActuator {
    /// The actuator of one tank per drive, with tables for `steps` advection steps of
    /// `per_step` solid sub-steps each per submission.
    fn new(device: &wgpu::Device, steps: usize, per_step: usize, drives: Vec<BaffleDrive>) -> Self {
        let n_tanks = drives.len();
        let buf = |label: &str, bytes: usize| storage_buffer(device, label, bytes as u64);
        Self {
            clock: buf("baffle_clock", n_tanks * 4),
            base_table: buf("base_table", steps * per_step * n_tanks * 8),
            active_table: buf("active_table", steps * n_tanks * 16),
            strain_time: drives.iter().map(|d| d.control_time).collect(),
            drives,
        }
    }
}

impl GpuBaffle {
    /// Checks that every tank has the same coupled baffle (or none) and allocates the buffers.
    pub fn new(
        device: &wgpu::Device,
        sims: &[TankSimulation],
        cells_per_tank: usize,
        max_steps: usize,
        acoustic_steps: u32,
        deformation: &[f32],
    ) -> Result<Self, GpuError> {
        let first = sims[0].baffle.as_ref();
        for (t, s) in sims.iter().enumerate() {
            match (first, s.baffle.as_ref()) {
                (None, None) => {}
                (Some(a), Some(b))
                    if a.mode == b.mode
                        && a.solid.reference.pos0 == b.solid.reference.pos0
                        && a.solid.params == b.solid.params
                        && a.sub_steps == b.sub_steps
                        && a.boundary_offset == b.boundary_offset => {}
                _ => {
                    return Err(GpuError::Batch(format!(
                        "tank {t} has another baffle than tank 0; the tanks of a batch share \
                         their baffle's geometry, material and mode"
                    )))
                }
            }
        }
        if let Some(b) = first {
            let r = &b.solid.reference;
            let uniform = r.volume0.iter().all(|&v| v == r.volume0[0])
                && r.mass.iter().all(|&m| m == r.mass[0]);
            if !uniform {
                return Err(GpuError::Batch(
                    "the baffle's particles differ in volume or mass; the device assumes one"
                        .into(),
                ));
            }
        }
        let n = first.map_or(0, |b| b.solid.len());
        let n_tanks = sims.len();
        let per_step = acoustic_steps as usize * first.map_or(0, |b| b.sub_steps as usize);
        let (row_heights, row_table) = match first {
            Some(b) => {
                let (heights, row_of) = b.rows();
                let probe_rows = deformation.iter().map(|&y| row_of[b.deflection_row(y)[0]]);
                let mut table = vec![heights.len() as u32, deformation.len() as u32];
                table.extend(&row_of);
                table.extend(probe_rows);
                (heights, table)
            }
            None => (Vec::new(), Vec::new()),
        };
        let rows = Rows {
            table: row_table,
            heights: row_heights,
            deformation_probes: if n > 0 { deformation.len() } else { 0 },
        };
        let active = first.and_then(|b| b.actuator.active.clone());
        let drives = sims
            .iter()
            .map(|s| {
                s.baffle.as_ref().map_or(BaffleDrive::new(BaffleMode::Fixed), |b| b.actuator.drive)
            })
            .collect();
        Ok(Self {
            n,
            n_tanks,
            state: GpuBaffleBuffers::new(device, n * n_tanks),
            reference: GpuBaffleReference::new(device, n, rows, active),
            scratch: GpuBaffleScratch::new(device, n_tanks, cells_per_tank, n * n_tanks),
            actuator: GpuActuator::new(device, max_steps, per_step, drives),
            sub_steps: first.map_or(0, |b| b.sub_steps),
            sub_dt: first.map_or(0.0, |b| b.sub_dt),
        })
    }

    /// The buffers of one solid alone (`gpu::dry_solid`): one tank, no cells, no probe rows,
    /// no active strain, a fixed base, and a base table for `sub_steps` sub-steps of `sub_dt`
    /// (s) per submission (zeros: the base holds still).
    pub fn dry(device: &wgpu::Device, solid: &Solid, sub_steps: usize, sub_dt: f32) -> Self {
        let n = solid.len();
        let rows = Rows { table: Vec::new(), heights: Vec::new(), deformation_probes: 0 };
        Self {
            n,
            n_tanks: 1,
            state: GpuBaffleBuffers::new(device, n),
            reference: GpuBaffleReference::new(device, n, rows, None),
            scratch: GpuBaffleScratch::new(device, 1, 0, n),
            actuator: GpuActuator::new(
                device,
                1,
                sub_steps,
                vec![BaffleDrive::new(BaffleMode::Fixed)],
            ),
            sub_steps: 1,
            sub_dt,
        }
    }

    /// Whether the batch has a coupled baffle.
    pub fn is_coupled(&self) -> bool {
        self.n > 0
    }

    /// Items of the `baffle_probes` dispatch: the sums, every row, every deformation probe.
    pub fn probe_items(&self) -> u32 {
        (1 + self.reference.row_heights.len() + self.reference.deformation_probes) as u32
    }

    /// Words of a tank's probe block after the fluid's: force (x, y), BK, BE, the von Mises
    /// strain of every row, the deflection of every deformation probe (0 without a baffle).
    pub fn probe_words(&self) -> usize {
        if self.is_coupled() {
            4 + self.reference.row_heights.len() + self.reference.deformation_probes
        } else {
            0
        }
    }

    /// Every buffer with its binding index in `shaders/common.wgsl`.
    pub fn bindings(&self) -> [(u32, &wgpu::Buffer); 27] {
        [
            (33, &self.state.displacement),
            (34, &self.state.vel),
            (35, &self.state.displacement_gradient),
            (36, &self.state.deformation_rate),
            (40, &self.state.vel_ave),
            (41, &self.state.wall_acc),
            (42, &self.state.wall_pos),
            (43, &self.state.normal),
            (44, &self.state.viscous_force),
            (45, &self.state.pressure_force),
            (46, &self.state.dissipation_force),
            (47, &self.reference.pos0),
            (48, &self.reference.normal0),
            (49, &self.reference.gradient0),
            (50, &self.reference.constrained),
            (51, &self.reference.neighbors),
            (52, &self.reference.neighbor_count),
            (53, &self.scratch.cell_range),
            (55, &self.scratch.sorted),
            (56, &self.scratch.cell_of),
            (57, &self.actuator.clock),
            (58, &self.actuator.base_table),
            (59, &self.reference.active_profile),
            (60, &self.actuator.active_table),
            (61, &self.reference.row),
            (65, &self.scratch.fsi_pairs),
            (66, &self.scratch.fsi_count),
        ]
    }

    /// Uploads the reference configuration (the same for every tank).
    pub fn write_reference(&self, queue: &wgpu::Queue, baffle: &TankBaffle) {
        self.write_solid_reference(queue, &baffle.solid.reference);
        if let Some(a) = &self.reference.active {
            queue.write_buffer(
                &self.reference.active_profile,
                0,
                bytemuck::cast_slice(&a.device_table()),
            );
        }
        queue.write_buffer(&self.reference.row, 0, bytemuck::cast_slice(&self.reference.row_table));
    }

    /// Uploads a solid's reference configuration: positions, normals, the pairs' gradient
    /// weights, the constrained particles and the reference neighbours.
    pub fn write_solid_reference(&self, queue: &wgpu::Queue, r: &SolidReference) {
        queue.write_buffer(&self.reference.pos0, 0, bytemuck::cast_slice(&flat(&r.pos0)));
        queue.write_buffer(&self.reference.normal0, 0, bytemuck::cast_slice(&flat(&r.normal0)));
        let g: Vec<[f32; 4]> = r.gradient0.iter().map(|[a, b]| [a.x, a.y, b.x, b.y]).collect();
        queue.write_buffer(&self.reference.gradient0, 0, bytemuck::cast_slice(&g));
        let fixed: Vec<u32> = r.constrained.iter().map(|&c| u32::from(c)).collect();
        queue.write_buffer(&self.reference.constrained, 0, bytemuck::cast_slice(&fixed));
        let cap = r.neighbors.capacity;
        assert_eq!(cap, SOLID_NEIGHBOR_CAPACITY, "the solid's lists have the device's stride");
        let entries: Vec<GpuSolidNeighbor> = r.neighbors.entries.iter().map(Into::into).collect();
        queue.write_buffer(&self.reference.neighbors, 0, bytemuck::cast_slice(&entries));
        queue.write_buffer(
            &self.reference.neighbor_count,
            0,
            bytemuck::cast_slice(&r.neighbors.count),
        );
    }

    /// Uploads the integrated state of a solid alone (a batch of one, see [`GpuBaffle::dry`]):
    /// u, v, H, Ḟ and v̄; the fluid forces stay zero.
    pub fn write_body(&self, queue: &wgpu::Queue, body: &SolidBody) {
        assert_eq!(self.n_tanks, 1, "write_body uploads a solid alone");
        let s = &self.state;
        queue.write_buffer(&s.displacement, 0, bytemuck::cast_slice(&flat(&body.displacement)));
        queue.write_buffer(&s.vel, 0, bytemuck::cast_slice(&flat(&body.vel)));
        queue.write_buffer(&s.vel_ave, 0, bytemuck::cast_slice(&flat(&body.vel_ave)));
        let h: Vec<[f32; 4]> = body.displacement_gradient.iter().map(mat4).collect();
        queue.write_buffer(&s.displacement_gradient, 0, bytemuck::cast_slice(&h));
        let df: Vec<[f32; 4]> = body.deformation_rate.iter().map(mat4).collect();
        queue.write_buffer(&s.deformation_rate, 0, bytemuck::cast_slice(&df));
    }

    /// Tank t's base velocity (m/s): its command, or zero in the active-strain mode.
    pub fn base_velocity(&self, t: usize) -> f64 {
        self.actuator.drives.get(t).map_or(0.0, BaffleDrive::base_velocity)
    }

    /// Tank t's layer strains for its next advection step (zeros without an active strain,
    /// which leaves every stretch at 1), from the host clock before `step_table` advances it.
    pub fn strain_row(&mut self, t: usize) -> [f32; 4] {
        if self.reference.active.is_none() {
            return [0.0; 4];
        }
        self.actuator.strain_time[t] = self.actuator.drives[t].control_time;
        self.actuator.drives[t].layer_strains()
    }

    /// Uploads every tank's baffle state (the solid, the view the fluid has of it, the fluid
    /// forces) and the host-side clocks.
    pub fn write_state(&mut self, queue: &wgpu::Queue, sims: &[&TankSimulation]) {
        if !self.is_coupled() {
            return;
        }
        let mut u = Vec::new();
        let mut vel = Vec::new();
        let mut h = Vec::new();
        let mut df = Vec::new();
        let mut vel_ave = Vec::new();
        let mut wall_acc = Vec::new();
        let mut wall_pos = Vec::new();
        let mut normal = Vec::new();
        let mut fv = Vec::new();
        let mut fp = Vec::new();
        let mut fd = Vec::new();
        for (t, s) in sims.iter().enumerate() {
            let b = s.baffle.as_ref().expect("every tank of a coupled batch has its baffle");
            let body = &b.solid.body;
            let range = b.boundary_offset..b.boundary_offset + b.solid.len();
            u.extend(flat(&body.displacement));
            vel.extend(flat(&body.vel));
            h.extend(body.displacement_gradient.iter().map(mat4));
            df.extend(body.deformation_rate.iter().map(mat4));
            vel_ave.extend(flat(&body.vel_ave));
            wall_acc.extend(flat(&s.boundary.acc_ave[range.clone()]));
            wall_pos.extend(flat(&s.boundary.pos[range.clone()]));
            normal.extend(flat(&s.boundary.normal[range]));
            fv.extend(flat(&b.coupling.viscous_force));
            fp.extend(flat(&b.coupling.pressure_force));
            fd.extend(flat(&b.coupling.dissipation_force));
            self.actuator.drives[t] = b.actuator.drive;
            self.actuator.strain_time[t] = b.actuator.drive.control_time;
        }
        let v2: [(&wgpu::Buffer, &Vec<[f32; 2]>); 9] = [
            (&self.state.displacement, &u),
            (&self.state.vel, &vel),
            (&self.state.vel_ave, &vel_ave),
            (&self.state.wall_acc, &wall_acc),
            (&self.state.wall_pos, &wall_pos),
            (&self.state.normal, &normal),
            (&self.state.viscous_force, &fv),
            (&self.state.pressure_force, &fp),
            (&self.state.dissipation_force, &fd),
        ];
        for (buf, data) in v2 {
            queue.write_buffer(buf, 0, bytemuck::cast_slice(data));
        }
        queue.write_buffer(&self.state.displacement_gradient, 0, bytemuck::cast_slice(&h));
        queue.write_buffer(&self.state.deformation_rate, 0, bytemuck::cast_slice(&df));
    }

    /// The base displacement (m) in the middle and at the end of every solid sub-step of one
    /// advection step of tank t, from the host clock, as `TankBaffle::base_motion` gives them;
    /// then the clock advances by the step (the base moves on with the command it held).
    pub fn step_table(
        &mut self,
        t: usize,
        acoustic: (u32, f32),
        advection_dt: f32,
    ) -> Vec<[f32; 2]> {
        let (steps, dt) = acoustic;
        let sub_dt = self.sub_dt as f64;
        let drive = self.actuator.drives[t];
        let mut out = Vec::with_capacity((steps * self.sub_steps) as usize);
        for k in 0..steps {
            let offset = k as f64 * dt as f64;
            for j in 0..self.sub_steps {
                let start = offset + j as f64 * sub_dt;
                let mid = drive.base_at(start + 0.5 * sub_dt) as f32;
                let end = drive.base_at(start + sub_dt) as f32;
                out.push([mid, end]);
            }
        }
        self.actuator.drives[t].advance(advection_dt as f64);
        out
    }

    /// Reads every tank's baffle state back.
    pub fn read_state<E>(
        &self,
        read: &dyn Fn(&wgpu::Buffer) -> Result<Vec<f32>, E>,
    ) -> Result<Vec<GpuBaffleState>, E> {
        let v2 = |b: &wgpu::Buffer| -> Result<Vec<Vec2>, E> {
            Ok(read(b)?.chunks(2).map(|c| Vec2::new(c[0], c[1])).collect())
        };
        let m2 = |b: &wgpu::Buffer| -> Result<Vec<Mat2>, E> {
            Ok(read(b)?
                .chunks(4)
                .map(|c| Mat2 { xx: c[0], yx: c[1], xy: c[2], yy: c[3] })
                .collect())
        };
        let all = [
            v2(&self.state.displacement)?,
            v2(&self.state.vel)?,
            v2(&self.state.vel_ave)?,
            v2(&self.state.wall_acc)?,
            v2(&self.state.wall_pos)?,
            v2(&self.state.normal)?,
            v2(&self.state.viscous_force)?,
            v2(&self.state.pressure_force)?,
            v2(&self.state.dissipation_force)?,
        ];
        let (h, df) = (m2(&self.state.displacement_gradient)?, m2(&self.state.deformation_rate)?);
        Ok((0..if self.is_coupled() { self.n_tanks } else { 0 })
            .map(|t| {
                let r = t * self.n..(t + 1) * self.n;
                let pick = |k: usize| all[k][r.clone()].to_vec();
                GpuBaffleState {
                    displacement: pick(0),
                    vel: pick(1),
                    vel_ave: pick(2),
                    wall_acc: pick(3),
                    wall_pos: pick(4),
                    normal: pick(5),
                    viscous_force: pick(6),
                    pressure_force: pick(7),
                    dissipation_force: pick(8),
                    displacement_gradient: h[r.clone()].to_vec(),
                    deformation_rate: df[r].to_vec(),
                }
            })
            .collect())
    }

    /// Copies tank t's device state into a CPU tank (for the measurements of docs/method.md §4,
    /// which the host then takes with the CPU path's code).
    pub fn store_into(&self, t: usize, state: &GpuBaffleState, sim: &mut TankSimulation) {
        let Some(b) = sim.baffle.as_mut() else { return };
        let body = &mut b.solid.body;
        body.displacement.clone_from(&state.displacement);
        body.displacement_gradient.clone_from(&state.displacement_gradient);
        body.refresh(&b.solid.reference.pos0);
        body.vel.clone_from(&state.vel);
        body.deformation_rate.clone_from(&state.deformation_rate);
        body.vel_ave.clone_from(&state.vel_ave);
        body.normal.clone_from(&state.normal);
        b.coupling.viscous_force.clone_from(&state.viscous_force);
        b.coupling.pressure_force.clone_from(&state.pressure_force);
        b.coupling.dissipation_force.clone_from(&state.dissipation_force);
        b.actuator.drive = self.actuator.drives[t];
        b.update_active_strain_at(self.actuator.strain_time[t]);
        let range = b.boundary_offset..b.boundary_offset + b.solid.len();
        sim.boundary.pos[range.clone()].copy_from_slice(&state.wall_pos);
        sim.boundary.normal[range.clone()].copy_from_slice(&state.normal);
        sim.boundary.vel[range.clone()].copy_from_slice(&state.vel);
        sim.boundary.acc_ave[range].copy_from_slice(&state.wall_acc);
    }

    /// Bytes of the baffle's buffers.
    pub fn bytes(&self) -> u64 {
        self.bindings().iter().map(|(_, b)| b.size()).sum()
    }
}
