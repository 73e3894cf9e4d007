//! The vector environment (`TankVecEnv`) on the GPU backend against the CPU backend, tank for
//! tank: observations, rewards and infos on the same seed and actions, truncation and automatic
//! reset, and a tank's independence from the others in its batch.
//!
//! Tolerance: the device evaluates the CPU path's f32 expressions in the same order, so the two
//! differ only where a device fuses a multiply and an add or rounds division differently (see
//! `tests/gpu_parity.rs`; on lavapipe every pass agrees bit for bit). A few action intervals
//! (~36 advection steps of the tiny tank, ~86 of the coarse one, each) let such one-ulp
//! differences grow by the flow's sensitivity, not to visible size: we allow 1e-5 of each
//! quantity's scale (η in m relative to the depth, velocities relative to the largest probe
//! speed, with a floor of 1e-3 m/s, deflections relative to 1 mm), far below the sloshing
//! signal (η varies by ~1e-2 of d, velocities by ~10 %), so a wrong probe, order, ramp or
//! clock fails. Flags and the episode bookkeeping must agree exactly. The elastic baffle's case
//! has its own, wider bounds (`ELASTIC_TOLERANCE`, from the solid sub-cycle's known difference).
//!
//! Without an adapter the tests fail, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then they print that
//! they skipped.

mod common;

use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

use slosh::batch::Backend;
use slosh::case::{BaffleMode, Case};
use slosh::env::tank::{OBS_LEN_ELASTIC, OBS_LEN_RIGID};
use slosh::env::{EnvOptions, Step, TankVecEnv, VecEnv};
use slosh::gpu::GpuRuntime;

/// Relative tolerance of GPU vs CPU values (see the module doc).
const TOLERANCE: f32 = 1e-5;

/// Relative tolerances per part ([`PARTS`]) with the moving elastic baffle. On lavapipe the
/// solid sub-cycle is not bitwise (its velocity update is fused into a multiply-add, see
/// `tests/gpu_baffle_parity.rs`), and the stiff baffle carries that ulp into the fluid, growing
/// over the ~260 advection steps of 3 intervals. Measured (2 tanks × 3 steps): velocity 2.5e-2
/// of the largest probe speed (1.1e-3 after the first interval: one probe near the baffle or
/// the surface with few particles in its support), η 3.3e-5 of d (6.6 µm), deflection 7.4e-3 of
/// 1 mm (7 µm), reward and gauges 5.2e-6, command and base 0; with the coupling taking the
/// baffle's end-of-step velocity (`solid_sub_cycle`), whose trajectories differ: velocity
/// 8.1e-3, η 7.7e-5, deflection 2.4e-2 (24 µm of deflections up to 41 mm), reward and gauges
/// 2.2e-6. The bounds are about 2–3× the first measurement, the deflection's 2× the second (it
/// was 2e-2). None can be tighter than the flow allows: the CPU path itself, with the forcing
/// amplitude changed by 1 or 2 parts per million, moves these deflections by 24–170 µm over the
/// same 3 intervals (before and after the coupling change alike). The environment's own code
/// (probes, order, ramp, clocks) is held to [`TOLERANCE`] by the rigid case and by the exact
/// command/base part here.
const ELASTIC_TOLERANCE: [f32; 5] = [5e-2, 1e-4, TOLERANCE, 5e-2, 1e-4];

/// The tiny tank (moving rigid baffle) with a 2 s warm-up.
fn tiny() -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cases/test_tiny.toml");
    let mut c = Case::load(&path).unwrap();
    c.name = "gpu_env_tiny".into();
    c.control.warmup_time = 2.0;
    c
}

/// The default case (moving elastic baffle, dp = 5 mm) with a 0.3 s warm-up: a few actions
/// exercise the coupled baffle and the deformation probes without a long warm-up.
fn elastic() -> Case {
    let mut c = Case::default_case();
    c.name = "gpu_env_elastic".into();
    c.control.warmup_time = 0.3;
    c
}

/// The default case with the active-strain baffle: the actions command χ.
fn active() -> Case {
    let mut c = elastic();
    c.name = "gpu_env_active".into();
    c.baffle.as_mut().unwrap().mode = BaffleMode::ActiveStrain;
    c
}

fn cache_dir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

fn options(num_envs: usize, episode_actions: usize) -> EnvOptions {
    EnvOptions {
        num_envs,
        episode_actions,
        cache_dir: cache_dir().into(),
        show_progress: false,
        ..EnvOptions::default()
    }
}

/// Both envs on the shared cache, built one at a time so each warm start is computed once.
fn cpu_env(case: &Case, o: EnvOptions) -> TankVecEnv {
    static BUILDING: Mutex<()> = Mutex::new(());
    let _one = BUILDING.lock().unwrap_or_else(|e| e.into_inner());
    TankVecEnv::new(case, o).unwrap()
}

fn gpu_env(runtime: &Arc<GpuRuntime>, case: &Case, o: EnvOptions) -> TankVecEnv {
    // The CPU env of the same case computes the warm start first (under its lock).
    drop(cpu_env(case, EnvOptions { num_envs: 1, ..o.clone() }));
    TankVecEnv::on(&Backend::gpu(runtime.clone()), case, o).unwrap()
}

/// Per-tank actions of step `s`: different per tank, both signs, one outside [-1, 1].
fn actions(s: usize, n: usize) -> Vec<Vec<f32>> {
    (0..n)
        .map(|k| {
            let a = ((s * 7 + k * 3) as f32 * 0.9).sin() * 0.9;
            vec![if s == 1 && k == 0 { 1.7 } else { a }]
        })
        .collect()
}

/// The parts of a step compared, each relative to its scale (see the module doc): probe
/// velocities, free-surface heights, the command and base displacement, the deformation
/// probes, and the reward with the gauges of the info.
const PARTS: [&str; 5] = ["velocity", "eta", "command/base", "deflection", "reward/gauges"];

/// The largest relative difference of `gpu` from `cpu` in each part of the observation.
fn obs_difference(cpu: &[f32], gpu: &[f32], depth: f32) -> [f32; 5] {
    assert_eq!(cpu.len(), gpu.len(), "observation lengths differ");
    let speed = cpu[..48].iter().fold(1e-3f32, |m, v| m.max(v.abs()));
    let mut worst = [0.0f32; 5];
    for (i, (a, b)) in cpu.iter().zip(gpu).enumerate() {
        let (part, scale) = match i {
            0..48 => (0, speed),
            48..59 => (1, depth),
            59..61 => (2, 0.2),
            _ => (3, 1e-3),
        };
        worst[part] = worst[part].max((a - b).abs() / scale);
    }
    worst
}

fn max_parts(a: [f32; 5], b: [f32; 5]) -> [f32; 5] {
    std::array::from_fn(|i| a[i].max(b[i]))
}

/// Steps, rewards, flags and bookkeeping of one tank: the largest relative difference per part.
fn step_parts(cpu: &Step, gpu: &Step, depth: f32) -> [f32; 5] {
    let (a, b) = (&cpu.info, &gpu.info);
    assert_eq!(
        (a.action_clipped, a.command_clipped, a.base_clipped, &a.blow_up),
        (b.action_clipped, b.command_clipped, b.base_clipped, &b.blow_up),
        "flags differ"
    );
    assert_eq!((cpu.terminated, cpu.truncated), (gpu.terminated, gpu.truncated));
    assert_eq!(cpu.final_obs.is_some(), gpu.final_obs.is_some());
    let mut worst = obs_difference(&cpu.obs, &gpu.obs, depth);
    if let (Some(x), Some(y)) = (&cpu.final_obs, &gpu.final_obs) {
        worst = max_parts(worst, obs_difference(x, y, depth));
    }
    let command =
        (a.command - b.command).abs().max((a.base_displacement - b.base_displacement).abs());
    worst[2] = worst[2].max(command as f32 / 0.2);
    let gauges = [
        (cpu.reward - gpu.reward).abs(),
        (a.eta_l - b.eta_l).abs() as f32,
        (a.eta_r - b.eta_r).abs() as f32,
    ];
    worst[4] = gauges.iter().fold(worst[4], |w, &d| w.max(d / depth));
    worst
}

/// The largest relative difference of one tank's step over all parts.
fn step_difference(cpu: &Step, gpu: &Step, depth: f32) -> f32 {
    step_parts(cpu, gpu, depth).into_iter().fold(0.0, f32::max)
}

/// Runs both envs `steps` steps from `reset(seed)`: the largest relative difference per part.
fn compare(cpu: &mut TankVecEnv, gpu: &mut TankVecEnv, steps: usize, depth: f32) -> [f32; 5] {
    let n = cpu.num_envs();
    assert_eq!(gpu.num_envs(), n);
    assert_eq!(gpu.observation_len(), cpu.observation_len());
    let (c0, g0) = (cpu.reset(5).unwrap(), gpu.reset(5).unwrap());
    let mut worst = [0.0f32; 5];
    for (a, b) in c0.iter().zip(&g0) {
        worst = max_parts(worst, obs_difference(a, b, depth));
    }
    for s in 0..steps {
        // The demonstrator's actions agree too (the expert reads the clock and the command).
        let (ce, ge) = (cpu.expert_actions(), gpu.expert_actions());
        assert_eq!(ce.is_some(), ge.is_some(), "both envs have an expert, or neither");
        for (a, b) in ce.iter().flatten().flatten().zip(ge.iter().flatten().flatten()) {
            assert!((a - b).abs() < 1e-4, "step {s}: expert actions {ce:?} on the CPU, {ge:?}");
        }
        let act = actions(s, n);
        let (cs, gs) = (cpu.step(&act).unwrap(), gpu.step(&act).unwrap());
        for k in 0..n {
            let d = step_parts(&cs[k], &gs[k], depth);
            eprintln!(
                "step {s} tank {k}: relative differences {:?}",
                d.map(|x| format!("{x:.2e}"))
            );
            worst = max_parts(worst, d);
        }
    }
    for (part, w) in PARTS.iter().zip(worst) {
        eprintln!("largest relative difference, {part}: {w:.3e}");
    }
    worst
}

#[test]
#[ignore = "slow tier (51 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn gpu_env_matches_cpu_env_on_the_tiny_rigid_baffle_tank() {
    let Some(rt) = common::runtime("GPU env") else { return };
    let case = tiny();
    let mut cpu = cpu_env(&case, options(3, 200));
    let mut gpu = gpu_env(&rt, &case, options(3, 200));
    assert_eq!(gpu.observation_len(), OBS_LEN_RIGID);
    let worst = compare(&mut cpu, &mut gpu, 5, case.fluid.depth as f32);
    for (part, w) in PARTS.iter().zip(worst) {
        assert!(w <= TOLERANCE, "GPU env differs from the CPU env by {w:.3e} in {part}");
    }
}

/// Two tanks of `case` (an elastic baffle) on both envs for 3 steps, within
/// [`ELASTIC_TOLERANCE`].
fn check_elastic(case: &Case, observation_len: usize) {
    let Some(rt) = common::runtime("GPU env") else { return };
    let mut cpu = cpu_env(case, options(2, 200));
    let mut gpu = gpu_env(&rt, case, options(2, 200));
    assert_eq!(gpu.observation_len(), observation_len);
    let worst = compare(&mut cpu, &mut gpu, 3, case.fluid.depth as f32);
    for ((part, w), tol) in PARTS.iter().zip(worst).zip(ELASTIC_TOLERANCE) {
        assert!(w <= tol, "GPU env differs from the CPU env by {w:.3e} in {part} (bound {tol})");
    }
}

#[test]
#[ignore = "slow tier (75 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn gpu_env_matches_cpu_env_on_the_elastic_default_case() {
    check_elastic(&elastic(), OBS_LEN_ELASTIC);
}

/// The elastic bounds hold with the active strain too: the same solid sub-cycle, with each
/// tank's stretch from its own χ.
#[test]
#[ignore = "slow tier (68 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn gpu_env_matches_cpu_env_under_active_strain() {
    check_elastic(&active(), OBS_LEN_RIGID);
}

#[test]
#[ignore = "slow tier (53 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn gpu_env_truncates_and_resets_finished_tanks_like_the_cpu_env() {
    let Some(rt) = common::runtime("GPU env") else { return };
    let case = tiny();
    let mut cpu = cpu_env(&case, options(2, 3));
    let mut gpu = gpu_env(&rt, &case, options(2, 3));
    let first = gpu.reset(1).unwrap();
    cpu.reset(1).unwrap();
    let mut episode: Vec<Vec<Step>> = Vec::new();
    for s in 0..6 {
        let act = actions(s % 3, 2);
        let (cs, gs) = (cpu.step(&act).unwrap(), gpu.step(&act).unwrap());
        for k in 0..2 {
            let d = step_difference(&cs[k], &gs[k], 0.2);
            assert!(d <= TOLERANCE, "step {s} tank {k}: GPU differs from CPU by {d:.3e}");
            let done = s % 3 == 2;
            assert_eq!(gs[k].truncated, done, "step {s}: truncated only at the episode's end");
            assert_eq!(gs[k].final_obs.is_some(), done);
            assert!(!gs[k].terminated);
            if done {
                // The next episode starts from the warm start: the first observation again.
                assert_eq!(gs[k].obs, first[k], "tank {k} restarts from its warm start");
                assert_eq!(gpu.tank_actions(k), 0);
            }
        }
        episode.push(gs);
    }
    // The second episode repeats the first (same warm start, actions and excitation phase).
    for (s, (one, two)) in episode[..3].iter().zip(&episode[3..]).enumerate() {
        for (k, (a, b)) in one.iter().zip(two).enumerate() {
            assert_eq!(a.reward, b.reward, "step {s} tank {k}: the second episode differs");
            assert_eq!(a.info, b.info);
        }
    }
}

#[test]
#[ignore = "slow tier (25 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_tank_does_not_feel_the_other_tanks_of_its_batch() {
    let Some(rt) = common::runtime("GPU env") else { return };
    let case = tiny();
    let mut alone = gpu_env(&rt, &case, options(1, 200));
    let mut crowd = gpu_env(&rt, &case, options(3, 200));
    // Tank 0 of the crowd gets the lone tank's actions; the others something else.
    let (a0, c0) = (alone.reset(9).unwrap(), crowd.reset(9).unwrap());
    assert_eq!(a0[0], c0[0]);
    for s in 0..4 {
        let mine = actions(s, 1);
        let mut theirs = actions(s + 11, 3);
        theirs[0] = mine[0].clone();
        let (x, y) = (alone.step(&mine).unwrap(), crowd.step(&theirs).unwrap());
        assert_eq!(x[0], y[0], "step {s}: tank 0 changed with the other tanks in the batch");
        assert_ne!(y[1].obs, y[0].obs, "the other tanks run their own trajectories");
    }
}

#[test]
#[ignore = "slow tier (16 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn a_blow_up_resets_only_that_tank_and_is_reported() {
    let Some(rt) = common::runtime("GPU env") else { return };
    let case = tiny();
    let mut cpu = cpu_env(&case, options(2, 200));
    let mut gpu = gpu_env(&rt, &case, options(2, 200));
    let first = gpu.reset(0).unwrap();
    cpu.reset(0).unwrap();
    let zero = vec![vec![0.0f32]; 2];
    cpu.step(&zero).unwrap();
    gpu.step(&zero).unwrap();
    // Plant a blow-up in tank 1: one particle far faster than U_ref.
    let mut sim = gpu.prototypes()[0].sim.clone();
    sim.fluid.vel[0].x = 100.0;
    gpu.batch_mut().write_state(1, &sim).unwrap();
    let steps = gpu.step(&zero).unwrap();
    let message = steps[1].info.blow_up.as_ref().expect("tank 1 tripped");
    assert!(message.contains("tank 1") && message.contains("reference speed"), "{message}");
    assert!(steps[1].truncated && steps[1].final_obs.is_none() && steps[1].reward == 0.0);
    assert_eq!(steps[1].obs, first[1], "reset from the warm start");
    assert_eq!((gpu.blow_ups, gpu.tank_actions(1)), (1, 0));
    // Tank 0 goes on as on the CPU, and so does the reset tank.
    let cs = cpu.step(&zero).unwrap();
    let d = step_difference(&cs[0], &steps[0], 0.2);
    assert!(d <= TOLERANCE, "tank 0 differs from the CPU by {d:.3e} after tank 1's blow-up");
    for _ in 0..2 {
        let (cs, gs) = (cpu.step(&zero).unwrap(), gpu.step(&zero).unwrap());
        assert!(gs.iter().all(|s| s.info.blow_up.is_none()));
        let d = step_difference(&cs[0], &gs[0], 0.2);
        assert!(d <= TOLERANCE, "tank 0 differs from the CPU by {d:.3e} after tank 1's blow-up");
    }
}

/// The device batch under the env keeps a tank's trip although the device clears its guards
/// every submission and steps the tank on: its outcome stays the trip until it is written
/// again, the other tanks' stand, and it advances its tanks by the one count most want.
#[test]
fn a_tripped_device_tank_stays_tripped_until_written_again() {
    let Some(rt) = common::runtime("GPU env") else { return };
    let case = Case::default_case().with_dp(0.02);
    let mut batch = Backend::gpu(rt).batch(&case, 3).unwrap();
    assert_eq!(batch.step_counts(&[3, 2, 3]), [3, 3, 3]);
    let refused = batch.advance_each(&[1, 2, 1], &mut slosh::batch::hold).unwrap_err();
    assert!(refused.to_string().contains("by one count"), "{refused}");
    let start = batch.read_state().unwrap()[1].clone();
    let mut fast = start.clone();
    fast.fluid.vel[0].x = 100.0;
    batch.write_state(1, &fast).unwrap();
    let first = batch.advance_each(&[1, 1, 1], &mut slosh::batch::hold).unwrap();
    let trip = first[1].as_ref().expect_err("tank 1's fast particle trips the speed guard");
    assert_eq!(trip.tank, 1);
    assert!(first[0].is_ok() && first[2].is_ok());
    let again = batch.advance_each(&[1, 1, 1], &mut slosh::batch::hold).unwrap();
    assert_eq!(again[1].as_ref().unwrap_err(), trip, "the trip stays the outcome");
    assert!(again[0].is_ok() && again[2].is_ok(), "the other tanks go on");
    batch.write_state(1, &start).unwrap();
    let written = batch.advance_each(&[1, 1, 1], &mut slosh::batch::hold).unwrap();
    assert!(written.iter().all(|o| o.is_ok()), "written again, tank 1 steps cleanly");
}
