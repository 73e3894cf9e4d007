//! Parameter structs shared with WGSL (`shaders/common.wgsl`), field for field: `f32`/`u32`/
//! `[f32; 2]` only, explicit padding, a compile-time size check here and a naga reflection test
//! (`tests/gpu_shaders.rs`, `pod_structs_match_their_wgsl_declarations`) that compares every offset
//! with the WGSL declaration.

use bytemuck::{Pod, Zeroable};

use crate::neighbors::{CellGrid, Neighbor};
use crate::solid::passes::solid_reference::SOLID_NEIGHBOR_CAPACITY;
use crate::solid::Solid;
use crate::sph::baffle::{TankBaffle, FSI_NEIGHBOR_CAPACITY};
use crate::sph::params::SimParams;
use crate::sph::scheme::VISCOUS_REGULARISER;

/// Constants of a batch (`Params` in WGSL). Units as in [`SimParams`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    /// Lower-left corner of every tank's cell grid (m).
    pub grid_origin: [f32; 2],
    /// Cell size 2h (m).
    pub cell_size: f32,
    pub grid_nx: u32,
    pub grid_ny: u32,
    pub cells_per_tank: u32,
    pub n_tanks: u32,
    pub n_fluid: u32,
    pub n_boundary: u32,
    /// Smoothing length h (m).
    pub h: f32,
    /// (2h)² (m²).
    pub cutoff_sq: f32,
    /// 7/(4π h²) = W(0) (1/m²).
    pub kernel_factor: f32,
    pub rho0: f32,
    pub mu: f32,
    pub c0: f32,
    pub mass: f32,
    /// ρ0/σ0.
    pub density_scale: f32,
    /// 1/V0 (1/m²).
    pub inv_volume0: f32,
    /// 1/(ρ0 c0).
    pub inv_rho0_c0: f32,
    /// Acoustic step dt (s).
    pub acoustic_dt: f32,
    /// `VISCOUS_REGULARISER` h (m).
    pub viscous_eps: f32,
    /// U_ref² (m²/s²).
    pub speed_limit_sq: f32,
    pub inner_capacity: u32,
    pub contact_capacity: u32,
    /// 1 when the wall-pressure extrapolation is clipped at zero.
    pub clip_wall_pressure: u32,
    pub n_gauges: u32,
    pub n_velocity_probes: u32,
    /// dp/2 (m).
    pub half_dp: f32,
    /// m g (N per m of width).
    pub weight: f32,
    /// Baffle particles per tank (0: no coupled baffle).
    pub n_baffle: u32,
    /// Solid sub-steps per acoustic step.
    pub solid_sub_steps: u32,
    /// Acoustic steps per advection step.
    pub acoustic_steps: u32,
    /// Solid sub-step dt_s (s).
    pub solid_dt: f32,
    /// Volume V0 (m²) and mass ρ_s V0 (kg per m of width) of a baffle particle.
    pub baffle_volume: f32,
    pub baffle_mass: f32,
    /// Lamé λ and 2G (Pa).
    pub solid_lambda: f32,
    pub solid_two_shear: f32,
    /// ρ_s c_s h_s of the artificial damping.
    pub solid_rho_c_h: f32,
    /// κ/W(0) of the artificial damping (m²).
    pub solid_damping: f32,
    /// Fluid-neighbour capacity of a baffle particle on the CPU path.
    pub fsi_capacity: u32,
    /// Stride of the solid's reference neighbour lists.
    pub solid_capacity: u32,
    /// Words of a tank's probe block after the fluid's (0 without a coupled baffle).
    pub baffle_probe_words: u32,
}

const _: () = assert!(std::mem::size_of::<GpuParams>() == 168);

impl GpuParams {
    /// The batch constants, computed in `f32` exactly as the CPU passes compute them.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        params: &SimParams,
        grid: &CellGrid,
        n_tanks: usize,
        n_fluid: usize,
        n_boundary: usize,
        capacities: (usize, usize),
        probes: (usize, usize),
    ) -> Self {
        let kernel = params.kernel();
        Self {
            grid_origin: [grid.origin.x, grid.origin.y],
            cell_size: grid.cell_size,
            grid_nx: grid.nx,
            grid_ny: grid.ny,
            cells_per_tank: grid.nx * grid.ny,
            n_tanks: n_tanks as u32,
            n_fluid: n_fluid as u32,
            n_boundary: n_boundary as u32,
            h: params.h,
            cutoff_sq: kernel.cutoff() * kernel.cutoff(),
            kernel_factor: kernel.w0(),
            rho0: params.rho0,
            mu: params.mu,
            c0: params.c0,
            mass: params.mass,
            density_scale: params.rho0 / params.sigma0,
            inv_volume0: 1.0 / params.volume0,
            inv_rho0_c0: 1.0 / (params.rho0 * params.c0),
            acoustic_dt: params.acoustic_dt,
            viscous_eps: VISCOUS_REGULARISER * params.h,
            speed_limit_sq: params.u_ref * params.u_ref,
            inner_capacity: capacities.0 as u32,
            contact_capacity: capacities.1 as u32,
            clip_wall_pressure: u32::from(params.clip_wall_pressure),
            n_gauges: probes.0 as u32,
            n_velocity_probes: probes.1 as u32,
            half_dp: 0.5 * params.dp,
            weight: params.mass * params.gravity,
            n_baffle: 0,
            solid_sub_steps: 0,
            acoustic_steps: params.acoustic_steps,
            solid_dt: 0.0,
            baffle_volume: 0.0,
            baffle_mass: 0.0,
            solid_lambda: 0.0,
            solid_two_shear: 0.0,
            solid_rho_c_h: 0.0,
            solid_damping: 0.0,
            fsi_capacity: FSI_NEIGHBOR_CAPACITY as u32,
            solid_capacity: SOLID_NEIGHBOR_CAPACITY as u32,
            baffle_probe_words: 0,
        }
    }

    /// The constants of a coupled baffle, computed in `f32` exactly as the solid's passes do.
    pub fn with_baffle(self, baffle: &TankBaffle) -> Self {
        self.with_solid(&baffle.solid, baffle.sub_steps, baffle.sub_dt)
    }

    /// The constants of the solid `solid`, advanced by `sub_steps` sub-steps of `sub_dt` (s)
    /// per acoustic step: the coupled baffle's, or a solid alone (`gpu::dry_solid`).
    pub fn with_solid(self, solid: &Solid, sub_steps: u32, sub_dt: f32) -> Self {
        let p = &solid.params;
        Self {
            n_baffle: solid.len() as u32,
            solid_sub_steps: sub_steps,
            solid_dt: sub_dt,
            baffle_volume: solid.reference.volume0.first().copied().unwrap_or(0.0),
            baffle_mass: solid.reference.mass.first().copied().unwrap_or(0.0),
            solid_lambda: p.material.lambda(),
            solid_two_shear: 2.0 * p.material.shear_modulus(),
            solid_rho_c_h: p.material.rho0 * p.sound_speed() * p.kernel.h,
            solid_damping: p.damping_factor / p.kernel.w0(),
            ..self
        }
    }
}

/// One tank for one advection step (`TankParams` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct GpuTankParams {
    /// Gravity and excitation at this advection step (m/s²).
    pub body_acceleration: [f32; 2],
    pub fluid_offset: u32,
    pub fluid_count: u32,
    pub cell_offset: u32,
    /// Advection step within the current submission.
    pub step: u32,
    /// Mean fluid height at t = 0 (m): the device sums the potential energy about it.
    pub rest_height: f32,
    /// Commanded base velocity u_x (m/s) over this advection step.
    pub base_velocity: f32,
}

const _: () = assert!(std::mem::size_of::<GpuTankParams>() == 32);

/// A reference neighbour of a solid particle (`SolidNeighbor` in WGSL; `Neighbor` on the host).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct GpuSolidNeighbor {
    /// Index within the tank's baffle.
    pub j: u32,
    pub w: f32,
    pub dw: f32,
    pub r: f32,
    pub e: [f32; 2],
}

const _: () = assert!(std::mem::size_of::<GpuSolidNeighbor>() == 24);

impl From<&Neighbor> for GpuSolidNeighbor {
    fn from(n: &Neighbor) -> Self {
        Self { j: n.j, w: n.w, dw: n.dw, r: n.r, e: [n.e.x, n.e.y] }
    }
}

/// A Rust struct's layout, for the reflection test: WGSL name, size and `(field, offset)`.
#[derive(Debug, Clone, PartialEq)]
pub struct StructLayout {
    pub wgsl_name: &'static str,
    pub size: usize,
    pub fields: Vec<(&'static str, usize)>,
}

macro_rules! layout_of {
    ($ty:ty, $wgsl:literal, [$($field:ident),* $(,)?]) => {
        StructLayout {
            wgsl_name: $wgsl,
            size: std::mem::size_of::<$ty>(),
            fields: vec![$((stringify!($field), std::mem::offset_of!($ty, $field))),*],
        }
    };
}

/// Every struct that crosses to WGSL.
pub fn shared_layouts() -> Vec<StructLayout> {
    vec![
        layout_of!(
            GpuParams,
            "Params",
            [
                grid_origin,
                cell_size,
                grid_nx,
                grid_ny,
                cells_per_tank,
                n_tanks,
                n_fluid,
                n_boundary,
                h,
                cutoff_sq,
                kernel_factor,
                rho0,
                mu,
                c0,
                mass,
                density_scale,
                inv_volume0,
                inv_rho0_c0,
                acoustic_dt,
                viscous_eps,
                speed_limit_sq,
                inner_capacity,
                contact_capacity,
                clip_wall_pressure,
                n_gauges,
                n_velocity_probes,
                half_dp,
                weight,
                n_baffle,
                solid_sub_steps,
                acoustic_steps,
                solid_dt,
                baffle_volume,
                baffle_mass,
                solid_lambda,
                solid_two_shear,
                solid_rho_c_h,
                solid_damping,
                fsi_capacity,
                solid_capacity,
                baffle_probe_words,
            ]
        ),
        layout_of!(
            GpuTankParams,
            "TankParams",
            [
                body_acceleration,
                fluid_offset,
                fluid_count,
                cell_offset,
                step,
                rest_height,
                base_velocity,
            ]
        ),
        layout_of!(GpuSolidNeighbor, "SolidNeighbor", [j, w, dw, r, e]),
    ]
}
