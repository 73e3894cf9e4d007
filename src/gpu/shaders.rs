//! The WGSL sources of the GPU path. Every pass file is compiled with `shaders/common.wgsl` in
//! front of it; the file, its main entry point, the compute pass's label and the benchmark id
//! carry the pass's name (STYLE.md).

/// The prelude every pass shares: parameter structs, bindings, kernel, grid.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// One WGSL file and the entry points it defines, in the order a pass dispatches them.
#[derive(Debug, Clone, Copy)]
pub struct ShaderFile {
    /// File name without extension: the pass name.
    pub name: &'static str,
    /// Path under the repository root.
    pub path: &'static str,
    pub source: &'static str,
    pub entry_points: &'static [&'static str],
}

impl ShaderFile {
    /// The module source: the prelude followed by the file.
    pub fn module_source(&self) -> String {
        format!("{COMMON}\n{}", self.source)
    }
}

macro_rules! pass_file {
    ($name:literal, [$($entry:literal),+]) => {
        ShaderFile {
            name: $name,
            path: concat!("shaders/passes/", $name, ".wgsl"),
            source: include_str!(concat!("../../shaders/passes/", $name, ".wgsl")),
            entry_points: &[$($entry),+],
        }
    };
}

/// Every pass, in schedule order (the CPU twins are `src/sph/passes/<name>.rs`).
pub const PASS_FILES: [ShaderFile; 12] = [
    pass_file!(
        "cell_binning",
        [
            "cell_binning_count",
            "cell_binning_scan",
            "cell_binning_scatter",
            "cell_binning_sort",
            "cell_binning",
            "cell_binning_commit",
            "cell_binning_baffle"
        ]
    ),
    pass_file!("neighbor_search", ["neighbor_search", "neighbor_search_baffle"]),
    pass_file!("density_summation", ["density_summation"]),
    pass_file!("kernel_correction", ["kernel_correction"]),
    pass_file!("viscous_force", ["viscous_force"]),
    pass_file!("fsi_viscous_force", ["fsi_viscous_force"]),
    pass_file!(
        "acoustic_first_half",
        ["acoustic_first_half_initialization", "acoustic_first_half"]
    ),
    pass_file!("fsi_pressure_force", ["fsi_pressure_force"]),
    pass_file!("solid_sub_cycle", ["solid_normal", "solid_sub_cycle"]),
    pass_file!("acoustic_second_half", ["acoustic_second_half"]),
    pass_file!("fsi_dissipation_force", ["fsi_dissipation_force"]),
    pass_file!("guards", ["guards", "guards_baffle"]),
];

/// The probe block (twin of `src/probes.rs`).
pub const PROBES: ShaderFile = ShaderFile {
    name: "probes",
    path: "shaders/probes.wgsl",
    source: include_str!("../../shaders/probes.wgsl"),
    entry_points: &["probes", "baffle_probes"],
};

/// Every WGSL file with entry points.
pub fn all_files() -> Vec<ShaderFile> {
    PASS_FILES.iter().copied().chain(std::iter::once(PROBES)).collect()
}

/// Passes of the CPU schedule without a WGSL twin yet: none since the baffle kernels.
pub const PASSES_WITHOUT_KERNEL: &[&str] = &[];
