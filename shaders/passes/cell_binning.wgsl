// Cell binning (twin of src/sph/passes/cell_binning.rs): a counting sort of every tank's fluid
// particles into that tank's cells, then the fluid data reordered by cell. Cells are indexed per
// tank (tank t owns cells cell_offset .. cell_offset + cells_per_tank), so no cell holds
// particles of two tanks. Entry points run in this order:
//   cell_binning_count    count per cell and per block of SCAN_BLOCK cells (the counts are
//                         zero: the sort of the last binning cleared them, and a new batch's
//                         buffers are zero)
//   cell_binning_scan     exclusive prefix scan of every tank's cells, one workgroup per block
//                         of SCAN_BLOCK cells of a tank (grid: blocks × tanks): the block's
//                         offset is the sum of the counts of its tank's blocks before it
//   cell_binning_scatter  particles into their cells' slots
//   cell_binning_sort     each cell's slots by particle index: the stable order of the CPU's
//                         scatter; clears the cell's count for the next binning
//   cell_binning          reorder (gather) of the fluid fields into the spare buffers, and the
//                         frozen positions of this advection step; the host then binds the two
//                         sets the other way round (ping-pong, `GpuBatch::fluid_set`), so the
//                         rest of the step reads the reordered fields with no copy back

@compute @workgroup_size(WORKGROUP_SIZE)
fn cell_binning_count(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let x = pos[i];
    if !inside_grid(x) {
        record_trip(t, GUARD_LEFT_DOMAIN, i - tanks[t].fluid_offset);
    }
    let c = cell_coords(x);
    let cell = tanks[t].cell_offset + c.y * params.grid_nx + c.x;
    cell_of[i] = cell;
    atomicAdd(&cell_count[cell], 1u);
    atomicAdd(&cell_count[block_count_index(t, (c.y * params.grid_nx + c.x) / SCAN_BLOCK)], 1u);
}

// Cells per scan block: 4 per thread of a scan workgroup.
const SCAN_BLOCK: u32 = 4u * SCAN_WORKGROUP_SIZE;

fn scan_blocks_per_tank() -> u32 {
    return (params.cells_per_tank + SCAN_BLOCK - 1u) / SCAN_BLOCK;
}

// The particle count of block `block` of tank t, kept in cell_count past every tank's cells and
// the end entry.
fn block_count_index(t: u32, block: u32) -> u32 {
    return params.n_tanks * params.cells_per_tank + 1u + t * scan_blocks_per_tank() + block;
}

var<workgroup> scan_buffer: array<u32, SCAN_WORKGROUP_SIZE>;

// Inclusive Hillis–Steele scan of `scan_buffer` across the workgroup.
fn scan_workgroup(lid: u32) {
    workgroupBarrier();
    for (var stride = 1u; stride < SCAN_WORKGROUP_SIZE; stride *= 2u) {
        var add = 0u;
        if lid >= stride {
            add = scan_buffer[lid - stride];
        }
        workgroupBarrier();
        scan_buffer[lid] += add;
        workgroupBarrier();
    }
}

@compute @workgroup_size(SCAN_WORKGROUP_SIZE)
fn cell_binning_scan(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let block = wid.x;
    let t = wid.y;
    let cells = params.cells_per_tank;
    let offset = tanks[t].cell_offset;
    // The particles of the tank's blocks before this one.
    var before = 0u;
    for (var k = lid; k < block; k += SCAN_WORKGROUP_SIZE) {
        before += atomicLoad(&cell_count[block_count_index(t, k)]);
    }
    scan_buffer[lid] = before;
    scan_workgroup(lid);
    let block_offset = scan_buffer[SCAN_WORKGROUP_SIZE - 1u];
    workgroupBarrier();
    // This block's cells, 4 per thread.
    let chunk = SCAN_BLOCK / SCAN_WORKGROUP_SIZE;
    let begin = min(block * SCAN_BLOCK + lid * chunk, cells);
    let end = min(begin + chunk, cells);
    var sum = 0u;
    for (var c = begin; c < end; c++) {
        sum += atomicLoad(&cell_count[offset + c]);
    }
    scan_buffer[lid] = sum;
    scan_workgroup(lid);
    // Cells of tank t hold exactly its particles, so its prefix starts at its fluid offset.
    var run = tanks[t].fluid_offset + block_offset + scan_buffer[lid] - sum;
    for (var c = begin; c < end; c++) {
        let n = atomicLoad(&cell_count[offset + c]);
        cell_start[offset + c] = run;
        // The count becomes the scatter cursor of the cell.
        atomicStore(&cell_count[offset + c], run);
        run += n;
    }
    if end == cells && begin < end {
        // The end of the tank's last cell (the next tank's first start, the same value).
        cell_start[offset + cells] = run;
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn cell_binning_scatter(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i >= params.n_fluid {
        return;
    }
    let slot = atomicAdd(&cell_count[cell_of[i]], 1u);
    sorted[slot] = i;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn cell_binning_sort(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let c = flat_index(gid, groups);
    if c >= params.cells_per_tank * params.n_tanks {
        return;
    }
    // The scatter cursors and the block counts are spent: zero for the next binning's count.
    atomicStore(&cell_count[c], 0u);
    let local = c % params.cells_per_tank;
    if local % SCAN_BLOCK == 0u {
        atomicStore(&cell_count[block_count_index(c / params.cells_per_tank, local / SCAN_BLOCK)], 0u);
    }
    let start = cell_start[c];
    let end = cell_start[c + 1u];
    // Insertion sort: a cell holds a handful of particles.
    for (var k = start + 1u; k < end; k++) {
        let v = sorted[k];
        var m = k;
        while m > start && sorted[m - 1u] > v {
            sorted[m] = sorted[m - 1u];
            m -= 1u;
        }
        sorted[m] = v;
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn cell_binning(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let k = flat_index(gid, groups);
    if k >= params.n_fluid {
        return;
    }
    let i = sorted[k];
    spare_pos[k] = pos[i];
    pos_frozen[k] = pos[i];
    spare_vel[k] = vel[i];
    spare_rho[k] = rho[i];
    spare_p[k] = p[i];
    spare_drho_dt[k] = drho_dt[i];
    spare_force[k] = force[i];
}

// The boundary side of the binning: every tank's baffle particles (at the positions the fluid
// sees this advection step) into that tank's cells, in the order of a stable counting sort as
// the CPU path bins its boundary particles (walls are binned once on the host; they never
// move). One workgroup per tank, over its particles only (never its cells): clear the cells
// the baffle held last step, key each particle by (cell, index), rank the keys (each particle
// counts the smaller ones: a few hundred per tank), then write the sorted list and each
// occupied cell's range. The solid sub-cycle's capacity bounds a tank's baffle at
// BAFFLE_KEYS particles.
const BAFFLE_KEYS: u32 = 1024u;
var<workgroup> baffle_keys: array<u32, BAFFLE_KEYS>;
var<workgroup> baffle_ranked: array<u32, BAFFLE_KEYS>;

@compute @workgroup_size(SCAN_WORKGROUP_SIZE)
fn cell_binning_baffle(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let t = wid.x;
    let n = params.n_baffle;
    let offset = tanks[t].cell_offset;
    let first = t * n;
    // Last step's cells (a new batch's zeros name cell 0, which only tank 0 owns).
    for (var s = lid; s < n; s += SCAN_WORKGROUP_SIZE) {
        let old = baffle_cell_of[first + s];
        if old >= offset && old < offset + params.cells_per_tank {
            baffle_cell_range[old] = vec2<u32>(0u, 0u);
        }
    }
    storageBarrier();
    workgroupBarrier();
    for (var s = lid; s < n; s += SCAN_WORKGROUP_SIZE) {
        let cc = cell_coords(baffle_wall_pos[first + s]);
        let local = cc.y * params.grid_nx + cc.x;
        baffle_cell_of[first + s] = offset + local;
        baffle_keys[s] = (local << 10u) | s;
    }
    workgroupBarrier();
    for (var s = lid; s < n; s += SCAN_WORKGROUP_SIZE) {
        let key = baffle_keys[s];
        var rank = 0u;
        for (var k = 0u; k < n; k++) {
            rank += u32(baffle_keys[k] < key);
        }
        baffle_ranked[rank] = key;
        baffle_sorted[first + rank] = first + s;
    }
    workgroupBarrier();
    // A cell's range starts at its first key and ends past its last.
    for (var r = lid; r < n; r += SCAN_WORKGROUP_SIZE) {
        let local = baffle_ranked[r] >> 10u;
        let cell = offset + local;
        if r == 0u || (baffle_ranked[r - 1u] >> 10u) != local {
            baffle_cell_range[cell].x = first + r;
        }
        if r + 1u == n || (baffle_ranked[r + 1u] >> 10u) != local {
            baffle_cell_range[cell].y = first + r + 1u;
        }
    }
}
