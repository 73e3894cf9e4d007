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
    /// Pass files whose functions this file's fused entry points call (a pass of the advection
    /// step run in the same dispatch as this one, e.g. `fsi_pressure_force` beside
    /// `acoustic_first_half`): their sources go into this file's module, between the prelude
    /// and this file, with their own entry points (which this file's pipelines do not use).
    pub includes: &'static [&'static str],
}

impl ShaderFile {
    /// The module source: the prelude, the included pass files, then the file.
    pub fn module_source(&self) -> String {
        let mut source = format!("{COMMON}\n");
        for name in self.includes {
            source.push_str(pass_file_named(name).source);
            source.push('\n');
        }
        source.push_str(self.source);
        source
    }
}

/// Workgroup memory of one baffle particle in `solid_sub_cycle` (u, v, H and P̃: 2 + 2 + 4 + 4
/// floats).
pub const SOLID_BYTES_PER_PARTICLE: u32 = 48;
/// Threads of the solid sub-cycle's workgroup and the particles one thread owns at most (as
/// `SOLID_WORKGROUP_SIZE` and `SOLID_OWN` in `shaders/passes/solid_sub_cycle.wgsl`).
pub const SOLID_WORKGROUP_SIZE: u32 = 256;
pub const SOLID_OWN: u32 = 4;
/// The line of `solid_sub_cycle.wgsl` that the host rewrites with the device's capacity.
const SOLID_CAPACITY_LINE: &str = "const SOLID_CAPACITY: u32 = 341u;";

/// Baffle particles per tank that the solid sub-cycle holds with `workgroup_bytes` of workgroup
/// memory (341 in the 16 KiB every device has; at most [`SOLID_OWN`] per thread).
pub fn solid_capacity(workgroup_bytes: u32) -> u32 {
    (workgroup_bytes / SOLID_BYTES_PER_PARTICLE).min(SOLID_OWN * SOLID_WORKGROUP_SIZE)
}

/// `file`'s module source for a device with `workgroup_bytes` of workgroup memory: the solid
/// sub-cycle's arrays sized to [`solid_capacity`], every other file as it is.
pub fn device_module_source(file: &ShaderFile, workgroup_bytes: u32) -> String {
    let source = file.module_source();
    if file.name != "solid_sub_cycle" {
        return source;
    }
    assert!(source.contains(SOLID_CAPACITY_LINE), "solid_sub_cycle.wgsl declares its capacity");
    let line = format!("const SOLID_CAPACITY: u32 = {}u;", solid_capacity(workgroup_bytes));
    source.replacen(SOLID_CAPACITY_LINE, &line, 1)
}

/// The pass file named `name` (a member of [`PASS_FILES`]).
pub fn pass_file_named(name: &str) -> &'static ShaderFile {
    PASS_FILES
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no pass file {name} in gpu::shaders::PASS_FILES"))
}

macro_rules! pass_file {
    ($name:literal, [$($entry:literal),+]) => {
        pass_file!($name, [$($entry),+], [])
    };
    ($name:literal, [$($entry:literal),+], [$($include:literal),*]) => {
        ShaderFile {
            name: $name,
            path: concat!("shaders/passes/", $name, ".wgsl"),
            source: include_str!(concat!("../../shaders/passes/", $name, ".wgsl")),
            entry_points: &[$($entry),+],
            includes: &[$($include),*],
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
            "cell_binning_baffle"
        ]
    ),
    pass_file!(
        "neighbor_search",
        ["neighbor_search", "neighbor_search_baffle", "neighbor_search_fsi"]
    ),
    pass_file!("density_summation", ["density_summation"]),
    pass_file!("kernel_correction", ["kernel_correction"]),
    pass_file!("viscous_force", ["viscous_force", "viscous_force_fsi"], ["fsi_viscous_force"]),
    pass_file!("fsi_viscous_force", ["fsi_viscous_force"]),
    pass_file!(
        "acoustic_first_half",
        ["acoustic_first_half_initialization", "acoustic_first_half", "acoustic_first_half_fsi"],
        ["fsi_pressure_force"]
    ),
    pass_file!("fsi_pressure_force", ["fsi_pressure_force"]),
    pass_file!("solid_sub_cycle", ["solid_normal", "solid_sub_cycle"]),
    pass_file!(
        "acoustic_second_half",
        [
            "acoustic_second_half",
            "acoustic_second_half_fsi",
            "acoustic_second_half_guards",
            "acoustic_second_half_fsi_guards"
        ],
        ["fsi_dissipation_force", "guards"]
    ),
    pass_file!("fsi_dissipation_force", ["fsi_dissipation_force"]),
    pass_file!("guards", ["guards", "guards_baffle"]),
];

/// The probe block (twin of `src/probes.rs`).
pub const PROBES: ShaderFile = ShaderFile {
    name: "probes",
    path: "shaders/probes.wgsl",
    source: include_str!("../../shaders/probes.wgsl"),
    entry_points: &["probes", "baffle_probes"],
    includes: &[],
};

/// Every WGSL file with entry points.
pub fn all_files() -> Vec<ShaderFile> {
    PASS_FILES.iter().copied().chain(std::iter::once(PROBES)).collect()
}

/// Passes of the CPU schedule without a WGSL twin yet: none since the baffle kernels.
pub const PASSES_WITHOUT_KERNEL: &[&str] = &[];
