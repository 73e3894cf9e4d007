//! The GPU path from the command line: `slosh info --json` lists adapters; `simulate --backend
//! gpu --envs 2` writes, for each env, the files the CPU path writes, with the same rows; `bench
//! --backend gpu --json` has the CPU bench's fields and the GPU's own (repeats, commands); `bench
//! --parity` compares the two paths on a built-in case. Without an adapter
//! these fail, unless `SLOSH_ALLOW_NO_ADAPTER=1`: then they print that they skipped.

use std::path::Path;
use std::process::Command;

mod common;

const CASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/cases/gpu_small_tank.toml");

fn slosh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slosh"))
}

fn have_adapter() -> bool {
    common::have_adapter("the GPU CLI tests")
}

fn run(args: &[&str], out: &Path) -> String {
    let o = slosh().args(args).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "slosh {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn info_json_lists_adapters() {
    let o = slosh().args(["info", "--json"]).output().unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let adapters = v["adapters"].as_array().expect("an adapters array");
    for a in adapters {
        for key in ["name", "backend", "device_type", "max_storage_buffer_binding_size"] {
            assert!(!a[key].is_null(), "adapter without {key}: {a}");
        }
    }
    if have_adapter() {
        assert!(!adapters.is_empty());
    }
    // The learner's torch: docs/method.md §8 `info` lists it too.
    assert!(v["torch"]["version"].as_str().unwrap().starts_with("2.15.0"), "{v}");
    assert!(v["torch"]["cuda_available"].is_boolean(), "{v}");
}

#[test]
fn simulate_on_the_gpu_writes_what_the_cpu_path_writes() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (cpu, gpu) = (dir.path().join("cpu"), dir.path().join("gpu"));
    run(&["simulate", CASE, "--duration", "0.05"], &cpu);
    run(&["simulate", CASE, "--duration", "0.05", "--backend", "gpu", "--envs", "2"], &gpu);
    let (header, cpu_rows) = csv(&cpu.join("probes.csv"));
    assert!(cpu_rows.len() >= 5);
    for env in ["env_00", "env_01"] {
        let d = gpu.join(env);
        let (h, rows) = csv(&d.join("probes.csv"));
        assert_eq!(h, header, "{env}: probe columns");
        assert_eq!(rows.len(), cpu_rows.len(), "{env}: probe rows");
        for (g, c) in rows.iter().zip(&cpu_rows) {
            assert_eq!(g[0], c[0], "{env}: sample times");
            // Heights are a max (exact); velocities a Shepard sum in another order.
            for (k, (a, b)) in g.iter().zip(c).enumerate().skip(1) {
                assert!((a - b).abs() <= 1e-5, "{env} t = {}: column {k}: {a} vs {b}", c[0]);
            }
        }
        let (eh, e) = csv(&d.join("energies.csv"));
        let (ch, ce) = csv(&cpu.join("energies.csv"));
        assert_eq!((eh, e.len()), (ch, ce.len()), "{env}: energies");
        for (g, c) in e.iter().zip(&ce) {
            // Σ ½ m v² in f32 on the device, in f64 on the host; FP summed about the rest height.
            assert!((g[1] - c[1]).abs() <= 1e-4 * c[1].abs() + 1e-9, "FK {} vs {}", g[1], c[1]);
            assert!((g[2] - c[2]).abs() <= 1e-5, "FP {} vs {}", g[2], c[2]);
        }
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        let cs: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(cpu.join("summary.json")).unwrap())
                .unwrap();
        for key in ["fluid_particles", "boundary_particles", "advection_steps", "acoustic_steps"] {
            assert_eq!(s[key], cs[key], "{env}: summary {key}");
        }
    }
}

/// The default case: a moving elastic baffle coupled to the fluid.
const BAFFLE_CASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cases/baseline_coarse.toml");

/// Largest |gpu - cpu| of every column after the time column, over all rows.
fn column_gaps(gpu: &[Vec<f64>], cpu: &[Vec<f64>]) -> Vec<f64> {
    let n = cpu[0].len();
    (1..n)
        .map(|k| gpu.iter().zip(cpu).map(|(g, c)| (g[k] - c[k]).abs()).fold(0.0, f64::max))
        .collect()
}

#[test]
#[ignore = "slow tier (9 s measured): ./scripts/test runs it, or cargo test -- --ignored"]
fn simulate_with_a_coupled_baffle_on_the_gpu_writes_what_the_cpu_path_writes() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (cpu, gpu) = (dir.path().join("cpu"), dir.path().join("gpu"));
    // The base moves: the expert cosine from t = 0.
    let args = ["simulate", BAFFLE_CASE, "--duration", "0.02", "--policy", "expert"];
    run(&args, &cpu);
    run(&[&args[..], &["--backend", "gpu", "--envs", "2"]].concat(), &gpu);
    for env in ["env_00", "env_01"] {
        let d = gpu.join(env);
        for file in ["probes.csv", "energies.csv", "von_mises.csv"] {
            let (ch, c) = csv(&cpu.join(file));
            let (gh, g) = csv(&d.join(file));
            assert_eq!(gh, ch, "{env}/{file}: columns");
            assert_eq!(g.len(), c.len(), "{env}/{file}: rows");
            let gaps = column_gaps(&g, &c);
            let names: Vec<&str> = ch.split(',').skip(1).collect();
            let shown: Vec<String> = gaps.iter().map(|g| format!("{g:.1e}")).collect();
            eprintln!("{env}/{file}: max |gpu - cpu| per column: {}", shown.join(" "));
            for (k, gap) in gaps.iter().enumerate() {
                // The two paths drift apart by rounding only: the solid's sub-steps are not
                // bitwise on lavapipe (tests/gpu_baffle_parity.rs), and the baffle velocity the
                // fluid sees, v̄ = Δr/dt, turns one ulp of a baffle position at x ≈ 0.5 m into
                // 1.2e-3 m/s. Bounds after 0.02 s: 1e-5 m for heights, deflections and the
                // base; 1e-3 m/s for velocities (measured 3.0e-5; 3.7e-4 with the base held);
                // 1 N/m for the forces (measured 0.30, 0.15 % of one face's hydrostatic load
                // ρ g b²/2 ≈ 196 N/m); 1e-4 for energies (J) and strains.
                let name = names[k];
                let tol = if name.starts_with("force") {
                    1.0
                } else if name.ends_with("_mps") {
                    1e-3
                } else if name.ends_with("_m") && !name.starts_with('y') {
                    1e-5
                } else {
                    1e-4
                };
                assert!(*gap <= tol, "{env}/{file}: {name} differs by {gap:.3e} > {tol:.0e}");
            }
        }
        assert!(d.join("summary.json").exists(), "{env}: summary.json");
    }
    let (header, _) = csv(&cpu.join("probes.csv"));
    for col in ["X_b_m", "deflection_y0.195_m", "force_x_N_per_m"] {
        assert!(header.split(',').any(|h| h == col), "probes.csv has {col}");
    }
    let (_, rows) = csv(&cpu.join("probes.csv"));
    let base = header.split(',').position(|h| h == "X_b_m").unwrap();
    assert!(rows.last().unwrap()[base] > 1e-3, "the base moved");
    let (eh, _) = csv(&cpu.join("energies.csv"));
    assert!(eh.ends_with("BK_J,BE_J"), "energies.csv has BK and BE: {eh}");
}

#[test]
fn gpu_bench_json_has_the_cpu_fields_and_its_own() {
    if !have_adapter() {
        return;
    }
    let o = slosh()
        .args(["bench", CASE, "--backend", "gpu", "--envs", "3", "--steps", "2", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "backend",
        "adapter",
        "envs",
        "case",
        "fluid_particles",
        "acoustic_steps",
        "wall_time_s",
        "particle_steps_per_s",
        "acoustic_steps_per_advection_step",
        "simulated_s",
        "wall_s_per_simulated_s",
        "passes",
        "device_memory_per_tank_bytes",
    ] {
        assert!(!v[key].is_null(), "bench JSON without {key}: {v}");
    }
    assert_eq!(v["envs"], 3);
    assert_eq!(v["backend"], "gpu");
    assert!(v["passes"]["density_summation"].as_f64().unwrap() > 0.0);
}

#[test]
fn gpu_bench_repeats_report_their_median_and_the_commands_the_encoder_counted() {
    if !have_adapter() {
        return;
    }
    let o = slosh()
        .args(["bench", CASE, "--backend", "gpu", "--steps", "1", "--repeats", "3", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut samples: Vec<f64> = v["particle_steps_per_s_samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(samples.len(), 3, "{v}");
    samples.sort_by(f64::total_cmp);
    let median = v["particle_steps_per_s"].as_f64().unwrap();
    assert!((median - samples[1]).abs() <= 1e-9 * median, "median {median} of {samples:?}");
    let spread = v["particle_steps_per_s_spread"].as_f64().unwrap();
    assert!((spread - (samples[2] - samples[0]) / samples[1]).abs() < 1e-9, "{v}");

    // The small tank's baffle is fixed (a wall), so an advection step of A acoustic steps is
    // one compute pass of: cell binning (5 dispatches: count, scan, scatter, sort, reorder; the
    // reordered fields are ping-ponged, not copied back); neighbour search, density, kernel
    // correction and viscous force (one each); per
    // acoustic step the first half (2) and the second half (1), the last with the guards. No
    // copies: the step's tank parameters are bound at an offset.
    let a = v["acoustic_steps_per_advection_step"].as_u64().unwrap();
    let c = &v["commands_per_advection_step"];
    assert_eq!(c["copies"], 0, "{c}");
    assert_eq!(c["compute_passes"], 1, "{c}");
    assert_eq!(c["dispatches"], 5 + 4 + 3 * a, "{c}");
    let total = (1 + 9 + 3 * a) as f64;
    let per_acoustic = v["commands_per_acoustic_step"].as_f64().unwrap();
    assert!((per_acoustic - total / a as f64).abs() < 1e-12, "{per_acoustic} vs {total}/{a}");
}

#[test]
fn gpu_parity_check_reports_small_gaps_for_a_shipped_case_named_without_a_file() {
    if !have_adapter() {
        return;
    }
    // `test_tiny` is no file in the working folder: the built-in case of that name runs.
    let o = slosh()
        .args(["bench", "test_tiny", "--backend", "gpu", "--parity", "--steps", "3"])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["case"], "test_tiny");
    assert_eq!(v["advection_steps"], 3);
    assert!(v["fluid_particles"].as_u64().unwrap() > 0, "{v}");
    assert!(v["baffle_particles"].as_u64().unwrap() > 0, "the tiny tank's baffle is coupled: {v}");
    // The parity tests bound a trajectory's positions by 1e-3 dp; three steps are far inside.
    let gap = v["fluid_position_gap_dp"].as_f64().unwrap();
    assert!(gap < 1e-3, "fluid positions differ by {gap} dp: {v}");
    let density = v["fluid_density_rel_gap"].as_f64().unwrap();
    assert!(density < 1e-4, "densities differ by {density}: {v}");
    let o = slosh().args(["bench", "test_tiny", "--parity"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--parity needs --backend gpu"));
}

/// Points of every snapshot a run indexed in its `particles.pvd`, in order.
fn snapshot_points(dir: &Path) -> Vec<usize> {
    let pvd = std::fs::read_to_string(dir.join("particles.pvd")).unwrap();
    pvd.split("file=\"")
        .skip(1)
        .map(|rest| {
            let name = &rest[..rest.find('"').unwrap()];
            let vtp = std::fs::read_to_string(dir.join(name)).unwrap();
            let at = vtp.find("NumberOfPoints=\"").expect("a piece with points") + 16;
            vtp[at..at + vtp[at..].find('"').unwrap()].parse().unwrap()
        })
        .collect()
}

/// `--vtp-every` on the device: the particles read back at each snapshot time, written as the
/// CPU path writes them (the same snapshots, the same points).
#[test]
fn simulate_on_the_gpu_writes_the_cpu_paths_snapshots() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (cpu, gpu) = (dir.path().join("cpu"), dir.path().join("gpu"));
    let args = ["simulate", CASE, "--duration", "0.02", "--vtp-every", "0.01"];
    run(&args, &cpu);
    run(&[&args[..], &["--backend", "gpu"]].concat(), &gpu);
    let points = snapshot_points(&cpu);
    assert!(points.len() >= 2, "snapshots at 0 and 0.01 s: {points:?}");
    assert_eq!(snapshot_points(&gpu), points);
}
