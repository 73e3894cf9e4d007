// Guards (twin of src/sph/passes/guards.rs): a fluid particle faster than U_ref, or with a
// non-finite position, velocity, density or pressure, raises its tank's flag on the device; the
// host reads the flags with the probe block and stops the run with the first trip. In an
// advection step the guards run in the last acoustic second half (`acoustic_second_half_guards`,
// `acoustic_second_half_fsi_guards`); these entry points run them alone.

// Fluid particle i of the batch.
fn guard_fluid(i: u32) {
    let t = particle_tank[i];
    let local = i - tanks[t].fluid_offset;
    let v = vel[i];
    let finite = is_finite_vec2(v) && is_finite_vec2(pos[i]) && is_finite_f32(rho[i])
        && is_finite_f32(p[i]);
    if !finite {
        record_trip(t, GUARD_NON_FINITE, local);
    } else if !(squared(v) <= params.speed_limit_sq) {
        record_trip(t, GUARD_SPEED, local);
    }
}

fn is_finite_mat2(m: mat2x2<f32>) -> bool {
    return is_finite_vec2(m[0]) && is_finite_vec2(m[1]);
}

// The baffle's guard (the CPU's `Trip::BaffleNonFinite`) for baffle particle b of the batch: a
// non-finite position, velocity or deformation gradient raises the non-finite flag as particle
// fluid_count + s of its tank.
fn guard_baffle(b: u32) {
    let t = b / params.n_baffle;
    let finite = is_finite_vec2(baffle_displacement[b]) && is_finite_vec2(baffle_vel[b])
        && is_finite_mat2(baffle_displacement_gradient[b]);
    if !finite {
        record_trip(t, GUARD_NON_FINITE, tanks[t].fluid_count + b % params.n_baffle);
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn guards(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i < params.n_fluid {
        guard_fluid(i);
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn guards_baffle(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let b = flat_index(gid, groups);
    if b < params.n_baffle * params.n_tanks {
        guard_baffle(b);
    }
}
