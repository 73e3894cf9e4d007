// The probe block of every tank, reduced on the device (SPEC §4; twin of src/probes.rs and
// src/sph/measure.rs): free-surface height at each gauge, Shepard-interpolated velocity at each
// probe point, and the sums Σ ½ m v² and Σ m g (y - y_rest), y_rest the tank's mean height at t = 0. One workgroup per (item, tank); the block of
// tank t is probe[t · stride ..], stride = n_gauges + 2 n_velocity_probes + 2.

const PROBE_WORKGROUP_SIZE: u32 = 256u;

var<workgroup> reduce_a: array<f32, PROBE_WORKGROUP_SIZE>;
var<workgroup> reduce_b: array<f32, PROBE_WORKGROUP_SIZE>;
var<workgroup> reduce_c: array<f32, PROBE_WORKGROUP_SIZE>;

fn probe_stride() -> u32 {
    return params.n_gauges + 2u * params.n_velocity_probes + 2u;
}

@compute @workgroup_size(PROBE_WORKGROUP_SIZE)
fn probes(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let item = wid.x;
    let t = wid.y;
    let first = tanks[t].fluid_offset;
    let count = tanks[t].fluid_count;
    let is_gauge = item < params.n_gauges;
    let is_velocity = !is_gauge && item < params.n_gauges + params.n_velocity_probes;
    let point = probe_points[min(item, params.n_gauges + params.n_velocity_probes - 1u)];
    var a = 0.0;
    var b = 0.0;
    var c = 0.0;
    for (var k = lid; k < count; k += PROBE_WORKGROUP_SIZE) {
        let i = first + k;
        let x = pos[i];
        if is_gauge {
            if abs(x.x - point.x) <= params.h {
                a = max(a, x.y + params.half_dp);
            }
        } else if is_velocity {
            let r2 = squared(x - point);
            if r2 < params.cutoff_sq {
                let wv = kernel_w(sqrt(r2)) * volume[i];
                let v = vel[i];
                a += v.x * wv;
                b += v.y * wv;
                c += wv;
            }
        } else {
            let v = vel[i];
            a += 0.5 * params.mass * squared(v);
            b += params.weight * (x.y - tanks[t].rest_height);
        }
    }
    reduce_a[lid] = a;
    reduce_b[lid] = b;
    reduce_c[lid] = c;
    workgroupBarrier();
    for (var half = PROBE_WORKGROUP_SIZE / 2u; half > 0u; half /= 2u) {
        if lid < half {
            if is_gauge {
                reduce_a[lid] = max(reduce_a[lid], reduce_a[lid + half]);
            } else {
                reduce_a[lid] += reduce_a[lid + half];
                reduce_b[lid] += reduce_b[lid + half];
                reduce_c[lid] += reduce_c[lid + half];
            }
        }
        workgroupBarrier();
    }
    if lid == 0u {
        let base = t * probe_stride();
        if is_gauge {
            probe[base + item] = reduce_a[0];
        } else if is_velocity {
            let den = reduce_c[0];
            let u = select(vec2<f32>(0.0), vec2<f32>(reduce_a[0], reduce_b[0]) / den, den > 0.0);
            let slot = base + params.n_gauges + 2u * (item - params.n_gauges);
            probe[slot] = u.x;
            probe[slot + 1u] = u.y;
        } else {
            let slot = base + params.n_gauges + 2u * params.n_velocity_probes;
            probe[slot] = reduce_a[0];
            probe[slot + 1u] = reduce_b[0];
        }
    }
}
