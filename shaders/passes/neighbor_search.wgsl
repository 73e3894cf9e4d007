// Neighbour search (twin of src/sph/passes/neighbor_search.rs): per fluid particle, the fluid
// and contact (wall and baffle) particles within 2h of the positions at the start of the advection
// step, stored as the step's frozen pairs (`inner_pairs`, `contact_pairs` in common.wgsl) in the
// CPU lists' order: fluid neighbours row by row of the 3 × 3 cells; contact neighbours cell by
// cell, each cell's walls before the tank's baffle particles. Every interaction pass of the step
// reads these lists, so the pairs and the order of every sum are the CPU's. Past a capacity the
// pairs are counted but not stored, and the overflow guard trips where the CPU lists overflow.

// Fluid particle i of the batch.
fn neighbor_search_at(i: u32) {
    let t = particle_tank[i];
    let xi = pos_frozen[i];
    let win = cell_window(xi);
    let stride = params.n_fluid;
    var inner = 0u;
    var contact = 0u;
    for (var y = win.y0; y <= win.y1; y++) {
        let row = y * params.grid_nx;
        let fluid_row = tanks[t].cell_offset + row;
        for (var j = cell_start[fluid_row + win.x0]; j < cell_start[fluid_row + win.x1 + 1u]; j++) {
            if j != i && squared(xi - pos_frozen[j]) < params.cutoff_sq {
                if inner < params.inner_capacity {
                    inner_pairs[inner * stride + i] = j;
                }
                inner += 1u;
            }
        }
    }
    for (var y = win.y0; y <= win.y1; y++) {
        let row = y * params.grid_nx;
        for (var x = win.x0; x <= win.x1; x++) {
            let c = row + x;
            for (var s = boundary_cell_start[c]; s < boundary_cell_start[c + 1u]; s++) {
                let k = boundary_sorted[s];
                if squared(xi - boundary_pos[k]) < params.cutoff_sq {
                    if contact < params.contact_capacity {
                        contact_pairs[contact * stride + i] = k;
                    }
                    contact += 1u;
                }
            }
            let range = baffle_cell_range[tanks[t].cell_offset + c];
            for (var s = range.x; s < range.y; s++) {
                let k = baffle_sorted[s];
                if squared(xi - baffle_wall_pos[k]) < params.cutoff_sq {
                    if contact < params.contact_capacity {
                        contact_pairs[contact * stride + i] = k | CONTACT_BAFFLE;
                    }
                    contact += 1u;
                }
            }
        }
    }
    pair_count[i] = vec2<u32>(inner, contact);
    if inner > params.inner_capacity || contact > params.contact_capacity {
        record_trip(t, GUARD_NEIGHBOR_OVERFLOW, i - tanks[t].fluid_offset);
    }
}

// The same pairs seen from the baffle (the CPU's `fluid_neighbors` of every baffle particle),
// stored in `fsi_pairs` row by row of the 3 × 3 cells as the CPU walks them; a baffle particle
// with more fluid neighbours than its list holds raises the overflow guard, recorded as particle
// fluid_count + s of its tank (past the fluid: a baffle particle).
// Baffle particle b of the batch.
fn neighbor_search_baffle_at(b: u32) {
    let n_all = params.n_baffle * params.n_tanks;
    let t = b / params.n_baffle;
    let xs = baffle_wall_pos[b];
    let win = cell_window(xs);
    var count = 0u;
    for (var y = win.y0; y <= win.y1; y++) {
        let fluid_row = tanks[t].cell_offset + y * params.grid_nx;
        for (var f = cell_start[fluid_row + win.x0]; f < cell_start[fluid_row + win.x1 + 1u]; f++) {
            if squared(xs - pos_frozen[f]) < params.cutoff_sq {
                if count < params.fsi_capacity {
                    fsi_pairs[count * n_all + b] = f;
                }
                count += 1u;
            }
        }
    }
    fsi_count[b] = count;
    if count > params.fsi_capacity {
        record_trip(t, GUARD_NEIGHBOR_OVERFLOW, tanks[t].fluid_count + b % params.n_baffle);
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn neighbor_search(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        neighbor_search_at(i);
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn neighbor_search_baffle(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let b = flat_index(gid, groups);
    if b < params.n_baffle * params.n_tanks {
        neighbor_search_baffle_at(b);
    }
}

// With a coupled baffle, the advection step searches both in one dispatch: items past the fluid
// are the batch's baffle particles (each side reads the cells and the frozen positions and
// writes only its own lists).
@compute @workgroup_size(WORKGROUP_SIZE)
fn neighbor_search_fsi(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        neighbor_search_at(i);
    } else if i - params.n_fluid < params.n_baffle * params.n_tanks {
        neighbor_search_baffle_at(i - params.n_fluid);
    }
}
