//! Parity of the GPU path's baffle kernels with their CPU twins (docs/method.md §3.3–3.4, §7): the
//! FSI forces, the solid sub-cycle and the fluid passes that see each tank's own baffle, on random
//! states of uneven size (137, 150 and 91 fluid particles in three tanks, each with its own
//! baffle state and commanded base velocity), the sub-cycle also under an active strain (each
//! tank its own χ); trajectories of the coarse baffle tank with the base moving as the expert
//! cosine and with the baffle bent by the active strain; and tank independence with a coupled
//! baffle.
//!
//! As in `gpu_parity.rs`, the device walks the same cells in the same order as the CPU's lists
//! (walls, then the tank's baffle, cell by cell) and evaluates the same f32 expressions in the
//! same order. On lavapipe the FSI forces, the normals and the fluid passes with the baffle agree
//! bit for bit (measured difference 0); the solid sub-cycle does not. The difference enters in
//! the velocity update `(f_s + f_fluid) dt_s/m + a dt_s` (with a zero fluid force the sub-cycle
//! agrees bit for bit), consistent with lavapipe's compiler fusing it into a multiply-add, and
//! the stiff sub-steps carry that ulp on. The tolerances,
//! relative to the largest magnitude of the compared field:
//! - FSI forces: sums of ~10–20 pair terms with cancellation (pressure from both faces), one ulp
//!   per term on a device that fuses: 1e-4;
//! - solid sub-cycle (two acoustic steps, ~8 sub-steps): positions `r0 + u` 1e-6 (as before
//!   the state became `u` and `H`; measured 1.9e-7 then), the displacement `u` itself,
//!   velocities, F, Ḟ and the averages 1e-3 (measured at most 2.2e-5, 4.1e-7, 2.5e-5 and
//!   4.1e-4 with r and F as the state);
//! - fluid passes: as in `gpu_parity.rs`.
//!
//! Without an adapter the tests fail, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then they print that
//! they skipped.

use slosh::schedule::StageId;
use std::sync::Arc;

use slosh::case::{BaffleMode, Case};
use slosh::control;
use slosh::gpu::baffle::GpuBaffleState;
use slosh::gpu::batch::GpuBatch;
use slosh::gpu::parity::matched_gap;
use slosh::gpu::{GpuPass, GpuRuntime};
use slosh::math::{Mat2, Vec2};
use slosh::probes::ProbeLayout;
use slosh::sph::passes::acoustic_first_half::acoustic_first_half;
use slosh::sph::passes::acoustic_second_half::acoustic_second_half;
use slosh::sph::passes::density_summation::density_summation;
use slosh::sph::passes::fsi_dissipation_force::fsi_dissipation_force;
use slosh::sph::passes::fsi_pressure_force::fsi_pressure_force;
use slosh::sph::passes::fsi_viscous_force::fsi_viscous_force;
use slosh::sph::passes::guards::Trip;
use slosh::sph::passes::kernel_correction::kernel_correction;
use slosh::sph::passes::solid_sub_cycle::solid_sub_cycle;
use slosh::sph::passes::viscous_force::viscous_force;
use slosh::sph::simulation::TankSimulation;
use slosh::sph::state::FluidParticles;

mod common;
use common::parity::{cpu_bin_and_search, flat2, flat4, fluid_field, rel_err};
use common::{runtime, Rng};

const SMALL_TANK: &str = include_str!("cases/gpu_small_tank.toml");

/// The small parity tank at dp = 5 mm (about 1200 fluid particles when filled) with a moving
/// elastic baffle: 4 × 12 particles, the lowest two rows the base.
fn small_baffle_case() -> Case {
    small_baffle_case_in(BaffleMode::MovingElastic)
}

/// The small parity tank with its baffle in `mode`.
fn small_baffle_case_in(mode: BaffleMode) -> Case {
    let mut case = Case::from_toml_str(SMALL_TANK).expect("the parity case is valid");
    case.resolution.dp = 0.005;
    case.baffle.as_mut().expect("the small tank has a baffle").mode = mode;
    case
}

fn coarse_case() -> Case {
    let text = include_str!("../assets/cases/baseline_coarse.toml");
    Case::from_toml_str(text).expect("the coarse baseline is valid")
}

/// Particles per tank of the random batch: uneven, and none a multiple of a workgroup.
const RANDOM_SIZES: [usize; 3] = [137, 150, 91];
/// Commanded base velocity of each tank (m/s): different per tank.
const COMMANDS: [f64; 3] = [0.05, -0.12, 0.0];
/// Commanded χ of each tank in the active-strain mode, and its control time (s) then: the
/// onset `1 - e^(-2 t_c)` differs per tank too.
const CHI_COMMANDS: [f64; 3] = [0.06, 0.0, 0.045];
const CONTROL_TIMES: [f64; 3] = [0.3, 0.5, 2.0];
/// Advection steps on each tank's clock (so the excitation is not zero).
const CLOCK: u64 = 37;

/// A tank with random fluid (with a band of particles along each face of the baffle) and a
/// random baffle state: displaced, moving, deformed, loaded, with its own command.
fn random_tank(case: &Case, n: usize, seed: u32, command: f64) -> TankSimulation {
    let mut sim = TankSimulation::new(case);
    sim.restore_steps(CLOCK);
    let mut rng = Rng(seed);
    let p = sim.params;
    let b = sim.baffle.as_ref().expect("a coupled baffle");
    let (xc, half) = (b.x_center, 0.5 * 0.02);
    let mut pos: Vec<Vec2> = Vec::with_capacity(n);
    for k in 0..n {
        // Half near the baffle's faces (within 2h), half anywhere in the water.
        let x = if k % 2 == 0 {
            let side = if k % 4 == 0 { -1.0 } else { 1.0 };
            xc + side * (half + rng.range(0.2, 2.4) * p.dp)
        } else {
            rng.range(0.0, 0.3)
        };
        pos.push(Vec2::new(x, rng.range(0.0, 0.08)));
    }
    let mut fluid = FluidParticles::at_rest(pos, p.rho0, p.volume0);
    for i in 0..fluid.len() {
        fluid.vel[i] = rng.vec(0.5);
        fluid.rho[i] = p.rho0 * rng.range(0.99, 1.02);
        fluid.p[i] = p.pressure(fluid.rho[i]);
        fluid.drho_dt[i] = rng.range(-50.0, 50.0);
        fluid.force[i] = rng.vec(1e-3);
        fluid.force_prior[i] = rng.vec(1e-3) + Vec2::new(0.0, -9.81 * p.mass);
        fluid.correction[i] = Mat2::IDENTITY + rng.mat(0.2);
        fluid.volume[i] = p.mass / fluid.rho[i];
    }
    sim.fluid = fluid;
    let b = sim.baffle.as_mut().unwrap();
    b.actuator.drive.command = command;
    b.actuator.drive.base_displacement = rng.range(-0.002, 0.002) as f64;
    let body = &mut b.solid.body;
    for i in 0..body.len() {
        let pos0 = b.solid.reference.pos0[i];
        let u = rng.vec(0.05 * p.dp);
        body.vel[i] = rng.vec(0.05);
        body.place(i, pos0, pos0 + u, Mat2::IDENTITY + rng.mat(0.01));
        body.deformation_rate[i] = rng.mat(0.5);
        body.vel_ave[i] = rng.vec(0.05);
        b.coupling.viscous_force[i] = rng.vec(1e-4);
        b.coupling.pressure_force[i] = rng.vec(0.05);
        b.coupling.dissipation_force[i] = rng.vec(0.01);
    }
    b.solid.update_normals();
    let range = b.boundary_offset..b.boundary_offset + b.solid.len();
    sim.boundary.pos[range.clone()].copy_from_slice(&b.solid.body.pos);
    sim.boundary.normal[range.clone()].copy_from_slice(&b.solid.body.normal);
    sim.boundary.vel[range.clone()].copy_from_slice(&b.solid.body.vel);
    let fixed = b.solid.reference.constrained.clone();
    for (k, acc) in sim.boundary.acc_ave[range].iter_mut().enumerate() {
        *acc = if fixed[k] { rng.vec(2.0) } else { Vec2::ZERO };
    }
    sim
}

/// The device's baffle positions `r0 + u`, formed as the CPU forms them.
fn positions(g: &GpuBaffleState, pos0: &[Vec2]) -> Vec<Vec2> {
    g.displacement.iter().zip(pos0).map(|(u, p0)| *p0 + *u).collect()
}

/// The device's deformation gradients `I + H`, formed as the CPU forms them.
fn deformations(g: &GpuBaffleState) -> Vec<Mat2> {
    g.displacement_gradient.iter().map(|h| Mat2::IDENTITY + *h).collect()
}

/// A baffle field of the device state and the same field of a CPU tank.
fn baffle_field(g: &GpuBaffleState, c: &TankSimulation, name: &str) -> (Vec<f32>, Vec<f32>) {
    let b = c.baffle.as_ref().unwrap();
    let body = &b.solid.body;
    let range = b.boundary_offset..b.boundary_offset + b.solid.len();
    match name {
        "pos" => (flat2(&positions(g, &b.solid.reference.pos0)), flat2(&body.pos)),
        "displacement" => (flat2(&g.displacement), flat2(&body.displacement)),
        "vel" => (flat2(&g.vel), flat2(&body.vel)),
        "deformation" => (flat4(&deformations(g)), flat4(&body.deformation)),
        "deformation_rate" => (flat4(&g.deformation_rate), flat4(&body.deformation_rate)),
        "vel_ave" => (flat2(&g.vel_ave), flat2(&body.vel_ave)),
        "wall_vel" => (flat2(&g.vel), flat2(&c.boundary.vel[range.clone()])),
        "wall_acc" => (flat2(&g.wall_acc), flat2(&c.boundary.acc_ave[range])),
        "normal" => (flat2(&g.normal), flat2(&body.normal)),
        "viscous_force" => (flat2(&g.viscous_force), flat2(&b.coupling.viscous_force)),
        "pressure_force" => (flat2(&g.pressure_force), flat2(&b.coupling.pressure_force)),
        "dissipation_force" => (flat2(&g.dissipation_force), flat2(&b.coupling.dissipation_force)),
        other => panic!("no baffle field {other}"),
    }
}

/// Three random tanks with their baffles on both paths, binned and searched (the device's
/// frozen pairs written by its neighbour search); the batch holds
/// the CPU's reordered state and the step table of the tanks' next advection step.
fn random_batch(
    rt: Arc<GpuRuntime>,
    seed: u32,
    mode: BaffleMode,
) -> (Vec<TankSimulation>, GpuBatch) {
    let case = small_baffle_case_in(mode);
    let active = mode == BaffleMode::ActiveStrain;
    let commands = if active { CHI_COMMANDS } else { COMMANDS };
    let mut cpu: Vec<TankSimulation> = RANDOM_SIZES
        .iter()
        .zip(commands)
        .enumerate()
        .map(|(t, (&n, u))| {
            let mut sim = random_tank(&case, n, seed + 7 * t as u32, u);
            if active {
                sim.baffle.as_mut().unwrap().actuator.drive.control_time = CONTROL_TIMES[t];
            }
            sim
        })
        .collect();
    let mut gpu = GpuBatch::new(rt, &cpu, &ProbeLayout::from_case(&case), 8).unwrap();
    assert_eq!(gpu.steps(), CLOCK);
    gpu.write_step_tables(1, None);
    gpu.run_pass(GpuPass::Stage(StageId::CellBinning));
    gpu.run_pass(GpuPass::Stage(StageId::NeighborSearch));
    for s in &mut cpu {
        cpu_bin_and_search(s);
    }
    let states: Vec<&FluidParticles> = cpu.iter().map(|s| &s.fluid).collect();
    gpu.write_fluid(&states);
    (cpu, gpu)
}

/// Runs `pass` on both paths from the same state and compares fluid and baffle fields.
fn check_pass(
    pass: GpuPass,
    repeat: usize,
    run_cpu: impl Fn(&mut TankSimulation, usize),
    fluid_fields: &[(&str, f32)],
    baffle_fields: &[(&str, f32)],
) {
    check_pass_in(BaffleMode::MovingElastic, pass, repeat, run_cpu, fluid_fields, baffle_fields)
}

/// [`check_pass`] with the baffle in `mode`.
fn check_pass_in(
    mode: BaffleMode,
    pass: GpuPass,
    repeat: usize,
    run_cpu: impl Fn(&mut TankSimulation, usize),
    fluid_fields: &[(&str, f32)],
    baffle_fields: &[(&str, f32)],
) {
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let (mut cpu, gpu) = random_batch(rt, 0x2468_ace0 ^ pass.name().len() as u32, mode);
    for k in 0..repeat {
        gpu.run_pass(pass);
        for s in &mut cpu {
            run_cpu(s, k);
        }
    }
    let fluid = gpu.read_fluid();
    let baffle = gpu.read_baffle();
    for (t, c) in cpu.iter().enumerate() {
        for &(name, tol) in fluid_fields {
            let e = rel_err(&fluid_field(&fluid[t], name), &fluid_field(&c.fluid, name));
            eprintln!(
                "{}: tank {t} {name}: relative difference {e:.2e} (tol {tol:.0e})",
                pass.name()
            );
            assert!(e <= tol, "{}: tank {t} {name} differs by {e:.3e} > {tol:.0e}", pass.name());
        }
        for &(name, tol) in baffle_fields {
            let (g, cc) = baffle_field(&baffle[t], c, name);
            assert!(cc.iter().any(|&x| x != 0.0), "{name} of tank {t} is not all zero");
            let e = rel_err(&g, &cc);
            eprintln!(
                "{}: tank {t} baffle {name}: relative difference {e:.2e} (tol {tol:.0e})",
                pass.name()
            );
            assert!(
                e <= tol,
                "{}: tank {t} baffle {name} differs by {e:.3e} > {tol:.0e}",
                pass.name()
            );
        }
    }
}

#[test]
fn fsi_viscous_force_matches_cpu_on_a_displaced_loaded_baffle_with_fluid_along_its_faces() {
    check_pass(
        GpuPass::Stage(StageId::FsiViscousForce),
        1,
        |s, _| fsi_viscous_force(&s.params, &s.fluid, &s.boundary, s.baffle.as_mut().unwrap()),
        &[],
        &[("viscous_force", 1e-4)],
    );
}

#[test]
fn fsi_pressure_force_matches_cpu_on_a_displaced_loaded_baffle_with_fluid_along_its_faces() {
    check_pass(
        GpuPass::Stage(StageId::FsiPressureForce),
        1,
        |s, _| fsi_pressure_force(&s.params, &s.fluid, &s.boundary, s.baffle.as_mut().unwrap()),
        &[],
        &[("pressure_force", 1e-4)],
    );
}

#[test]
fn fsi_dissipation_force_matches_cpu_on_a_displaced_loaded_baffle_with_fluid_along_its_faces() {
    check_pass(
        GpuPass::Stage(StageId::FsiDissipationForce),
        1,
        |s, _| fsi_dissipation_force(&s.params, &s.fluid, &s.boundary, s.baffle.as_mut().unwrap()),
        &[],
        &[("dissipation_force", 1e-4)],
    );
}

/// The solid sub-cycle's CPU twin for the k-th acoustic step of an advection step.
fn cpu_sub_cycle(s: &mut TankSimulation, k: usize) {
    let dt = s.params.acoustic_dt;
    let a = s.params.body_acceleration(s.time());
    let offset = k as f64 * dt as f64;
    solid_sub_cycle(s.baffle.as_mut().unwrap(), &mut s.boundary, dt, offset, a);
}

/// The sub-cycle's fields and tolerances (see the module doc).
const SUB_CYCLE_FIELDS: [(&str, f32); 8] = [
    ("pos", 1e-6),
    ("displacement", 1e-3),
    ("vel", 1e-3),
    ("deformation", 1e-3),
    ("deformation_rate", 1e-3),
    ("vel_ave", 1e-3),
    ("wall_vel", 1e-3),
    ("wall_acc", 1e-3),
];

#[test]
fn solid_sub_cycle_of_two_acoustic_steps_matches_cpu() {
    // Twice: the device's acoustic clock and the base table of the second acoustic step.
    check_pass(GpuPass::Stage(StageId::SolidSubCycle), 2, cpu_sub_cycle, &[], &SUB_CYCLE_FIELDS);
}

/// The sub-cycle under an active strain: each tank its own χ and onset, so its own stretch per
/// layer. The CPU sets the stretch at the start of the advection step (`advection_step`), the
/// device from the layer strains the host wrote for the step.
#[test]
fn solid_sub_cycle_under_active_strain_matches_cpu() {
    let run_cpu = |s: &mut TankSimulation, k: usize| {
        if k == 0 {
            let b = s.baffle.as_mut().unwrap();
            b.update_active_strain();
            let stretch = &b.solid.body.active_stretch;
            assert!(stretch.iter().any(|&x| x < 0.99), "the strain is active");
        }
        cpu_sub_cycle(s, k);
    };
    let (mode, pass) = (BaffleMode::ActiveStrain, GpuPass::Stage(StageId::SolidSubCycle));
    check_pass_in(mode, pass, 2, run_cpu, &[], &SUB_CYCLE_FIELDS);
}

#[test]
fn solid_normal_matches_cpu_on_a_displaced_loaded_baffle_with_fluid_along_its_faces() {
    check_pass(
        GpuPass::Stage(StageId::SolidNormal),
        1,
        |s, _| s.baffle.as_mut().unwrap().solid.update_normals(),
        &[],
        &[("normal", 1e-6)],
    );
}

#[test]
fn neighbor_search_stores_contacts_and_the_baffles_fluid_pairs_in_the_cpu_order() {
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let (cpu, gpu) = random_batch(rt, 0x51de, BaffleMode::MovingElastic);
    let s = &gpu.scratch;
    let counts: Vec<[u32; 2]> = gpu.read(&s.pair_count);
    let contact: Vec<u32> = gpu.read(&s.contact_pairs);
    let n_fluid = counts.len();
    // A baffle particle is `t · n_baffle + s | CONTACT_BAFFLE` on the device and
    // `boundary_offset + s` in the CPU's contact space.
    const CONTACT_BAFFLE: u32 = 0x8000_0000;
    let (mut offset, mut baffle_pairs) = (0, 0);
    for (t, c) in cpu.iter().enumerate() {
        let b = c.baffle.as_ref().unwrap();
        let (first, n_baffle) = (b.boundary_offset as u32, b.solid.len() as u32);
        for i in 0..c.fluid.len() {
            let g = offset + i;
            let list = c.scratch.contact.of(i);
            assert_eq!(counts[g][1], list.len() as u32, "tank {t} particle {i}: contacts");
            let want: Vec<u32> = list
                .iter()
                .map(|n| match n.j.checked_sub(first) {
                    Some(s) => (t as u32 * n_baffle + s) | CONTACT_BAFFLE,
                    None => n.j,
                })
                .collect();
            let got: Vec<u32> = (0..list.len()).map(|k| contact[k * n_fluid + g]).collect();
            assert_eq!(got, want, "tank {t} particle {i}: contact pairs");
            baffle_pairs += want.iter().filter(|&&e| e & CONTACT_BAFFLE != 0).count();
        }
        offset += c.fluid.len();
    }
    assert!(baffle_pairs > 0, "fluid particles along the baffle's faces have baffle pairs");

    // Seen from the baffle: each particle's fluid pairs, as the CPU's `fluid_neighbors`.
    let fsi_count: Vec<u32> = gpu.read(&gpu.baffle.scratch.fsi_count);
    let fsi: Vec<u32> = gpu.read(&gpu.baffle.scratch.fsi_pairs);
    let n_all = fsi_count.len();
    let (mut offset, mut fsi_pairs) = (0u32, 0);
    for (t, c) in cpu.iter().enumerate() {
        let b = c.baffle.as_ref().unwrap();
        for s in 0..b.solid.len() {
            let g = t * b.solid.len() + s;
            let list = b.coupling.fluid_neighbors.of(s);
            assert_eq!(fsi_count[g], list.len() as u32, "tank {t} baffle particle {s}: count");
            let want: Vec<u32> = list.iter().map(|n| n.j + offset).collect();
            let got: Vec<u32> = (0..list.len()).map(|k| fsi[k * n_all + g]).collect();
            assert_eq!(got, want, "tank {t} baffle particle {s}: fluid pairs");
            fsi_pairs += list.len();
        }
        offset += c.fluid.len() as u32;
    }
    assert!(fsi_pairs > 0, "the baffles have fluid pairs");
}

#[test]
fn fluid_passes_see_their_own_tanks_baffle_like_the_cpu() {
    check_pass(
        GpuPass::Stage(StageId::DensitySummation),
        1,
        |s, _| {
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            density_summation(&s.params, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("rho", 1e-6), ("volume", 1e-6)],
        &[],
    );
    check_pass(
        GpuPass::Stage(StageId::KernelCorrection),
        1,
        |s, _| kernel_correction(&mut s.fluid, &s.boundary, &s.scratch.inner, &s.scratch.contact),
        &[("correction", 1e-4)],
        &[],
    );
    check_pass(
        GpuPass::Stage(StageId::ViscousForce),
        1,
        |s, _| {
            let a = s.params.body_acceleration(s.time());
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            viscous_force(&s.params, a, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("force_prior", 1e-5)],
        &[],
    );
    check_pass(
        GpuPass::Stage(StageId::AcousticFirstHalf),
        1,
        |s, _| {
            let dt = s.params.acoustic_dt;
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            acoustic_first_half(&s.params, dt, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("p", 1e-4), ("pos", 1e-6), ("force", 1e-4), ("drho_dt", 1e-4), ("vel", 1e-5)],
        &[],
    );
    check_pass(
        GpuPass::Stage(StageId::AcousticSecondHalf),
        1,
        |s, _| {
            let dt = s.params.acoustic_dt;
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            acoustic_second_half(&s.params, dt, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("pos", 1e-6), ("drho_dt", 1e-4), ("force", 1e-4), ("rho", 1e-6)],
        &[],
    );
}

/// Largest |gpu - cpu| of the baffle tip (the highest particle row's mean x) and the gauges.
fn tip_x(pos: &[Vec2], pos0: &[Vec2]) -> f32 {
    let top = pos0.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let (sum, n) = pos
        .iter()
        .zip(pos0)
        .filter(|(_, p0)| (p0.y - top).abs() < 1e-6)
        .fold((0.0f32, 0u32), |(s, n), (p, p0)| (s + (p.x - p0.x), n + 1));
    sum / n as f32
}

/// After a trajectory: the tip displacement on both paths (gpu, cpu) and the largest position
/// gaps (fluid, baffle), m. The fluid's gap matches particles by position: the reorder by cell
/// of every advection step can order two particles of one cell differently on the two paths
/// once one of them sat on the other side of a cell edge by a rounding in an earlier step
/// (measured: after 40 advection steps of the coarse tank, particles 6102 and 6103 swapped, at
/// 5.0e-3 m from each other's place; matched, the largest gap was 1.2e-6 m). The baffle's
/// particles keep their order.
fn trajectory_gaps(gpu: &GpuBatch, cpu: &TankSimulation) -> [f32; 4] {
    let g = &gpu.read_fluid()[0];
    let gb = &gpu.read_baffle()[0];
    let b = cpu.baffle.as_ref().unwrap();
    let pos0 = &b.solid.reference.pos0;
    let gpu_pos = positions(gb, pos0);
    let (tip_gpu, tip_cpu) = (tip_x(&gpu_pos, pos0), tip_x(&b.solid.body.pos, pos0));
    let gap =
        |a: &[Vec2], c: &[Vec2]| a.iter().zip(c).map(|(a, c)| (*a - *c).norm()).fold(0.0, f32::max);
    assert_eq!(g.pos.len(), cpu.fluid.pos.len());
    [
        tip_gpu,
        tip_cpu,
        matched_gap(&g.pos, &cpu.fluid.pos, cpu.params.dp),
        gap(&gpu_pos, &b.solid.body.pos),
    ]
}

/// The trajectory bounds: 1e-3 dp for positions, 1 % of the tip displacement (plus 1e-3 dp)
/// for the tip.
fn assert_trajectory_close(cpu: &TankSimulation, [tip_gpu, tip_cpu, dx, db]: [f32; 4]) {
    let tol = 1e-3 * cpu.params.dp;
    let tip_tol = 1e-2 * tip_cpu.abs() + tol;
    assert!((tip_gpu - tip_cpu).abs() <= tip_tol, "tip {tip_gpu} vs {tip_cpu}");
    assert!(dx <= tol && db <= tol, "positions differ: fluid {dx:.3e}, baffle {db:.3e} m");
}

#[test]
#[ignore = "slow tier (18 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn trajectory_of_the_coarse_baffle_tank_with_a_cosine_base_matches_cpu() {
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let case = coarse_case();
    let mut cpu = TankSimulation::new(&case);
    let steps = 200u64.div_ceil(cpu.params.acoustic_steps as u64);
    let layout = ProbeLayout::from_case(&case);
    let mut gpu = GpuBatch::new(rt, std::slice::from_ref(&cpu), &layout, 64).unwrap();
    let mut expert = control::by_name("expert", &case).unwrap();
    for _ in 0..steps {
        let t = cpu.time();
        cpu.set_command(expert.command(t));
        cpu.step(None).unwrap();
    }
    let mut expert = control::by_name("expert", &case).unwrap();
    gpu.advance_commanded(steps, &mut |_, t| expert.command(t)).unwrap();
    assert_eq!(gpu.steps(), cpu.steps());
    let gaps = trajectory_gaps(&gpu, &cpu);
    let [tip_gpu, tip_cpu, dx, db] = gaps;
    let base = cpu.baffle.as_ref().unwrap().actuator.drive.base_displacement;
    eprintln!(
        "{} acoustic steps: base X_b = {base:.3e} m, tip displacement gpu {tip_gpu:.6e} cpu \
         {tip_cpu:.6e} m, max |Δr| fluid {dx:.2e} m, baffle {db:.2e} m",
        steps * cpu.params.acoustic_steps as u64
    );
    assert!(base.abs() > 1e-4, "the base moved");
    // Not bitwise, even on lavapipe: the solid's velocity update differs by an ulp (see the
    // header), and the stiff solid carries it through its elastic waves into the fluid.
    // Measured after 200 acoustic steps (40 advection steps): 1.2e-6 m in the fluid (matched
    // by position), 1.9e-6 m in the baffle, 2.7e-4 of the tip displacement. Bounds: 1e-3 dp for
    // positions and gauges, 1 % of the tip displacement (plus 1e-3 dp), far below anything
    // physical.
    assert_trajectory_close(&cpu, gaps);
    let tol = 1e-3 * cpu.params.dp;
    let block = &gpu.probe().unwrap()[0];
    let s = layout.sample(&cpu);
    let gauge = block.sample.eta.iter().zip(&s.eta).map(|(g, c)| (g - c).abs()).fold(0.0, f32::max);
    eprintln!("gauges: max |Δη| = {gauge:.2e} m");
    assert!(gauge <= tol, "free-surface heights differ by {gauge:.3e} m");
}

/// The coarse tank with its baffle bent by the active strain: χ = 0.06 (the left layer
/// contracts, the right one not) from the start of control, so the strain grows with its
/// onset `1 - e^(-2 t_c)` as in an episode (a sudden strain throws the tip out faster than the
/// speed guard allows). Same tolerances as the cosine base above.
#[test]
#[ignore = "slow tier (18 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn trajectory_of_the_coarse_tank_under_active_strain_matches_cpu() {
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let mut case = coarse_case();
    case.baffle.as_mut().unwrap().mode = BaffleMode::ActiveStrain;
    let mut cpu = TankSimulation::new(&case);
    let steps = 200u64.div_ceil(cpu.params.acoustic_steps as u64);
    let layout = ProbeLayout::from_case(&case);
    let mut gpu = GpuBatch::new(rt, std::slice::from_ref(&cpu), &layout, 64).unwrap();
    cpu.set_command(0.06);
    for _ in 0..steps {
        cpu.step(None).unwrap();
    }
    gpu.advance_commanded(steps, &mut |_, _| 0.06).unwrap();
    let gaps = trajectory_gaps(&gpu, &cpu);
    let [tip_gpu, tip_cpu, dx, db] = gaps;
    eprintln!(
        "{} acoustic steps under χ = 0.06: tip displacement gpu {tip_gpu:.6e} cpu {tip_cpu:.6e} \
         m, max |Δr| fluid {dx:.2e} m, baffle {db:.2e} m",
        steps * cpu.params.acoustic_steps as u64
    );
    assert_eq!(
        cpu.baffle.as_ref().unwrap().actuator.drive.base_displacement,
        0.0,
        "the base stays put"
    );
    assert_eq!(
        gpu.baffle.actuator.drives[0].base_displacement, 0.0,
        "the base stays put on the device"
    );
    // The strain bends the baffle towards its contracting (left) layer.
    assert!(tip_cpu < -1e-3 * cpu.params.dp, "the tip moved left: {tip_cpu:.3e} m");
    assert_trajectory_close(&cpu, gaps);
}

#[test]
#[ignore = "slow tier (9 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_tank_with_a_baffle_does_not_see_the_other_tanks_of_its_batch() {
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let case = small_baffle_case();
    let mut other = small_baffle_case();
    other.excitation.frequency = 0.9;
    let layout = ProbeLayout::from_case(&case);
    let mut a = GpuBatch::new(rt.clone(), &[TankSimulation::new(&case)], &layout, 8).unwrap();
    let together = [TankSimulation::new(&other), TankSimulation::new(&case)];
    let mut b = GpuBatch::new(rt, &together, &layout, 8).unwrap();
    // Tank 1 of the pair gets the lone tank's command; tank 0 another one.
    a.advance_commanded(20, &mut |_, t| 0.1 * (5.0 * t).cos()).unwrap();
    b.advance_commanded(20, &mut |k, t| if k == 1 { 0.1 * (5.0 * t).cos() } else { -0.15 })
        .unwrap();
    let (fa, fb) = (&a.read_fluid()[0], b.read_fluid());
    let (ba, bb) = (&a.read_baffle()[0], b.read_baffle());
    assert_eq!(fa.pos, fb[1].pos, "tank 1 of two moves exactly as the tank alone");
    assert_eq!(fa.vel, fb[1].vel);
    assert_eq!(ba.displacement, bb[1].displacement, "its baffle too");
    assert_eq!(ba.vel, bb[1].vel);
    assert_eq!(ba.displacement_gradient, bb[1].displacement_gradient);
    assert_ne!(bb[0].displacement, bb[1].displacement, "the other tank's baffle moved differently");
    assert_ne!(fb[0].pos, fb[1].pos);
}

#[test]
fn a_non_finite_baffle_raises_its_tanks_guard() {
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let (mut cpu, mut gpu) = random_batch(rt, 77, BaffleMode::MovingElastic);
    cpu[1].baffle.as_mut().unwrap().solid.body.vel[3] = Vec2::new(f32::NAN, 0.0);
    let all: Vec<&TankSimulation> = cpu.iter().collect();
    gpu.write_baffle(&all);
    gpu.reset_guards();
    gpu.run_pass(GpuPass::Stage(StageId::Guards));
    assert!(!cpu[1].baffle.as_ref().unwrap().solid.is_finite(), "the CPU's guard trips too");
    let err = gpu.check_guards(0).unwrap_err();
    assert_eq!(err.tank, 1);
    assert_eq!(err.trip, Trip::BaffleNonFinite { particle: Some(3) }, "{err}");
    assert!(err.to_string().contains("baffle particle 3"), "{err}");
}

/// The probe block's baffle part, reduced on the device, against the CPU's measurements of the
/// same random states (moving elastic, and active strain for BE's elastic part): fluid force,
/// BK, BE, the von Mises strain of every row and the deflections. The device sums in the CPU's
/// order, in f32 where the CPU sums BK and BE in f64; tolerances relative to the field's
/// largest term: force and deflections 1e-5 (sums of ~50 terms without products), energies
/// and von Mises 1e-4 (products a device may fuse, f32 sums).
#[test]
fn baffle_probes_match_cpu() {
    let Some(rt) = runtime("the baffle probe block") else { return };
    for mode in [BaffleMode::MovingElastic, BaffleMode::ActiveStrain] {
        let (mut cpu, mut gpu) = random_batch(rt.clone(), 71, mode);
        let layout = ProbeLayout::from_case(&small_baffle_case_in(mode));
        let blocks = gpu.probe().unwrap();
        for (t, (sim, block)) in cpu.iter_mut().zip(&blocks).enumerate() {
            let b = sim.baffle.as_mut().unwrap();
            b.update_active_strain();
            // The host's base is at the end of the step its step table holds.
            b.actuator.drive.base_displacement = gpu.baffle.actuator.drives[t].base_displacement;
            let want = layout.sample_baffle(sim).unwrap();
            let got = block.baffle.clone().unwrap();
            let b = sim.baffle.as_ref().unwrap();
            let scale = (0..b.solid.len()).map(|i| b.particle_fluid_force(i).norm()).sum::<f32>();
            let df = (got.force - want.force).norm();
            println!("{mode:?} tank {t}: force {:?} vs {:?} (gap {df:.2e})", got.force, want.force);
            assert!(df <= 1e-5 * scale, "force {:?} vs {:?}", got.force, want.force);
            for (name, g, w) in [
                ("BK", got.kinetic_energy, want.kinetic_energy),
                ("BE", got.elastic_energy, want.elastic_energy),
            ] {
                println!("  {name} {g:.6e} vs {w:.6e} (rel {:.1e})", (g - w).abs() / w.abs());
                assert!(w > 0.0 && (g - w).abs() <= 1e-4 * w, "{name}: {g} vs {w}");
            }
            assert_eq!(
                (got.base_displacement, got.base_velocity),
                (b.actuator.drive.base_displacement, b.base_velocity())
            );
            let defl_scale = want.deflection.iter().fold(1e-9f32, |m, d| m.max(d.abs()));
            assert_eq!(got.deflection.len(), want.deflection.len());
            for (g, w) in got.deflection.iter().zip(&want.deflection) {
                assert!((g - w).abs() <= 1e-5 * defl_scale, "deflections {got:?} vs {want:?}");
            }
            let rows = b.von_mises_by_row();
            // The device's rows in f32, widened to f64 as every probe is.
            let device = &block.von_mises;
            assert_eq!(device.len(), rows.len());
            let vm_scale = rows.iter().fold(0.0f64, |m, r| m.max(r.1 as f64));
            let gap =
                device.iter().zip(&rows).fold(0.0f64, |m, (g, r)| m.max((g - r.1 as f64).abs()));
            println!("  {} rows, von Mises up to {vm_scale:.3e}, gap {gap:.1e}", rows.len());
            assert!(vm_scale > 0.0 && gap <= 1e-4 * vm_scale, "von Mises {device:?} vs {rows:?}");
        }
    }
}

#[test]
#[ignore = "slow tier (9 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_batch_spread_over_rows_of_workgroups_steps_exactly_as_in_one_row() {
    // Past 65,535 workgroups in x (8.4 M particles) the passes run on a grid of rows; here two
    // workgroups per row stand in for that on a small batch, every pass (fluid, cells, baffle).
    let Some(rt) = runtime("GPU baffle parity") else { return };
    let case = coarse_case();
    let sims: Vec<TankSimulation> = (0..3).map(|_| TankSimulation::new(&case)).collect();
    let layout = ProbeLayout::from_case(&case);
    let mut one_row = GpuBatch::new(rt.clone(), &sims, &layout, 8).unwrap();
    let mut rows = GpuBatch::new(rt, &sims, &layout, 8).unwrap();
    rows.set_workgroup_row_max(2);
    let n = one_row.fluid_count(0) as u32 * 3;
    assert_eq!(one_row.workgroups(n).1, 1, "the batch fits one row");
    assert!(rows.workgroups(n).1 > 1, "spread over rows");
    let mut expert = control::by_name("expert", &case).unwrap();
    one_row.advance_commanded(6, &mut |_, t| expert.command(t)).unwrap();
    let mut expert = control::by_name("expert", &case).unwrap();
    rows.advance_commanded(6, &mut |_, t| expert.command(t)).unwrap();
    for (a, b) in rows.read_fluid().iter().zip(&one_row.read_fluid()) {
        assert_eq!(a.pos, b.pos, "fluid positions");
        assert_eq!(a.vel, b.vel, "fluid velocities");
        assert_eq!(a.rho, b.rho, "fluid densities");
    }
    assert_eq!(rows.read_baffle(), one_row.read_baffle(), "baffle");
}
