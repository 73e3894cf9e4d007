//! What a batch binds: the buffer table of `shaders/common.wgsl`'s bindings, the bind groups of
//! every entry point for each set of the reordered fields (ping-pong, `GpuBatch::fluid_set`),
//! and the entry points and fields a batch reads through them.

use std::collections::HashMap;

use super::{GpuBatch, GpuBoundary, GpuFluid, GpuRuntime, GpuScratch};
use crate::gpu::baffle::GpuBaffle;
use crate::gpu::layout::GpuTankParams;
use crate::gpu::pipelines::{WgEntry, LAST_BINDING, TANK_PARAMS_BINDING};

/// The fluid, wall and scratch buffers in the binding order of `shaders/common.wgsl`
/// (bindings 0..33; the baffle's follow, see `GpuBaffle::bindings`).
pub(super) fn bound_buffers<'a>(
    f: &'a GpuFluid,
    b: &'a GpuBoundary,
    s: &'a GpuScratch,
) -> [&'a wgpu::Buffer; 33] {
    [
        &s.params,
        &s.tank_table,
        &f.particle_tank,
        &f.pos,
        &f.vel,
        &f.rho,
        &f.p,
        &f.drho_dt,
        &f.force,
        &f.force_prior,
        &f.correction,
        &f.volume,
        &f.pos_frozen,
        &s.cell_of,
        &s.cell_start,
        &s.cell_count,
        &s.sorted,
        &s.spare_pos,
        &s.spare_vel,
        &s.spare_rho,
        &s.spare_p,
        &s.spare_drho_dt,
        &s.spare_force,
        &b.pos,
        &b.normal,
        &b.vel,
        &b.acc_ave,
        &b.volume,
        &b.cell_start,
        &b.sorted,
        &s.guard,
        &s.probe,
        &s.probe_points,
    ]
}

/// The bindings of the fields the cell binning reorders and of their spare twins: pos, vel, ρ,
/// p, Dρ and force (`shaders/common.wgsl`).
const REORDERED_BINDINGS: [(usize, usize); 6] =
    [(3, 17), (4, 18), (5, 19), (6, 20), (7, 21), (8, 22)];

/// The reordered fields of the set that holds the state (see `GpuBatch::fluid_set`).
#[derive(Debug, Clone, Copy)]
pub struct FluidFields<'a> {
    pub pos: &'a wgpu::Buffer,
    pub vel: &'a wgpu::Buffer,
    pub rho: &'a wgpu::Buffer,
    pub p: &'a wgpu::Buffer,
    pub drho_dt: &'a wgpu::Buffer,
    pub force: &'a wgpu::Buffer,
}

/// The frozen pairs with their bindings in `shaders/common.wgsl` (after the baffle's).
pub(super) fn pair_buffers(s: &GpuScratch) -> [(u32, &wgpu::Buffer); 3] {
    [(62, &s.inner_pairs), (63, &s.contact_pairs), (64, &s.pair_count)]
}

/// The bind groups of every entry point with the reordered fields' set `set` bound as the
/// fields (bindings 3..9) and the other set as their reorder target (`spare_*`, 17..23).
pub(super) fn bind_groups(
    runtime: &GpuRuntime,
    (f, b, baffle, s): (&GpuFluid, &GpuBoundary, &GpuBaffle, &GpuScratch),
    n_tanks: usize,
    set: usize,
    solid_sub_cycle: Option<&WgEntry>,
) -> HashMap<&'static str, wgpu::BindGroup> {
    let fluid = bound_buffers(f, b, s);
    let mut table: Vec<Option<&wgpu::Buffer>> = vec![None; LAST_BINDING as usize + 1];
    for (k, buf) in fluid.into_iter().enumerate() {
        table[k] = Some(buf);
    }
    if set == 1 {
        for (field, spare) in REORDERED_BINDINGS {
            table.swap(field, spare);
        }
    }
    // One step slot of the step table, the rest reached by dynamic offsets.
    let slot = wgpu::BufferBinding {
        buffer: &s.tank_table,
        offset: 0,
        size: wgpu::BufferSize::new((n_tanks * std::mem::size_of::<GpuTankParams>()) as u64),
    };
    for (k, buf) in baffle.bindings() {
        table[k as usize] = Some(buf);
    }
    for (k, buf) in pair_buffers(s) {
        table[k as usize] = Some(buf);
    }
    runtime
        .passes
        .entries()
        .map(|(name, entry)| {
            let entry = match (name, solid_sub_cycle) {
                ("solid_sub_cycle", Some(batch_own)) => batch_own,
                _ => entry,
            };
            let group = entry_bind_group(&runtime.ctx.device, name, entry, |k| {
                if k == TANK_PARAMS_BINDING {
                    Some(wgpu::BindingResource::Buffer(slot.clone()))
                } else {
                    table[k as usize].map(|b| b.as_entire_binding())
                }
            });
            (name, group)
        })
        .collect()
}

/// The bind group of `entry` (labelled `name`), each of its bindings bound to what `resource`
/// gives for it; panics on a binding it has nothing for.
pub(crate) fn entry_bind_group<'a>(
    device: &wgpu::Device,
    name: &str,
    entry: &WgEntry,
    resource: impl Fn(u32) -> Option<wgpu::BindingResource<'a>>,
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = entry
        .bindings
        .iter()
        .map(|&k| wgpu::BindGroupEntry {
            binding: k,
            resource: resource(k).unwrap_or_else(|| panic!("{name}: no buffer for binding {k}")),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(name),
        layout: &entry.bind_group_layout,
        entries: &entries,
    })
}

impl GpuBatch {
    /// An entry point's pipeline (the solid sub-cycle: this batch's).
    pub(super) fn entry(&self, name: &str) -> &WgEntry {
        match (name, &self.solid_sub_cycle) {
            ("solid_sub_cycle", Some(own)) => own,
            _ => self.runtime.passes.entry(name),
        }
    }

    /// The buffers that hold the reordered fields now (after every binding encoded so far).
    pub fn fluid_fields(&self) -> FluidFields<'_> {
        let (f, s) = (&self.fluid, &self.scratch);
        match self.fluid_set.get() {
            0 => FluidFields {
                pos: &f.pos,
                vel: &f.vel,
                rho: &f.rho,
                p: &f.p,
                drho_dt: &f.drho_dt,
                force: &f.force,
            },
            _ => FluidFields {
                pos: &s.spare_pos,
                vel: &s.spare_vel,
                rho: &s.spare_rho,
                p: &s.spare_p,
                drho_dt: &s.spare_drho_dt,
                force: &s.spare_force,
            },
        }
    }
}
