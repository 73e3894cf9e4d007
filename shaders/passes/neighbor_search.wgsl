// Neighbour search (twin of src/sph/passes/neighbor_search.rs). The CPU path stores, per fluid
// particle, the fluid and boundary particles within 2h of the positions at the start of the
// advection step. The device keeps only those frozen positions and the cell list, and every pass
// walks the same cells in the same order, so the pairs, their kernel values and the order of
// every sum are the CPU's. This pass counts the pairs and raises the overflow guard where the
// CPU lists would overflow.

@compute @workgroup_size(WORKGROUP_SIZE)
fn neighbor_search(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let win = cell_window(xi);
    var inner = 0u;
    var contact = 0u;
    for (var y = win.y0; y <= win.y1; y++) {
        let row = y * params.grid_nx;
        let fluid_row = tanks[t].cell_offset + row;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            if j != i && squared(xi - pos_frozen[j]) < params.cutoff_sq {
                inner += 1u;
            }
        }
        let b0 = boundary_cell_start[row + win.x0];
        let b1 = boundary_cell_start[row + win.x1 + 1u];
        for (var s = b0; s < b1; s++) {
            if squared(xi - boundary_pos[boundary_sorted[s]]) < params.cutoff_sq {
                contact += 1u;
            }
        }
        let bc = tanks[t].cell_offset + row;
        for (var s = baffle_cell_start[bc + win.x0]; s < baffle_cell_start[bc + win.x1 + 1u]; s++) {
            if squared(xi - baffle_wall_pos[baffle_sorted[s]]) < params.cutoff_sq {
                contact += 1u;
            }
        }
    }
    if inner > params.inner_capacity || contact > params.contact_capacity {
        record_trip(t, GUARD_NEIGHBOR_OVERFLOW, i - tanks[t].fluid_offset);
    }
}

// The same pairs seen from the baffle (the CPU's `fluid_neighbors` of every baffle particle):
// a baffle particle with more fluid neighbours than its list holds raises the overflow guard,
// recorded as particle fluid_count + s of its tank (past the fluid: a baffle particle).
@compute @workgroup_size(WORKGROUP_SIZE)
fn neighbor_search_baffle(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.x;
    if b >= params.n_baffle * params.n_tanks {
        return;
    }
    let t = b / params.n_baffle;
    let xs = baffle_wall_pos[b];
    let win = cell_window(xs);
    var count = 0u;
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var f = cell_start[fluid_row + win.x0]; f < cell_start[fluid_row + win.x1 + 1u]; f++) {
            if squared(xs - pos_frozen[f]) < params.cutoff_sq {
                count += 1u;
            }
        }
    }
    if count > params.fsi_capacity {
        record_trip(t, GUARD_NEIGHBOR_OVERFLOW, tanks[t].fluid_count + b % params.n_baffle);
    }
}
