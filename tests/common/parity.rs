//! What the parity tests share: the CPU's binning and search as the device runs them, fields
//! flattened for comparison, and the relative gap a tolerance bounds.

use slosh::math::{Mat2, Vec2};
use slosh::sph::passes::cell_binning::{cell_binning, reorder_fluid};
use slosh::sph::passes::neighbor_search::{neighbor_search, CellIndexed};
use slosh::sph::simulation::TankSimulation;
use slosh::sph::state::FluidParticles;

/// Steps 1–2 of the CPU schedule: cells, the fluid reordered by cell, the fluid–fluid and
/// fluid–boundary lists and, with a coupled baffle, the baffle–fluid lists; none may overflow.
/// Returns the order the reorder applied.
pub fn cpu_bin_and_search(sim: &mut TankSimulation) -> Vec<u32> {
    let kernel = sim.params.kernel();
    let TankSimulation { grid, fluid, boundary, baffle, scratch, .. } = sim;
    cell_binning(grid, &fluid.pos, &mut scratch.fluid_cells);
    let order = scratch.fluid_cells.sorted.clone();
    reorder_fluid(fluid, &mut scratch.spare, &scratch.fluid_cells.sorted);
    for (k, s) in scratch.fluid_cells.sorted.iter_mut().enumerate() {
        *s = k as u32;
    }
    cell_binning(grid, &boundary.pos, &mut scratch.boundary_cells);
    let fc = CellIndexed { pos: &fluid.pos, cells: &scratch.fluid_cells, same_set: true };
    assert_eq!(neighbor_search(grid, &kernel, &fluid.pos, &fc, &mut scratch.inner), None);
    let bc = CellIndexed { pos: &boundary.pos, cells: &scratch.boundary_cells, same_set: false };
    assert_eq!(neighbor_search(grid, &kernel, &fluid.pos, &bc, &mut scratch.contact), None);
    if let Some(b) = baffle.as_mut() {
        let from_baffle = CellIndexed { same_set: false, ..fc };
        let range = b.boundary_offset..b.boundary_offset + b.solid.len();
        let lists = &mut b.coupling.fluid_neighbors;
        let pos = &boundary.pos[range];
        assert_eq!(neighbor_search(grid, &kernel, pos, &from_baffle, lists), None);
    }
    order
}

/// Largest |gpu - cpu| over the largest |cpu| (relative to the field's scale).
pub fn rel_err(gpu: &[f32], cpu: &[f32]) -> f32 {
    assert_eq!(gpu.len(), cpu.len());
    let scale = cpu.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(f32::MIN_POSITIVE);
    gpu.iter().zip(cpu).fold(0.0f32, |m, (g, c)| m.max((g - c).abs())) / scale
}

pub fn flat2(v: &[Vec2]) -> Vec<f32> {
    v.iter().flat_map(|x| [x.x, x.y]).collect()
}

pub fn flat4(v: &[Mat2]) -> Vec<f32> {
    v.iter().flat_map(|m| [m.xx, m.xy, m.yx, m.yy]).collect()
}

/// The named field of a fluid state, flattened.
pub fn fluid_field(f: &FluidParticles, name: &str) -> Vec<f32> {
    match name {
        "pos" => flat2(&f.pos),
        "vel" => flat2(&f.vel),
        "rho" => f.rho.clone(),
        "p" => f.p.clone(),
        "drho_dt" => f.drho_dt.clone(),
        "force" => flat2(&f.force),
        "force_prior" => flat2(&f.force_prior),
        "correction" => flat4(&f.correction),
        "volume" => f.volume.clone(),
        other => panic!("no fluid field {other}"),
    }
}
