//! The schedule: the passes of one advection step in order (SPEC §3.2), the one place that lists
//! them. Reads like the physics: rebuild cells and neighbours, density, correction, prior forces,
//! then the acoustic sub-steps; the guards close the step.

use std::time::Instant;

use crate::sph::passes::acoustic_first_half::acoustic_first_half;
use crate::sph::passes::acoustic_second_half::acoustic_second_half;
use crate::sph::passes::cell_binning::{cell_binning, reorder_fluid};
use crate::sph::passes::density_summation::density_summation;
use crate::sph::passes::fsi_dissipation_force::fsi_dissipation_force;
use crate::sph::passes::fsi_pressure_force::fsi_pressure_force;
use crate::sph::passes::fsi_viscous_force::fsi_viscous_force;
use crate::sph::passes::guards::{guards, Trip};
use crate::sph::passes::kernel_correction::kernel_correction;
use crate::sph::passes::neighbor_search::{neighbor_search, CellIndexed};
use crate::sph::passes::solid_sub_cycle::solid_sub_cycle;
use crate::sph::passes::viscous_force::viscous_force;
use crate::sph::passes::PASS_NAMES;
use crate::sph::simulation::TankSimulation;

/// Accumulated wall time per pass (for `slosh bench`).
#[derive(Debug, Clone, Default)]
pub struct PassTimings {
    /// `(pass name, total seconds, calls)` in schedule order.
    pub passes: Vec<(&'static str, f64, u64)>,
}

impl PassTimings {
    pub fn new() -> Self {
        Self { passes: PASS_NAMES.iter().map(|&n| (n, 0.0, 0)).collect() }
    }

    fn add(&mut self, name: &'static str, seconds: f64) {
        if let Some(entry) = self.passes.iter_mut().find(|e| e.0 == name) {
            entry.1 += seconds;
            entry.2 += 1;
        }
    }

    /// Mean seconds per call of each pass that ran.
    pub fn per_call(&self) -> Vec<(&'static str, f64)> {
        self.passes.iter().filter(|p| p.2 > 0).map(|&(n, s, c)| (n, s / c as f64)).collect()
    }
}

/// Runs `f` and adds its wall time to `timings` under `name`.
#[inline(always)]
fn timed<R>(
    timings: &mut Option<&mut PassTimings>,
    name: &'static str,
    f: impl FnOnce() -> R,
) -> R {
    match timings {
        Some(t) => {
            let start = Instant::now();
            let r = f();
            t.add(name, start.elapsed().as_secs_f64());
            r
        }
        None => f(),
    }
}

/// One advection step `Dt` of one tank. Returns the first guard trip, if any.
pub fn advection_step(
    sim: &mut TankSimulation,
    mut timings: Option<&mut PassTimings>,
) -> Option<Trip> {
    let params = sim.params;
    let kernel = params.kernel();
    let body_acceleration = params.body_acceleration(sim.time());
    let TankSimulation { grid, fluid, boundary, baffle, scratch, .. } = sim;
    let grid = *grid;

    // 0. The baffle as the fluid sees it during this step: positions, normals n = R(F) n0, and
    //    the active strain for the current command.
    if let Some(b) = baffle.as_mut() {
        b.solid.update_normals();
        b.update_active_strain();
        let range = b.boundary_offset..b.boundary_offset + b.solid.len();
        boundary.pos[range.clone()].copy_from_slice(&b.solid.body.pos);
        boundary.normal[range].copy_from_slice(&b.solid.body.normal);
    }

    // 1. Cell-linked lists: fluid sorted and reordered by cell, boundary sorted.
    let outside = timed(&mut timings, "cell_binning", || {
        let outside = cell_binning(&grid, &fluid.pos, &mut scratch.fluid_cells);
        reorder_fluid(fluid, &mut scratch.spare, &scratch.fluid_cells.sorted);
        // After the reorder, the particles of cell c are simply cell_start[c]..cell_start[c+1].
        for (k, s) in scratch.fluid_cells.sorted.iter_mut().enumerate() {
            *s = k as u32;
        }
        cell_binning(&grid, &boundary.pos, &mut scratch.boundary_cells);
        outside
    });
    if let Some(i) = outside {
        // The reorder moved particle indices: report the offender by its position.
        let particle = fluid.pos.iter().position(|p| grid.coords(*p).is_none()).unwrap_or(i);
        return Some(Trip::LeftDomain { particle, position: fluid.pos[particle] });
    }

    // 2. Neighbour lists with the pair kernels, frozen for this advection step: fluid–fluid,
    //    fluid–boundary and baffle–fluid (the same pairs seen from the baffle).
    let overflow = timed(&mut timings, "neighbor_search", || {
        let fluid_candidates =
            CellIndexed { pos: &fluid.pos, cells: &scratch.fluid_cells, same_set: true };
        let inner =
            neighbor_search(&grid, &kernel, &fluid.pos, &fluid_candidates, &mut scratch.inner);
        let boundary_candidates =
            CellIndexed { pos: &boundary.pos, cells: &scratch.boundary_cells, same_set: false };
        let contact =
            neighbor_search(&grid, &kernel, &fluid.pos, &boundary_candidates, &mut scratch.contact);
        let fsi = baffle.as_mut().and_then(|b| {
            let from_baffle = CellIndexed { same_set: false, ..fluid_candidates };
            let range = b.boundary_offset..b.boundary_offset + b.solid.len();
            let lists = &mut b.fluid_neighbors;
            neighbor_search(&grid, &kernel, &boundary.pos[range], &from_baffle, lists)
                .map(|(i, n)| (i, n, lists.capacity))
        });
        inner
            .map(|(i, n)| (i, n, scratch.inner.capacity))
            .or(contact.map(|(i, n)| (i, n, scratch.contact.capacity)))
            .or(fsi)
    });
    if let Some((particle, count, capacity)) = overflow {
        return Some(Trip::NeighborOverflow { particle, count, capacity });
    }
    let (inner, contact) = (&scratch.inner, &scratch.contact);

    // 3. Density re-initialisation, 4. kernel correction, 5. viscous + body forces, on the fluid
    //    and (equal and opposite) on the baffle.
    timed(&mut timings, "density_summation", || {
        density_summation(&params, fluid, boundary, inner, contact)
    });
    timed(&mut timings, "kernel_correction", || kernel_correction(fluid, boundary, inner, contact));
    timed(&mut timings, "viscous_force", || {
        viscous_force(&params, body_acceleration, fluid, boundary, inner, contact)
    });
    if let Some(b) = baffle.as_mut() {
        timed(&mut timings, "fsi_viscous_force", || fsi_viscous_force(&params, fluid, boundary, b));
    }

    // 6. Acoustic sub-steps covering Dt exactly; the baffle sub-cycles inside each, between the
    //    fluid's halves.
    let dt = params.acoustic_dt;
    for k in 0..params.acoustic_steps {
        timed(&mut timings, "acoustic_first_half", || {
            acoustic_first_half(&params, dt, fluid, boundary, inner, contact)
        });
        // The baffle moves over the same interval the fluid drifts over in its second half, so
        // the fluid's continuity sees the baffle velocity of this step, not the last one.
        if let Some(b) = baffle.as_mut() {
            timed(&mut timings, "fsi_pressure_force", || {
                fsi_pressure_force(&params, fluid, boundary, b)
            });
            let offset = k as f64 * dt as f64;
            timed(&mut timings, "solid_sub_cycle", || {
                solid_sub_cycle(b, boundary, dt, offset, body_acceleration)
            });
        }
        timed(&mut timings, "acoustic_second_half", || {
            acoustic_second_half(&params, dt, fluid, boundary, inner, contact)
        });
        if let Some(b) = baffle.as_mut() {
            timed(&mut timings, "fsi_dissipation_force", || {
                fsi_dissipation_force(&params, fluid, boundary, b)
            });
        }
    }

    // 7. The base moves on with the command it held; the control clock advances.
    if let Some(b) = baffle.as_mut() {
        b.base_displacement += b.base_velocity() * params.advection_dt as f64;
        b.control_time += params.advection_dt as f64;
    }

    // 8. Guards.
    timed(&mut timings, "guards", || {
        guards(fluid, params.u_ref).or_else(|| {
            baffle.as_ref().filter(|b| !b.solid.is_finite()).map(|_| Trip::BaffleNonFinite)
        })
    })
}
