//! The elastic body: its simulated state, its frozen reference configuration and its scratch.

use super::SolidMaterial;
use crate::kernel::WendlandC2;
use crate::math::{Mat2, Vec2};
use crate::neighbors::NeighborLists;

/// Simulated state of a solid body (structure of arrays, one entry per particle).
///
/// The integrated state is the displacement `u = r - r0` and the displacement gradient
/// `H = F - I`, not `r` and `F`: a sub-step moves a particle by `v dt_s / 2`, about 1e-8 m at the
/// paper's resolution (dt_s = 3.2 µs) for a baffle moving at 1 cm/s, which is below half the
/// `f32` spacing of a coordinate near 0.5 m (3e-8 m) and is rounded away, while `u` (a few mm)
/// resolves it to 1e-10 m. The same holds for `F`'s diagonal near 1 against `H`. `pos` and
/// `deformation` are what the passes read, refreshed as `r0 + u` and `I + H` whenever `u` and
/// `H` change (README, "The paper case's baffle and f32 positions").
#[derive(Debug, Clone, Default)]
pub struct SolidBody {
    /// Displacement `u = r - r0` (m), integrated.
    pub displacement: Vec<Vec2>,
    /// Displacement gradient `H = F - I`, integrated.
    pub displacement_gradient: Vec<Mat2>,
    /// Current position `r0 + u` (m).
    pub pos: Vec<Vec2>,
    /// Velocity (m/s).
    pub vel: Vec<Vec2>,
    /// Deformation gradient `F = ∂r/∂r0 = I + H`.
    pub deformation: Vec<Mat2>,
    /// Its rate `Ḟ` (1/s), from the last second half.
    pub deformation_rate: Vec<Mat2>,
    /// Current unit normal `n = R(F) n0` (zero for interior particles).
    pub normal: Vec<Vec2>,
    /// Force from the fluid on each particle (N), held fixed over the solid sub-steps of an
    /// acoustic step.
    pub force_from_fluid: Vec<Vec2>,
    /// Velocity averaged over the last acoustic step, `Δu/dt` (m/s), for `acc_ave` (the fluid
    /// sees `vel`, the velocity at the end of the step: see `sph::passes::solid_sub_cycle`).
    pub vel_ave: Vec<Vec2>,
    /// Acceleration averaged over the last acoustic step, `Δv̄/dt` (m/s²), what the fluid sees
    /// of the prescribed particles.
    pub acc_ave: Vec<Vec2>,
    /// Displacement at the start of the current acoustic step (m), for `vel_ave`.
    pub displacement_step_start: Vec<Vec2>,
    /// Imposed active stretch `F_a,yy = sqrt(1 + 2 E_a,yy)` (docs/method.md §3.5; 1 = none). The
    /// active deformation is `F_a = diag(1, F_a,yy)`.
    pub active_stretch: Vec<f32>,
}

/// The reference configuration at t = 0, frozen for the whole run (total Lagrangian).
#[derive(Debug, Clone, Default)]
pub struct SolidReference {
    /// Reference position r0 (m).
    pub pos0: Vec<Vec2>,
    /// Reference unit normal n0 (zero for interior particles).
    pub normal0: Vec<Vec2>,
    /// Reference volume V0 (m²).
    pub volume0: Vec<f32>,
    /// Mass `ρ_s V0` (kg).
    pub mass: Vec<f32>,
    /// Gradient weights `[g_ij, g_ji]` of each reference pair, laid out as `neighbors.entries`
    /// (see [`SolidGradient`]).
    pub gradient0: Vec<[Vec2; 2]>,
    /// Whether a particle is clamped: its position and velocity are prescribed (the base).
    pub constrained: Vec<bool>,
    /// Neighbours in the reference configuration, with `W0`, `dW0`, `r0`, `e0`.
    pub neighbors: NeighborLists,
}

/// Per-sub-step scratch, rebuilt every sub-step.
#[derive(Debug, Clone, Default)]
pub struct SolidScratch {
    /// First Piola–Kirchhoff stress `P` (Pa).
    pub stress_pk1: Vec<Mat2>,
    /// Internal elastic and damping force of the last first half (N).
    pub force: Vec<Vec2>,
}

/// The prescribed rigid translation of the constrained particles (the base), as a displacement
/// from the reference position (m) and a velocity (m/s) at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BaseMotion {
    pub displacement: Vec2,
    pub velocity: Vec2,
}

/// Fixed parameters of one solid body's sub-steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidParams {
    pub material: SolidMaterial,
    /// Kernel of the solid (smoothing length h_s, default 1.3 dp).
    pub kernel: WendlandC2,
    /// Factor of the artificial damping (default: 0.25, as SPHinXsys).
    pub damping_factor: f32,
    /// How the deformation gradient and the elastic force are discretised.
    pub gradient: SolidGradient,
}

/// The solid's gradient operator in the reference configuration (docs/method.md §3.3): every
/// pass reads it as per-pair weights `g_ij`, `∇φ_i = Σ_j (φ_j - φ_i) ⊗ g_ij`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolidGradient {
    /// SPHinXsys's kernel-gradient correction, `g_ij = B0_iᵀ ∇W0_ij V_j`: exact for a linear
    /// field only, so a bent beam's strain near its faces is that of a point nearer its middle,
    /// and a baffle 4 particles across is too soft (0.63 of beam theory's stiffness).
    Linear,
    /// A least-squares fit by a full quadratic around each particle (weights `V_j W0_ij`): exact
    /// for a bent beam's displacement; its one-sided weights at the faces are larger, so it
    /// needs the smaller sub-step [`SOLID_CFL_QUADRATIC`](crate::sph::scheme::SOLID_CFL_QUADRATIC).
    #[default]
    Quadratic,
}

impl SolidGradient {
    /// The CFL number of the solid sub-step for this operator.
    pub fn cfl(self) -> f32 {
        match self {
            Self::Linear => crate::sph::scheme::SOLID_CFL,
            Self::Quadratic => crate::sph::scheme::SOLID_CFL_QUADRATIC,
        }
    }
}

impl std::fmt::Display for SolidGradient {
    /// As the case file writes it (`quadratic`, `linear`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Linear => "linear",
            Self::Quadratic => "quadratic",
        })
    }
}

impl SolidParams {
    /// Sound speed c_s (m/s).
    pub fn sound_speed(&self) -> f32 {
        self.material.sound_speed()
    }

    /// Fixed solid sub-step `dt_s = C_s h_s/(c_s + v_max)` (s) for a reference speed `v_max`
    /// (m/s), `C_s` the operator's CFL number ([`SolidGradient::cfl`]), docs/method.md §3.6.
    pub fn time_step(&self, v_max: f32) -> f32 {
        self.gradient.cfl() * self.kernel.h / (self.sound_speed() + v_max)
    }
}

impl SolidBody {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Recomputes the position `r0 + u` and `F = I + H` of every particle from the state.
    pub fn refresh(&mut self, pos0: &[Vec2]) {
        for ((pos, p0), u) in self.pos.iter_mut().zip(pos0).zip(&self.displacement) {
            *pos = *p0 + *u;
        }
        for (f, h) in self.deformation.iter_mut().zip(&self.displacement_gradient) {
            *f = Mat2::IDENTITY + *h;
        }
    }

    /// Places particle i at `pos` with deformation gradient `f` (sets `u`, `H` and the
    /// position and `F` derived from them).
    pub fn place(&mut self, i: usize, pos0: Vec2, pos: Vec2, f: Mat2) {
        self.displacement[i] = pos - pos0;
        self.displacement_gradient[i] = f - Mat2::IDENTITY;
        self.pos[i] = pos0 + self.displacement[i];
        self.deformation[i] = Mat2::IDENTITY + self.displacement_gradient[i];
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}
