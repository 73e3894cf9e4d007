//! The baffle in a tank: the elastic solid, how it is driven (docs/method.md §1 modes), and the
//! pair lists and forces that couple it to the fluid (docs/method.md §3.4).

use crate::case::{BaffleMode, Case};
use crate::drive::BaffleDrive;
use crate::kernel::WendlandC2;
use crate::math::Vec2;
use crate::neighbors::NeighborLists;
use crate::scene::Scene;
use crate::solid::{BaseMotion, Solid, SolidError, SolidMaterial, SolidParams};
use crate::sph::active_strain::ActiveStrainProfile;
use crate::sph::params::SimParams;

/// Fluid neighbours per baffle particle: about half a full support.
pub const FSI_NEIGHBOR_CAPACITY: usize = 40;

/// A driven, fluid-coupled baffle: the solid (its state, reference configuration and scratch),
/// what couples it to the fluid, and its actuator.
#[derive(Debug, Clone)]
pub struct TankBaffle {
    pub mode: BaffleMode,
    pub solid: Solid,
    /// First index of the baffle's particles in the tank's boundary arrays.
    pub boundary_offset: usize,
    /// The fluid's pairs with the baffle and the forces it puts on it.
    pub coupling: FluidCoupling,
    /// Solid sub-steps per acoustic step, and their length dt_s (s): `Σ dt_s = dt`.
    pub sub_steps: u32,
    pub sub_dt: f32,
    pub actuator: BaffleActuator,
    /// Baffle height b (m) and centre line x (m).
    pub height: f32,
    pub x_center: f32,
}

/// What couples the baffle to the fluid (docs/method.md §3.4): the pairs, frozen for an
/// advection step, and the fluid's forces on every baffle particle (N), rebuilt by the FSI
/// passes.
#[derive(Debug, Clone)]
pub struct FluidCoupling {
    /// Fluid neighbours of every baffle particle, frozen for an advection step.
    pub fluid_neighbors: NeighborLists,
    /// Viscous force, per advection step.
    pub viscous_force: Vec<Vec2>,
    /// Pressure force, per acoustic step.
    pub pressure_force: Vec<Vec2>,
    /// Riemann dissipation force from the last second half, applied in the next acoustic step
    /// (as the fluid applies its opposite).
    pub dissipation_force: Vec<Vec2>,
}

/// What drives the baffle (docs/method.md §1 modes): the base's command and clocks, and the
/// active strain's profile.
#[derive(Debug, Clone)]
pub struct BaffleActuator {
    /// The command held over the current advection step (base velocity u_x in m/s, or χ), the
    /// base displacement X_b and the control clock, in f64.
    pub drive: BaffleDrive,
    /// The layers and height profile of the active strain (active-strain mode only).
    pub active: Option<ActiveStrainProfile>,
}

impl TankBaffle {
    /// Builds the solid from the scene's baffle particles; `None` for no baffle or a fixed one:
    /// those are static walls.
    pub fn new(
        case: &Case,
        scene: &Scene,
        params: &SimParams,
        boundary_offset: usize,
    ) -> Result<Option<Self>, SolidError> {
        let Some(b) = case.baffle.as_ref().filter(|b| b.mode != BaffleMode::Fixed) else {
            return Ok(None);
        };
        let eff = b.effective();
        let material = SolidMaterial {
            rho0: eff.density as f32,
            youngs_modulus: eff.youngs_modulus as f32,
            poisson_ratio: b.poisson_ratio as f32,
        };
        // The solid's own spacing dp_s (scene.baffle_dp) sets its kernel, h_s = (h/dp) dp_s, its
        // particle volume dp_s² and, through h_s, its sub-step; the fluid keeps its own.
        let kernel = WendlandC2::new((case.resolution.smoothing_ratio * scene.baffle_dp) as f32);
        let solid_params =
            SolidParams { material, kernel, damping_factor: 0.25, gradient: b.gradient };
        let volume0 = scene.baffle_volume();
        let pos0 = scene.baffle.pos.clone();
        let n = pos0.len();
        let base = b.base_height as f32;
        let constrained: Vec<bool> =
            pos0.iter().map(|p| b.mode == BaffleMode::MovingRigid || p.y < base).collect();
        let mut solid = Solid::new(solid_params, pos0, vec![volume0; n], constrained)?;
        // The geometry knows the normals exactly (nearest face, diagonal at the tip corners).
        solid.reference.normal0.clone_from(&scene.baffle.normal);
        solid.update_normals();
        let sub_cfl = solid.params.time_step(params.u_ref);
        let sub_steps = (params.acoustic_dt / sub_cfl).ceil().max(1.0) as u32;
        let active = (b.mode == BaffleMode::ActiveStrain).then(|| {
            let (x_center, height) = (b.x_center as f32, b.height as f32);
            ActiveStrainProfile::new(&solid.reference.pos0, x_center, height)
        });
        Ok(Some(Self {
            mode: b.mode,
            solid,
            boundary_offset,
            coupling: FluidCoupling {
                fluid_neighbors: NeighborLists::new(FSI_NEIGHBOR_CAPACITY),
                viscous_force: vec![Vec2::ZERO; n],
                pressure_force: vec![Vec2::ZERO; n],
                dissipation_force: vec![Vec2::ZERO; n],
            },
            sub_steps,
            sub_dt: params.acoustic_dt / sub_steps as f32,
            actuator: BaffleActuator { drive: BaffleDrive::new(b.mode), active },
            height: b.height as f32,
            x_center: b.x_center as f32,
        }))
    }

    /// Commanded base velocity u_x (m/s); zero in the active-strain mode.
    pub fn base_velocity(&self) -> f64 {
        self.actuator.drive.base_velocity()
    }

    /// The base motion `s` seconds into the current advection step.
    pub fn base_motion(&self, s: f64) -> BaseMotion {
        BaseMotion {
            displacement: Vec2::new(self.actuator.drive.base_at(s) as f32, 0.0),
            velocity: Vec2::new(self.base_velocity() as f32, 0.0),
        }
    }

    /// Sets the active stretch of every particle for the current χ and control time
    /// (docs/method.md §3.5, [`super::active_strain`]).
    pub fn update_active_strain(&mut self) {
        self.update_active_strain_at(self.actuator.drive.control_time);
    }

    /// As [`TankBaffle::update_active_strain`], at control time `control_time` (s).
    pub fn update_active_strain_at(&mut self, control_time: f64) {
        let Some(profile) = &self.actuator.active else { return };
        let strains = BaffleDrive { control_time, ..self.actuator.drive }.layer_strains();
        for (i, stretch) in self.solid.body.active_stretch.iter_mut().enumerate() {
            *stretch = profile.stretch(i, &strains);
        }
    }

    /// Fluid force on each baffle particle (N): pressure, dissipation and viscous.
    pub fn particle_fluid_force(&self, i: usize) -> Vec2 {
        let c = &self.coupling;
        c.pressure_force[i] + c.dissipation_force[i] + c.viscous_force[i]
    }

    /// Total fluid force on the baffle (N per metre of depth): pressure, dissipation, viscous.
    pub fn fluid_force(&self) -> Vec2 {
        (0..self.solid.len()).fold(Vec2::ZERO, |acc, i| acc + self.particle_fluid_force(i))
    }

    /// Horizontal displacement of the centre line relative to the base at height `y` (m): the
    /// mean x displacement of the particle row nearest to `y`, minus the base displacement.
    pub fn deflection_at(&self, y: f32) -> f32 {
        let row = self.deflection_row(y);
        let base = self.actuator.drive.base_displacement;
        self.deflection_of(&row, |i| self.solid.body.displacement[i], base)
    }

    /// The particles (indices, ascending) of the row whose reference height is nearest `y`.
    pub fn deflection_row(&self, y: f32) -> Vec<usize> {
        let r = &self.solid.reference;
        let row_y = r
            .pos0
            .iter()
            .map(|p| p.y)
            .min_by(|a, b| (a - y).abs().total_cmp(&(b - y).abs()))
            .unwrap_or(0.0);
        (0..r.pos0.len()).filter(|&i| (r.pos0[i].y - row_y).abs() < 1e-6).collect()
    }

    /// The mean horizontal displacement of the particles `row` relative to the base (m), with
    /// particle i displaced by `displacement(i)` (`u = r - r0`: the body's, or read back from a
    /// device) and the base at `base_displacement` (m).
    pub fn deflection_of(
        &self,
        row: &[usize],
        displacement: impl Fn(usize) -> Vec2,
        base_displacement: f64,
    ) -> f32 {
        let mut sum = 0.0f32;
        for &i in row {
            sum += displacement(i).x;
        }
        sum / (row.len() as u32).max(1) as f32 - base_displacement as f32
    }

    /// The particle rows of the baffle: their reference heights (m, ascending) and the row of
    /// every particle (particles within 1e-6 m of one height share a row).
    pub fn rows(&self) -> (Vec<f32>, Vec<u32>) {
        let pos0 = &self.solid.reference.pos0;
        let mut heights: Vec<f32> = Vec::new();
        for p0 in pos0 {
            if !heights.iter().any(|y| (y - p0.y).abs() < 1e-6) {
                heights.push(p0.y);
            }
        }
        heights.sort_by(f32::total_cmp);
        let row_of = pos0
            .iter()
            .map(|p0| heights.iter().position(|y| (y - p0.y).abs() < 1e-6).unwrap_or(0) as u32)
            .collect();
        (heights, row_of)
    }

    /// Rows of the baffle (reference height, m) and the largest von Mises strain in each.
    pub fn von_mises_by_row(&self) -> Vec<(f32, f32)> {
        let (heights, row_of) = self.rows();
        let mut rows: Vec<(f32, f32)> = heights.into_iter().map(|y| (y, 0.0)).collect();
        for (&r, e) in row_of.iter().zip(self.solid.von_mises_strain()) {
            rows[r as usize].1 = rows[r as usize].1.max(e);
        }
        rows
    }
}
