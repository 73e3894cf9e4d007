//! Case-file tests: every shipped case loads, every range check names its field.

use super::*;

/// The validation cases under `assets/cases/validation`, by their path under `assets/cases`.
const VALIDATION_CASES: &[(&str, &str)] = &[
    ("validation/hydrostatic.toml", include_str!("../../assets/cases/validation/hydrostatic.toml")),
    ("validation/dam_break.toml", include_str!("../../assets/cases/validation/dam_break.toml")),
    (
        "validation/standing_wave.toml",
        include_str!("../../assets/cases/validation/standing_wave.toml"),
    ),
];

/// Every case file under `assets/cases`, by its path there: the built-in ones and the
/// validation cases.
fn asset_cases() -> Vec<(String, &'static str)> {
    let builtin = BUILTIN_CASES.iter().map(|(n, t)| (format!("{n}.toml"), *t));
    builtin.chain(VALIDATION_CASES.iter().map(|(n, t)| (n.to_string(), *t))).collect()
}

/// The smallest valid case: a 1.0 × 0.7 tank, 0.2 m of water, dp = 5 mm. Tests append to it.
const MINIMAL: &str = "[tank]\nlength = 1.0\nheight = 0.7\n\n[fluid]\ndepth = 0.2\n\n\
                       [resolution]\ndp = 0.005\n";

fn asset(name: &str) -> Case {
    let cases = asset_cases();
    let (_, text) = cases.iter().find(|(n, _)| n == name).expect("listed asset");
    Case::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The message of the error that `toml` (a case text) is rejected with.
fn rejection(toml: &str) -> String {
    match Case::from_toml_str(toml) {
        Ok(case) => panic!("accepted an invalid case: {case:?}"),
        Err(e) => e.to_string(),
    }
}

fn range_field(toml: &str) -> String {
    match Case::from_toml_str(toml) {
        Err(CaseError::Range { field, .. }) => field,
        other => panic!("expected a range error, got {other:?}"),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn default_case_parses_and_validates() {
    let case = Case::default_case();
    case.validate().unwrap();
    assert_eq!(case, asset("baseline_coarse.toml"));
    assert_eq!(case.resolution.dp, 0.005);
    assert_eq!(case.baffle.as_ref().map(|b| b.mode), Some(BaffleMode::MovingElastic));
}

#[test]
fn every_asset_case_parses_and_validates() {
    for (name, text) in asset_cases() {
        let case = Case::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let stem = Path::new(&name).file_stem().and_then(|s| s.to_str()).unwrap();
        assert_eq!(case.name, stem, "{name}: `name` should be the file stem");
    }
}

/// Guards the list above: a case file added on disk must be listed (and so tested), and every
/// file on disk loads through [`Case::load`].
#[test]
fn every_case_file_on_disk_is_listed_and_loads() {
    let candidates = [
        Path::new(file!()).parent().unwrap().join("../assets/cases"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cases"),
    ];
    let dir = candidates.iter().find(|d| d.is_dir()).expect("assets/cases directory");
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<(String, PathBuf)>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_str().unwrap().to_string();
            if path.is_dir() {
                walk(&path, &format!("{prefix}{name}/"), out);
            } else if name.ends_with(".toml") {
                out.push((format!("{prefix}{name}"), path));
            }
        }
    }
    let mut found = Vec::new();
    walk(dir, "", &mut found);
    let cases = asset_cases();
    assert_eq!(found.len(), cases.len(), "case files on disk: {found:?}");
    for (name, path) in &found {
        assert!(cases.iter().any(|(n, _)| n == name), "{name} is not built in or listed");
        Case::load(path).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn sloshing_cases_carry_the_spec_probes() {
    let d = 0.2;
    let mut velocity = Vec::new();
    for x in [0.2, 0.4, 0.6, 0.8] {
        for f in [0.1, 0.3, 0.5, 0.7, 0.9] {
            velocity.push([x, f * d]);
        }
    }
    velocity.extend([[0.45, 0.5 * d], [0.55, 0.5 * d], [0.45, 0.9 * d], [0.55, 0.9 * d]]);
    let heights: Vec<f64> = (1..=9).map(|i| i as f64 / 10.0).collect();
    for name in [
        "baseline.toml",
        "baseline_coarse.toml",
        "baseline_medium.toml",
        "bench.toml",
        "baseline_coarse_rigid.toml",
        "test_tiny.toml",
    ] {
        let case = asset(name);
        assert_eq!(case.fluid.depth, d, "{name}");
        let p = &case.probes;
        assert_eq!((p.left_gauge, p.right_gauge), (0.032, 0.968), "{name}");
        assert_eq!(p.heights.len(), heights.len(), "{name}");
        assert!(p.heights.iter().zip(&heights).all(|(a, b)| close(*a, *b)), "{name}");
        assert_eq!(p.velocity.len(), 24, "{name}");
        for (i, (a, b)) in p.velocity.iter().zip(&velocity).enumerate() {
            assert!(
                close(a[0], b[0]) && close(a[1], b[1]),
                "{name}: velocity[{i}] = {a:?}, want {b:?}"
            );
        }
    }
}

#[test]
fn asset_resolutions_and_baffles() {
    let cases = [
        ("baseline.toml", 0.0015, 0.006, false, BaffleMode::MovingElastic),
        ("baseline_coarse.toml", 0.005, 0.010, true, BaffleMode::MovingElastic),
        ("baseline_medium.toml", 0.003, 0.006, false, BaffleMode::MovingElastic),
        ("bench.toml", 0.002, 0.006, false, BaffleMode::MovingElastic),
    ];
    for (name, dp, model, thickened, mode) in cases {
        let case = asset(name);
        let baffle = case.baffle.as_ref().unwrap();
        let eff = baffle.effective();
        assert_eq!(case.resolution.dp, dp, "{name}");
        assert_eq!(baffle.mode, mode, "{name}");
        assert_eq!(baffle.thickness, 0.006, "{name}");
        assert!(close(eff.thickness, model) && eff.thickened == thickened, "{name}: {eff:?}");
    }
    for name in [
        "validation/hydrostatic.toml",
        "validation/dam_break.toml",
        "validation/standing_wave.toml",
    ] {
        let case = asset(name);
        assert!(case.baffle.is_none(), "{name}");
        assert_eq!(case.excitation.amplitude, 0.0, "{name}");
    }
    let dam = asset("validation/dam_break.toml");
    assert!(close(dam.resolution.dp, 0.146 / 40.0));
    assert_eq!(
        dam.fluid.blocks,
        vec![WaterBlock { x: [0.0, 0.146], y: [0.0, 0.292], surface_amplitude: 0.0 }]
    );
    assert!(asset("validation/hydrostatic.toml").probes.velocity.is_empty());
}

#[test]
fn effective_baffle_at_dp_5mm_keeps_stiffness_and_mass() {
    let baffle = Case::default_case().baffle.unwrap();
    let eff = baffle.effective();
    assert!(eff.thickened);
    assert!(close(eff.thickness, 0.010));
    assert!((eff.youngs_modulus - 6.48e6).abs() < 1e-3, "{}", eff.youngs_modulus);
    assert!((eff.density - 750.0).abs() < 1e-9, "{}", eff.density);
    // EI per depth (E l³/12) and mass per height (ρ l) are those of the physical baffle.
    let ei = |e: f64, l: f64| e * l.powi(3) / 12.0;
    assert!(close(ei(eff.youngs_modulus, eff.thickness), ei(30e6, 0.006)));
    assert!(close(eff.density * eff.thickness, 1250.0 * 0.006));

    let line = eff.to_string();
    assert!(line.contains("thickened to 10.0 mm") && line.contains("E_eq = 6.48 MPa"), "{line}");
    assert!(line.contains("ρ_eq = 750 kg/m³"), "{line}");
    assert_eq!(
        baffle.summary(),
        "baffle thickened from 6.0 mm to 10.0 mm (docs/method.md §2): E_eq = 6.48 MPa, ρ_eq = 750 kg/m³ \
         keep EI and mass per height"
    );
}

#[test]
fn effective_baffle_as_built() {
    let baffle = asset("baseline.toml").baffle.unwrap();
    let eff = baffle.effective();
    assert_eq!(
        eff,
        EffectiveBaffle {
            thickness: 0.006,
            youngs_modulus: 30e6,
            density: 1250.0,
            thickened: false
        }
    );
    assert_eq!(eff.to_string(), "baffle thickness 6.0 mm as built (E = 30 MPa, ρ_s = 1250 kg/m³)");
    assert_eq!(baffle.summary(), eff.to_string());
}

#[test]
fn with_dp_thickens_only_when_needed() {
    let paper = asset("baseline.toml");
    let coarse = paper.with_dp(0.005);
    coarse.validate().unwrap();
    assert_eq!(coarse.resolution.dp, 0.005);
    let baffle = coarse.baffle.as_ref().unwrap();
    assert_eq!(baffle.model_thickness, Some(0.010));
    assert_eq!(baffle.thickness, 0.006);
    // Same inputs; compared to rounding, since the optimiser may fold `powi` differently.
    let (a, b) = (baffle.effective(), Case::default_case().baffle.unwrap().effective());
    assert_eq!((a.thickness, a.density, a.thickened), (b.thickness, b.density, b.thickened));
    assert!((a.youngs_modulus - b.youngs_modulus).abs() <= 1e-9 * b.youngs_modulus);

    let medium = paper.with_dp(0.003);
    medium.validate().unwrap();
    assert_eq!(medium.baffle.as_ref().unwrap().model_thickness, None);

    // A thickening already in the case stays at finer dp.
    let fine = Case::default_case().with_dp(0.0015);
    fine.validate().unwrap();
    assert_eq!(fine.baffle.as_ref().unwrap().model_thickness, Some(0.010));

    let no_baffle = asset("validation/hydrostatic.toml").with_dp(0.01);
    no_baffle.validate().unwrap();
    assert!(no_baffle.baffle.is_none());
}

#[test]
fn cases_round_trip_through_toml_and_json() {
    for (name, text) in asset_cases() {
        let case = Case::from_toml_str(text).unwrap();
        let toml_text = toml::to_string(&case).unwrap();
        assert_eq!(Case::from_toml_str(&toml_text).unwrap(), case, "{name} via TOML");
        let json = serde_json::to_string(&case).unwrap();
        assert_eq!(serde_json::from_str::<Case>(&json).unwrap(), case, "{name} via JSON");
    }
}

#[test]
fn minimal_case_takes_the_documented_defaults() {
    let case = Case::from_toml_str(MINIMAL).unwrap();
    assert_eq!(case.name, "case");
    assert_eq!(case.tank.wall_layers, 4);
    assert_eq!(
        (case.fluid.density, case.fluid.viscosity, case.fluid.sound_speed_factor),
        (1000.0, 1e-3, 10.0)
    );
    assert_eq!(case.fluid.reference_speed, None);
    assert!(case.fluid.blocks.is_empty());
    assert_eq!(case.resolution.smoothing_ratio, 1.3);
    assert_eq!(case.gravity, Gravity { g: 9.81, ramp_time: 0.0 });
    assert_eq!(case.excitation, Excitation { amplitude: 0.0, frequency: 1.1, ramp_time: 0.0 });
    assert!(case.baffle.is_none());
    assert_eq!(case.probes, Probes::default());
    assert_eq!(case.output, Output::default());

    // A [baffle] table takes the default baffle (docs/method.md §1), fixed; integers are accepted
    // for reals.
    let with_baffle = Case::from_toml_str(&format!(
        "{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nyoungs_modulus = 30000000\n"
    ))
    .unwrap();
    let baffle = with_baffle.baffle.unwrap();
    assert_eq!(baffle.mode, BaffleMode::Fixed);
    assert_eq!((baffle.x_center, baffle.height, baffle.thickness), (0.5, 0.2, 0.006));
    assert_eq!((baffle.base_height, baffle.youngs_modulus), (0.026, 30e6));
    assert_eq!((baffle.density, baffle.poisson_ratio), (1250.0, 0.47));
}

#[test]
fn rejects_unknown_key_by_name() {
    let msg = rejection(&MINIMAL.replace("height = 0.7\n", "height = 0.7\nwidht = 0.1\n"));
    assert!(msg.contains("widht"), "{msg}");
    let msg = rejection(&format!("{MINIMAL}\n[bafle]\nheight = 0.2\n"));
    assert!(msg.contains("bafle"), "{msg}");
    let msg = rejection(&format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nyoung = 1.0\n"));
    assert!(msg.contains("young"), "{msg}");
}

#[test]
fn rejects_wrong_type() {
    let msg = rejection(&MINIMAL.replace("length = 1.0", "length = \"1.0\""));
    assert!(msg.contains("invalid type") && msg.contains("length"), "{msg}");
    let msg =
        rejection(&format!("{MINIMAL}\n[baffle]\nmode = \"wobbly\"\nmodel_thickness = 0.01\n"));
    assert!(msg.contains("wobbly") && msg.contains("moving_elastic"), "{msg}");
    let msg =
        rejection(&format!("{MINIMAL}\n[baffle]\ngradient = \"cubic\"\nmodel_thickness = 0.01\n"));
    assert!(msg.contains("gradient") && msg.contains("quadratic"), "{msg}");
    let msg = rejection(&MINIMAL.replace("[tank]\n", "[tank]\nwall_layers = 2.5\n"));
    assert!(msg.contains("wall_layers"), "{msg}");
}

#[test]
fn rejects_water_deeper_than_the_tank() {
    let toml = MINIMAL.replace("depth = 0.2", "depth = 0.8");
    assert_eq!(range_field(&toml), "fluid.depth");
    let msg = rejection(&toml);
    assert!(
        msg.starts_with(
            "case field `fluid.depth` = 0.8 is out of range: must be < tank.height (0.7)"
        ),
        "{msg}"
    );
    assert!(msg.contains("(0, 0.7)"), "{msg}");
}

#[test]
fn rejects_non_positive_dp() {
    for dp in ["0.0", "-0.005"] {
        let toml = MINIMAL.replace("dp = 0.005", &format!("dp = {dp}"));
        assert_eq!(range_field(&toml), "resolution.dp");
        let msg = rejection(&toml);
        assert!(msg.contains("`resolution.dp`") && msg.contains("must be > 0"), "{msg}");
    }
    let toml = MINIMAL.replace("dp = 0.005", "dp = 0.2");
    assert_eq!(range_field(&toml), "resolution.dp");
}

#[test]
fn rejects_probe_outside_the_tank() {
    let toml = format!("{MINIMAL}\n[probes]\nvelocity = [[1.2, 0.1], [0.5, 0.1]]\n");
    assert_eq!(range_field(&toml), "probes.velocity[0]");
    let msg = rejection(&toml);
    assert!(
        msg.contains("`probes.velocity[0]` = [1.2, 0.1]") && msg.contains("(0, 1) × (0, 0.7)"),
        "{msg}"
    );
    let toml = format!(
        "{MINIMAL}\n[probes]\nvelocity = [[0.5, 0.1], [0.5, 0.1], [0.5, 0.1], [0.5, -0.01]]\n"
    );
    assert_eq!(range_field(&toml), "probes.velocity[3]");
    let toml = format!("{MINIMAL}\n[probes]\nheights = [0.5, 1.5]\n");
    assert_eq!(range_field(&toml), "probes.heights[1]");
    let toml = format!("{MINIMAL}\n[probes]\nright_gauge = 1.01\n");
    assert_eq!(range_field(&toml), "probes.right_gauge");
}

#[test]
fn rejects_nan_and_infinity() {
    let toml = MINIMAL.replace("depth = 0.2\n", "depth = 0.2\nviscosity = nan\n");
    assert_eq!(range_field(&toml), "fluid.viscosity");
    let msg = rejection(&toml);
    assert!(msg.contains("= NaN") && msg.contains("finite"), "{msg}");

    let toml = format!("{MINIMAL}\n[gravity]\ng = inf\n");
    assert_eq!(range_field(&toml), "gravity.g");
    let toml = format!("{MINIMAL}\n[probes]\nvelocity = [[nan, 0.1]]\n");
    assert_eq!(range_field(&toml), "probes.velocity[0]");
    assert!(rejection(&toml).contains("finite"));
    let toml = format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.0, 1.0]\ny = [0.0, nan]\n");
    assert_eq!(range_field(&toml), "fluid.blocks[0].y[1]");
}

#[test]
fn rejects_baffle_thinner_than_2dp_without_model_thickness() {
    let toml = format!("{MINIMAL}\n[baffle]\nthickness = 0.006\n");
    assert_eq!(range_field(&toml), "baffle.model_thickness");
    let msg = rejection(&toml);
    assert!(msg.contains("set `baffle.model_thickness` ≥ 2 dp (0.01)"), "{msg}");
    assert!(msg.contains("docs/method.md §2") && msg.contains("two sides"), "{msg}");

    let toml = format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.008\n");
    assert_eq!(range_field(&toml), "baffle.model_thickness");
    let toml = format!("{MINIMAL}\n[baffle]\nthickness = 0.012\nmodel_thickness = 0.011\n");
    assert_eq!(range_field(&toml), "baffle.model_thickness");
    assert!(rejection(&toml).contains("baffle.thickness (0.012)"));
    // Exactly 2 dp, written in decimal, is thick enough.
    Case::from_toml_str(&format!("{}\n[baffle]\n", MINIMAL.replace("0.005", "0.003"))).unwrap();
}

#[test]
fn rejects_every_section_out_of_range() {
    let cases = [
        (MINIMAL.replace("length = 1.0", "length = 0.0"), "tank.length"),
        (MINIMAL.replace("height = 0.7", "height = 101.0"), "tank.height"),
        (MINIMAL.replace("[tank]\n", "[tank]\nwall_layers = 0\n"), "tank.wall_layers"),
        (MINIMAL.replace("[tank]\n", "[tank]\nwall_layers = 9\n"), "tank.wall_layers"),
        (MINIMAL.replace("depth = 0.2", "depth = 0.0"), "fluid.depth"),
        (MINIMAL.replace("depth = 0.2", "depth = 0.2\ndensity = 0.5"), "fluid.density"),
        (MINIMAL.replace("depth = 0.2", "depth = 0.2\nviscosity = -1e-3"), "fluid.viscosity"),
        (MINIMAL.replace("depth = 0.2", "depth = 0.2\nsound_speed_factor = 0.5"), "fluid.sound_speed_factor"),
        (MINIMAL.replace("depth = 0.2", "depth = 0.2\nreference_speed = 0.0"), "fluid.reference_speed"),
        (format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.0, 1.1]\ny = [0.0, 0.2]\n"), "fluid.blocks[0].x[1]"),
        (
            format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.0, 0.5]\ny = [0.0, 0.2]\n[[fluid.blocks]]\nx = [0.5, 1.0]\ny = [0.2, 0.1]\n"),
            "fluid.blocks[1].y",
        ),
        (format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.6, 0.5]\ny = [0.0, 0.2]\n"), "fluid.blocks[0].x"),
        (
            format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.0, 1.0]\ny = [0.0, 0.2]\nsurface_amplitude = -0.3\n"),
            "fluid.blocks[0].surface_amplitude",
        ),
        (
            format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.0, 1.0]\ny = [0.3, 0.69]\nsurface_amplitude = 0.02\n"),
            "fluid.blocks[0].surface_amplitude",
        ),
        (MINIMAL.replace("dp = 0.005", "dp = 0.005\nsmoothing_ratio = 2.5"), "resolution.smoothing_ratio"),
        (format!("{MINIMAL}\n[gravity]\ng = -9.81\n"), "gravity.g"),
        (format!("{MINIMAL}\n[gravity]\nramp_time = 1001.0\n"), "gravity.ramp_time"),
        (format!("{MINIMAL}\n[excitation]\namplitude = 0.6\n"), "excitation.amplitude"),
        (format!("{MINIMAL}\n[excitation]\nfrequency = 0.0\n"), "excitation.frequency"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nthickness = 0.0\n"), "baffle.thickness"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nx_center = 0.004\n"), "baffle.x_center"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nx_center = 0.996\n"), "baffle.x_center"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nheight = 0.8\n"), "baffle.height"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nbase_height = 0.2\n"), "baffle.base_height"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\nyoungs_modulus = 0.0\n"), "baffle.youngs_modulus"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\ndensity = 2e5\n"), "baffle.density"),
        (format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\npoisson_ratio = 0.5\n"), "baffle.poisson_ratio"),
        (format!("{MINIMAL}\n[probes]\nleft_gauge = -0.01\n"), "probes.left_gauge"),
        (format!("{MINIMAL}\n[output]\ninterval = 0.0\n"), "output.interval"),
        (format!("{MINIMAL}\n[output]\nduration = 2e5\n"), "output.duration"),
        (format!("name = \"\"\n{MINIMAL}"), "name"),
        (format!("{MINIMAL}\n[sweep]\nvariants = [{{ frequency = 0.0 }}]\n"), "sweep.variants[0].frequency"),
        (format!("{MINIMAL}\n[sweep]\nvariants = [{{}}, {{ depth = 0.7 }}]\n"), "sweep.variants[1].depth"),
        (
            format!("{MINIMAL}\n[sweep]\nvariants = [{{ reference_speed = -4.0 }}]\n"),
            "sweep.variants[0].reference_speed",
        ),
        (
            format!("{MINIMAL}\n[[fluid.blocks]]\nx = [0.0, 1.0]\ny = [0.0, 0.2]\n[sweep]\nvariants = [{{ depth = 0.15 }}]\n"),
            "sweep.variants[0].depth",
        ),
    ];
    for (toml, field) in &cases {
        assert_eq!(range_field(toml), *field, "{toml}");
        let msg = rejection(toml);
        assert!(msg.contains(&format!("`{field}`")) && msg.contains("must"), "{msg}");
    }
}

#[test]
fn load_names_the_file() {
    let dir = std::env::temp_dir().join(format!("slosh_case_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, MINIMAL.replace("[tank]\n", "[tank]\nwidth = 0.1\n")).unwrap();
    let err = Case::load(&path).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, CaseError::Parse { .. }), "{err:?}");
    assert!(
        msg.starts_with("case file ") && msg.contains("bad.toml") && msg.contains("width"),
        "{msg}"
    );

    let missing = dir.join("missing.toml");
    let err = Case::load(&missing).unwrap_err();
    assert!(
        matches!(err, CaseError::Io { .. }) && err.to_string().contains("missing.toml"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn baffle_modes_display_as_the_case_file_writes_them() {
    use BaffleMode::*;
    for mode in [Fixed, MovingElastic, MovingRigid, ActiveStrain] {
        let written = toml::Value::try_from(mode).unwrap();
        assert_eq!(written.as_str(), Some(mode.to_string().as_str()));
    }
}

#[test]
fn sweep_variants_default_to_the_case_and_leave_the_warm_start_key_alone() {
    let plain = Case::from_toml_str(MINIMAL).unwrap();
    assert!(plain.sweep.variants.is_empty());
    assert!((plain.reference_speed() - 2.0 * (9.81f64 * 0.2).sqrt()).abs() < 1e-12);
    let toml = format!(
        "{MINIMAL}\n[sweep]\nvariants = [{{ frequency = 1.3, reference_speed = 4.0 }}, {{}}]\n"
    );
    let case = Case::from_toml_str(&toml).unwrap();
    let v = &case.sweep.variants;
    assert_eq!((v[0].frequency, v[0].depth, v[0].reference_speed), (Some(1.3), None, Some(4.0)));
    assert_eq!(v[1], SweepVariant::default());
    // The case's own U_ref is the default: the sweep's list changes no run of the case itself.
    assert_eq!(case.reference_speed(), plain.reference_speed());
    assert!(toml::to_string(&case).unwrap().contains("[[sweep.variants]]"));
    assert!(!toml::to_string(&plain).unwrap().contains("sweep"));
}

#[test]
fn a_shipped_case_is_found_by_name_where_no_file_is() {
    for (name, text) in BUILTIN_CASES {
        let want = Case::from_toml_str(text).unwrap();
        assert_eq!(Case::load_or_builtin(Path::new(name)).unwrap(), want, "{name}");
        let with_ext = format!("{name}.toml");
        assert_eq!(Case::load_or_builtin(Path::new(&with_ext)).unwrap(), want, "{with_ext}");
    }
    // A path that exists is that file; an unknown name is the missing file's error.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bench");
    std::fs::write(&file, MINIMAL).unwrap();
    assert_eq!(Case::load_or_builtin(&file).unwrap(), Case::from_toml_str(MINIMAL).unwrap());
    let err = Case::load_or_builtin(Path::new("no_such_case")).unwrap_err();
    assert!(matches!(err, CaseError::Io { .. }), "{err}");
}

#[test]
fn the_baffle_has_its_own_spacing_4_across_unless_the_fluid_is_finer() {
    let default = Case::default_case();
    let b = default.baffle.as_ref().unwrap();
    assert_eq!(b.dp, None);
    assert_eq!(b.particles_across(0.005), 4);
    assert!(close(b.solid_spacing(0.005), 0.0025));
    assert_eq!(
        b.spacing_summary(0.005),
        "baffle particles: 4 across, dp_s = 2.5 mm (the fluid's dp = 5.0 mm)"
    );
    // The paper case: 6 mm as built at 1.5 mm, the same 4 across as the fluid's.
    let paper = asset("baseline.toml");
    let p = paper.baffle.as_ref().unwrap();
    assert_eq!((p.particles_across(0.0015), p.solid_spacing(0.0015)), (4, 0.0015));
    // A fluid finer than a quarter of the thickness: the solid follows it (6 mm at 1 mm: 6
    // across), never coarser than the fluid.
    let fine = paper.with_dp(0.001);
    fine.validate().unwrap();
    assert_eq!(fine.baffle.as_ref().unwrap().particles_across(0.001), 6);
    assert!(close(fine.baffle.as_ref().unwrap().solid_spacing(0.001), 0.001));
    // Set in the case, it is kept.
    let set = format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\ndp = 0.00125\n");
    let case = Case::from_toml_str(&set).unwrap();
    let b = case.baffle.as_ref().unwrap();
    assert_eq!((b.particles_across(0.005), b.solid_spacing(0.005)), (8, 0.00125));
}

#[test]
fn rejects_a_baffle_spacing_that_is_coarser_than_the_fluid_or_does_not_divide_it() {
    let with = |dp: &str| format!("{MINIMAL}\n[baffle]\nmodel_thickness = 0.01\ndp = {dp}\n");
    for bad in ["0.0", "-0.001", "0.01", "0.0051", "0.003", "nan"] {
        assert_eq!(range_field(&with(bad)), "baffle.dp", "dp = {bad}");
    }
    let msg = rejection(&with("0.003"));
    assert!(msg.contains("whole number of at least 2 particles across (it gives 3.333"), "{msg}");
    let msg = rejection(&with("0.0051"));
    assert!(msg.contains("resolution.dp"), "{msg}");
    // 5 mm is 2 across 10 mm and no coarser than the fluid; written in decimal, 10/3 mm passes.
    Case::from_toml_str(&with("0.005")).unwrap();
    Case::from_toml_str(&with("0.0033333333333")).unwrap();
}
