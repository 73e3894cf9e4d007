//! The `slosh` binary end to end: simulate writes its files; bad input is refused clearly.

use std::process::Command;

fn slosh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slosh"))
}

#[test]
fn simulate_writes_probes_summary_and_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let out = slosh()
        .args(["simulate", "--duration", "0.02", "--vtp-every", "0.01", "--dp", "0.01", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "probes.csv",
        "energies.csv",
        "von_mises.csv",
        "summary.json",
        "particles.pvd",
        "particles_00000.vtp",
    ] {
        assert!(dir.path().join(f).exists(), "missing {f}");
    }
    let probes = std::fs::read_to_string(dir.path().join("probes.csv")).unwrap();
    let header = probes.lines().next().unwrap();
    assert!(header.starts_with("t_s,eta_l_m,"), "{header}");
    assert!(header.contains("eta_r_m"), "{header}");
    // 11 gauges, 24 velocity probes × (u, v), then the elastic baffle of the default case: X_b,
    // u_x, 4 deformation probes, the force (x, y).
    assert_eq!(header.split(',').count(), 1 + 11 + 48 + 8, "{header}");
    assert!(header.ends_with("X_b_m,u_x_mps,deflection_y0.050_m,deflection_y0.100_m,deflection_y0.150_m,deflection_y0.195_m,force_x_N_per_m,force_y_N_per_m"), "{header}");
    let energies = std::fs::read_to_string(dir.path().join("energies.csv")).unwrap();
    assert_eq!(energies.lines().next().unwrap(), "t_s,FK_J,FP_J,BK_J,BE_J");
    assert!(probes.lines().count() >= 3);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert!(summary["eta_mean"].is_null(), "too short for 10 periods");
    for key in ["eta_mean_first_harmonic", "eta_mean_first_harmonic_right"] {
        assert!(summary[key].is_null(), "{key}: too short for 10 periods");
    }
    for key in ["period_first_harmonic_left", "period_first_harmonic_right"] {
        assert!(summary[key].is_array(), "{key}: {summary}");
    }
    assert_eq!(summary["settling"]["settled"], false, "too short to be settled");
    assert!(summary["fluid_particles"].as_u64().unwrap() > 1000);
    let pvd = std::fs::read_to_string(dir.path().join("particles.pvd")).unwrap();
    assert!(pvd.contains("particles_00000.vtp"));
    // No terminal here: the progress comes as lines (at most one per tenth of the run; the
    // progress is reported every output interval, 0.01 s).
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("baseline_coarse: 0.01 s simulated, "), "{stderr}");
}

#[test]
fn the_expert_policy_on_an_active_strain_baffle_is_refused_naming_the_mode() {
    let dir = tempfile::tempdir().unwrap();
    let out = slosh()
        .args(["simulate", "--duration", "0.02", "--dp", "0.01", "--policy", "expert"])
        .args(["--mode", "active-strain", "--out"])
        .arg(dir.path())
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("the case's baffle mode is `active_strain`"), "{stderr}");
}

#[test]
fn simulate_with_the_expert_policy_moves_the_base() {
    let dir = tempfile::tempdir().unwrap();
    let out = slosh()
        .args(["simulate", "--duration", "0.05", "--dp", "0.01", "--policy", "expert", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let probes = std::fs::read_to_string(dir.path().join("probes.csv")).unwrap();
    let header: Vec<&str> = probes.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let last: Vec<f64> =
        probes.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // u_x = A_b cos(ω t) with A_b = 0.15 m/s: the base has moved by about A_b t.
    let (t, x_b, u_x) = (last[0], last[col("X_b_m")], last[col("u_x_mps")]);
    assert!(t > 0.035, "{t}");
    assert!((u_x - 0.15 * (2.0 * std::f64::consts::PI * 1.1 * t).cos()).abs() < 2e-3, "{u_x}");
    assert!((x_b - 0.15 * t).abs() < 0.1 * 0.15 * t, "X_b = {x_b} at t = {t}");

    let out = slosh().args(["simulate", "--duration", "0.01", "--policy", "sideways"]).output();
    let err = String::from_utf8_lossy(&out.unwrap().stderr).to_string();
    assert!(err.contains("unknown policy `sideways`"), "{err}");
}

#[test]
fn bad_case_file_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let text = slosh::case::DEFAULT_CASE_TOML.replace("depth = 0.2", "depth = 0.9");
    std::fs::write(&path, text).unwrap();
    let out = slosh().arg("simulate").arg(&path).arg("--duration").arg("0.01").output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("fluid.depth"), "{err}");
}

#[test]
fn unknown_key_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let text = slosh::case::DEFAULT_CASE_TOML.replace("[tank]", "[tank]\nlenght = 1.0");
    std::fs::write(&path, text).unwrap();
    let out = slosh().arg("simulate").arg(&path).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("lenght"), "{err}");
}

#[test]
fn bench_prints_json_with_throughput_and_passes() {
    let out = slosh().args(["bench", "--steps", "2", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["backend", "adapter", "envs", "fluid_particles", "acoustic_steps"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert!(v["particle_steps_per_s"].as_f64().unwrap() > 0.0);
    // The cost of a simulated second: the wall time over the steps' simulated time, and the
    // step counts it follows from.
    let per_advection = v["acoustic_steps_per_advection_step"].as_u64().unwrap();
    assert!(per_advection >= 1, "{v}");
    assert_eq!(v["acoustic_steps"].as_u64().unwrap(), 2 * per_advection, "{v}");
    let (wall, simulated) =
        (v["wall_time_s"].as_f64().unwrap(), v["simulated_s"].as_f64().unwrap());
    assert!(simulated > 0.0 && simulated < 0.01, "2 advection steps: {v}");
    let per_s = v["wall_s_per_simulated_s"].as_f64().unwrap();
    assert!((per_s - wall / simulated).abs() <= 1e-9 * per_s, "{v}");
    // The bench case has the elastic baffle: every pass runs and is timed, the solid sub-step too.
    for pass in slosh::sph::passes::PASS_NAMES {
        assert!(v["passes"][pass].as_f64().unwrap() > 0.0, "pass {pass} not timed: {v}");
    }
    assert!(v["solid_sub_step_s"].as_f64().unwrap() > 0.0, "{v}");
    assert!(v["solid_particles"].as_u64().unwrap() > 100, "{v}");
}

/// `--envs 2 --repeats 2` on the CPU: two tanks timed together (twice the particles), one
/// sample per repeat with their median and spread, every tank's passes timed.
#[test]
fn bench_times_several_cpu_tanks_over_repeats() {
    let args = ["bench", "baseline_coarse", "--steps", "1", "--repeats", "2", "--json"];
    let run = |envs: &str| {
        let out = slosh().args(args).args(["--envs", envs]).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let (one, two) = (run("1"), run("2"));
    assert_eq!(two["envs"], 2, "{two}");
    assert_eq!(two["backend"], "cpu", "{two}");
    let particles = |v: &serde_json::Value| v["fluid_particles"].as_u64().unwrap();
    assert_eq!(particles(&two), 2 * particles(&one), "{two}");
    let samples = two["particle_steps_per_s_samples"].as_array().unwrap();
    assert_eq!(samples.len(), 2, "{two}");
    // The throughput at the median wall time: of two repeats, the samples' harmonic mean.
    let median = two["particle_steps_per_s"].as_f64().unwrap();
    let harmonic = 2.0 / samples.iter().map(|s| 1.0 / s.as_f64().unwrap()).sum::<f64>();
    assert!((median - harmonic).abs() <= 1e-9 * median, "the median wall's throughput: {two}");
    let per_tank = two["particle_steps_per_s_per_tank"].as_f64().unwrap();
    assert!((per_tank - median / 2.0).abs() <= 1e-9 * median, "{two}");
    assert!(two["passes"]["density_summation"].as_f64().unwrap() > 0.0, "{two}");
    assert!(two.get("device_type").is_none(), "no device on the CPU: {two}");
}

#[test]
fn bench_of_a_fixed_baffle_reports_only_the_passes_that_ran() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fixed.toml");
    let text = slosh::bench::BENCH_CASE.replace("mode = \"moving_elastic\"", "mode = \"fixed\"");
    std::fs::write(&path, text).unwrap();
    let out = slosh().arg("bench").arg(&path).args(["--steps", "1", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for pass in slosh::sph::passes::BAFFLE_PASS_NAMES {
        assert!(v["passes"].get(pass).is_none(), "{pass} reported but never ran: {v}");
    }
    assert!(v["solid_sub_step_s"].is_null(), "{v}");
}

#[test]
fn bad_flags_are_refused() {
    let out = slosh().args(["simulate", "--duration", "-1"]).output().unwrap();
    assert!(!out.status.success());
    let out = slosh().args(["validate", "no-such-case"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("hydrostatic"));
}

#[test]
fn zero_tanks_are_refused_by_every_command_that_takes_envs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for args in [
        vec!["train", "--envs", "0", "--out", out],
        vec!["simulate", "--backend", "gpu", "--envs", "0", "--out", out],
        vec!["bench", "--envs", "0"],
        vec!["bench", "--backend", "gpu", "--envs", "0"],
        vec!["bench", "--env", "--envs", "0"],
        vec!["bench", "--env", "--soak", "--envs", "0"],
    ] {
        let done = slosh().args(&args).env("RUST_BACKTRACE", "0").output().unwrap();
        let err = String::from_utf8_lossy(&done.stderr);
        assert!(!done.status.success(), "{args:?} ran with no tanks");
        assert!(err.contains("--envs") && err.contains("at least 1"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// `--envs 2` on the CPU runs two tanks in parallel; each writes what a run of one writes, byte
/// for byte, in its own folder, and stdout lists both summaries.
#[test]
fn simulate_with_two_envs_on_the_cpu_writes_each_tank_as_a_run_of_one() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let args = ["simulate", "--duration", "0.02", "--dp", "0.01", "--policy", "expert", "--out"];
    let out = slosh().args(args).arg(&one).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let single: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(single.is_object(), "one tank prints its summary: {single}");
    let out = slosh().args(args).arg(&two).args(["--envs", "2"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let both: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(both.as_array().map(Vec::len), Some(2), "two tanks print both: {both}");
    for env in ["env_00", "env_01"] {
        for file in ["probes.csv", "energies.csv", "von_mises.csv"] {
            let a = std::fs::read(one.join(file)).unwrap();
            let b = std::fs::read(two.join(env).join(file)).unwrap();
            assert!(a == b, "{env}/{file} differs from the single run's");
        }
    }
}
