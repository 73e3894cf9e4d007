//! Parity of the GPU path with its CPU twin (docs/method.md §7): every pass on random small states
//! of uneven size (137, 150 and 91 particles in three tanks) with planted edge cases, a trajectory
//! of a small tank with a fixed baffle, and tank independence within a batch.
//!
//! The device walks the same cells in the same order as the CPU path's neighbour lists and
//! evaluates the same f32 expressions in the same order, so the two differ only where a device
//! rounds differently: WGSL lets a driver fuse a multiply and an add and gives division 2.5 ulp.
//! lavapipe does neither: on it every pass and the 200-step trajectory agree bit for bit
//! (measured difference 0). The tolerances, relative to the largest magnitude of the field
//! compared, are for devices that fuse: a sum of ~20 terms with cancellation (pressure force,
//! Dρ, the inverse in B) loses up to ~1e-5 of its scale at one ulp per term (tolerance 1e-4); sums
//! of positive terms (density, volume, positions) stay within a few ulp (1e-6).
//!
//! Without an adapter the tests fail, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then they print that
//! they skipped.

use slosh::schedule::StageId;
use std::sync::Arc;

use slosh::case::Case;
use slosh::gpu::batch::GpuBatch;
use slosh::gpu::layout::GpuTankParams;
use slosh::gpu::{GpuPass, GpuRuntime};
use slosh::math::{Mat2, Vec2};
use slosh::probes::ProbeLayout;
use slosh::sph::passes::acoustic_first_half::acoustic_first_half;
use slosh::sph::passes::acoustic_second_half::acoustic_second_half;
use slosh::sph::passes::density_summation::density_summation;
use slosh::sph::passes::guards::{guards, Trip};
use slosh::sph::passes::kernel_correction::kernel_correction;
use slosh::sph::passes::viscous_force::viscous_force;
use slosh::sph::simulation::TankSimulation;
use slosh::sph::state::FluidParticles;

mod common;
use common::parity::{cpu_bin_and_search, fluid_field as field, rel_err};
use common::{runtime, Rng};

/// A small tank (0.3 m × 0.2 m, water 0.1 m deep, dp = 1 cm) with a fixed baffle, a static wall.
const SMALL_TANK: &str = include_str!("cases/gpu_small_tank.toml");

fn small_case() -> Case {
    Case::from_toml_str(SMALL_TANK).expect("the parity case is valid")
}

/// Particles per tank of the random batch: uneven, and none a multiple of a workgroup.
const RANDOM_SIZES: [usize; 3] = [137, 150, 91];

/// A tank whose fluid is `n` random particles with random fields, plus planted edge cases:
/// a particle with no neighbour, a pair exactly 2h apart and a pair just inside 2h.
fn random_tank(case: &Case, n: usize, seed: u32) -> TankSimulation {
    let mut sim = TankSimulation::new(case);
    let mut rng = Rng(seed);
    let c = sim.params.kernel().cutoff();
    let mut pos: Vec<Vec2> =
        (0..n - 5).map(|_| Vec2::new(rng.range(0.0, 0.3), rng.range(0.0, 0.11))).collect();
    pos.push(Vec2::new(0.06, 0.16));
    pos.push(Vec2::new(0.06 + c, 0.16));
    pos.push(Vec2::new(0.22, 0.16));
    pos.push(Vec2::new(0.22 + 0.999 * c, 0.16));
    pos.push(Vec2::new(0.15, 0.185));
    let p = sim.params;
    let mut fluid = FluidParticles::at_rest(pos, p.rho0, p.volume0);
    for i in 0..fluid.len() {
        fluid.vel[i] = rng.vec(0.5);
        fluid.rho[i] = p.rho0 * rng.range(0.99, 1.02);
        fluid.p[i] = p.pressure(fluid.rho[i]);
        fluid.drho_dt[i] = rng.range(-50.0, 50.0);
        fluid.force[i] = rng.vec(1e-3);
        fluid.force_prior[i] = rng.vec(1e-3) + Vec2::new(0.0, -9.81 * p.mass);
        fluid.correction[i] = Mat2::new(
            rng.range(0.8, 1.2),
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
            rng.range(0.8, 1.2),
        );
        fluid.volume[i] = p.mass / fluid.rho[i];
    }
    sim.fluid = fluid;
    sim
}

/// Random wall motion shared by every tank, so the wall terms of every pass are exercised.
fn random_boundary_motion(sims: &mut [TankSimulation], seed: u32) {
    let mut rng = Rng(seed);
    let n = sims[0].boundary.len();
    let vel: Vec<Vec2> = (0..n).map(|_| rng.vec(0.2)).collect();
    let acc: Vec<Vec2> = (0..n).map(|_| rng.vec(2.0)).collect();
    for s in sims {
        s.boundary.vel.clone_from(&vel);
        s.boundary.acc_ave.clone_from(&acc);
    }
}

/// Steps 1–2 of the CPU schedule: cells, reorder, neighbour lists. Returns the sort order.
/// Three random tanks on both paths, binned and searched; the GPU batch holds the CPU's
/// reordered state.
struct RandomBatch {
    cpu: Vec<TankSimulation>,
    gpu: GpuBatch,
    orders: Vec<Vec<u32>>,
}

fn random_batch(rt: Arc<GpuRuntime>, seed: u32) -> RandomBatch {
    let case = small_case();
    let mut cpu: Vec<TankSimulation> = RANDOM_SIZES
        .iter()
        .enumerate()
        .map(|(t, &n)| random_tank(&case, n, seed + 7 * t as u32))
        .collect();
    random_boundary_motion(&mut cpu, seed ^ 0x5555);
    let gpu = GpuBatch::new(rt, &cpu, &ProbeLayout::from_case(&case), 8).unwrap();
    let tanks: Vec<GpuTankParams> = (0..cpu.len())
        .map(|t| {
            let a = cpu[t].params.body_acceleration(0.3);
            let mut p = base_tank_params(&gpu, t);
            p.body_acceleration = [a.x, a.y];
            p
        })
        .collect();
    gpu.write_tank_params(&tanks);
    gpu.run_pass(GpuPass::Stage(StageId::CellBinning));
    gpu.run_pass(GpuPass::Stage(StageId::NeighborSearch));
    let orders = cpu.iter_mut().map(cpu_bin_and_search).collect();
    RandomBatch { cpu, gpu, orders }
}

fn base_tank_params(batch: &GpuBatch, t: usize) -> GpuTankParams {
    let offset: usize = (0..t).map(|k| batch.fluid_count(k)).sum();
    GpuTankParams {
        fluid_offset: offset as u32,
        fluid_count: batch.fluid_count(t) as u32,
        cell_offset: (t * batch.grid.cells()) as u32,
        ..Default::default()
    }
}

/// Runs one pass on both paths from the same (CPU) state and compares `fields`.
fn check_pass(pass: GpuPass, run_cpu: impl Fn(&mut TankSimulation), fields: &[(&str, f32)]) {
    let Some(rt) = runtime("GPU parity") else { return };
    let mut b = random_batch(rt, 0x1234_5678 ^ pass.name().len() as u32);
    let states: Vec<&FluidParticles> = b.cpu.iter().map(|s| &s.fluid).collect();
    b.gpu.write_fluid(&states);
    b.gpu.run_pass(pass);
    for s in &mut b.cpu {
        run_cpu(s);
    }
    let gpu = b.gpu.read_fluid();
    for (t, (g, c)) in gpu.iter().zip(&b.cpu).enumerate() {
        for &(name, tol) in fields {
            let e = rel_err(&field(g, name), &field(&c.fluid, name));
            eprintln!(
                "{}: tank {t} {name}: relative difference {e:.2e} (tolerance {tol:.0e})",
                pass.name()
            );
            assert!(e <= tol, "{}: tank {t} {name} differs by {e:.3e} > {tol:.0e}", pass.name());
        }
    }
}

#[test]
fn cell_binning_sorts_and_reorders_like_the_cpu_stable_counting_sort() {
    let Some(rt) = runtime("GPU parity") else { return };
    let b = random_batch(rt, 99);
    let (cell_start, sorted) = b.gpu.read_cells();
    let cells = b.gpu.grid.cells();
    let mut offset = 0u32;
    for (t, c) in b.cpu.iter().enumerate() {
        let n = c.fluid.len() as u32;
        let gpu_start: Vec<u32> = cell_start[t * cells..=(t + 1) * cells].to_vec();
        let cpu_start: Vec<u32> =
            c.scratch.fluid_cells.cell_start.iter().map(|s| s + offset).collect();
        assert_eq!(gpu_start, cpu_start, "tank {t}: cell starts");
        let gpu_order: Vec<u32> = sorted[offset as usize..(offset + n) as usize].to_vec();
        let cpu_order: Vec<u32> = b.orders[t].iter().map(|i| i + offset).collect();
        assert_eq!(gpu_order, cpu_order, "tank {t}: sort order (stable within a cell)");
        offset += n;
    }
    // Empty cells exist (air, walls): their start equals their end.
    assert!(cell_start.windows(2).any(|w| w[0] == w[1]), "an empty cell");
    let gpu = b.gpu.read_fluid();
    for (t, (g, c)) in gpu.iter().zip(&b.cpu).enumerate() {
        for name in ["pos", "vel", "rho", "p", "drho_dt", "force"] {
            assert_eq!(field(g, name), field(&c.fluid, name), "tank {t}: reordered {name}");
        }
    }
}

#[test]
fn neighbor_search_stores_the_cpu_lists_pair_for_pair_in_order() {
    let Some(rt) = runtime("GPU parity") else { return };
    let b = random_batch(rt, 4242);
    let s = &b.gpu.scratch;
    let counts: Vec<[u32; 2]> = b.gpu.read(&s.pair_count);
    let inner: Vec<u32> = b.gpu.read(&s.inner_pairs);
    let contact: Vec<u32> = b.gpu.read(&s.contact_pairs);
    let n_fluid = counts.len();
    let mut offset = 0;
    let mut pairs = [0usize; 2];
    for (t, c) in b.cpu.iter().enumerate() {
        let (ci, cc) = (&c.scratch.inner, &c.scratch.contact);
        for i in 0..c.fluid.len() {
            let g = offset + i;
            assert_eq!(counts[g], [ci.count[i], cc.count[i]], "tank {t} particle {i}: counts");
            let slots = |list: &[u32], n: u32| -> Vec<u32> {
                (0..n as usize).map(|k| list[k * n_fluid + g]).collect()
            };
            let cpu_inner: Vec<u32> = ci.of(i).iter().map(|n| n.j + offset as u32).collect();
            assert_eq!(slots(&inner, ci.count[i]), cpu_inner, "tank {t} particle {i}: fluid pairs");
            let cpu_contact: Vec<u32> = cc.of(i).iter().map(|n| n.j).collect();
            assert_eq!(slots(&contact, cc.count[i]), cpu_contact, "tank {t} particle {i}: walls");
            pairs[0] += ci.count[i] as usize;
            pairs[1] += cc.count[i] as usize;
        }
        offset += c.fluid.len();
    }
    eprintln!("{} fluid and {} wall pairs, every one in the CPU's order", pairs[0], pairs[1]);
    assert!(pairs[0] > 0 && pairs[1] > 0, "the random tanks have both kinds of pairs");
}

#[test]
fn density_summation_matches_cpu_on_uneven_tanks_with_a_lone_particle_and_pairs_at_2h() {
    check_pass(
        GpuPass::Stage(StageId::DensitySummation),
        |s| {
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            density_summation(&s.params, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("rho", 1e-6), ("volume", 1e-6)],
    );
}

#[test]
fn kernel_correction_matches_cpu_on_uneven_tanks_with_a_lone_particle_and_pairs_at_2h() {
    check_pass(
        GpuPass::Stage(StageId::KernelCorrection),
        |s| kernel_correction(&mut s.fluid, &s.boundary, &s.scratch.inner, &s.scratch.contact),
        &[("correction", 1e-4)],
    );
}

#[test]
fn viscous_force_matches_cpu_on_uneven_tanks_with_a_lone_particle_and_pairs_at_2h() {
    check_pass(
        GpuPass::Stage(StageId::ViscousForce),
        |s| {
            let a = s.params.body_acceleration(0.3);
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            viscous_force(&s.params, a, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("force_prior", 1e-5)],
    );
}

#[test]
fn acoustic_first_half_matches_cpu_on_uneven_tanks_with_a_lone_particle_and_pairs_at_2h() {
    check_pass(
        GpuPass::Stage(StageId::AcousticFirstHalf),
        |s| {
            let dt = s.params.acoustic_dt;
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            acoustic_first_half(&s.params, dt, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[
            ("rho", 1e-6),
            ("p", 1e-4),
            ("volume", 1e-6),
            ("pos", 1e-6),
            ("force", 1e-4),
            ("drho_dt", 1e-4),
            ("vel", 1e-5),
        ],
    );
}

#[test]
fn acoustic_second_half_matches_cpu_on_uneven_tanks_with_a_lone_particle_and_pairs_at_2h() {
    check_pass(
        GpuPass::Stage(StageId::AcousticSecondHalf),
        |s| {
            let dt = s.params.acoustic_dt;
            let (inner, contact) = (&s.scratch.inner, &s.scratch.contact);
            acoustic_second_half(&s.params, dt, &mut s.fluid, &s.boundary, inner, contact);
        },
        &[("pos", 1e-6), ("drho_dt", 1e-4), ("force", 1e-4), ("rho", 1e-6)],
    );
}

#[test]
fn guards_flag_the_same_particles_as_the_cpu() {
    let Some(rt) = runtime("GPU parity") else { return };
    let mut b = random_batch(rt, 4242);
    // Tank 0 clean, tank 1 a NaN density at particle 5, tank 2 a fast particle at 9 and 40.
    b.cpu[1].fluid.rho[5] = f32::NAN;
    let u = b.cpu[2].params.u_ref;
    b.cpu[2].fluid.vel[40] = Vec2::new(0.0, -1.5 * u);
    b.cpu[2].fluid.vel[9] = Vec2::new(1.01 * u, 0.0);
    let states: Vec<&FluidParticles> = b.cpu.iter().map(|s| &s.fluid).collect();
    b.gpu.write_fluid(&states);
    b.gpu.reset_guards();
    b.gpu.run_pass(GpuPass::Stage(StageId::Guards));
    let words: Vec<u32> = b.gpu.read(&b.gpu.scratch.guard);
    let u_ref = b.cpu[0].params.u_ref;
    assert_eq!(guards(&b.cpu[0].fluid, u_ref), None);
    assert!(words[0..4].iter().all(|&w| w == u32::MAX), "tank 0 clean: {:x?}", &words[0..4]);
    assert!(matches!(guards(&b.cpu[1].fluid, u_ref), Some(Trip::NonFinite { particle: 5, .. })));
    assert_eq!(words[4], 5, "tank 1: non-finite at particle 5");
    assert!(matches!(guards(&b.cpu[2].fluid, u_ref), Some(Trip::Speed { particle: 9, .. })));
    assert_eq!(words[9], 9, "tank 2: the lowest fast particle");
    let err = b.gpu.check_guards(0).unwrap_err();
    assert_eq!((err.tank, err.step), (1, 1));
    assert!(matches!(err.trip, Trip::NonFinite { particle: 5, position: None, .. }), "{err}");
}

#[test]
fn neighbor_overflow_and_leaving_the_grid_raise_guards() {
    let Some(rt) = runtime("GPU parity") else { return };
    let case = small_case();
    let mut a = random_tank(&case, 137, 1);
    let mut b = random_tank(&case, 91, 2);
    // 60 particles within 2h of each other in tank 0; one particle far outside in tank 1.
    for k in 0..60 {
        a.fluid.pos[k] = Vec2::new(0.1 + 1e-4 * k as f32, 0.05);
    }
    b.fluid.pos[3] = Vec2::new(5.0, 0.05);
    let sims = [a, b];
    let gpu = GpuBatch::new(rt, &sims, &ProbeLayout::from_case(&case), 4).unwrap();
    gpu.reset_guards();
    gpu.run_pass(GpuPass::Stage(StageId::CellBinning));
    gpu.run_pass(GpuPass::Stage(StageId::NeighborSearch));
    let words: Vec<u32> = gpu.read(&gpu.scratch.guard);
    // Tank 0: after the reorder the clustered particles sit together; some one overflows.
    assert_ne!(words[3], u32::MAX, "tank 0 neighbour overflow");
    assert_eq!(words[2], u32::MAX, "tank 0 stays inside");
    assert_eq!(words[4 + 2], 3, "tank 1: particle 3 left the grid");
    assert_eq!(words[4 + 3], u32::MAX, "tank 1 has no overflow");
}

/// Maximum over tanks and particles of |Δpos| (m) and |Δv| (m/s) between two states.
fn trajectory_gap(a: &FluidParticles, b: &FluidParticles) -> (f32, f32) {
    let dp = a.pos.iter().zip(&b.pos).map(|(x, y)| (*x - *y).norm()).fold(0.0, f32::max);
    let dv = a.vel.iter().zip(&b.vel).map(|(x, y)| (*x - *y).norm()).fold(0.0, f32::max);
    (dp, dv)
}

#[test]
fn trajectory_of_a_small_tank_matches_cpu() {
    let Some(rt) = runtime("GPU parity") else { return };
    let case = small_case();
    let mut cpu = TankSimulation::new(&case);
    let steps = 200u64.div_ceil(cpu.params.acoustic_steps as u64);
    let mut gpu =
        GpuBatch::new(rt, std::slice::from_ref(&cpu), &ProbeLayout::from_case(&case), 16).unwrap();
    for _ in 0..steps {
        cpu.step(None).unwrap();
    }
    gpu.advance(steps).unwrap();
    assert_eq!(gpu.steps(), cpu.steps());
    let g = &gpu.read_fluid()[0];
    let (dx, dv) = trajectory_gap(g, &cpu.fluid);
    let speed = cpu.fluid.vel.iter().map(|v| v.norm()).fold(0.0, f32::max);
    eprintln!(
        "{} acoustic steps: max |Δr| = {dx:.2e} m, max |Δv| = {dv:.2e} m/s (max speed {speed:.3} m/s)",
        steps * cpu.params.acoustic_steps as u64
    );
    // Bitwise equal on lavapipe; on a device that fuses, ulp differences grow through the
    // pressure waves. 1e-6 dp and 1e-3 of the largest speed are far below anything physical.
    assert!(dx <= 1e-6 * cpu.params.dp, "positions differ by {dx:.3e} m");
    assert!(dv <= 1e-3 * speed.max(1e-3), "velocities differ by {dv:.3e} m/s");
    // And the device's probe block reads what the CPU probes read.
    let block = &gpu.probe().unwrap()[0];
    let layout = ProbeLayout::from_case(&case);
    let s = layout.sample(&cpu);
    for (g, c) in block.sample.eta.iter().zip(&s.eta) {
        assert!((g - c).abs() <= 1e-6, "free-surface height {g} vs {c}");
    }
    for (g, c) in block.sample.velocity.iter().zip(&s.velocity) {
        assert!((*g - *c).norm() <= 1e-3 * speed.max(1e-3), "velocity probe {g:?} vs {c:?}");
    }
    let fk = cpu.kinetic_energy();
    assert!(
        (block.kinetic_energy - fk).abs() <= 1e-3 * fk.max(1e-9),
        "FK {} vs {fk}",
        block.kinetic_energy
    );
}

#[test]
fn a_tank_does_not_see_the_other_tanks_of_its_batch() {
    let Some(rt) = runtime("GPU parity") else { return };
    let case = small_case();
    let mut other = small_case();
    other.excitation.frequency = 0.9;
    let alone = [TankSimulation::new(&case)];
    let mut jittered = TankSimulation::new(&case);
    for (k, p) in jittered.fluid.pos.iter_mut().enumerate() {
        p.x += 1e-4 * ((k as f32 * 0.618_034).fract() - 0.5);
    }
    let together = [TankSimulation::new(&other), TankSimulation::new(&case), jittered];
    let layout = ProbeLayout::from_case(&case);
    let mut a = GpuBatch::new(rt.clone(), &alone, &layout, 8).unwrap();
    let mut b = GpuBatch::new(rt, &together, &layout, 8).unwrap();
    a.advance(20).unwrap();
    b.advance(20).unwrap();
    let fa = &a.read_fluid()[0];
    let fb = b.read_fluid();
    assert_eq!(fa.pos, fb[1].pos, "tank 1 of three moves exactly as the tank alone");
    assert_eq!(fa.vel, fb[1].vel);
    assert_eq!(fa.rho, fb[1].rho);
    // The neighbours in the batch did run, differently.
    assert_ne!(fb[0].pos, fb[1].pos, "another excitation frequency gives another state");
    assert_ne!(fb[2].pos, fb[1].pos);
}
