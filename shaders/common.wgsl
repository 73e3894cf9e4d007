// Shared by every pass of the GPU path: the parameter structs (mirrored field for field by
// `src/gpu/layout.rs`, checked by `tests/gpu_shaders.rs`), the bindings of the one buffer set that
// holds all tanks, the Wendland C2 kernel and the cell grid. Each pass file is compiled with this
// prelude in front of it.

// Threads per workgroup of the per-particle and per-cell passes.
const WORKGROUP_SIZE: u32 = 128u;
// Threads of the per-tank scan workgroup of `cell_binning`.
const SCAN_WORKGROUP_SIZE: u32 = 256u;
// Guard words per tank: 0 non-finite, 1 speed, 2 left the grid, 3 neighbour overflow. Each holds
// `step << 20 | particle` of the first trip (0xffffffff: none), particle counted within its tank.
const GUARD_WORDS: u32 = 4u;
const GUARD_NON_FINITE: u32 = 0u;
const GUARD_SPEED: u32 = 1u;
const GUARD_LEFT_DOMAIN: u32 = 2u;
const GUARD_NEIGHBOR_OVERFLOW: u32 = 3u;
const GUARD_PARTICLE_BITS: u32 = 20u;

// Constants of the batch, derived on the host from `SimParams` (same f32 values as the CPU path).
struct Params {
    // Lower-left corner of every tank's cell grid (m).
    grid_origin: vec2<f32>,
    // Cell size 2h (m).
    cell_size: f32,
    grid_nx: u32,
    grid_ny: u32,
    // nx · ny.
    cells_per_tank: u32,
    n_tanks: u32,
    // Fluid particles of all tanks.
    n_fluid: u32,
    // Boundary particles (walls and fixed baffle), stored once for all tanks.
    n_boundary: u32,
    // Smoothing length h (m).
    h: f32,
    // (2h)² (m²).
    cutoff_sq: f32,
    // Wendland C2 factor 7/(4π h²) = W(0) (1/m²).
    kernel_factor: f32,
    rho0: f32,
    mu: f32,
    c0: f32,
    // Fluid particle mass m (kg per m of width).
    mass: f32,
    // ρ0/σ0 (kg m⁰): the density summation's scale.
    density_scale: f32,
    // 1/V0 (1/m²).
    inv_volume0: f32,
    // 1/(ρ0 c0).
    inv_rho0_c0: f32,
    // Acoustic step dt (s).
    acoustic_dt: f32,
    // 0.01 h (m), the viscous term's regulariser.
    viscous_eps: f32,
    // U_ref² (m²/s²), the guards' speed limit squared.
    speed_limit_sq: f32,
    // Neighbour-list capacities of the CPU path (overflow is a guard trip on both paths).
    inner_capacity: u32,
    contact_capacity: u32,
    // 1: clip the wall-pressure extrapolation at zero (fluid.clip_wall_pressure).
    clip_wall_pressure: u32,
    // Probe block: gauges (x in probe_points[0 .. n_gauges]), then velocity probes.
    n_gauges: u32,
    n_velocity_probes: u32,
    // dp/2 (m), added to the highest particle for the free-surface height.
    half_dp: f32,
    // m g (N per m of width), for the potential energy.
    weight: f32,
    // Baffle particles per tank (0: no coupled baffle); every tank has the same baffle.
    n_baffle: u32,
    // Solid sub-steps per acoustic step and acoustic steps per advection step.
    solid_sub_steps: u32,
    acoustic_steps: u32,
    // Solid sub-step dt_s (s), Σ dt_s = dt.
    solid_dt: f32,
    // Volume V0 (m²) and mass ρ_s V0 (kg per m of width) of every baffle particle.
    baffle_volume: f32,
    baffle_mass: f32,
    // Lamé λ and 2G of the solid (Pa).
    solid_lambda: f32,
    solid_two_shear: f32,
    // ρ_s c_s h (kg/m/s) and κ/W(0) (m²) of the solid's artificial damping.
    solid_rho_c_h: f32,
    solid_damping: f32,
    // Fluid neighbours a baffle particle's list holds on the CPU path (overflow is a trip).
    fsi_capacity: u32,
    // Stride of the solid's reference neighbour lists.
    solid_capacity: u32,
    // Words of a tank's probe block after the fluid's (0 without a coupled baffle): force (x,
    // y), BK, BE, the von Mises strain of each particle row, the deflection of each probe row.
    baffle_probe_words: u32,
}

// One tank of the batch for the current advection step.
struct TankParams {
    // Gravity and excitation at this advection step (m/s²).
    body_acceleration: vec2<f32>,
    // First fluid particle of this tank and their count.
    fluid_offset: u32,
    fluid_count: u32,
    // First cell of this tank in the batch's cell arrays.
    cell_offset: u32,
    // Advection step within the current submission (guards record it).
    step: u32,
    // Mean fluid height at t = 0 (m): the potential energy is summed about it, in f32.
    rest_height: f32,
    // Commanded base velocity u_x (m/s) held over this advection step (0: base fixed).
    base_velocity: f32,
}

// A reference neighbour of a solid particle (as `Neighbor` of the CPU path): index within the
// tank's baffle, W0, dW0, r0 and e0.
struct SolidNeighbor {
    j: u32,
    w: f32,
    dw: f32,
    r: f32,
    e: vec2<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> tanks: array<TankParams>;
// Tank of every fluid particle.
@group(0) @binding(2) var<storage, read_write> particle_tank: array<u32>;
// Fluid fields (structure of arrays, docs/method.md §7), all tanks one after the other.
@group(0) @binding(3) var<storage, read_write> pos: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> vel: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> rho: array<f32>;
@group(0) @binding(6) var<storage, read_write> p: array<f32>;
@group(0) @binding(7) var<storage, read_write> drho_dt: array<f32>;
@group(0) @binding(8) var<storage, read_write> force: array<vec2<f32>>;
@group(0) @binding(9) var<storage, read_write> force_prior: array<vec2<f32>>;
@group(0) @binding(10) var<storage, read_write> correction: array<mat2x2<f32>>;
@group(0) @binding(11) var<storage, read_write> volume: array<f32>;
// Positions at the start of the advection step: the pairs and their kernel values are those of
// these positions for the whole step, as the CPU path's frozen neighbour lists.
@group(0) @binding(12) var<storage, read_write> pos_frozen: array<vec2<f32>>;
// Cell-linked list of the fluid (per-step scratch).
@group(0) @binding(13) var<storage, read_write> cell_of: array<u32>;
// cell_start[c]..cell_start[c + 1]: the fluid particles of global cell c (after the reorder).
@group(0) @binding(14) var<storage, read_write> cell_start: array<u32>;
// Counts, then scatter cursors, of the counting sort; past every tank's cells, the counts per
// scan block (`cell_binning.wgsl`).
@group(0) @binding(15) var<storage, read_write> cell_count: array<atomic<u32>>;
@group(0) @binding(16) var<storage, read_write> sorted: array<u32>;
// Destination of the reorder: the other set of the six fields above, bound the other way round
// after it (ping-pong, `GpuBatch::fluid_set`).
@group(0) @binding(17) var<storage, read_write> spare_pos: array<vec2<f32>>;
@group(0) @binding(18) var<storage, read_write> spare_vel: array<vec2<f32>>;
@group(0) @binding(19) var<storage, read_write> spare_rho: array<f32>;
@group(0) @binding(20) var<storage, read_write> spare_p: array<f32>;
@group(0) @binding(21) var<storage, read_write> spare_drho_dt: array<f32>;
@group(0) @binding(22) var<storage, read_write> spare_force: array<vec2<f32>>;
// Boundary particles, shared by all tanks, and their (static) cell list over one tank's grid.
@group(0) @binding(23) var<storage, read_write> boundary_pos: array<vec2<f32>>;
@group(0) @binding(24) var<storage, read_write> boundary_normal: array<vec2<f32>>;
@group(0) @binding(25) var<storage, read_write> boundary_vel: array<vec2<f32>>;
@group(0) @binding(26) var<storage, read_write> boundary_acc_ave: array<vec2<f32>>;
@group(0) @binding(27) var<storage, read_write> boundary_volume: array<f32>;
@group(0) @binding(28) var<storage, read_write> boundary_cell_start: array<u32>;
@group(0) @binding(29) var<storage, read_write> boundary_sorted: array<u32>;
// GUARD_WORDS per tank.
@group(0) @binding(30) var<storage, read_write> guard: array<atomic<u32>>;
// Probe block per tank (see probes.wgsl), and the probe points.
@group(0) @binding(31) var<storage, read_write> probe: array<f32>;
@group(0) @binding(32) var<storage, read_write> probe_points: array<vec2<f32>>;
// The coupled baffle (docs/method.md §3.3–3.4), params.n_baffle particles per tank, tank t at
// t · n_baffle: the solid's state, its scratch, and what the fluid sees of it. The state is
// integrated as the displacement u = r - r0 and H = F - I, not r and F: a sub-step's v dt_s/2 is
// below the f32 spacing of a coordinate near 0.5 m at the paper's resolution (SolidBody in
// src/solid/state.rs); r = r0 + u and F = I + H are formed where they are used.
@group(0) @binding(33) var<storage, read_write> baffle_displacement: array<vec2<f32>>;
@group(0) @binding(34) var<storage, read_write> baffle_vel: array<vec2<f32>>;
@group(0) @binding(35) var<storage, read_write> baffle_displacement_gradient: array<mat2x2<f32>>;
@group(0) @binding(36) var<storage, read_write> baffle_deformation_rate: array<mat2x2<f32>>;
// Bindings 37–39 are free (the sub-cycle's scratch lives in workgroup memory and registers).
// Velocity averaged over the last acoustic step (for ā), and the acceleration the fluid sees (ā of
// the prescribed particles, zero for the free ones). The fluid sees baffle_vel, the velocity at
// the end of the acoustic step (see src/sph/passes/solid_sub_cycle.rs).
@group(0) @binding(40) var<storage, read_write> baffle_vel_ave: array<vec2<f32>>;
@group(0) @binding(41) var<storage, read_write> baffle_wall_acc: array<vec2<f32>>;
// Positions the fluid sees during the advection step (frozen at its start) and current normals.
@group(0) @binding(42) var<storage, read_write> baffle_wall_pos: array<vec2<f32>>;
@group(0) @binding(43) var<storage, read_write> baffle_normal: array<vec2<f32>>;
// Fluid forces on every baffle particle (N per m of width).
@group(0) @binding(44) var<storage, read_write> baffle_viscous_force: array<vec2<f32>>;
@group(0) @binding(45) var<storage, read_write> baffle_pressure_force: array<vec2<f32>>;
@group(0) @binding(46) var<storage, read_write> baffle_dissipation_force: array<vec2<f32>>;
// Reference configuration, one tank's worth shared by all (indices within a tank's baffle).
@group(0) @binding(47) var<storage, read_write> baffle_pos0: array<vec2<f32>>;
@group(0) @binding(48) var<storage, read_write> baffle_normal0: array<vec2<f32>>;
// params.solid_capacity slots per particle, as baffle_neighbors: the pair's gradient weights
// (g_ij.xy, g_ji.xy), ∇φ_i = Σ_j (φ_j - φ_i) ⊗ g_ij (src/solid/passes/solid_reference.rs).
@group(0) @binding(49) var<storage, read_write> baffle_gradient0: array<vec4<f32>>;
// 1: a prescribed (base) particle.
@group(0) @binding(50) var<storage, read_write> baffle_constrained: array<u32>;
// params.solid_capacity slots per particle, baffle_neighbor_count[s] of them used.
@group(0) @binding(51) var<storage, read_write> baffle_neighbors: array<SolidNeighbor>;
@group(0) @binding(52) var<storage, read_write> baffle_neighbor_count: array<u32>;
// Cell list of the baffle particles in every tank's cells: per cell (global index) the range
// [x, y) of `baffle_sorted` (global baffle particle indices); (0, 0) where the cell holds none.
// `baffle_cell_of` is every particle's cell, so the next binning clears only those cells.
@group(0) @binding(53) var<storage, read_write> baffle_cell_range: array<vec2<u32>>;
@group(0) @binding(55) var<storage, read_write> baffle_sorted: array<u32>;
@group(0) @binding(56) var<storage, read_write> baffle_cell_of: array<u32>;
// Acoustic step within the advection step, per tank (solid_normal resets it, solid_sub_cycle
// advances it).
@group(0) @binding(57) var<storage, read_write> baffle_clock: array<u32>;
// Base displacement x (m) in the middle and at the end of every solid sub-step, per submission
// step, tank, acoustic step and sub-step (computed in f64 on the host, as the CPU path does).
@group(0) @binding(58) var<storage, read_write> base_table: array<vec2<f32>>;
// Active strain (docs/method.md §3.5, `sph::active_strain`): per reference particle its layer (0
// left, 1 right, 2 centre, as a float) and (b² - y0²)/b²; per submission step and tank the layer
// strains χ_layer (1 - e^(-2 t_c)) (left, right, centre, 0). All zeros without an active strain.
@group(0) @binding(59) var<storage, read_write> baffle_active_profile: array<vec2<f32>>;
@group(0) @binding(60) var<storage, read_write> active_table: array<vec4<f32>>;
// The rows of the baffle for the probe block's baffle part: the number of rows and of
// deformation probes, then per reference particle the index of its row (particles of one
// reference height, ascending), then per deformation probe the row it reads.
@group(0) @binding(61) var<storage, read_write> baffle_row: array<u32>;
// The frozen pairs of the advection step, written by `neighbor_search` in the order the CPU's
// neighbour lists hold them and read by every interaction pass of the step instead of walking
// cells. Slot-major: pair slot s of fluid particle i at s · n_fluid + i (a warp reading slot s
// of consecutive particles reads consecutive words). Inner pairs hold the fluid neighbour's
// index; contact pairs a wall particle's index, or a baffle particle's global index with
// CONTACT_BAFFLE set (see `contact_at`).
@group(0) @binding(62) var<storage, read_write> inner_pairs: array<u32>;
@group(0) @binding(63) var<storage, read_write> contact_pairs: array<u32>;
// Pairs found per fluid particle (inner, contact), also past the capacities (then the overflow
// guard trips, as on the CPU; the passes read at most a capacity of them).
@group(0) @binding(64) var<storage, read_write> pair_count: array<vec2<u32>>;

// The same pairs seen from each baffle particle (the CPU's `fluid_neighbors`): the fluid
// particles within 2h of its frozen position, slot-major (slot s of baffle particle b at
// s · n_baffle · n_tanks + b), written by `neighbor_search_baffle`, and their counts.
@group(0) @binding(65) var<storage, read_write> fsi_pairs: array<u32>;
@group(0) @binding(66) var<storage, read_write> fsi_count: array<u32>;

// A contact entry with this bit names a baffle particle.
const CONTACT_BAFFLE: u32 = 0x80000000u;

// The thread index of a one-dimensional pass dispatched as a grid of workgroups (x, y, 1): a
// batch past the adapter's workgroups per dimension (65,535: 8.4 M particles at 128 threads)
// spreads its workgroups over rows (see `GpuBatch::workgroups`).
fn flat_index(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * WORKGROUP_SIZE;
}

fn is_finite_f32(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn is_finite_vec2(v: vec2<f32>) -> bool {
    return is_finite_f32(v.x) && is_finite_f32(v.y);
}

// Wendland C2, as `kernel.rs` writes it: W(r) (1/m²), zero at and beyond 2h.
fn kernel_w(r: f32) -> f32 {
    let q = r / params.h;
    if q >= 2.0 {
        return 0.0;
    }
    let s = 1.0 - 0.5 * q;
    let s2 = s * s;
    return params.kernel_factor * s2 * s2 * (1.0 + 2.0 * q);
}

// ∂W/∂r (1/m³, ≤ 0), zero at and beyond 2h.
fn kernel_dw(r: f32) -> f32 {
    let q = r / params.h;
    if q >= 2.0 {
        return 0.0;
    }
    let s = 1.0 - 0.5 * q;
    return -5.0 * params.kernel_factor * q * s * s * s / params.h;
}

// Cell coordinates of a position, clamped to the grid (NaN goes to 0), as
// `CellGrid::index_clamped`.
fn cell_coords(x: vec2<f32>) -> vec2<u32> {
    var f = (x - params.grid_origin) / params.cell_size;
    // `!(f >= 0)` also catches NaN.
    if !(f.x >= 0.0) {
        f.x = 0.0;
    }
    if !(f.y >= 0.0) {
        f.y = 0.0;
    }
    let cx = min(u32(f.x), params.grid_nx - 1u);
    let cy = min(u32(f.y), params.grid_ny - 1u);
    return vec2<u32>(cx, cy);
}

// Whether a position lies inside the grid, as `CellGrid::coords(p).is_some()`.
fn inside_grid(x: vec2<f32>) -> bool {
    let f = (x - params.grid_origin) / params.cell_size;
    return f.x >= 0.0 && f.y >= 0.0 && f.x < f32(params.grid_nx) && f.y < f32(params.grid_ny);
}

// The 3 × 3 cells around a particle: rows y0..=y1, columns x0..=x1 (contiguous in a row).
struct CellWindow {
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
}

fn cell_window(x: vec2<f32>) -> CellWindow {
    let c = cell_coords(x);
    var w: CellWindow;
    w.x0 = select(c.x - 1u, 0u, c.x == 0u);
    w.x1 = min(c.x + 1u, params.grid_nx - 1u);
    w.y0 = select(c.y - 1u, 0u, c.y == 0u);
    w.y1 = min(c.y + 1u, params.grid_ny - 1u);
    return w;
}

// A neighbour pair of the frozen positions, with its kernel values (as `Neighbor`).
struct Pair {
    w: f32,
    dw: f32,
    r: f32,
    e: vec2<f32>,
}

fn make_pair(d: vec2<f32>, r2: f32) -> Pair {
    var n: Pair;
    n.r = sqrt(r2);
    // Coincident particles get no direction (and no gradient).
    n.e = select(vec2<f32>(0.0), d / n.r, n.r > 0.0);
    n.w = kernel_w(n.r);
    n.dw = kernel_dw(n.r);
    return n;
}

fn squared(d: vec2<f32>) -> f32 {
    return d.x * d.x + d.y * d.y;
}

// The equation of state p = ρ0 c0² (ρ/ρ0 - 1) (Pa).
fn pressure_of(density: f32) -> f32 {
    return params.rho0 * params.c0 * params.c0 * (density / params.rho0 - 1.0);
}

// Riemann dissipation D(u) = ρ0 c0 u min(3 max(u, 0)/c0, 1) (Pa), of the fluid's second half and
// the baffle's dissipation force alike.
fn riemann_dissipation(u: f32) -> f32 {
    return params.rho0 * params.c0 * u * min(RIEMANN_LIMITER * max(u, 0.0) / params.c0, 1.0);
}

// The frozen pairs of fluid particle i: how many of each list to read, and entry s.
fn inner_count(i: u32) -> u32 {
    return min(pair_count[i].x, params.inner_capacity);
}

fn contact_count(i: u32) -> u32 {
    return min(pair_count[i].y, params.contact_capacity);
}

fn inner_at(i: u32, s: u32) -> u32 {
    return inner_pairs[s * params.n_fluid + i];
}

// The fluid pairs of baffle particle b: how many to read, and entry s.
fn fsi_pair_count(b: u32) -> u32 {
    return min(fsi_count[b], params.fsi_capacity);
}

fn fsi_at(b: u32, s: u32) -> u32 {
    return fsi_pairs[s * params.n_baffle * params.n_tanks + b];
}

// A particle of the contact space (docs/method.md §3.3), a wall or the tank's baffle: what the
// fluid sees of it during the advection step.
struct Contact {
    // Position frozen at the step's start (m).
    x: vec2<f32>,
    volume: f32,
    vel: vec2<f32>,
    // The acceleration of the wall-pressure extrapolation (ā).
    acc: vec2<f32>,
    normal: vec2<f32>,
}

fn contact_at(i: u32, s: u32) -> Contact {
    let entry = contact_pairs[s * params.n_fluid + i];
    var c: Contact;
    if (entry & CONTACT_BAFFLE) != 0u {
        let k = entry & ~CONTACT_BAFFLE;
        c.x = baffle_wall_pos[k];
        c.volume = params.baffle_volume;
        c.vel = baffle_vel[k];
        c.acc = baffle_wall_acc[k];
        c.normal = baffle_normal[k];
    } else {
        c.x = boundary_pos[entry];
        c.volume = boundary_volume[entry];
        c.vel = boundary_vel[entry];
        c.acc = boundary_acc_ave[entry];
        c.normal = boundary_normal[entry];
    }
    return c;
}

fn record_trip(tank: u32, word: u32, local_particle: u32) {
    let key = (tanks[tank].step << GUARD_PARTICLE_BITS) | local_particle;
    atomicMin(&guard[tank * GUARD_WORDS + word], key);
}

fn identity2() -> mat2x2<f32> {
    return mat2x2<f32>(1.0, 0.0, 0.0, 1.0);
}

// Baffle particle b (index s within its tank): current position r0 + u and F = I + H.
fn baffle_position(b: u32, s: u32) -> vec2<f32> {
    return baffle_pos0[s] + baffle_displacement[b];
}

fn baffle_deformation(b: u32) -> mat2x2<f32> {
    return identity2() + baffle_displacement_gradient[b];
}

// Matrix products written out as `math::Mat2` computes them (each product rounded, then the
// sum), so no compiler can contract them into fused multiply-adds. m[column][row].
fn mat_mul(a: mat2x2<f32>, b: mat2x2<f32>) -> mat2x2<f32> {
    let xx = a[0].x * b[0].x + a[1].x * b[0].y;
    let xy = a[0].x * b[1].x + a[1].x * b[1].y;
    let yx = a[0].y * b[0].x + a[1].y * b[0].y;
    let yy = a[0].y * b[1].x + a[1].y * b[1].y;
    return mat2x2<f32>(xx, yx, xy, yy);
}

fn mat_vec(a: mat2x2<f32>, v: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a[0].x * v.x + a[1].x * v.y, a[0].y * v.x + a[1].y * v.y);
}

// Green–Lagrange strain E = ½(FᵀF - I) (`material::green_strain`).
fn green_strain(f: mat2x2<f32>) -> mat2x2<f32> {
    return (mat_mul(transpose(f), f) - identity2()) * 0.5;
}

// The active stretch of reference particle s under a step's layer strains
// (`ActiveStrainProfile::stretch`; 1 without active strain, where the profile is zero).
fn active_stretch(s: u32, strains: vec4<f32>) -> f32 {
    let profile = baffle_active_profile[s];
    let e = -strains[u32(profile.x)] * profile.y;
    return sqrt(1.0 + 2.0 * e);
}
