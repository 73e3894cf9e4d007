//! The passes of an advection step on the device ([`GpuPass`]), named as their CPU twins.

/// The passes of one advection step on the device, in schedule order (names as the CPU twins).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GpuPass {
    /// The baffle as the fluid sees it this step: normals `n = R(F) n0`, frozen positions
    /// (step 0 of the CPU schedule; runs only with a coupled baffle, like the `Fsi*` passes).
    SolidNormal,
    CellBinning,
    NeighborSearch,
    DensitySummation,
    KernelCorrection,
    ViscousForce,
    FsiViscousForce,
    AcousticFirstHalf,
    FsiPressureForce,
    SolidSubCycle,
    AcousticSecondHalf,
    FsiDissipationForce,
    Guards,
    Probes,
}

impl GpuPass {
    /// The passes of an advection step before its acoustic steps, in schedule order (the baffle
    /// passes encode nothing without a coupled baffle).
    pub const ADVECTION: [GpuPass; 7] = [
        GpuPass::SolidNormal,
        GpuPass::CellBinning,
        GpuPass::NeighborSearch,
        GpuPass::DensitySummation,
        GpuPass::KernelCorrection,
        GpuPass::ViscousForce,
        GpuPass::FsiViscousForce,
    ];
    /// The passes of one acoustic step, in schedule order.
    pub const ACOUSTIC: [GpuPass; 5] = [
        GpuPass::AcousticFirstHalf,
        GpuPass::FsiPressureForce,
        GpuPass::SolidSubCycle,
        GpuPass::AcousticSecondHalf,
        GpuPass::FsiDissipationForce,
    ];
    /// Every pass of the schedule (advection, acoustic, guards), then the probe block.
    pub const ALL: [GpuPass; 14] = {
        let mut all = [GpuPass::Guards; 14];
        let mut i = 0;
        while i < 7 {
            all[i] = Self::ADVECTION[i];
            i += 1;
        }
        while i < 12 {
            all[i] = Self::ACOUSTIC[i - 7];
            i += 1;
        }
        all[13] = GpuPass::Probes;
        all
    };

    pub fn name(self) -> &'static str {
        match self {
            GpuPass::SolidNormal => "solid_normal",
            GpuPass::CellBinning => "cell_binning",
            GpuPass::NeighborSearch => "neighbor_search",
            GpuPass::DensitySummation => "density_summation",
            GpuPass::KernelCorrection => "kernel_correction",
            GpuPass::ViscousForce => "viscous_force",
            GpuPass::FsiViscousForce => "fsi_viscous_force",
            GpuPass::AcousticFirstHalf => "acoustic_first_half",
            GpuPass::FsiPressureForce => "fsi_pressure_force",
            GpuPass::SolidSubCycle => "solid_sub_cycle",
            GpuPass::AcousticSecondHalf => "acoustic_second_half",
            GpuPass::FsiDissipationForce => "fsi_dissipation_force",
            GpuPass::Guards => "guards",
            GpuPass::Probes => "probes",
        }
    }

    /// Whether the pass exists only with a coupled baffle.
    pub fn is_baffle_pass(self) -> bool {
        matches!(
            self,
            GpuPass::SolidNormal
                | GpuPass::FsiViscousForce
                | GpuPass::FsiPressureForce
                | GpuPass::SolidSubCycle
                | GpuPass::FsiDissipationForce
        )
    }
}
