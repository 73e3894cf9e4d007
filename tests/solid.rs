//! The elastic solid (docs/method.md §3.3): kinematics on a particle block, the clamped base, the
//! oscillating plate at a coarse resolution, and the default case's baffle bending dry.

use slosh::batch::Backend;
use slosh::case::Case;
use slosh::kernel::WendlandC2;
use slosh::math::{Mat2, Vec2};
use slosh::solid::passes::solid_first_half::solid_first_half;
use slosh::solid::passes::solid_second_half::solid_second_half;
use slosh::solid::passes::solid_stress::solid_stress;
use slosh::solid::{BaseMotion, Solid, SolidGradient, SolidMaterial, SolidParams};
use slosh::validate::baffle_bending::{self, BeamTheory, K1L};
use slosh::validate::oscillating_plate::{
    self, analytic_period, first_mode, PlateSetup, THICKNESS,
};
use slosh::validate::ValidateError;

fn block(nx: usize, ny: usize, dp: f32, constrained_columns: usize) -> Solid {
    let params = SolidParams {
        material: SolidMaterial { rho0: 1000.0, youngs_modulus: 2.0e6, poisson_ratio: 0.4 },
        kernel: WendlandC2::new(1.3 * dp),
        damping_factor: 0.25,
        gradient: SolidGradient::default(),
    };
    let mut pos = Vec::new();
    let mut constrained = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            // A slightly irregular offset so the block is not symmetric about its centre.
            pos.push(Vec2::new((i as f32 + 0.5) * dp + 0.013, (j as f32 + 0.5) * dp - 0.007));
            constrained.push(i < constrained_columns);
        }
    }
    let n = pos.len();
    Solid::new(params, pos, vec![dp * dp; n], constrained).unwrap()
}

fn norm(m: Mat2) -> f32 {
    m.contract(m).sqrt()
}

#[test]
fn corrected_gradient_reproduces_a_linear_field_on_every_particle() {
    // v = A r0 gives Ḟ = A exactly with the quadratic weights, on the surface and corner
    // particles too.
    let mut solid = block(9, 7, 0.01, 0);
    let a = Mat2::new(0.3, -0.2, 0.15, -0.1);
    for i in 0..solid.len() {
        solid.body.vel[i] = a.mul_vec(solid.reference.pos0[i]);
    }
    solid_second_half(1e-6, BaseMotion::default(), &mut solid.body, &solid.reference);
    for (i, df) in solid.body.deformation_rate.iter().enumerate() {
        assert!(norm(*df - a) < 1e-4, "particle {i}: Ḟ = {df:?}, expected {a:?}");
    }
}

/// The tank builds its baffle with the case's operator where the baffle can carry it, at that
/// operator's sub-step (docs/method.md §3.6's table): the default case's elastic baffle, 4
/// across, runs the quadratic one in 27 sub-steps (14 with `gradient = "linear"`); a rigid
/// baffle, all of it prescribed, the linear one: the coarse rigid case's 4 across in 14, the
/// tiny case's 2 across in 3.
#[test]
fn each_tanks_baffle_runs_the_operator_it_can_carry_at_its_sub_step() {
    use slosh::sph::simulation::TankSimulation;
    let run = |case: &Case| {
        let sim = TankSimulation::new(case);
        let b = sim.baffle.expect("the case has a moving baffle");
        (b.solid.params.gradient, b.sub_steps)
    };
    let default = Case::default_case();
    assert_eq!(run(&default), (SolidGradient::Quadratic, 27));
    let mut linear = default.clone();
    linear.baffle.as_mut().unwrap().gradient = SolidGradient::Linear;
    assert_eq!(run(&linear), (SolidGradient::Linear, 14));
    let builtin = |name: &str| Case::load_or_builtin(std::path::Path::new(name)).unwrap();
    assert_eq!(run(&builtin("baseline_coarse_rigid")), (SolidGradient::Linear, 14));
    assert_eq!(run(&builtin("test_tiny")), (SolidGradient::Linear, 3));
}

#[test]
fn linear_displacement_integrates_to_f_equal_i_plus_a() {
    // Moving every particle with v = A r0 for a time T gives u = A T r0 and F = I + A T.
    let mut solid = block(8, 6, 0.01, 0);
    let a = Mat2::new(0.02, 0.05, -0.03, 0.01);
    let (steps, dt) = (100, 1e-3f32);
    for _ in 0..steps {
        for i in 0..solid.len() {
            solid.body.vel[i] = a.mul_vec(solid.reference.pos0[i]);
        }
        // Only the kinematics: the second half, twice per step as the two halves would.
        solid_second_half(dt, BaseMotion::default(), &mut solid.body, &solid.reference);
        solid_second_half(dt, BaseMotion::default(), &mut solid.body, &solid.reference);
    }
    let expected = Mat2::IDENTITY + a * (steps as f32 * dt);
    for (i, f) in solid.body.deformation.iter().enumerate() {
        assert!(norm(*f - expected) < 1e-4, "particle {i}: F = {f:?}, expected {expected:?}");
    }
}

#[test]
fn rigid_rotation_gives_no_force_and_rotates_the_normals() {
    let mut solid = block(10, 6, 0.01, 0);
    let (s, c) = 0.6f32.sin_cos();
    let r = Mat2::new(c, -s, s, c);
    for i in 0..solid.len() {
        let p0 = solid.reference.pos0[i];
        solid.body.place(i, p0, r.mul_vec(p0), r);
    }
    let (p, body, reference, scratch) =
        (&solid.params, &mut solid.body, &solid.reference, &mut solid.scratch);
    solid_stress(p, 0.0, body, reference, scratch);
    solid_first_half(p, 1e-5, Vec2::ZERO, BaseMotion::default(), body, reference, scratch);
    let scale = solid.params.material.youngs_modulus * 0.01; // force of a unit strain on dp²·(1/dp)
    for (i, f) in solid.scratch.force.iter().enumerate() {
        assert!(f.norm() < 1e-5 * scale, "particle {i}: force {f:?} under a rigid rotation");
    }
    solid.update_normals();
    let mut surface = 0;
    for i in 0..solid.len() {
        let n0 = solid.reference.normal0[i];
        if n0 != Vec2::ZERO {
            surface += 1;
            assert!((solid.body.normal[i] - r.mul_vec(n0)).norm() < 1e-5);
        }
    }
    assert!(surface > 0, "the block has surface normals");
}

#[test]
fn stretched_block_pulls_back() {
    // A uniform stretch along x (F = diag(1.1, 1)) must pull the free ends inwards.
    let mut solid = block(12, 6, 0.01, 0);
    let f = Mat2::diagonal(1.1, 1.0);
    for i in 0..solid.len() {
        let p0 = solid.reference.pos0[i];
        solid.body.place(i, p0, f.mul_vec(p0), f);
    }
    let (p, body, reference, scratch) =
        (&solid.params, &mut solid.body, &solid.reference, &mut solid.scratch);
    solid_stress(p, 0.0, body, reference, scratch);
    solid_first_half(p, 1e-5, Vec2::ZERO, BaseMotion::default(), body, reference, scratch);
    let centre = solid.reference.pos0.iter().fold(0.0, |a, p| a + p.x) / solid.len() as f32;
    let (mut left, mut right) = (0.0, 0.0);
    for i in 0..solid.len() {
        if solid.reference.pos0[i].x < centre {
            left += solid.scratch.force[i].x;
        } else {
            right += solid.scratch.force[i].x;
        }
    }
    assert!(left > 0.0 && right < 0.0, "left {left}, right {right}");
    // Newton's third law: the pairwise form conserves momentum.
    let total: Vec2 = solid.scratch.force.iter().fold(Vec2::ZERO, |a, f| a + *f);
    assert!(total.norm() < 1e-4 * left.abs(), "net force {total:?}");
    // ρ = ρ_s / det F.
    assert!(solid.density().iter().all(|rho| (rho - 1000.0 / 1.1).abs() < 1e-2));
    // And the strain energy is ½ S:E V per particle.
    let w = solid.params.material.strain_energy_density(f);
    let expected = w as f64 * 0.01 * 0.01 * solid.len() as f64;
    assert!((solid.strain_energy() - expected).abs() < 1e-3 * expected);
}

#[test]
fn slow_motion_in_tiny_sub_steps_is_not_rounded_away() {
    // The paper case's sub-step (3.2 µs) moves a baffle particle at 1 cm/s by 1.6e-8 m per half
    // step, below half the f32 spacing of a coordinate near 0.5 m (3e-8 m): integrated as r
    // and F, the motion and the strain were lost. As u and H they are not.
    let dp = 0.0015;
    let params = SolidParams {
        material: SolidMaterial { rho0: 1250.0, youngs_modulus: 30.0e6, poisson_ratio: 0.47 },
        kernel: WendlandC2::new(1.3 * dp),
        damping_factor: 0.25,
        gradient: SolidGradient::default(),
    };
    let mut pos = Vec::new();
    for i in 0..4 {
        for j in 0..8 {
            pos.push(Vec2::new(0.5 + (i as f32 + 0.5) * dp, 0.1 + (j as f32 + 0.5) * dp));
        }
    }
    let n = pos.len();
    let mut solid = Solid::new(params, pos, vec![dp * dp; n], vec![false; n]).unwrap();
    let (dt, steps) = (3.2e-6f32, 20_000);
    // A slow uniform strain rate: v = A r0, so Ḟ = A exactly and u grows as A r0 t.
    let a = Mat2::new(0.02, 0.0, 0.0, -0.01);
    let drift = Vec2::new(0.01, 0.0);
    for i in 0..n {
        solid.body.vel[i] = drift + a.mul_vec(solid.reference.pos0[i] - Vec2::new(0.5, 0.1));
    }
    let (body, reference) = (&mut solid.body, &solid.reference);
    for _ in 0..steps {
        solid_second_half(dt, BaseMotion::default(), body, reference);
    }
    let t = 0.5 * dt * steps as f32;
    for i in 0..n {
        let v = solid.body.vel[i];
        let moved = solid.body.displacement[i];
        assert!((moved - v * t).norm() < 1e-3 * (v * t).norm(), "particle {i}: u {moved:?}");
        let position = solid.body.pos[i] - solid.reference.pos0[i];
        assert!((position - v * t).norm() < 0.05 * (v * t).norm(), "particle {i}: r {position:?}");
        let h = solid.body.displacement_gradient[i];
        assert!(
            norm(h - a * t) < 1e-3 * norm(a * t),
            "particle {i}: H {h:?}, expected {:?}",
            a * t
        );
        assert_eq!(solid.body.deformation[i], Mat2::IDENTITY + h);
    }
}

#[test]
fn constrained_particles_follow_their_prescribed_motion_exactly() {
    let mut solid = block(12, 4, 0.01, 3);
    for v in solid.body.vel.iter_mut() {
        *v = Vec2::new(0.0, 0.3);
    }
    let dt = solid.params.time_step(1.0);
    let (amp, omega) = (0.01f32, 20.0f32);
    let base = |t: f32| BaseMotion {
        displacement: Vec2::new(amp * (omega * t).sin(), 0.0),
        velocity: Vec2::new(amp * omega * (omega * t).cos(), 0.0),
    };
    let mut t = 0.0f32;
    for _ in 0..500 {
        let mid = base(t + 0.5 * dt);
        solid.sub_step(dt, Vec2::new(0.0, -9.81), mid, base(t + dt));
        t += dt;
        for i in 0..solid.len() {
            if solid.reference.constrained[i] {
                let expected = solid.reference.pos0[i] + base(t).displacement;
                assert_eq!(solid.body.pos[i], expected, "particle {i} at t = {t}");
                assert_eq!(solid.body.vel[i], mid.velocity);
            }
        }
    }
    // The free particles did move.
    let free = solid.reference.constrained.iter().position(|c| !c).unwrap();
    assert!((solid.body.pos[free] - solid.reference.pos0[free]).norm() > 1e-4);
    assert!(solid.is_finite());
}

#[test]
fn undamped_plate_conserves_energy() {
    let setup = PlateSetup { damping_factor: 0.0, ..PlateSetup::with_dp(THICKNESS / 6.0) };
    let run =
        oscillating_plate::simulate(&setup, 1.5 * analytic_period(), &Backend::Cpu, &mut |_| {})
            .unwrap();
    assert!(run.finite);
    let drift = (run.energy_end - run.energy_start).abs() / run.energy_start;
    assert!(drift < 5e-3, "energy {} -> {}", run.energy_start, run.energy_end);
}

#[test]
#[ignore = "slow tier (26 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn coarse_oscillating_plate_period_within_five_percent() {
    // H/dp = 12 (measured +4.6 %); H/dp = 10 is +6.0 %.
    let setup = PlateSetup::with_dp(THICKNESS / 12.0);
    let run = oscillating_plate::simulate(
        &setup,
        oscillating_plate::PERIODS_SIMULATED * analytic_period(),
        &Backend::Cpu,
        &mut |_| {},
    )
    .unwrap();
    assert!(run.finite);
    let (period, halves) = run.period().expect("the tip oscillates");
    let err = period / analytic_period() - 1.0;
    assert!(halves >= 3, "{halves} half periods");
    assert!(err.abs() <= 0.05, "period {period} s, error {err}");
    // The initial kick reaches about V_f c0/ω at the tip.
    let amp = run.tip.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let amp_ref = oscillating_plate::VELOCITY_FACTOR * oscillating_plate::c0()
        / oscillating_plate::analytic_omega();
    assert!((amp / amp_ref - 1.0).abs() < 0.06, "amplitude {amp} vs {amp_ref}");
}

/// The mode shape is clamped at 0 (no deflection, no slope) and free at L (no moment, no shear),
/// and 1 at the tip.
#[test]
fn first_mode_is_clamped_at_the_base_and_free_at_the_tip() {
    // Central differences of the closed form (defined on either side of 0 and L).
    let (l, e) = (0.174, 1e-4);
    let w = |s: f64| first_mode(s, l, K1L);
    let slope = |s: f64| (w(s + e) - w(s - e)) / (2.0 * e);
    let curvature = |s: f64| (w(s + e) - 2.0 * w(s) + w(s - e)) / (e * e);
    let shear = |s: f64| (curvature(s + e) - curvature(s - e)) / (2.0 * e);
    assert!(w(0.0).abs() < 1e-12);
    assert!(slope(0.0).abs() < 1e-4 * slope(l), "slope at the clamp: {}", slope(0.0));
    assert!((w(l) - 1.0).abs() < 1e-9, "tip {}", w(l));
    assert!(curvature(l).abs() < 1e-3 * curvature(0.0).abs(), "moment at the tip");
    assert!(shear(l).abs() < 1e-2 * shear(0.0).abs(), "shear at the tip");
}

/// Beam theory of the default case's 6 mm baffle, worked by hand: E' = 30 MPa/(1 − 0.47²),
/// I = t³/12, ρ_s t = 7.5 kg/m², L = 0.2 − 0.026 m.
#[test]
fn beam_theory_of_the_default_baffle() {
    let theory = BeamTheory::of(&Case::default_case()).unwrap();
    assert!((theory.length - 0.174).abs() < 1e-12);
    let f = 1.0 / theory.period();
    assert!((f - 5.618_780).abs() < 1e-5, "f1 = {f} Hz");
    let tip = theory.tip_deflection(1.0);
    assert!((tip / 0.001_239_846 - 1.0).abs() < 1e-6, "tip {tip} m at 1 m/s²");
    assert!((theory.deflection(theory.length, 1.0) - tip).abs() < 1e-15);
}

/// The dry baffle of `case` as the tank builds it: it stays finite, rings for at least 5 half
/// periods, and its two measurements agree on one bending stiffness, `(f/f_th)² = δ_th/δ` within
/// 3 %, whatever each is against beam theory (README "Validation status" gives those errors).
fn check_one_stiffness(case: &Case) -> baffle_bending::BendingResult {
    let r = baffle_bending::measure(case, &Backend::Cpu, &mut |_| {}).unwrap();
    let m = &r.metrics;
    assert!(r.finite && r.half_periods >= 5, "{m}");
    let from_frequency = (1.0 + r.frequency_error).powi(2);
    let from_deflection = 1.0 / (1.0 + r.deflection_error);
    let gap = from_frequency / from_deflection - 1.0;
    assert!(gap.abs() < 0.03, "stiffness ratios {from_frequency} and {from_deflection}: {m}");
    r
}

/// The default case's baffle at `baffle.dp` = 5 mm: 2 particles across its 10 mm modelled
/// thickness.
#[test]
fn dry_baffle_frequency_and_deflection_give_one_stiffness() {
    let mut case = Case::default_case();
    case.baffle.as_mut().unwrap().dp = Some(0.005);
    case.validate().unwrap();
    let r = check_one_stiffness(&case);
    assert_eq!(r.metrics["particles_across"], 2, "{}", r.metrics);
}

/// The default case's baffle at its default spacing, 4 particles across (as the paper resolves
/// its baffle), and the same baffle with the fluid at half the spacing: the solid's spacing is
/// its own, so it bends alike (the sub-step, a whole fraction of the fluid's acoustic step,
/// differs a little).
#[test]
#[ignore = "slow tier (40-60 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn dry_baffle_at_four_particles_across_gives_one_stiffness_whatever_the_fluid() {
    let coarse = check_one_stiffness(&Case::default_case());
    let fine_fluid = Case::default_case().with_dp(0.0025);
    assert_eq!(fine_fluid.baffle.as_ref().unwrap().solid_spacing(0.0025), 0.0025);
    let fine = check_one_stiffness(&fine_fluid);
    for r in [&coarse, &fine] {
        assert_eq!(r.metrics["particles_across"], 4, "{}", r.metrics);
        assert_eq!(r.metrics["solid_dp_m"], 0.0025, "{}", r.metrics);
    }
    let (a, b) = (&coarse.metrics, &fine.metrics);
    for key in ["frequency_hz", "tip_deflection_m"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!((x / y - 1.0).abs() < 0.01, "{key}: {x} at fluid dp 5 mm, {y} at 2.5 mm");
    }
}

#[test]
fn a_case_without_a_baffle_has_nothing_to_bend() {
    let mut case = Case::default_case();
    case.baffle = None;
    let err = baffle_bending::measure(&case, &Backend::Cpu, &mut |_| {}).expect_err("no baffle");
    assert!(matches!(err, ValidateError::NoBaffle), "{err}");
}
