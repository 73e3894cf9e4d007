// Guards (twin of src/sph/passes/guards.rs): a fluid particle faster than U_ref, or with a
// non-finite position, velocity, density or pressure, raises its tank's flag on the device; the
// host reads the flags with the probe block and stops the run with the first trip.

@compute @workgroup_size(WORKGROUP_SIZE)
fn guards(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.n_fluid {
        return;
    }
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
