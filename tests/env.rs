//! The control environment (docs/method.md §5) on the tiny test tank
//! (`assets/cases/test_tiny.toml`, dp = 12 mm, moving rigid baffle with the coupling on):
//! observation, reward, clipping and ramp, base bound, truncation and auto-reset, seeding, blow-up
//! recovery, and the expert policy.
//!
//! Warm starts are computed once per test process into a temporary cache; most tests shorten
//! the warm-up to 2 s (the physics of the environment does not need developed sloshing).

use std::collections::HashSet;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use slosh::case::{BaffleMode, Case};
use slosh::env::eval::{eval, EvalOptions};
use slosh::env::policy::from_arg;
use slosh::env::tank::{
    interval_steps, output_steps, reward, ObservationLayout, BASE_BOUND, OBS_LEN_ELASTIC,
    OBS_LEN_RIGID,
};
use slosh::env::{EnvOptions, TankVecEnv, TracedVecEnv, Variation, VecEnv};
use slosh::sph::measure::{free_surface_height, velocity_probe};

fn tiny() -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cases/test_tiny.toml");
    Case::load(&path).unwrap()
}

/// The tiny tank with a 2 s warm-up.
fn quick() -> Case {
    let mut c = tiny();
    c.name = "test_quick".into();
    c.control.warmup_time = 2.0;
    c
}

fn cache_dir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

/// Builds an env on the shared cache, one construction at a time, so that each warm start is
/// computed once in this process and read by every later test.
fn env(case: &Case, options: EnvOptions) -> TankVecEnv {
    static BUILDING: Mutex<()> = Mutex::new(());
    let _one_at_a_time = BUILDING.lock().unwrap_or_else(|e| e.into_inner());
    let options = EnvOptions { cache_dir: cache_dir().into(), show_progress: false, ..options };
    TankVecEnv::new(case, options).unwrap()
}

fn one(case: &Case) -> TankVecEnv {
    env(case, EnvOptions::default())
}

#[test]
fn observation_has_the_documented_length_order_and_finite_values() {
    let case = quick();
    let mut e = one(&case);
    assert_eq!(e.observation_len(), OBS_LEN_RIGID);
    assert_eq!(e.action_len(), 1);
    let obs = e.reset(0).unwrap();
    assert_eq!(obs[0].len(), OBS_LEN_RIGID);
    for _ in 0..3 {
        let s = e.step(&[vec![0.3]]).unwrap().remove(0);
        assert_eq!(s.obs.len(), OBS_LEN_RIGID);
        assert!(s.obs.iter().all(|v| v.is_finite()), "{:?}", s.obs);
        // Recompute every value independently from the tank's particles, in the order of
        // docs/method.md §5.
        let sim = &e.batch_mut().read_state().unwrap()[0];
        let (h, dp, kernel) = (sim.params.h, sim.params.dp, sim.params.kernel());
        let d = case.fluid.depth as f32;
        let mut k = 0;
        for x in [0.2f32, 0.4, 0.6, 0.8] {
            for y in [0.1f32, 0.3, 0.5, 0.7, 0.9] {
                let v = velocity_probe(&sim.fluid, &kernel, slosh::math::Vec2::new(x, y * d));
                assert_eq!((s.obs[k], s.obs[k + 1]), (v.x, v.y), "probe ({x}, {y} d)");
                k += 2;
            }
        }
        for (x, y) in [(0.45f32, 0.5f32), (0.55, 0.5), (0.45, 0.9), (0.55, 0.9)] {
            let v = velocity_probe(&sim.fluid, &kernel, slosh::math::Vec2::new(x, y * d));
            assert_eq!((s.obs[k], s.obs[k + 1]), (v.x, v.y));
            k += 2;
        }
        assert_eq!(k, 48);
        let xs = [0.032f32, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.968];
        for x in xs {
            assert_eq!(s.obs[k], free_surface_height(&sim.fluid, x, h, dp), "gauge {x}");
            k += 1;
        }
        assert_eq!(s.obs[48] as f64, s.info.eta_l);
        assert_eq!(s.obs[58] as f64, s.info.eta_r);
        assert_eq!(s.obs[59] as f64, s.info.command as f32 as f64);
        assert_eq!(s.obs[60], s.info.base_displacement as f32);
        assert!(s.info.base_displacement > 0.0, "the base moves with u_x > 0");
    }
    // A moving elastic baffle adds the 4 deformation probes (65 values).
    let mut elastic = quick();
    elastic.baffle.as_mut().unwrap().mode = BaffleMode::MovingElastic;
    assert_eq!(ObservationLayout::for_case(&elastic).len(), OBS_LEN_ELASTIC);
}

/// `control.observe_phase` appends `cos ω_e t`, `sin ω_e t` at each observation's instant on
/// the excitation's clock (the expert's: the tank's advection steps times Dt), the rest the same
/// values as without it; the warm start is shared.
#[test]
fn the_excitation_phase_ends_each_observation_when_the_case_asks_for_it() {
    let plain = quick();
    let mut case = plain.clone();
    case.control.observe_phase = true;
    let (mut e, mut p) = (one(&case), one(&plain));
    assert_eq!(e.observation_len(), OBS_LEN_RIGID + 2);
    let omega = 2.0 * std::f64::consts::PI * case.excitation.frequency;
    let phase_at = |e: &TankVecEnv| {
        let t = e.batch().tank_steps(0) as f64 * e.batch().tank_params(0).advection_dt as f64;
        let (sin, cos) = (omega * t).sin_cos();
        [cos as f32, sin as f32]
    };
    let (first, first_plain) = (e.reset(0).unwrap().remove(0), p.reset(0).unwrap().remove(0));
    assert_eq!(first.len(), OBS_LEN_RIGID + 2);
    assert_eq!(first[..OBS_LEN_RIGID], first_plain[..]);
    assert_eq!(first[OBS_LEN_RIGID..], phase_at(&e));
    // 2 s of warm-up at 1.1 Hz: 2.2 periods, so the phase is not a trivial one.
    assert!(first[OBS_LEN_RIGID + 1].abs() > 0.5, "{:?}", &first[OBS_LEN_RIGID..]);
    for _ in 0..3 {
        let s = e.step(&[vec![0.3]]).unwrap().remove(0);
        let s_plain = p.step(&[vec![0.3]]).unwrap().remove(0);
        assert_eq!(s.obs[..OBS_LEN_RIGID], s_plain.obs[..]);
        assert_eq!(s.obs[OBS_LEN_RIGID..], phase_at(&e));
    }
}

#[test]
fn reward_is_eta_b_minus_the_larger_gauge_elevation() {
    let case = quick();
    let mut e = one(&case);
    e.reset(0).unwrap();
    let eta_b = e.prototypes()[0].eta_b;
    assert!(eta_b > 0.0 && eta_b < 0.2, "η_b = {eta_b}");
    for _ in 0..3 {
        let s = e.step(&[vec![0.0]]).unwrap().remove(0);
        let d = case.fluid.depth;
        let expected = reward(eta_b, d, s.info.eta_l, s.info.eta_r);
        assert_eq!(s.reward, expected as f32);
        let by_hand = eta_b - (s.info.eta_l - d).abs().max((s.info.eta_r - d).abs());
        assert!((s.reward as f64 - by_hand).abs() < 1e-6);
    }
}

#[test]
#[ignore = "slow tier (11 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn actions_are_clipped_and_the_command_ramps_linearly() {
    let mut case = quick();
    // Sample the trace every advection step to see the ramp.
    case.output.interval = 1e-5;
    let mut e = env(&case, EnvOptions { record_trace: true, ..Default::default() });
    e.reset(0).unwrap();
    let dt = e.batch().tank_params(0).advection_dt as f64;
    let x0 = e.batch().drive(0).expect("a moving baffle").base_displacement;
    assert_eq!(x0, 0.0);

    // First command 0.15 m/s; a = 0.5 steps it to 0.2 m/s, no clipping.
    let s = e.step(&[vec![0.5]]).unwrap().remove(0);
    assert!(!s.info.action_clipped && !s.info.command_clipped && !s.info.base_clipped);
    assert!((s.info.command - 0.2).abs() < 1e-12);
    let trace = &e.take_traces()[0];
    let n = trace.len() - 1;
    assert_eq!(n, (0.05 / dt).round() as usize, "one sample per advection step");
    for (j, sample) in trace[1..].iter().enumerate() {
        let expected = 0.15 + 0.05 * (j as f64 + 0.5) / n as f64;
        assert!(
            (sample.applied - expected).abs() < 1e-9,
            "step {j}: {} vs {expected}",
            sample.applied
        );
    }
    // The base travelled the ramp's integral.
    let travelled = s.info.base_displacement;
    assert!((travelled - 0.5 * (0.15 + 0.2) * n as f64 * dt).abs() < 1e-9, "{travelled}");

    // An action outside [-1, 1] is clipped to 1, and the command to 0.2 m/s.
    let s = e.step(&[vec![3.0]]).unwrap().remove(0);
    assert!(s.info.action_clipped && s.info.command_clipped);
    assert_eq!(s.info.command, 0.2);
    // Down by 0.1 m/s per full action, to the lower limit.
    let mut commands = Vec::new();
    for _ in 0..5 {
        let s = e.step(&[vec![-1.0]]).unwrap().remove(0);
        assert!(!s.info.action_clipped);
        commands.push((s.info.command * 1e6).round() / 1e6);
    }
    assert_eq!(commands, [0.1, 0.0, -0.1, -0.2, -0.2]);
    let s = e.step(&[vec![f32::NAN]]).unwrap().remove(0);
    assert!(s.info.action_clipped, "a NaN action counts as clipped (applied as 0)");
    assert_eq!(s.info.command, -0.2);
}

#[test]
#[ignore = "slow tier (12 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn base_stops_at_its_bound() {
    let case = quick();
    let mut e = one(&case);
    e.reset(0).unwrap();
    // Full speed ahead: 0.2 m/s reaches X_b = 0.2 m after about one second (20 actions).
    let mut clipped_at = None;
    for k in 0..24 {
        let s = e.step(&[vec![1.0]]).unwrap().remove(0);
        assert!(s.info.base_displacement <= BASE_BOUND + 1e-12, "{}", s.info.base_displacement);
        if s.info.base_clipped && clipped_at.is_none() {
            clipped_at = Some(k);
        }
        if clipped_at.is_some() {
            assert!((s.info.base_displacement - BASE_BOUND).abs() < 1e-9);
            assert_eq!(s.info.command, 0.0, "the base at the bound stops");
        }
    }
    let k = clipped_at.expect("the base reached the bound");
    assert!((19..=21).contains(&k), "reached the bound at action {k}");
    // Commanded back, it leaves the bound.
    let s = e.step(&[vec![-1.0]]).unwrap().remove(0);
    assert!(!s.info.base_clipped);
    assert!(s.info.base_displacement < BASE_BOUND - 1e-3);
}

/// Episodes are 200 actions by default (10 s, docs/method.md §5).
#[test]
fn episodes_are_200_actions_by_default() {
    assert_eq!(EnvOptions::default().episode_actions, 200);
    assert_eq!(EvalOptions::default().episode_actions, 200);
}

/// Truncation and reset are the same code at any episode length: two episodes of 6 actions
/// check them in a few seconds (200 actions took 111 s).
#[test]
fn episodes_are_truncated_after_their_last_action_and_reset_automatically() {
    const ACTIONS: usize = 6;
    let case = quick();
    let mut e = env(&case, EnvOptions { episode_actions: ACTIONS, ..Default::default() });
    let first = e.reset(0).unwrap().remove(0);
    for k in 1..=2 * ACTIONS {
        let s = e.step(&[vec![0.0]]).unwrap().remove(0);
        assert!(!s.terminated);
        assert!(s.info.blow_up.is_none());
        if k % ACTIONS != 0 {
            assert!(!s.truncated && s.final_obs.is_none(), "action {k}");
            assert_eq!(e.tank_actions(0), k % ACTIONS);
        } else {
            assert!(s.truncated, "the episode's last action truncates");
            let last = s.final_obs.expect("the episode's last observation");
            assert_eq!(last.len(), OBS_LEN_RIGID);
            assert_ne!(last, first);
            // The new episode starts from the warm start again.
            assert_eq!(s.obs, first);
            assert_eq!(e.tank_actions(0), 0);
            assert_eq!(e.context(0).control_time, 0.0);
        }
    }
}

#[test]
#[ignore = "slow tier (17 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_same_seed_gives_the_same_trajectories() {
    let case = quick();
    let variation = Variation { frequencies: vec![1.1, 1.3], depths: vec![] };
    let opts = || EnvOptions { num_envs: 2, variation: variation.clone(), ..Default::default() };
    let run = |seed: u64| {
        let mut e = env(&case, opts());
        let mut out = vec![e.reset(seed).unwrap()];
        let names: Vec<String> = (0..2).map(|k| e.tank_case(k).name.clone()).collect();
        for k in 0..4 {
            let a = 0.5 * (k as f32).sin();
            let steps = e.step(&[vec![a], vec![-a]]).unwrap();
            out.push(steps.into_iter().map(|s| s.obs).collect());
        }
        (names, out)
    };
    let (names_a, a) = run(7);
    let (names_b, b) = run(7);
    assert_eq!(names_a, names_b);
    assert_eq!(a, b, "same seed, same trajectory");
    // The seed picks each tank's variant: over a few seeds both frequencies occur.
    let mut seen = HashSet::new();
    for seed in 0..8 {
        let mut e = env(&case, opts());
        e.reset(seed).unwrap();
        for k in 0..2 {
            seen.insert(e.tank_case(k).excitation.frequency.to_bits());
        }
    }
    assert_eq!(seen.len(), 2);
}

/// Depth variants on the CPU: two tanks of different depths, so different time steps, in one
/// batch, each taking its own interval's advection steps, tracing at its own output interval
/// and measured at its own depth's probe points.
#[test]
#[ignore = "slow tier (a second warm start; 20 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn depth_variants_keep_each_tanks_own_time_step_trace_and_probes() {
    let case = quick();
    let variation = Variation { frequencies: vec![], depths: vec![0.2, 0.15] };
    let options = EnvOptions { num_envs: 2, variation, record_trace: true, ..Default::default() };
    let mut e = env(&case, options);
    let differ = |e: &TankVecEnv| e.tank_case(0).fluid.depth != e.tank_case(1).fluid.depth;
    let seed = (0..32).find(|&s| e.reset(s).is_ok() && differ(&e)).expect("a seed for both depths");
    e.reset(seed).unwrap();
    e.take_traces();
    let dts: Vec<f64> = (0..2).map(|k| e.batch().tank_params(k).advection_dt as f64).collect();
    assert_ne!(dts[0], dts[1], "the depths' time steps differ");
    let mut last = Vec::new();
    for _ in 0..2 {
        last = e.step(&[vec![0.1], vec![-0.1]]).unwrap();
    }
    let traces = e.take_traces();
    let sims = e.batch_mut().read_state().unwrap().to_vec();
    for k in 0..2 {
        let (p, dt) = (e.tank_prototype(k).clone(), dts[k]);
        let (_, end) = interval_steps(p.sim.steps(), 1, dt);
        assert_eq!(sims[k].steps(), end, "tank {k} took its own intervals' advection steps");
        let every = output_steps(&p.case, dt);
        assert_eq!(traces[k].len() as u64, (end - p.sim.steps()) / every, "tank {k}'s samples");
        for s in &traces[k] {
            let n = (s.t / dt).round() as u64;
            assert_eq!((n - p.sim.steps()) % every, 0, "tank {k} sampled off its output interval");
        }
        // The probe at (0.2 L, 0.5 d) of the tank's own depth.
        let (sim, d) = (&sims[k], p.case.fluid.depth as f32);
        let kernel = sim.params.kernel();
        let v = velocity_probe(&sim.fluid, &kernel, slosh::math::Vec2::new(0.2, 0.5 * d));
        assert_eq!((last[k].obs[4], last[k].obs[5]), (v.x, v.y), "tank {k}'s probe depth");
    }
}

#[test]
fn a_blow_up_resets_the_tank_and_is_reported() {
    let case = quick();
    let mut e = env(&case, EnvOptions { num_envs: 2, ..Default::default() });
    let first = e.reset(0).unwrap();
    e.step(&[vec![0.0], vec![0.0]]).unwrap();
    // Plant a blow-up in tank 1: a speed guard far below the sloshing's speeds.
    let mut sim = e.batch_mut().read_state().unwrap()[1].clone();
    sim.params.u_ref = 1e-3;
    e.batch_mut().write_state(1, &sim).unwrap();
    let steps = e.step(&[vec![0.0], vec![0.0]]).unwrap();
    assert!(steps[0].info.blow_up.is_none());
    let message = steps[1].info.blow_up.as_ref().expect("tank 1 tripped");
    assert!(message.contains("tank 1") && message.contains("reference speed"), "{message}");
    assert!(steps[1].truncated && steps[1].final_obs.is_none());
    assert_eq!(steps[1].obs, first[1], "reset from the warm start");
    assert_eq!(e.blow_ups, 1);
    // The reset tank carries on with the warm start's parameters.
    let again = e.step(&[vec![0.0], vec![0.0]]).unwrap();
    assert!(again.iter().all(|s| s.info.blow_up.is_none()));
}

#[test]
#[ignore = "slow tier (52 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_expert_policy_reduces_eta_mean() {
    // The full 10 s warm-up of the tiny case, so the sloshing is developed when control starts.
    let case = tiny();
    let options = EvalOptions {
        actions: 200,
        periods: 8,
        cache_dir: cache_dir().into(),
        out: None,
        show_progress: false,
        ..Default::default()
    };
    drop(env(&case, EnvOptions::default()));
    let mut expert = from_arg("expert", &case, None).unwrap();
    let r = eval(&case, expert.as_mut(), &options, |_, _| {}).unwrap();
    assert!(r.baffle_driven);
    assert!(r.eta_mean_uncontrolled > 0.0 && r.eta_mean_controlled > 0.0, "{r:?}");
    assert!(r.eta_mean_controlled < r.eta_mean_uncontrolled, "{r:?}");
    assert!(r.reduction > 0.0);
    // The expert reduces the spray-proof first harmonic too.
    let (fu, fc) = (r.eta_mean_first_harmonic_uncontrolled, r.eta_mean_first_harmonic_controlled);
    assert!(fu > 0.0 && fc > 0.0, "{r:?}");
    assert!(fc < fu, "{r:?}");
    let cv = r.first_harmonic_coefficient_of_variation_uncontrolled.unwrap();
    assert!(cv.is_finite() && cv >= 0.0, "{r:?}");
}

/// The environment's expert (the learner's demonstrator) steps the command to the docs/method.md §5
/// cosine `A_b cos(ω_e t)` at every interval's end; a fixed baffle has no expert.
#[test]
#[ignore = "slow tier (36 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_environments_expert_follows_the_cosine_and_a_fixed_baffle_has_none() {
    // The whole 10 s warm-up: control starts after whole periods, where the cosine is at the
    // first command 0.15 m/s, so no action needs clipping.
    let case = tiny();
    let mut e = one(&case);
    let obs = e.reset(0).unwrap();
    assert_eq!(obs.len(), 1);
    let amplitude = slosh::control::ExpertPolicy::default_amplitude(case.excitation.frequency);
    let omega = 2.0 * std::f64::consts::PI * case.excitation.frequency;
    for k in 0..6 {
        let actions = e.expert_actions().expect("a moving baffle has an expert");
        let t_end = e.context(0).time + slosh::env::tank::ACTION_INTERVAL;
        let step = e.step(&actions).unwrap().remove(0);
        let want = amplitude * (omega * t_end).cos();
        assert!(!step.info.action_clipped, "action {k}: {actions:?}");
        assert!(
            (step.info.command - want).abs() < 1e-6, // the action is an f32
            "action {k}: command {} against the cosine's {want}",
            step.info.command
        );
    }
    let mut fixed = quick();
    fixed.name = "test_quick_fixed".into();
    fixed.baffle.as_mut().unwrap().mode = BaffleMode::Fixed;
    assert_eq!(one(&fixed).expert_actions(), None);
}

/// The uncontrolled and the expert runs are deterministic, so an evaluation stores them in the
/// cache and the next one reads them (a stored run is what the report then shows, so tampering
/// with it shows through); a case that differs in anything gets runs of its own.
#[test]
#[ignore = "slow tier (43 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn the_uncontrolled_and_expert_runs_are_cached_reused_and_invalidated_by_the_case() {
    let cache = tempfile::tempdir().unwrap();
    let case = quick();
    let options = EvalOptions {
        actions: 40,
        periods: 1,
        cache_dir: cache.path().into(),
        show_progress: false,
        episode_actions: 30,
        ..Default::default()
    };
    let run = |case: &Case| {
        let mut expert = from_arg("expert", case, None).unwrap();
        eval(case, expert.as_mut(), &options, |_, _| {}).unwrap()
    };
    let stored = |policy: &str| -> Vec<std::path::PathBuf> {
        let mut v: Vec<_> = std::fs::read_dir(cache.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                name.starts_with("eval-") && name.contains(&format!("-{policy}-"))
            })
            .collect();
        v.sort();
        v
    };
    let first = run(&case);
    assert!(!first.cached_uncontrolled && !first.cached_controlled);
    assert_eq!((stored("none").len(), stored("expert").len()), (1, 1));
    let ret = first.episode_return_controlled.unwrap();
    assert!(ret.is_finite() && ret != 0.0);
    assert!(first.episode_return_uncontrolled.unwrap() != ret);

    let again = run(&case);
    assert!(again.cached_uncontrolled && again.cached_controlled);
    let strip = |r: &slosh::env::eval::EvalReport| slosh::env::eval::EvalReport {
        cached_uncontrolled: false,
        cached_controlled: false,
        wall_time_s: 0.0,
        ..r.clone()
    };
    assert_eq!(strip(&again), strip(&first), "the stored runs give the same report");

    // Double every stored reward of the expert run: the next report shows it.
    let path = &stored("expert")[0];
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for r in v["rewards"].as_array_mut().unwrap() {
        *r = serde_json::json!(2.0 * r.as_f64().unwrap());
    }
    std::fs::write(path, v.to_string()).unwrap();
    let tampered = run(&case);
    let want = 2.0 * first.mean_reward_controlled;
    assert!((tampered.mean_reward_controlled - want).abs() < 1e-6 * want.abs(), "{tampered:?}");

    // Another case (the elastic baffle on the same warm start): runs of its own, stored beside.
    let mut elastic = quick();
    elastic.baffle.as_mut().unwrap().mode = BaffleMode::MovingElastic;
    let other = run(&elastic);
    assert!(!other.cached_uncontrolled && !other.cached_controlled);
    assert_eq!((stored("none").len(), stored("expert").len()), (2, 2));
    assert_ne!(other.eta_mean_controlled, first.eta_mean_controlled);
}
