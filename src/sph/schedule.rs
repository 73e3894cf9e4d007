//! The CPU executor of the schedule: one advection step of one tank, walking the stages that
//! [`crate::schedule::STAGES`] declares (docs/method.md §3.2) and mapping each to its function.
//! Reads like the physics: the baffle's view, cells and neighbours, density, correction, prior
//! forces, then the acoustic sub-steps; the base clock and the guards close the step.

use std::time::Instant;

use crate::schedule::{self, StageId, Visit};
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

    /// Adds `other`'s seconds and calls to these (several tanks' timings as one).
    pub fn absorb(&mut self, other: &PassTimings) {
        for (entry, more) in self.passes.iter_mut().zip(&other.passes) {
            debug_assert_eq!(entry.0, more.0, "timings list the passes in one order");
            entry.1 += more.1;
            entry.2 += more.2;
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

/// One advection step `Dt` of one tank: the CPU executor of the schedule's declaration
/// ([`crate::schedule::STAGES`]), each stage mapped to its function. Returns the first guard
/// trip, if any (binning and neighbour search stop the step where they trip).
pub fn advection_step(
    sim: &mut TankSimulation,
    mut timings: Option<&mut PassTimings>,
) -> Option<Trip> {
    let params = sim.params;
    let kernel = params.kernel();
    let body_acceleration = params.body_acceleration(sim.time());
    let coupled = sim.baffle.is_some();
    let TankSimulation { grid, fluid, boundary, baffle, scratch, .. } = sim;
    let grid = *grid;
    let dt = params.acoustic_dt;

    for Visit { stage, acoustic } in schedule::sequence(params.acoustic_steps, coupled) {
        scratch.trace.visit(stage);
        let trip = timed(&mut timings, stage.name(), || match stage.id {
            // The active strain for the current command and control time.
            StageId::ActiveStrain => {
                if let Some(b) = baffle.as_mut() {
                    b.update_active_strain();
                }
                None
            }
            // The baffle as the fluid sees it during this step: positions, normals n = R(F) n0.
            StageId::SolidNormal => {
                let b = baffle.as_mut().expect("a baffle stage runs with the baffle");
                b.solid.update_normals();
                let range = b.boundary_offset..b.boundary_offset + b.solid.len();
                boundary.pos[range.clone()].copy_from_slice(&b.solid.body.pos);
                boundary.normal[range].copy_from_slice(&b.solid.body.normal);
                None
            }
            // Cell-linked lists: fluid sorted and reordered by cell, boundary sorted.
            StageId::CellBinning => {
                let outside = cell_binning(&grid, &fluid.pos, &mut scratch.fluid_cells);
                reorder_fluid(fluid, &mut scratch.spare, &scratch.fluid_cells.sorted);
                // After the reorder, the particles of cell c are cell_start[c]..cell_start[c+1].
                for (k, s) in scratch.fluid_cells.sorted.iter_mut().enumerate() {
                    *s = k as u32;
                }
                cell_binning(&grid, &boundary.pos, &mut scratch.boundary_cells);
                outside.map(|i| {
                    // The reorder moved particle indices: report the offender by its position.
                    let particle =
                        fluid.pos.iter().position(|p| grid.coords(*p).is_none()).unwrap_or(i);
                    Trip::LeftDomain { particle, position: Some(fluid.pos[particle]) }
                })
            }
            // Neighbour lists with the pair kernels, frozen for this advection step: fluid–fluid,
            // fluid–boundary and baffle–fluid (the same pairs seen from the baffle).
            StageId::NeighborSearch => {
                let fluid_candidates =
                    CellIndexed { pos: &fluid.pos, cells: &scratch.fluid_cells, same_set: true };
                let inner = neighbor_search(
                    &grid,
                    &kernel,
                    &fluid.pos,
                    &fluid_candidates,
                    &mut scratch.inner,
                );
                let boundary_candidates = CellIndexed {
                    pos: &boundary.pos,
                    cells: &scratch.boundary_cells,
                    same_set: false,
                };
                let contact = neighbor_search(
                    &grid,
                    &kernel,
                    &fluid.pos,
                    &boundary_candidates,
                    &mut scratch.contact,
                );
                let fsi = baffle.as_mut().and_then(|b| {
                    let from_baffle = CellIndexed { same_set: false, ..fluid_candidates };
                    let range = b.boundary_offset..b.boundary_offset + b.solid.len();
                    let lists = &mut b.coupling.fluid_neighbors;
                    neighbor_search(&grid, &kernel, &boundary.pos[range], &from_baffle, lists)
                        .map(|(i, n)| (i, n, lists.capacity))
                });
                inner
                    .map(|(i, n)| (i, n, scratch.inner.capacity))
                    .or(contact.map(|(i, n)| (i, n, scratch.contact.capacity)))
                    .or(fsi)
                    .map(|(particle, count, capacity)| Trip::NeighborOverflow {
                        particle,
                        count: Some(count),
                        capacity: Some(capacity),
                    })
            }
            // Density re-initialisation, kernel correction, viscous + body forces on the fluid
            // and (equal and opposite) on the baffle.
            StageId::DensitySummation => {
                density_summation(&params, fluid, boundary, &scratch.inner, &scratch.contact);
                None
            }
            StageId::KernelCorrection => {
                kernel_correction(fluid, boundary, &scratch.inner, &scratch.contact);
                None
            }
            StageId::ViscousForce => {
                let (inner, contact) = (&scratch.inner, &scratch.contact);
                viscous_force(&params, body_acceleration, fluid, boundary, inner, contact);
                None
            }
            StageId::FsiViscousForce => {
                let b = baffle.as_mut().expect("a baffle stage runs with the baffle");
                fsi_viscous_force(&params, fluid, boundary, b);
                None
            }
            // The acoustic sub-steps cover Dt exactly; the baffle sub-cycles inside each, between
            // the fluid's halves.
            StageId::AcousticFirstHalf => {
                acoustic_first_half(&params, dt, fluid, boundary, &scratch.inner, &scratch.contact);
                None
            }
            StageId::FsiPressureForce => {
                let b = baffle.as_mut().expect("a baffle stage runs with the baffle");
                fsi_pressure_force(&params, fluid, boundary, b);
                None
            }
            // The baffle moves over the same interval the fluid drifts over in its second half,
            // so the fluid's continuity sees the baffle velocity of this step, not the last one.
            StageId::SolidSubCycle => {
                let b = baffle.as_mut().expect("a baffle stage runs with the baffle");
                let offset = acoustic.unwrap_or(0) as f64 * dt as f64;
                solid_sub_cycle(b, boundary, dt, offset, body_acceleration);
                None
            }
            StageId::AcousticSecondHalf => {
                let (inner, contact) = (&scratch.inner, &scratch.contact);
                acoustic_second_half(&params, dt, fluid, boundary, inner, contact);
                None
            }
            StageId::FsiDissipationForce => {
                let b = baffle.as_mut().expect("a baffle stage runs with the baffle");
                fsi_dissipation_force(&params, fluid, boundary, b);
                None
            }
            // The base moves on with the command it held; the control clock advances.
            StageId::BaseClock => {
                let b = baffle.as_mut().expect("a baffle stage runs with the baffle");
                b.actuator.drive.advance(params.advection_dt as f64);
                None
            }
            StageId::Guards => guards(fluid, params.u_ref).or_else(|| {
                baffle
                    .as_ref()
                    .filter(|b| !b.solid.is_finite())
                    .map(|_| Trip::BaffleNonFinite { particle: None })
            }),
        });
        if trip.is_some() {
            return trip;
        }
    }
    None
}
