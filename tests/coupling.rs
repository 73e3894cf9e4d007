//! Fluid–baffle coupling (docs/method.md §3.4): the force the baffle feels is, pair for pair, the
//! opposite of the force the fluid feels from it, to rounding.

use slosh::case::Case;
use slosh::math::Vec2;
use slosh::neighbors::NeighborLists;
use slosh::sph::passes::acoustic_first_half::acoustic_first_half;
use slosh::sph::passes::acoustic_second_half::acoustic_second_half;
use slosh::sph::passes::fsi_dissipation_force::fsi_dissipation_force;
use slosh::sph::passes::fsi_pressure_force::fsi_pressure_force;
use slosh::sph::passes::fsi_viscous_force::fsi_viscous_force;
use slosh::sph::passes::viscous_force::viscous_force;
use slosh::sph::simulation::TankSimulation;
use slosh::sph::state::FluidParticles;

/// The contact lists without the baffle's particles (indices from `offset` on).
fn without_baffle(lists: &NeighborLists, offset: usize) -> NeighborLists {
    let mut out = NeighborLists::new(lists.capacity);
    out.resize(lists.count.len());
    for i in 0..lists.count.len() {
        let kept: Vec<_> =
            lists.of(i).iter().filter(|n| (n.j as usize) < offset).copied().collect();
        out.count[i] = kept.len() as u32;
        out.entries[i * lists.capacity..][..kept.len()].copy_from_slice(&kept);
    }
    out
}

/// Σ v in f64.
fn sum(v: &[Vec2]) -> [f64; 2] {
    v.iter().fold([0.0, 0.0], |a, b| [a[0] + b.x as f64, a[1] + b.y as f64])
}

/// Σ (a_i - b_i) in f64: per-particle differences, so shared terms (gravity) cancel exactly.
fn difference(a: &[Vec2], b: &[Vec2]) -> [f64; 2] {
    a.iter()
        .zip(b)
        .fold([0.0, 0.0], |s, (x, y)| [s[0] + (x.x - y.x) as f64, s[1] + (x.y - y.y) as f64])
}

fn force_difference(a: &FluidParticles, b: &FluidParticles) -> [f64; 2] {
    difference(&a.force, &b.force)
}

fn residual(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] + b[0]).hypot(a[1] + b[1])
}

#[test]
fn momentum_exchange_between_fluid_and_baffle_is_equal_and_opposite() {
    let case = Case::default_case();
    let mut sim = TankSimulation::new(&case);
    // A few steps of shaking so the fluid moves against the baffle and the baffle deforms.
    for _ in 0..8 {
        sim.step(None).unwrap();
    }
    let params = sim.params;
    let dt = params.acoustic_dt;
    let body_acc = params.body_acceleration(sim.time());
    let TankSimulation { fluid, boundary, baffle, scratch, .. } = &mut sim;
    let baffle = baffle.as_mut().unwrap();
    let (inner, contact) = (&scratch.inner, &scratch.contact);
    let bare = without_baffle(contact, baffle.boundary_offset);

    // Viscous: the fluid's prior force with and without the baffle, against the baffle's share.
    let (mut with, mut without) = (fluid.clone(), fluid.clone());
    viscous_force(&params, body_acc, &mut with, boundary, inner, contact);
    viscous_force(&params, body_acc, &mut without, boundary, inner, &bare);
    let on_fluid = difference(&with.force_prior, &without.force_prior);
    fsi_viscous_force(&params, &with, boundary, baffle);
    let on_baffle = sum(&baffle.coupling.viscous_force);
    let scale = baffle.coupling.viscous_force.iter().map(|f| f.norm() as f64).sum::<f64>();
    assert!(scale > 0.0, "the fluid moves against the baffle");
    let r = residual(on_fluid, on_baffle);
    assert!(r <= 1e-4 * scale, "viscous {on_fluid:?} vs {on_baffle:?}: residual {r}");

    // Pressure (first half) and dissipation (second half), against the baffle's pressure force.
    let (mut with, mut without) = (fluid.clone(), fluid.clone());
    acoustic_first_half(&params, dt, &mut with, boundary, inner, contact);
    acoustic_first_half(&params, dt, &mut without, boundary, inner, &bare);
    let pressure_on_fluid = force_difference(&with, &without);
    fsi_pressure_force(&params, &with, boundary, baffle);
    let (mut second, mut second_bare) = (with.clone(), with.clone());
    acoustic_second_half(&params, dt, &mut second, boundary, inner, contact);
    acoustic_second_half(&params, dt, &mut second_bare, boundary, inner, &bare);
    let dissipation_on_fluid = force_difference(&second, &second_bare);
    let on_baffle = sum(&baffle.coupling.pressure_force);
    let scale = baffle.coupling.pressure_force.iter().map(|f| f.norm() as f64).sum::<f64>();
    assert!(scale > 1.0, "water presses on the baffle: {scale} N/m");
    let r = residual(pressure_on_fluid, on_baffle);
    assert!(r <= 1e-4 * scale, "pressure {pressure_on_fluid:?} vs {on_baffle:?}: residual {r}");

    // Dissipation (second half), against the baffle's dissipation force from the same state.
    fsi_dissipation_force(&params, &second, boundary, baffle);
    let on_baffle = sum(&baffle.coupling.dissipation_force);
    let scale = baffle.coupling.dissipation_force.iter().map(|f| f.norm() as f64).sum::<f64>();
    assert!(scale > 0.0, "the water moves against the baffle");
    let r = residual(dissipation_on_fluid, on_baffle);
    assert!(
        r <= 1e-4 * scale,
        "dissipation {dissipation_on_fluid:?} vs {on_baffle:?}: residual {r}"
    );
}

#[test]
fn coupled_baffle_base_follows_its_command_exactly() {
    let case = Case::default_case();
    let mut sim = TankSimulation::new(&case);
    let u = 0.05;
    sim.set_command(u);
    for _ in 0..5 {
        sim.step(None).unwrap();
    }
    let b = sim.baffle.as_ref().unwrap();
    let expected = u * 5.0 * sim.params.advection_dt as f64;
    assert!((b.actuator.drive.base_displacement - expected).abs() < 1e-12);
    for (i, p) in b.solid.body.pos.iter().enumerate() {
        if b.solid.reference.constrained[i] {
            let p0 = b.solid.reference.pos0[i];
            assert!((p.x - p0.x - expected as f32).abs() < 1e-6, "base particle {i} at {p:?}");
            assert_eq!(p.y, p0.y);
            assert_eq!(b.solid.body.vel[i], Vec2::new(u as f32, 0.0));
        }
    }
}

#[test]
#[ignore = "slow tier (30 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn coupled_elastic_baffle_stays_stable_under_forcing() {
    // The explicit coupling diverged within 30 advection steps before the fluid-side ordering
    // (solid between the fluid's halves, its end-of-step velocity, no ā_s feedback).
    let case = Case::default_case();
    let mut sim = TankSimulation::new(&case);
    let mut max_tip = 0.0f32;
    for _ in 0..600 {
        sim.step(None).unwrap();
        let b = sim.baffle.as_ref().unwrap();
        max_tip = max_tip.max(b.deflection_at(0.195).abs());
    }
    let b = sim.baffle.as_ref().unwrap();
    assert!(b.solid.strain_energy().is_finite() && b.solid.kinetic_energy().is_finite());
    assert!(max_tip > 1e-4, "the water bends the baffle: tip {max_tip} m");
    assert!(max_tip < 0.05, "tip {max_tip} m over {} s", sim.time());
}

/// Tip deflection and drop (m) of the default case's baffle (4 particles across), without fluid
/// or gravity, after 0.5 s of active strain with parameter χ switched on as the tank switches it
/// on (the onset `1 - e^(-2 t_c)` from t_c = 0, updated every sub-step). Switched on at full
/// strain at once, the baffle rings axially at about 3 % strain, far above its buckling load, and
/// then buckles from rounding (measured: a 2 mm tip at χ = 0.03 after 0.2 s, growing ~10-fold
/// every 0.02 s), which says nothing of the profile's symmetry.
fn active_strain_tip(chi: f64) -> (f32, f32) {
    let mut case = Case::default_case();
    case.baffle.as_mut().unwrap().mode = slosh::case::BaffleMode::ActiveStrain;
    let mut sim = TankSimulation::new(&case);
    let b = sim.baffle.as_mut().unwrap();
    b.actuator.drive.command = chi;
    let still = b.base_motion(0.0);
    for k in 0..(0.5 / b.sub_dt as f64) as usize {
        b.update_active_strain_at((k as f64 + 0.5) * b.sub_dt as f64);
        b.solid.sub_step(b.sub_dt, Vec2::ZERO, still, still);
    }
    let r = &b.solid.reference;
    let top = (0..b.solid.len()).max_by(|&i, &j| r.pos0[i].y.total_cmp(&r.pos0[j].y)).unwrap();
    (b.deflection_at(0.195), r.pos0[top].y - b.solid.body.pos[top].y)
}

#[test]
fn neutral_active_strain_leaves_the_baffle_straight() {
    let (straight, drop) = active_strain_tip(0.03);
    let (bent, _) = active_strain_tip(0.045);
    assert!(drop > 1e-3, "both layers shorten: the tip drops {drop} m");
    assert!(bent < -1e-3, "a shorter left layer bends the baffle to the left: {bent} m");
    assert!(straight.abs() < 1e-3 * bent.abs(), "χ = 0.03: tip {straight} m vs {bent} m");
}

/// The normalised kernel sum `σ_i/σ0 = [W(0) + Σ_j W_ij + Σ_k W_ik V_k/V0]/σ0` of the fluid
/// particle nearest `at`, before `density_summation`'s clip at ρ0 (which would hide a deficit).
fn kernel_sum_near(sim: &TankSimulation, at: Vec2) -> f32 {
    let i = (0..sim.fluid.len())
        .min_by(|&a, &b| (sim.fluid.pos[a] - at).norm().total_cmp(&(sim.fluid.pos[b] - at).norm()))
        .unwrap();
    let (inner, contact) = (&sim.scratch.inner, &sim.scratch.contact);
    let inv_v0 = 1.0 / sim.params.volume0;
    let sigma = sim.params.kernel().w0()
        + inner.of(i).iter().map(|n| n.w).sum::<f32>()
        + contact
            .of(i)
            .iter()
            .map(|n| n.w * sim.boundary.volume[n.j as usize] * inv_v0)
            .sum::<f32>();
    sigma / sim.params.sigma0
}

#[test]
fn the_fluid_sees_a_baffle_of_finer_spacing_as_it_sees_a_wall_of_its_own() {
    // The default case: fluid at 5 mm, the baffle's own lattice at 2.5 mm (4 across 10 mm).
    let case = Case::default_case();
    let mut sim = TankSimulation::new(&case);
    let baffle = sim.baffle.as_ref().unwrap();
    let dp = sim.params.dp;
    assert_eq!(baffle.solid.reference.volume0[0], 0.0025 * 0.0025);
    assert!((baffle.solid.params.kernel.h - 1.3 * 0.0025).abs() < 1e-9);
    let (offset, n) = (baffle.boundary_offset, baffle.solid.len());
    assert!(sim.boundary.volume[offset..offset + n].iter().all(|&v| v == 0.0025 * 0.0025));
    assert!(sim.boundary.volume[..offset].iter().all(|&v| v == dp * dp));
    sim.step(None).unwrap();
    // Mid-depth, half a fluid spacing from the baffle's left face, from the left wall, and in
    // the open water. The wall, on the fluid's own lattice, continues it: the same sum to
    // rounding. The baffle's finer lattice samples the fluid's kernel (h = 1.3 dp) at other
    // distances, which puts the sum 1.6 % high (the same sum over the two lattices done by hand:
    // 1.01603): the water next to it starts that much denser and relaxes away in the first
    // steps. Had the baffle's particles the fluid's volume, the sum would be 1.71 (by hand).
    let beside_baffle = kernel_sum_near(&sim, Vec2::new(0.495 - 0.5 * dp, 0.1));
    let beside_wall = kernel_sum_near(&sim, Vec2::new(0.5 * dp, 0.1));
    let open = kernel_sum_near(&sim, Vec2::new(0.25, 0.1));
    assert!(
        (beside_wall - open).abs() <= 1e-3 * open,
        "beside the wall: {beside_wall}, open {open}"
    );
    assert!(
        (beside_baffle - open).abs() <= 0.02 * open,
        "beside the baffle: {beside_baffle}, open {open}"
    );
}
