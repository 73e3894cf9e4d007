//! The physics passes of one advection step, one file each. Every pass has the same name as its
//! WGSL twin in `shaders/passes/` (the GPU path) and as its benchmark id.

pub mod acoustic_first_half;
pub mod acoustic_second_half;
pub mod cell_binning;
pub mod density_summation;
pub mod fsi_dissipation_force;
pub mod fsi_pressure_force;
pub mod fsi_viscous_force;
pub mod guards;
pub mod kernel_correction;
pub mod neighbor_search;
pub mod solid_sub_cycle;
pub mod viscous_force;

/// Pass names in schedule order (benchmark ids, progress labels, shader file names).
pub const PASS_NAMES: [&str; 12] = [
    "cell_binning",
    "neighbor_search",
    "density_summation",
    "kernel_correction",
    "viscous_force",
    "fsi_viscous_force",
    "acoustic_first_half",
    "fsi_pressure_force",
    "solid_sub_cycle",
    "acoustic_second_half",
    "fsi_dissipation_force",
    "guards",
];

/// Passes that run only with an elastic or moving baffle.
pub const BAFFLE_PASS_NAMES: [&str; 4] =
    ["fsi_viscous_force", "fsi_pressure_force", "solid_sub_cycle", "fsi_dissipation_force"];
