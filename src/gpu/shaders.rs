//! The WGSL sources of the GPU path. Every pass file is compiled with `shaders/common.wgsl` in
//! front of it; the file, its main entry point, the compute pass's label and the benchmark id
//! carry the pass's name (STYLE.md).

/// The prelude every pass shares: parameter structs, bindings, kernel, grid.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// The prelude as compiled: the scheme's constants (`sph::scheme`, defined once) in front of
/// [`COMMON`].
pub fn common_source() -> String {
    format!("{}{COMMON}", crate::sph::scheme::wgsl_constants())
}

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
        let mut source = format!("{}\n", common_source());
        for name in self.includes {
            source.push_str(pass_file_named(name).source);
            source.push('\n');
        }
        source.push_str(self.source);
        source
    }
}

/// Workgroup memory of one baffle particle in `solid_sub_cycle` (u, v, H and P: 2 + 2 + 4 + 4
/// floats).
pub const SOLID_BYTES_PER_PARTICLE: u32 = 48;
/// Threads of the solid sub-cycle's workgroup: one per baffle particle, a multiple of this.
pub const SOLID_WORKGROUP_STEP: u32 = 32;
/// The line of `solid_sub_cycle.wgsl` that the host rewrites with a batch's workgroup size.
const SOLID_WORKGROUP_LINE: &str = "const SOLID_WORKGROUP_SIZE: u32 = 256u;";

/// The most baffle particles per tank a device's solid sub-cycle holds: one thread each, within
/// its threads per workgroup and its workgroup memory (48 bytes a particle), a multiple of
/// [`SOLID_WORKGROUP_STEP`] (256 with the limits every device has; 672 on lavapipe's 1024
/// threads and 32 KiB; 1024 with 48 KiB).
pub fn solid_capacity(limits: &wgpu::Limits) -> u32 {
    let threads =
        limits.max_compute_invocations_per_workgroup.min(limits.max_compute_workgroup_size_x);
    let fit = threads.min(limits.max_compute_workgroup_storage_size / SOLID_BYTES_PER_PARTICLE);
    fit / SOLID_WORKGROUP_STEP * SOLID_WORKGROUP_STEP
}

/// The solid sub-cycle's workgroup for a baffle of `particles` per tank: the count rounded up
/// to a multiple of [`SOLID_WORKGROUP_STEP`]; `None` past [`solid_capacity`].
pub fn solid_workgroup_size(particles: usize, limits: &wgpu::Limits) -> Option<u32> {
    let size = (particles.max(1) as u32).div_ceil(SOLID_WORKGROUP_STEP) * SOLID_WORKGROUP_STEP;
    (size <= solid_capacity(limits)).then_some(size)
}

/// The module of `solid_sub_cycle.wgsl` with a workgroup (and workgroup arrays) of `size`
/// threads.
pub fn solid_module_source(size: u32) -> String {
    let source = pass_file_named("solid_sub_cycle").module_source();
    assert!(source.contains(SOLID_WORKGROUP_LINE), "solid_sub_cycle.wgsl declares its workgroup");
    let line = format!("const SOLID_WORKGROUP_SIZE: u32 = {size}u;");
    source.replacen(SOLID_WORKGROUP_LINE, &line, 1)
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
