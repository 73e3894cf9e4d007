// Density re-initialisation for a free surface (twin of src/sph/passes/density_summation.rs):
// ρ_sum,i = ρ0/σ0 · [W(0) + Σ_j W_ij + Σ_k W_ik V_k/V0]
// over the frozen pairs with fluid and contact (walls, the tank's baffle) particles,
// ρ_i = max(ρ_sum,i, ρ0), V_i = m/ρ_i.

@compute @workgroup_size(WORKGROUP_SIZE)
fn density_summation(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = flat_index(gid, groups);
    if i >= params.n_fluid {
        return;
    }
    let xi = pos_frozen[i];
    var sigma_inner = 0.0;
    for (var s = 0u; s < inner_count(i); s++) {
        let d = xi - pos_frozen[inner_at(i, s)];
        sigma_inner += make_pair(d, squared(d)).w;
    }
    var sigma_contact = 0.0;
    for (var s = 0u; s < contact_count(i); s++) {
        let k = contact_at(i, s);
        let d = xi - k.x;
        sigma_contact += make_pair(d, squared(d)).w * k.volume;
    }
    let rho_sum =
        params.density_scale * (params.kernel_factor + sigma_inner + sigma_contact * params.inv_volume0);
    let r = max(rho_sum, params.rho0);
    rho[i] = r;
    volume[i] = params.mass / r;
}
