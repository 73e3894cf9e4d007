//! One tank: its parameters, state and scratch, advanced by the schedule.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use crate::case::Case;
use crate::math::Vec2;
use crate::neighbors::{CellGrid, CellList, NeighborLists};
use crate::scene::Scene;
use crate::schedule::StageTrace;
use crate::sph::baffle::TankBaffle;
use crate::sph::params::SimParams;
use crate::sph::passes::guards::Trip;
use crate::sph::schedule::{advection_step, PassTimings};
use crate::sph::state::{BoundaryParticles, FluidParticles};

/// Neighbour-list capacity per fluid particle: ~20 at rest for h = 1.3 dp, room for strong
/// compression (a dam-break impact).
pub const FLUID_NEIGHBOR_CAPACITY: usize = 48;
/// Boundary neighbours per fluid particle with every boundary at the fluid's spacing: ~20 at
/// most in a corner.
pub const BOUNDARY_NEIGHBOR_CAPACITY: usize = 40;

/// Boundary neighbours per fluid particle in a tank of `case`: [`BOUNDARY_NEIGHBOR_CAPACITY`],
/// plus, where the baffle is finer than the fluid, the extra baffle particles that one support
/// can hold: a support (radius 2h) covers at most every column of the baffle and `4h/dp_s + 1`
/// of its rows, against `4h/dp + 1` rows of the thickness over dp columns at the fluid's spacing.
/// `scene` is the tank's, whose baffle lattice has the spacing dp_s.
pub fn contact_capacity(case: &Case, scene: &Scene) -> usize {
    let Some(b) = &case.baffle else { return BOUNDARY_NEIGHBOR_CAPACITY };
    let dp = case.resolution.dp;
    let dp_s = scene.baffle_dp;
    let diameter = 4.0 * case.resolution.smoothing_ratio * dp;
    let bound = |spacing: f64| {
        let columns = (b.effective().thickness / spacing).round().max(1.0);
        columns * ((diameter / spacing).floor() + 1.0)
    };
    let extra = (bound(dp_s) - bound(dp)).max(0.0) as usize;
    BOUNDARY_NEIGHBOR_CAPACITY + extra
}

/// Plants a blow-up, for the tests of what `simulate`, `eval` and `train` do on one: with
/// `SLOSH_FAILPOINT_TRIP=K` in the environment, the K-th advection step this process takes (over
/// all tanks, counting from 1) runs with the tank's speed guard lowered to 1 mm/s, far below any
/// sloshing speed, so the guard trips in that step. A tank restored from its warm start gets its
/// own guard back.
pub const TRIP_FAILPOINT: &str = "SLOSH_FAILPOINT_TRIP";

/// Whether this advection step is the one [`TRIP_FAILPOINT`] names.
fn trip_planted_now() -> bool {
    static AT: OnceLock<Option<u64>> = OnceLock::new();
    static STEPS: AtomicU64 = AtomicU64::new(0);
    let Some(at) = *AT.get_or_init(|| std::env::var(TRIP_FAILPOINT).ok()?.parse().ok()) else {
        return false;
    };
    STEPS.fetch_add(1, Ordering::Relaxed) + 1 == at
}

/// Per-step buffers that can be rebuilt at any time from the state.
#[derive(Debug, Clone)]
pub struct Scratch {
    pub spare: FluidParticles,
    pub fluid_cells: CellList,
    pub boundary_cells: CellList,
    pub inner: NeighborLists,
    pub contact: NeighborLists,
    /// The stages the executor visited, while recorded (the schedule's sequence test).
    pub trace: StageTrace,
}

/// A guard tripped: what, where, when and in which tank.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("tank {tank} at t = {time:.4} s (advection step {step}): {trip}")]
pub struct GuardError {
    pub tank: usize,
    pub time: f64,
    pub step: u64,
    pub trip: Trip,
}

/// One tank advanced on the CPU.
#[derive(Debug, Clone)]
pub struct TankSimulation {
    /// Index of this tank in its batch (reported by the guards).
    pub tank: usize,
    pub params: SimParams,
    pub grid: CellGrid,
    pub fluid: FluidParticles,
    pub boundary: BoundaryParticles,
    /// The elastic or moving baffle (none without a baffle or with a fixed one).
    pub baffle: Option<TankBaffle>,
    pub scratch: Scratch,
    /// Σ m g y at t = 0, the zero of the fluid potential energy (J per m of width).
    pub potential_rest: f64,
    steps: u64,
}

impl TankSimulation {
    pub fn new(case: &Case) -> Self {
        let params = SimParams::from_case(case);
        let scene = Scene::from_case(case);
        let fluid = FluidParticles::at_rest(scene.fluid.clone(), params.rho0, params.volume0);
        let mut boundary = BoundaryParticles::default();
        boundary.push_static(&scene.walls.pos, &scene.walls.normal, params.volume0);
        let baffle = TankBaffle::new(case, &scene, &params, boundary.len())
            .expect("a lattice baffle has fewer reference neighbours than the lists hold");
        boundary.push_static(&scene.baffle.pos, &scene.baffle.normal, scene.baffle_volume());
        let margin = (case.tank.wall_layers as f64 * case.resolution.dp) as f32;
        let grid = CellGrid::covering(
            Vec2::new(-margin, -margin),
            Vec2::new(case.tank.length as f32 + margin, case.tank.height as f32 + margin),
            params.kernel().cutoff(),
        );
        let scratch = Scratch {
            spare: FluidParticles::default(),
            fluid_cells: CellList::default(),
            boundary_cells: CellList::default(),
            inner: NeighborLists::new(FLUID_NEIGHBOR_CAPACITY),
            contact: NeighborLists::new(contact_capacity(case, &scene)),
            trace: StageTrace::default(),
        };
        let mut sim = Self {
            tank: 0,
            params,
            grid,
            fluid,
            boundary,
            baffle,
            scratch,
            potential_rest: 0.0,
            steps: 0,
        };
        sim.potential_rest = sim.potential_sum();
        sim
    }

    /// Simulated time (s): advection steps × Dt, counted in f64.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.advection_dt as f64
    }

    /// Advection steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets the advection-step counter (the clock) of a restored state (a warm start).
    pub fn restore_steps(&mut self, steps: u64) {
        self.steps = steps;
    }

    /// One advection step; a tripped guard becomes an error naming tank, time and particle.
    pub fn step(&mut self, timings: Option<&mut PassTimings>) -> Result<(), GuardError> {
        if trip_planted_now() {
            tracing::warn!("{TRIP_FAILPOINT}: lowering tank {}'s speed guard", self.tank);
            self.params.u_ref = 1e-3;
        }
        let trip = advection_step(self, timings);
        self.steps += 1;
        match trip {
            None => Ok(()),
            Some(trip) => {
                Err(GuardError { tank: self.tank, time: self.time(), step: self.steps, trip })
            }
        }
    }

    /// Sets the actuator command for the next advection steps: base velocity u_x (m/s) in the
    /// moving modes, χ in the active-strain mode. No effect without a driven baffle.
    pub fn set_command(&mut self, command: f64) {
        if let Some(b) = self.baffle.as_mut() {
            b.actuator.drive.command = command;
        }
    }

    /// Advances until the clock reaches `t_end` (whole advection steps).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), GuardError> {
        while self.time() + 0.5 * self.params.advection_dt as f64 <= t_end {
            self.step(None)?;
        }
        Ok(())
    }

    fn potential_sum(&self) -> f64 {
        let mg = self.params.mass as f64 * self.params.gravity as f64;
        self.fluid.pos.iter().map(|p| mg * p.y as f64).sum()
    }

    /// Fluid kinetic energy `FK = Σ ½ m v²` (J per m of width).
    pub fn kinetic_energy(&self) -> f64 {
        let m = self.params.mass as f64;
        self.fluid.vel.iter().map(|v| 0.5 * m * v.norm_squared() as f64).sum()
    }

    /// Fluid potential energy `FP = Σ m g (y - y_rest)` (J per m of width).
    pub fn potential_energy(&self) -> f64 {
        self.potential_sum() - self.potential_rest
    }
}
