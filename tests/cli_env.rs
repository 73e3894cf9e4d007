//! `slosh warmup`, `slosh eval` and `slosh bench --env` end to end on a tiny case with a short
//! warm-up: the printed JSON, the files written, and refusals that name the file and the reason.

use std::path::Path;
use std::process::Command;

mod common;

fn slosh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slosh"))
}

/// The tiny test tank with a `warmup` s warm-up, written to `dir/case.toml`.
fn short_case(dir: &Path, warmup: f64) -> std::path::PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cases/test_tiny.toml");
    let text = std::fs::read_to_string(src).unwrap();
    let text = text.replace("warmup_time = 10.0", &format!("warmup_time = {warmup}"));
    assert!(text.contains(&format!("warmup_time = {warmup}")));
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn run(cmd: &mut Command) -> (bool, String, String) {
    let out = cmd.output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.success(), text(&out.stdout), text(&out.stderr))
}

#[test]
fn warmup_computes_then_reuses_then_refuses_a_damaged_file() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let cache = dir.path().join("cache");
    let warmup = || {
        let mut c = slosh();
        c.arg("warmup").arg(&case).arg("--cache").arg(&cache);
        c
    };
    let (ok, stdout, stderr) = run(&mut warmup());
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["computed"], true);
    assert!(v["eta_b_m"].as_f64().unwrap() >= 0.0);
    let file = v["file"].as_str().unwrap().to_string();
    assert!(Path::new(&file).starts_with(&cache));
    let (ok, stdout, _) = run(&mut warmup());
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["computed"], false, "the second run reads the cache");
    // Damage it: refused, naming the file; --force recomputes it.
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() - 8]).unwrap();
    let (ok, _, stderr) = run(&mut warmup());
    assert!(!ok);
    assert!(stderr.contains(&file) && stderr.contains("truncated"), "{stderr}");
    let (ok, stdout, stderr) = run(warmup().arg("--force"));
    assert!(ok, "{stderr}");
    assert!(stdout.contains("\"computed\": true"));
    assert_eq!(std::fs::read(&file).unwrap(), bytes, "recomputed identically");
}

#[test]
fn eval_prints_the_reduction_and_writes_series_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 1.0);
    let out = dir.path().join("eval");
    let (ok, stdout, stderr) = run(slosh()
        .arg("eval")
        .arg(&case)
        .args(["--policy", "expert", "--json", "--actions", "20", "--periods", "1", "--cache"])
        .arg(dir.path().join("cache"))
        .arg("--out")
        .arg(&out));
    assert!(ok, "{stderr}");
    // No terminal here: the warm-up's progress comes as lines (one per simulated second).
    assert!(stderr.contains("warm-up test_tiny: done, 1.00 s simulated in "), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    for key in [
        "eta_mean_uncontrolled",
        "eta_mean_controlled",
        "reduction",
        "eta_mean_first_harmonic_uncontrolled",
        "eta_mean_first_harmonic_controlled",
    ] {
        assert!(v[key].as_f64().unwrap().is_finite(), "{key}: {v}");
    }
    assert_eq!(v["case"], "test_tiny");
    assert_eq!(v["policy"], "expert");
    assert_eq!(v["backend"], "cpu");
    for f in ["eta.csv", "baffle.csv", "energies.csv", "summary.json"] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    for f in ["eta_l.png", "baffle.png", "energies.png"] {
        let bytes = std::fs::read(out.join(f)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{f} is a PNG");
    }
    let eta = std::fs::read_to_string(out.join("eta.csv")).unwrap();
    // 20 actions of 0.05 s sampled every 10 ms, plus the first sample.
    let rows = eta.lines().count() - 1;
    assert!((95..=106).contains(&rows), "{rows} rows");
}

/// `slosh eval CASE --sweep`, short runs, cache and outputs in `dir`.
fn sweep(dir: &Path, case: &Path) -> Command {
    let mut cmd = slosh();
    cmd.arg("eval").arg(case).args(["--sweep", "--actions", "24", "--periods", "1", "--cache"]);
    cmd.arg(dir.join("cache")).arg("--out").arg(dir.join("sweep"));
    cmd
}

#[test]
#[ignore = "slow tier (23 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn eval_sweep_prints_a_table_of_every_variant() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.5);
    let (ok, stdout, stderr) = run(&mut sweep(dir.path(), &case));
    assert!(ok, "{stderr}");
    let rows: Vec<&str> =
        stdout.lines().filter(|l| l.starts_with("| ") && l.contains('%')).collect();
    assert_eq!(rows.len(), 5, "{stdout}");
    for (row, (f, d)) in
        rows.iter().zip([(0.9, 0.2), (1.1, 0.2), (1.3, 0.2), (1.1, 0.15), (1.1, 0.25)])
    {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells[1].parse::<f64>().unwrap(), f, "{row}");
        assert_eq!(cells[2].parse::<f64>().unwrap(), d, "{row}");
    }
}

/// A case file's `[sweep]` replaces the default variants; a variant's own reference speed is
/// marked in the table, named under it and given in the JSON next to the default.
#[test]
#[ignore = "slow tier (8 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn eval_sweep_runs_the_case_files_variants_and_marks_their_reference_speed() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let mut text = std::fs::read_to_string(&case).unwrap();
    text.push_str(
        "\n[sweep]\nvariants = [{ frequency = 1.3, reference_speed = 3.0 }, { depth = 0.15 }]\n",
    );
    std::fs::write(&case, text).unwrap();
    let (ok, stdout, stderr) = run(&mut sweep(dir.path(), &case));
    assert!(ok, "{stderr}");
    let rows: Vec<&str> =
        stdout.lines().filter(|l| l.starts_with("| ") && l.contains('%')).collect();
    assert_eq!(rows.len(), 2, "{stdout}");
    let cells: Vec<&str> = rows[0].split('|').map(str::trim).collect();
    assert_eq!((cells[1], cells[2], cells[3]), ("1.30", "0.20", "3.00*"), "{stdout}");
    let cells: Vec<&str> = rows[1].split('|').map(str::trim).collect();
    assert_eq!((cells[1], cells[2], cells[3]), ("1.10", "0.15", "2.43"), "{stdout}");
    assert!(
        stdout.contains("test_tiny_f1.3_d0.2_uref3: U_ref = 3.00 m/s (2 sqrt(g d) = 2.801 m/s)"),
        "{stdout}"
    );

    let (ok, stdout, stderr) = run(sweep(dir.path(), &case).arg("--json"));
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let speeds: Vec<(f64, f64)> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (e["reference_speed"].as_f64().unwrap(), e["spec_reference_speed"].as_f64().unwrap())
        })
        .collect();
    assert_eq!(speeds[0].0, 3.0);
    assert!((speeds[0].1 - 2.0 * (9.81f64 * 0.2).sqrt()).abs() < 1e-12, "{speeds:?}");
    assert_eq!(speeds[1].0, speeds[1].1);
    assert!(v[0]["reduction"].is_number() && v[1]["eta_mean_controlled"].is_number(), "{v}");
}

/// A variant that blows up (here its warm-up, by the trip hook) gets a row without numbers and
/// its reason; the other variants still run, and the command then fails.
#[test]
#[ignore = "slow tier (16 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn eval_sweep_goes_on_past_a_variant_that_blows_up() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let (ok, stdout, stderr) =
        run(sweep(dir.path(), &case).env("SLOSH_FAILPOINT_TRIP", "3").env("RUST_BACKTRACE", "0"));
    assert!(!ok, "{stdout}");
    assert!(stderr.contains("1 of 5 variants have no result"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let rows: Vec<&str> =
        stdout.lines().filter(|l| l.starts_with("| ") && l.contains('.')).collect();
    assert_eq!(rows.len(), 5, "{stdout}");
    assert_eq!(rows.iter().filter(|r| r.contains('%')).count(), 4, "{stdout}");
    assert_eq!(rows.iter().filter(|r| r.contains('—')).count(), 1, "{stdout}");
    let note = stdout.lines().find(|l| l.contains("no result:")).expect(&stdout);
    assert!(note.contains("warm-up of case test_tiny_f"), "{note}");
    assert!(note.contains("failed: tank 0 at t = "), "{note}");
    assert!(note.contains("U_ref = 0.001 m/s"), "{note}");
}

#[test]
fn eval_refuses_unknown_policies_and_too_few_actions() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let (ok, _, stderr) = run(slosh().arg("eval").arg(&case).args(["--policy", "bogus"]));
    assert!(!ok);
    assert!(stderr.contains("unknown policy `bogus`"), "{stderr}");
    let (ok, _, stderr) = run(slosh()
        .arg("eval")
        .arg(&case)
        .args(["--actions", "10", "--cache"])
        .arg(dir.path().join("cache")));
    assert!(!ok);
    assert!(stderr.contains("fewer than the 10 periods"), "{stderr}");
}

/// What `simulate` and `eval` print when a guard trips: an error naming the tank, the time, the
/// step and the trip, never a panic. The trip is planted by lowering the speed guard of one step.
#[test]
fn simulate_and_eval_stop_on_a_blow_up_naming_tank_time_and_trip() {
    use slosh::sph::simulation::TRIP_FAILPOINT;
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let cache = dir.path().join("cache");
    let mut simulate = slosh();
    simulate.arg("simulate").arg(&case).args(["--duration", "0.05", "--out"]);
    simulate.arg(dir.path().join("simulate")).env("RUST_BACKTRACE", "0");
    let (ok, _, stderr) = run(simulate.env(TRIP_FAILPOINT, "5"));
    assert!(!ok, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for part in ["tank 0 at t = ", "(advection step 5)", "reference speed"] {
        assert!(stderr.contains(part), "missing {part:?}: {stderr}");
    }
    // Without the planted trip the same run succeeds.
    let (ok, _, stderr) = run(simulate.env_remove(TRIP_FAILPOINT));
    assert!(ok, "{stderr}");

    // eval: the warm start in its own process, then eval's 3rd advection step trips.
    let (ok, _, stderr) = run(slosh().arg("warmup").arg(&case).arg("--cache").arg(&cache));
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = run(slosh()
        .arg("eval")
        .arg(&case)
        .args(["--policy", "expert", "--actions", "20", "--periods", "1", "--cache"])
        .arg(&cache)
        .env("RUST_BACKTRACE", "0")
        .env(TRIP_FAILPOINT, "3"));
    assert!(!ok, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for part in ["run of case test_tiny blew up at action 0", "reference speed"] {
        assert!(stderr.contains(part), "missing {part:?}: {stderr}");
    }
    // The planted step is the process's third, so either run's tank may take it (the tanks
    // step in parallel): the uncontrolled run is tank 0 of eval's batch, the expert's tank 1.
    let named =
        if stderr.contains("none run of case") { "tank 0 at t = " } else { "tank 1 at t = " };
    assert!(stderr.contains(named), "missing {named:?}: {stderr}");
}

#[test]
fn env_commands_on_the_gpu_name_a_missing_adapter() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let cache = dir.path().join("cache");
    for args in [
        vec!["bench", "--env", "--envs", "1"],
        vec!["train", "--envs", "1", "--episodes", "1", "--no-eval"],
        vec!["eval", "--policy", "none"],
    ] {
        let mut c = slosh();
        c.args(&args).arg(&case).args(["--backend", "gpu", "--adapter", "no-such-adapter"]);
        c.arg("--cache").arg(&cache).env("RUST_BACKTRACE", "0");
        if args[0] == "train" {
            c.arg("--out").arg(dir.path().join("train"));
        }
        let (ok, _, err) = run(&mut c);
        assert!(!ok, "{args:?} ran without the adapter");
        assert!(
            err.contains("no GPU adapter found whose name contains \"no-such-adapter\""),
            "{args:?}: {err}"
        );
    }
}

#[test]
#[ignore = "slow tier (8 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn bench_env_runs_on_the_gpu_backend() {
    if !common::have_adapter("the GPU backend of the env commands") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let mut c = slosh();
    c.args(["bench", "--env", "--backend", "gpu", "--envs", "1,2", "--env-steps", "1", "--json"]);
    c.arg(&case).arg("--cache").arg(dir.path().join("cache"));
    let (ok, out, err) = run(&mut c);
    assert!(ok, "{err}");
    let rows: Vec<serde_json::Value> =
        out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(rows.len(), 2, "{out}");
    for (row, tanks) in rows.iter().zip([1, 2]) {
        assert_eq!(row["backend"], "gpu");
        assert_eq!(row["tanks"], tanks);
        assert!(row["env_steps_per_s"].as_f64().unwrap() > 0.0, "{row}");
        assert!(row["adapter"].is_string(), "{row}");
    }
}

#[test]
#[ignore = "slow tier (16 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn train_runs_on_the_gpu_backend() {
    if !common::have_adapter("the GPU backend of the env commands") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let out = dir.path().join("train");
    let mut c = slosh();
    c.arg("train").arg(&case).args(["--backend", "gpu", "--envs", "2", "--episodes", "2"]);
    c.args(["--episode-actions", "3", "--no-eval", "--set", "hidden=[16,16]"]);
    c.args(["--set", "batch_size=4", "--set", "warmup_transitions=4", "--set", "torch_threads=1"]);
    c.arg("--out").arg(&out).arg("--cache").arg(dir.path().join("cache"));
    let (ok, _, err) = run(&mut c);
    assert!(ok, "{err}");
    assert!(err.contains("tanks on"), "{err}");
    let progress = std::fs::read_to_string(out.join("progress.csv")).unwrap();
    assert!(progress.lines().count() >= 2, "{progress}");
}

#[test]
fn soak_reports_trips_and_memory_and_passes_on_a_healthy_run() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let mut c = slosh();
    c.args(["bench", "--env", "--soak", "--envs", "2", "--env-steps", "6", "--json"]);
    c.args(["--episode-actions", "2"]);
    c.arg(&case).arg("--cache").arg(dir.path().join("cache"));
    let (ok, out, err) = run(&mut c);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!((r["backend"].as_str(), r["tanks"].as_u64()), (Some("cpu"), Some(2)), "{r}");
    assert_eq!(r["env_steps"], 12, "{r}");
    assert_eq!(r["episodes_finished"], 6, "episodes of 2 actions: {r}");
    assert_eq!(r["blow_ups"].as_array().map(Vec::len), Some(0), "{r}");
    assert_eq!(r["memory_grew"], false, "{r}");
    let samples = r["samples"].as_array().unwrap();
    assert!(samples.len() >= 2 && samples.last().unwrap()["step"] == 6, "{r}");
    assert!(r["last"]["rss_bytes"].as_u64().unwrap() > 1 << 20, "Linux reports the resident set");
    assert!(err.contains("soak: step 6/6"), "progress is shown: {err}");
}

/// `slosh train` ends with `OUT/eval/final.json` (the trained policy and the expert against no
/// control, the run's counters) and a learning curve; a second run on the same case reads the
/// uncontrolled and the expert run from the cache and says so.
#[test]
#[ignore = "slow tier (11 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn train_writes_final_json_and_reuses_the_cached_uncontrolled_and_expert_runs() {
    let dir = tempfile::tempdir().unwrap();
    let case = short_case(dir.path(), 0.2);
    let train = |out: &str, seed: &str| {
        let mut c = slosh();
        c.arg("train").arg(&case).args(["--envs", "1", "--episodes", "2", "--seed", seed]);
        c.args(["--episode-actions", "4", "--eval-actions", "20", "--eval-periods", "1"]);
        c.args(["--set", "hidden=[16,16]", "--set", "batch_size=4", "--set", "torch_threads=1"]);
        c.args(["--set", "warmup_transitions=4", "--set", "pretrain_steps=5"]);
        c.args(["--set", "updates_per_transition=2"]);
        c.arg("--out").arg(dir.path().join(out)).arg("--cache").arg(dir.path().join("cache"));
        let (ok, stdout, err) = run(&mut c);
        assert!(ok, "{err}");
        let text = std::fs::read_to_string(dir.path().join(out).join("eval/final.json")).unwrap();
        (stdout, err, serde_json::from_str::<serde_json::Value>(&text).unwrap())
    };
    let (stdout, err, a) = train("a", "1");
    assert!(stdout.contains("trained (best)") && stdout.contains("expert"), "{stdout}");
    // A log (no terminal) gets a line at every tenth of the env-steps; the run's one
    // evaluation round, after its last, is skipped for the final evaluation, and says so.
    let skipped = "round 1: no evaluation round, its policy is the run's only one";
    for line in ["train: 1 of 8 env-steps", "train: 8 of 8 env-steps", skipped] {
        assert!(err.contains(line), "missing {line:?}: {err}");
    }
    for key in ["eta_mean_uncontrolled", "wall_time_s", "training_wall_time_s"] {
        assert!(a[key].as_f64().unwrap() > 0.0, "{key}: {a}");
    }
    assert_eq!((a["seed"].as_u64(), a["env_steps"].as_u64()), (Some(1), Some(8)), "{a}");
    assert_eq!(a["pretrain_steps"].as_u64(), Some(5), "{a}");
    assert_eq!(
        a["gradient_steps"].as_u64(),
        Some(5 + 2 * 4),
        "pre-training, then 2 per transition"
    );
    for side in ["trained", "expert"] {
        let r = &a[side]["reduction"].as_f64().unwrap();
        let (u, c) = (
            a["eta_mean_uncontrolled"].as_f64().unwrap(),
            a[side]["eta_mean_controlled"].as_f64().unwrap(),
        );
        assert!((r - (1.0 - c / u)).abs() < 1e-12, "{side}: {a}");
        assert!(a[side]["episode_return"].as_f64().is_some(), "{side}: {a}");
    }
    assert_eq!(
        (a["uncontrolled_cached"].as_bool(), a["expert"]["cached"].as_bool()),
        (Some(false), Some(false))
    );
    assert_eq!(a["trained"]["cached"].as_bool(), Some(false));
    assert!(dir.path().join("a/learning_curve.png").exists());

    let (stdout, _, b) = train("b", "2");
    assert!(stdout.contains("(cached run)"), "{stdout}");
    assert_eq!(
        (b["uncontrolled_cached"].as_bool(), b["expert"]["cached"].as_bool()),
        (Some(true), Some(true))
    );
    assert_eq!(b["trained"]["cached"].as_bool(), Some(false), "a trained policy is never cached");
    assert_eq!(b["expert"]["eta_mean_controlled"], a["expert"]["eta_mean_controlled"]);
    assert_eq!(b["eta_mean_uncontrolled"], a["eta_mean_uncontrolled"]);
}
