//! Simulated state of one tank, kept apart from the per-step scratch (neighbour lists, cells).
//!
//! Particle fields are one array per field (structure of arrays), as the device buffers are.

use crate::math::{Mat2, Vec2};

/// Fluid particles. Mass is uniform (`SimParams::mass`); the volume follows `V = m/ρ`.
#[derive(Debug, Clone, Default)]
pub struct FluidParticles {
    /// Position (m).
    pub pos: Vec<Vec2>,
    /// Velocity (m/s).
    pub vel: Vec<Vec2>,
    /// Density ρ (kg/m³).
    pub rho: Vec<f32>,
    /// Pressure p (Pa).
    pub p: Vec<f32>,
    /// Density rate Dρ/Dt (kg/m³/s), carried from the second half into the next first half.
    pub drho_dt: Vec<f32>,
    /// Acoustic force F (N): the dissipation of the second half, carried into the next first
    /// half, plus the pressure force of the first half.
    pub force: Vec<Vec2>,
    /// Prior force (N): viscous, gravity and excitation, fixed for one advection step.
    pub force_prior: Vec<Vec2>,
    /// Kernel-gradient correction matrix B.
    pub correction: Vec<Mat2>,
    /// Volume V = m/ρ (m²).
    pub volume: Vec<f32>,
}

impl FluidParticles {
    pub fn at_rest(pos: Vec<Vec2>, rho0: f32, volume0: f32) -> Self {
        let n = pos.len();
        Self {
            pos,
            vel: vec![Vec2::ZERO; n],
            rho: vec![rho0; n],
            p: vec![0.0; n],
            drho_dt: vec![0.0; n],
            force: vec![Vec2::ZERO; n],
            force_prior: vec![Vec2::ZERO; n],
            correction: vec![Mat2::IDENTITY; n],
            volume: vec![volume0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

/// Particles the fluid sees as a wall: the tank's dummy walls and the baffle.
///
/// Walls never move (`vel = acc_ave = 0`); a moving baffle updates its own range after each of
/// its sub-cycles (see `solid_sub_cycle`): its velocity at the end of the acoustic step and the
/// acceleration averaged over it.
#[derive(Debug, Clone, Default)]
pub struct BoundaryParticles {
    /// Position (m).
    pub pos: Vec<Vec2>,
    /// Unit normal pointing into the fluid.
    pub normal: Vec<Vec2>,
    /// Velocity the fluid sees (m/s): the baffle's at the end of the last acoustic step.
    pub vel: Vec<Vec2>,
    /// Acceleration averaged over the last acoustic step (m/s²).
    pub acc_ave: Vec<Vec2>,
    /// Volume (m²).
    pub volume: Vec<f32>,
}

impl BoundaryParticles {
    pub fn push_static(&mut self, pos: &[Vec2], normal: &[Vec2], volume: f32) {
        self.pos.extend_from_slice(pos);
        self.normal.extend_from_slice(normal);
        self.vel.resize(self.pos.len(), Vec2::ZERO);
        self.acc_ave.resize(self.pos.len(), Vec2::ZERO);
        self.volume.resize(self.pos.len(), volume);
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}
