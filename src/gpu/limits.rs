//! Device limits, checked before a batch allocates anything: the bytes of every buffer a batch
//! of N tanks creates, against the adapter's limits on one storage binding
//! (`max_storage_buffer_binding_size`, 128 MiB on lavapipe) and on one buffer
//! (`max_buffer_size`), and the workgroups of every dispatch against the adapter's grid
//! (`max_compute_workgroups_per_dimension`). A batch that does not fit is refused with the
//! largest N that does; a baffle with more particles per tank than the solid sub-cycle's one
//! workgroup holds (one thread and 48 bytes of workgroup memory a particle) is refused whatever
//! N; and
//! the total device memory of a batch is known before it exists.
//!
//! [`BatchShape::buffers`] lists what [`super::GpuBatch::new`] and [`super::baffle::GpuBaffle`]
//! allocate, buffer by buffer; `tests/gpu_limits.rs` checks the list against a real batch, so the
//! two cannot drift apart unnoticed.

use crate::gpu::batch::{
    cell_count_words, tank_slot_stride, GUARD_WORDS, MAX_STEPS_PER_SUBMISSION, SCAN_BLOCK,
    WORKGROUP_SIZE,
};
use crate::gpu::layout::{GpuParams, GpuSolidNeighbor};
use crate::gpu::shaders::solid_capacity;
use crate::probes::ProbeLayout;
use crate::solid::passes::solid_reference::SOLID_NEIGHBOR_CAPACITY;
use crate::sph::baffle::FSI_NEIGHBOR_CAPACITY;
use crate::sph::simulation::{TankSimulation, FLUID_NEIGHBOR_CAPACITY};

use super::{GpuError, GpuRuntime};

/// `tanks` copies of `case` for one batch, refused before all but the first are built (and
/// before anything is allocated on the device) when they do not fit the adapter's limits.
pub fn build_batch_tanks(
    runtime: &GpuRuntime,
    case: &crate::case::Case,
    tanks: usize,
    probe_layout: &ProbeLayout,
    steps_per_submission: usize,
) -> Result<Vec<TankSimulation>, GpuError> {
    if tanks == 0 {
        return Err(GpuError::Batch("a batch needs a tank".into()));
    }
    let first = TankSimulation::new(case);
    let limits = runtime.ctx.device.limits();
    BatchShape::of(std::slice::from_ref(&first), probe_layout, steps_per_submission)
        .with_tanks(tanks)
        .check(&limits)?;
    let mut sims = Vec::with_capacity(tanks);
    sims.push(first);
    sims.extend((1..tanks).map(|_| TankSimulation::new(case)));
    Ok(sims)
}

/// The refusal of a baffle of `particles` per tank that the solid sub-cycle's workgroup does not
/// hold on a device with `limits`.
pub fn baffle_too_large(particles: usize, limits: &wgpu::Limits) -> GpuError {
    GpuError::BaffleTooLarge {
        particles,
        capacity: solid_capacity(limits),
        threads: limits.max_compute_invocations_per_workgroup,
        workgroup_bytes: limits.max_compute_workgroup_storage_size,
    }
}

/// What sizes a batch's buffers: its tanks and the parts they share.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchShape {
    pub tanks: usize,
    /// Fluid particles of all tanks, and of the largest tank (to scale to other N).
    pub fluid: usize,
    pub fluid_per_tank_max: usize,
    /// Wall particles (stored once).
    pub walls: usize,
    pub cells_per_tank: usize,
    /// Boundary neighbours a fluid particle's contact list holds
    /// (`sph::simulation::contact_capacity`).
    pub contact_capacity: usize,
    /// Particles of one tank's coupled baffle (0 without one).
    pub baffle_per_tank: usize,
    /// Base-motion table entries per advection step (acoustic steps × solid sub-steps).
    pub base_entries_per_step: usize,
    pub steps_per_submission: usize,
    pub gauges: usize,
    pub velocity_probes: usize,
    /// Particle rows of the baffle and deformation probes (0 without a coupled baffle).
    pub baffle_rows: usize,
    pub deformation_probes: usize,
}

/// Bytes of one storage buffer as `storage_buffer` rounds them (never empty, whole words).
fn rounded(bytes: usize) -> u64 {
    (bytes as u64).max(16).next_multiple_of(4)
}

impl BatchShape {
    /// The shape of a batch of `sims`, `steps_per_submission` advection steps per submission.
    pub fn of(
        sims: &[TankSimulation],
        probe_layout: &ProbeLayout,
        steps_per_submission: usize,
    ) -> Self {
        let first = &sims[0];
        let baffle = first.baffle.as_ref();
        let fluid_per_tank_max = sims.iter().map(|s| s.fluid.len()).max().unwrap_or(0);
        Self {
            tanks: sims.len(),
            fluid: sims.iter().map(|s| s.fluid.len()).sum(),
            fluid_per_tank_max,
            walls: baffle.map_or(first.boundary.len(), |b| b.boundary_offset),
            cells_per_tank: first.grid.cells(),
            contact_capacity: first.scratch.contact.capacity,
            baffle_per_tank: baffle.map_or(0, |b| b.solid.len()),
            base_entries_per_step: baffle
                .map_or(0, |b| first.params.acoustic_steps as usize * b.sub_steps as usize),
            steps_per_submission: steps_per_submission.clamp(1, MAX_STEPS_PER_SUBMISSION),
            gauges: probe_layout.gauges.len(),
            velocity_probes: probe_layout.velocity.len(),
            baffle_rows: baffle.map_or(0, |b| b.rows().0.len()),
            deformation_probes: baffle.map_or(0, |_| probe_layout.deformation.len()),
        }
    }

    /// The same batch with `tanks` copies of its largest tank.
    pub fn with_tanks(&self, tanks: usize) -> Self {
        Self { tanks, fluid: tanks * self.fluid_per_tank_max, ..self.clone() }
    }

    /// Every buffer the batch allocates, with its bytes.
    pub fn buffers(&self) -> Vec<(&'static str, u64)> {
        let (n, nf, nw, cells) = (self.tanks, self.fluid, self.walls, self.cells_per_tank);
        let nb = self.baffle_per_tank;
        let all_b = nb * n;
        let (f32s, vec2s, mat2s) = (|k: usize| k * 4, |k: usize| k * 8, |k: usize| k * 16);
        let baffle_words = match nb {
            0 => 0,
            _ => 4 + self.baffle_rows + self.deformation_probes,
        };
        let probe_words = self.gauges + 2 * self.velocity_probes + 2 + baffle_words;
        let mut out: Vec<(&'static str, u64)> = Vec::new();
        let mut add = |name, bytes: usize| out.push((name, rounded(bytes)));
        // Fluid (GpuFluid) and its reordering scratch.
        for name in ["particle_tank", "rho", "p", "drho_dt", "volume", "cell_of", "sorted"] {
            add(name, f32s(nf));
        }
        for name in ["spare_rho", "spare_p", "spare_drho_dt"] {
            add(name, f32s(nf));
        }
        for name in ["pos", "vel", "force", "force_prior", "pos_frozen"] {
            add(name, vec2s(nf));
        }
        for name in ["spare_pos", "spare_vel", "spare_force"] {
            add(name, vec2s(nf));
        }
        add("correction", mat2s(nf));
        // The frozen pairs of an advection step.
        add("inner_pairs", f32s(nf * FLUID_NEIGHBOR_CAPACITY));
        add("contact_pairs", f32s(nf * self.contact_capacity));
        add("pair_count", vec2s(nf));
        // Walls, stored once.
        for name in ["boundary_pos", "boundary_normal", "boundary_vel", "boundary_acc_ave"] {
            add(name, vec2s(nw));
        }
        add("boundary_volume", f32s(nw));
        add("boundary_sorted", f32s(nw));
        add("boundary_cell_start", f32s(cells + 1));
        // Per-tank tables and blocks.
        add("tank_table", self.steps_per_submission * tank_slot_stride(n));
        add("cell_start", f32s(n * cells + 1));
        add("cell_count", f32s(cell_count_words(n, cells)));
        add("guard", f32s(n * GUARD_WORDS));
        add("probe", f32s(n * probe_words));
        add("probe_points", vec2s(self.gauges + self.velocity_probes));
        // The baffle of every tank (GpuBaffle), its reference shared.
        for name in [
            "baffle_displacement",
            "baffle_vel",
            "baffle_vel_ave",
            "baffle_wall_acc",
            "baffle_wall_pos",
            "baffle_normal",
            "baffle_viscous_force",
            "baffle_pressure_force",
            "baffle_dissipation_force",
        ] {
            add(name, vec2s(all_b));
        }
        for name in ["baffle_displacement_gradient", "baffle_deformation_rate"] {
            add(name, mat2s(all_b));
        }
        add("baffle_sorted", f32s(all_b));
        add("baffle_cell_of", f32s(all_b));
        add("fsi_pairs", f32s(all_b * FSI_NEIGHBOR_CAPACITY));
        add("fsi_count", f32s(all_b));
        add("baffle_pos0", vec2s(nb));
        add("baffle_normal0", vec2s(nb));
        add("baffle_gradient0", mat2s(nb * SOLID_NEIGHBOR_CAPACITY));
        add("baffle_constrained", f32s(nb));
        add(
            "baffle_neighbors",
            nb * SOLID_NEIGHBOR_CAPACITY * std::mem::size_of::<GpuSolidNeighbor>(),
        );
        add("baffle_neighbor_count", f32s(nb));
        add("baffle_cell_range", vec2s(n * cells));
        add("baffle_clock", f32s(n));
        add("base_table", vec2s(self.steps_per_submission * n * self.base_entries_per_step));
        add("baffle_active_profile", vec2s(nb));
        add("active_table", 16 * self.steps_per_submission * n);
        let row_table = if nb == 0 { 0 } else { 2 + nb + self.deformation_probes };
        add("baffle_row", f32s(row_table));
        // The uniform block, not a storage binding.
        out.push(("params", std::mem::size_of::<GpuParams>() as u64));
        out
    }

    /// Device memory of all buffers (bytes).
    pub fn total_bytes(&self) -> u64 {
        self.buffers().iter().map(|(_, b)| b).sum()
    }

    /// The largest storage buffer: its name and bytes.
    pub fn largest_storage_buffer(&self) -> (&'static str, u64) {
        self.buffers()
            .into_iter()
            .filter(|(name, _)| *name != "params")
            .max_by_key(|(_, b)| *b)
            .expect("a batch has buffers")
    }

    /// The first dispatch of the batch whose workgroups do not fit the adapter's grid: its
    /// passes and the workgroups they need. Per-tank passes (cell binning's scan, the solid
    /// sub-cycle, the probes) put one workgroup per tank in one dimension (the scan its blocks of
    /// a tank's cells in the other); per-item passes spread
    /// theirs over rows of at most the per-dimension limit (`workgroup_grid`).
    pub fn dispatch_too_large(&self, limits: &wgpu::Limits) -> Option<(&'static str, u64)> {
        let max = limits.max_compute_workgroups_per_dimension as u64;
        let per_item = |items: usize| (items as u64).div_ceil(WORKGROUP_SIZE as u64);
        let checks = [
            ("the per-tank passes", self.tanks as u64, max),
            ("the cell scan", self.cells_per_tank.div_ceil(SCAN_BLOCK) as u64, max),
            ("the per-particle passes", per_item(self.fluid), max * max),
            ("the per-cell passes", per_item(self.tanks * self.cells_per_tank), max * max),
            (
                "the per-baffle-particle passes",
                per_item(self.tanks * self.baffle_per_tank),
                max * max,
            ),
        ];
        let index_limit = u32::MAX as u64;
        checks
            .into_iter()
            .find(|&(_, groups, limit)| {
                groups > limit || groups * WORKGROUP_SIZE as u64 > index_limit
            })
            .map(|(what, groups, _)| (what, groups))
    }

    /// Whether every storage buffer and every dispatch fits the limits.
    fn fits(&self, limits: &wgpu::Limits) -> bool {
        let limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        self.largest_storage_buffer().1 <= limit && self.dispatch_too_large(limits).is_none()
    }

    /// The most tanks like this batch's largest that fit (0 when not even one does).
    pub fn largest_batch(&self, limits: &wgpu::Limits) -> usize {
        if !self.with_tanks(1).fits(limits) {
            return 0;
        }
        // Buffer sizes grow with N: double, then bisect.
        let (mut lo, mut hi) = (1usize, 2usize);
        while self.with_tanks(hi).fits(limits) {
            lo = hi;
            hi *= 2;
            if hi > 1 << 24 {
                return lo;
            }
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if self.with_tanks(mid).fits(limits) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// `Ok(total device bytes)` when the batch fits `limits`; otherwise a refusal that names the
    /// buffer (or the dispatch), its size, the limit and the largest number of tanks that fits.
    pub fn check(&self, limits: &wgpu::Limits) -> Result<u64, GpuError> {
        if self.baffle_per_tank > solid_capacity(limits) as usize {
            return Err(baffle_too_large(self.baffle_per_tank, limits));
        }
        if self.fits(limits) {
            return Ok(self.total_bytes());
        }
        let buffer_limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        let buffers_fit = self.largest_storage_buffer().1 <= buffer_limit;
        if let (true, Some((passes, workgroups))) = (buffers_fit, self.dispatch_too_large(limits)) {
            return Err(GpuError::TooManyWorkgroups {
                tanks: self.tanks,
                passes,
                workgroups,
                limit: limits.max_compute_workgroups_per_dimension,
                largest: self.largest_batch(limits),
            });
        }
        let (buffer, bytes) = self.largest_storage_buffer();
        Err(GpuError::DoesNotFit {
            tanks: self.tanks,
            buffer,
            bytes,
            limit: limits.max_storage_buffer_binding_size.min(limits.max_buffer_size),
            largest: self.largest_batch(limits),
            steps_per_submission: self.steps_per_submission,
        })
    }
}
