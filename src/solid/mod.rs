//! The elastic solid of docs/method.md §3.3: a total-Lagrangian Saint Venant–Kirchhoff body,
//! integrated with its own sub-step `dt_s` (position–velocity Verlet, in two halves).
//!
//! One sub-step reads like the physics:
//! 1. [`solid_stress`](passes::solid_stress): `r += ½dt v`, `F += ½dt Ḟ`, `P = F S`;
//! 2. [`solid_first_half`](passes::solid_first_half): elastic and damping force,
//!    `v += (f + f_fluid)/m dt + a_body dt`, the base imposed;
//! 3. [`solid_second_half`](passes::solid_second_half): `r += ½dt v`, `Ḟ`, `F += ½dt Ḟ`.
//!
//! The reference neighbours and each pair's gradient weights
//! ([`solid_reference`](passes::solid_reference)) are built once; the normals
//! ([`solid_normal`](passes::solid_normal)) follow the rotation of `F`.

pub mod material;
pub mod passes;
pub mod state;

pub use material::SolidMaterial;
pub use state::{BaseMotion, SolidBody, SolidGradient, SolidParams, SolidReference, SolidScratch};

use crate::math::{Mat2, Vec2};
use passes::solid_first_half::solid_first_half;
use passes::solid_normal::solid_normal;
use passes::solid_reference::{pair_gradients, reference_normals, solid_reference};
use passes::solid_second_half::solid_second_half;
use passes::solid_stress::solid_stress;

#[derive(Debug, thiserror::Error)]
pub enum SolidError {
    #[error(
        "solid particle {particle} has {count} reference neighbours, more than the lists hold \
         ({capacity}); is the particle spacing much finer than h/1.3?"
    )]
    NeighborOverflow { particle: usize, count: usize, capacity: usize },
}

/// One elastic body: parameters, state, reference configuration and scratch.
#[derive(Debug, Clone)]
pub struct Solid {
    pub params: SolidParams,
    pub body: SolidBody,
    pub reference: SolidReference,
    pub scratch: SolidScratch,
}

impl Solid {
    /// A body at rest in its reference configuration `pos0` with particle volumes `volume0`;
    /// `constrained[i]` marks the base particles. The reference normals come from the
    /// kernel-gradient sum (see [`reference_normals`]); override `reference.normal0` (and call
    /// [`Solid::update_normals`]) where the geometry knows better. `params.gradient` becomes the
    /// operator in use: the linear one where no free particle carries the quadratic fit.
    pub fn new(
        mut params: SolidParams,
        pos0: Vec<Vec2>,
        volume0: Vec<f32>,
        constrained: Vec<bool>,
    ) -> Result<Self, SolidError> {
        let n = pos0.len();
        assert!(volume0.len() == n && constrained.len() == n, "Solid::new: field lengths differ");
        let neighbors = solid_reference(&params.kernel, &pos0).map_err(|(particle, count)| {
            SolidError::NeighborOverflow {
                particle,
                count,
                capacity: passes::solid_reference::SOLID_NEIGHBOR_CAPACITY,
            }
        })?;
        let (mut gradient0, fitted) =
            pair_gradients(&params.kernel, &neighbors, &volume0, params.gradient);
        // The operator in use: a body whose free particles all keep the linear weights (2
        // across, or all of it prescribed) runs the linear one everywhere, at its sub-step.
        if params.gradient != SolidGradient::Linear
            && !fitted.iter().zip(&constrained).any(|(&fit, &fixed)| fit && !fixed)
        {
            params.gradient = SolidGradient::Linear;
            gradient0 = pair_gradients(&params.kernel, &neighbors, &volume0, params.gradient).0;
        }
        let normal0 = reference_normals(&params.kernel, &neighbors, &volume0, 0.3);
        let mass = volume0.iter().map(|v| v * params.material.rho0).collect();
        let body = SolidBody {
            displacement: vec![Vec2::ZERO; n],
            displacement_gradient: vec![Mat2::ZERO; n],
            pos: pos0.clone(),
            vel: vec![Vec2::ZERO; n],
            deformation: vec![Mat2::IDENTITY; n],
            deformation_rate: vec![Mat2::ZERO; n],
            normal: normal0.clone(),
            force_from_fluid: vec![Vec2::ZERO; n],
            vel_ave: vec![Vec2::ZERO; n],
            acc_ave: vec![Vec2::ZERO; n],
            displacement_step_start: vec![Vec2::ZERO; n],
            active_stretch: vec![1.0; n],
        };
        let reference =
            SolidReference { pos0, normal0, volume0, mass, gradient0, constrained, neighbors };
        Ok(Self { params, body, reference, scratch: SolidScratch::default() })
    }

    pub fn len(&self) -> usize {
        self.body.len()
    }

    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }

    /// One solid sub-step of `dt` (s) with the free particles accelerated by `body_acc` (m/s²,
    /// frame acceleration plus gravity) besides the forces, and the base at `t + ½dt`
    /// (`base_mid`) and `t + dt` (`base_end`).
    pub fn sub_step(
        &mut self,
        dt: f32,
        body_acc: Vec2,
        base_mid: BaseMotion,
        base_end: BaseMotion,
    ) {
        let (p, body, reference, scratch) =
            (&self.params, &mut self.body, &self.reference, &mut self.scratch);
        solid_stress(p, dt, body, reference, scratch);
        solid_first_half(p, dt, body_acc, base_mid, body, reference, scratch);
        solid_second_half(dt, base_end, body, reference);
    }

    /// Current normals `n = R(F) n0`.
    pub fn update_normals(&mut self) {
        solid_normal(&mut self.body, &self.reference);
    }

    /// Marks the start of an acoustic step (the sub-steps that follow sum to its `dt`).
    pub fn begin_acoustic_step(&mut self) {
        self.body.displacement_step_start.clone_from(&self.body.displacement);
    }

    /// After the sub-steps of an acoustic step of `dt` (s): `v̄ = Δr/dt` and `ā = Δv̄/dt`
    /// (docs/method.md §3.4; the fluid sees `ā` of the prescribed particles and the velocity at the
    /// end of the step, see `sph::passes::solid_sub_cycle`).
    pub fn end_acoustic_step(&mut self, dt: f32) {
        let b = &mut self.body;
        for i in 0..b.pos.len() {
            let v = (b.displacement[i] - b.displacement_step_start[i]) / dt;
            b.acc_ave[i] = (v - b.vel_ave[i]) / dt;
            b.vel_ave[i] = v;
        }
    }

    /// Von Mises equivalent strain of every particle (-).
    pub fn von_mises_strain(&self) -> Vec<f32> {
        self.body.deformation.iter().map(|f| material::von_mises_strain(*f)).collect()
    }

    /// Current density `ρ = ρ_s / det F` of every particle (kg/m³).
    pub fn density(&self) -> Vec<f32> {
        let rho0 = self.params.material.rho0;
        self.body.deformation.iter().map(|f| rho0 / f.determinant()).collect()
    }

    /// SVK strain energy `Σ ½ tr(S E) V0` of the elastic part `F_e = F F_a⁻¹` (J per metre of
    /// depth).
    pub fn strain_energy(&self) -> f64 {
        let m = &self.params.material;
        let b = &self.body;
        (0..b.len())
            .map(|i| {
                let fe = material::elastic_part(b.deformation[i], b.active_stretch[i]);
                (m.strain_energy_density(fe) * self.reference.volume0[i]) as f64
            })
            .sum()
    }

    /// Kinetic energy `Σ ½ m v²` (J per metre of depth).
    pub fn kinetic_energy(&self) -> f64 {
        self.body
            .vel
            .iter()
            .zip(&self.reference.mass)
            .map(|(v, m)| 0.5 * (*m as f64) * v.norm_squared() as f64)
            .sum()
    }

    /// Whether every position, velocity and deformation gradient is finite.
    pub fn is_finite(&self) -> bool {
        self.body.displacement.iter().all(|p| p.is_finite())
            && self.body.pos.iter().all(|p| p.is_finite())
            && self.body.vel.iter().all(|v| v.is_finite())
            && self.body.displacement_gradient.iter().all(|f| f.is_finite())
            && self.body.deformation.iter().all(|f| f.is_finite())
    }
}
