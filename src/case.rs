//! Case files: the TOML description of one simulation (tank, water, baffle, excitation, probes).
//!
//! Every section rejects unknown keys (serde names the key) and [`Case::validate`] range-checks
//! every number with a message that names the field and its allowed range.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The built-in default case (the coarse baseline), embedded in the binary.
pub const DEFAULT_CASE_TOML: &str = include_str!("../assets/cases/baseline_coarse.toml");

/// The shipped cases of `assets/cases/`, embedded in the binary, by file stem: a command given
/// `NAME` where no file `NAME` exists runs the built-in `NAME` (so a bare machine with only the
/// binary runs `slosh bench baseline`).
pub const BUILTIN_CASES: [(&str, &str); 6] = [
    ("baseline", include_str!("../assets/cases/baseline.toml")),
    ("baseline_coarse", DEFAULT_CASE_TOML),
    ("baseline_coarse_rigid", include_str!("../assets/cases/baseline_coarse_rigid.toml")),
    ("baseline_medium", include_str!("../assets/cases/baseline_medium.toml")),
    ("bench", include_str!("../assets/cases/bench.toml")),
    ("test_tiny", include_str!("../assets/cases/test_tiny.toml")),
];

/// One simulation case. Units are SI throughout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Short name used in outputs (default: "case").
    #[serde(default = "default_name")]
    pub name: String,
    pub tank: Tank,
    pub fluid: Fluid,
    pub resolution: Resolution,
    #[serde(default)]
    pub gravity: Gravity,
    #[serde(default)]
    pub excitation: Excitation,
    #[serde(default)]
    pub baffle: Option<Baffle>,
    #[serde(default)]
    pub probes: Probes,
    #[serde(default)]
    pub output: Output,
    #[serde(default)]
    pub control: Control,
    #[serde(default, skip_serializing_if = "Sweep::is_default")]
    pub sweep: Sweep,
}

fn default_name() -> String {
    "case".into()
}

/// The rectangular tank, interior `[0, length] × [0, height]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Interior length L (m).
    pub length: f64,
    /// Interior height H_t (m).
    pub height: f64,
    /// Layers of dummy wall particles (default: 4).
    #[serde(default = "default_wall_layers")]
    pub wall_layers: u32,
}

fn default_wall_layers() -> u32 {
    4
}

/// Water properties and the water blocks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Water depth d (m): sets U_ref = 2 sqrt(g d) and the rest level of the gauges.
    /// Without `blocks` the water fills the tank bottom to this depth.
    pub depth: f64,
    /// Rest density ρ0 (kg/m³, default: 1000).
    #[serde(default = "default_density")]
    pub density: f64,
    /// Dynamic viscosity μ (Pa·s, default: 1e-3).
    #[serde(default = "default_viscosity")]
    pub viscosity: f64,
    /// Artificial sound speed as a multiple of U_ref: c0 = factor · U_ref (default: 10).
    #[serde(default = "default_sound_speed_factor")]
    pub sound_speed_factor: f64,
    /// Reference speed U_ref (m/s) overriding 2 sqrt(g d); the time steps and the speed guard use
    /// it (default: none, i.e. 2 sqrt(g d)).
    #[serde(default)]
    pub reference_speed: Option<f64>,
    /// Clip the wall-pressure extrapolation at zero, as SPHinXsys does (docs/method.md §3.2)
    /// (default: false — the clipped form drives a spurious circulation along vertical walls;
    /// see `sph::passes::acoustic_first_half`).
    #[serde(default)]
    pub clip_wall_pressure: bool,
    /// Rectangular water blocks (default: one block filling the tank bottom to `depth`).
    #[serde(default)]
    pub blocks: Vec<WaterBlock>,
}

fn default_density() -> f64 {
    1000.0
}
fn default_viscosity() -> f64 {
    1.0e-3
}
fn default_sound_speed_factor() -> f64 {
    10.0
}

/// A rectangle of water `[x0, x1] × [y0, y1]`, optionally with a cosine free surface
/// `y1 + surface_amplitude · cos(π (x - x0) / (x1 - x0))` (first sloshing mode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterBlock {
    /// Horizontal extent `[x0, x1]` (m).
    pub x: [f64; 2],
    /// Vertical extent `[y0, y1]` (m).
    pub y: [f64; 2],
    /// Amplitude of the first-mode cosine added to the top surface (m, default: 0).
    #[serde(default)]
    pub surface_amplitude: f64,
}

/// Particle spacing and kernel size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Particle spacing dp (m), fluid and solid.
    pub dp: f64,
    /// Smoothing length ratio h/dp (default: 1.3).
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
}

fn default_smoothing_ratio() -> f64 {
    1.3
}

/// Gravity, with an optional smooth start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gravity {
    /// Gravitational acceleration g (m/s², downward, default: 9.81).
    #[serde(default = "default_g")]
    pub g: f64,
    /// Gravity ramps from 0 to g over this time with a half-cosine (s, default: 0 = instant).
    #[serde(default)]
    pub ramp_time: f64,
}

fn default_g() -> f64 {
    9.81
}

impl Default for Gravity {
    fn default() -> Self {
        Self { g: default_g(), ramp_time: 0.0 }
    }
}

/// Horizontal harmonic shaking of the tank: `a_e(t) = -A ω² sin(ω t)`, `ω = 2π f`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// Displacement amplitude A (m, default: 0 = no shaking).
    #[serde(default)]
    pub amplitude: f64,
    /// Frequency f_e (Hz, default: 1.1).
    #[serde(default = "default_frequency")]
    pub frequency: f64,
    /// Ramp time T_r of the forcing (s, default: 0 = full amplitude from t = 0): the
    /// excitation's acceleration is scaled by `(1 - cos(π t / T_r)) / 2` for `t < T_r`, so the
    /// forcing starts smoothly instead of kicking the free modes. Left out of a written case when
    /// 0, so the warm-start key of a case without it is unchanged.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ramp_time: f64,
}

fn default_frequency() -> f64 {
    1.1
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for Excitation {
    fn default() -> Self {
        Self { amplitude: 0.0, frequency: default_frequency(), ramp_time: 0.0 }
    }
}

/// How the baffle is driven (docs/method.md §1). `fixed` is a rigid wall that never moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaffleMode {
    Fixed,
    MovingElastic,
    MovingRigid,
    ActiveStrain,
}

impl std::fmt::Display for BaffleMode {
    /// As the case file writes it (`moving_elastic`, ...).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Fixed => "fixed",
            Self::MovingElastic => "moving_elastic",
            Self::MovingRigid => "moving_rigid",
            Self::ActiveStrain => "active_strain",
        })
    }
}

/// The vertical baffle standing on the tank bottom.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baffle {
    /// How the baffle is driven (default: fixed).
    #[serde(default = "default_mode")]
    pub mode: BaffleMode,
    /// Centre line position x (m, default: 0.5).
    #[serde(default = "default_baffle_x")]
    pub x_center: f64,
    /// Height b from the tank bottom (m, default: 0.2).
    #[serde(default = "default_baffle_height")]
    pub height: f64,
    /// Physical thickness l (m, default: 0.006).
    #[serde(default = "default_baffle_thickness")]
    pub thickness: f64,
    /// Thickness used in the model when dp is too coarse for `thickness` (docs/method.md §2): must
    /// be at least 2 dp; E and ρ_s are scaled to keep EI and mass per height (m, default: =
    /// thickness).
    #[serde(default)]
    pub model_thickness: Option<f64>,
    /// Particle spacing of the solid (m), its own, apart from the fluid's `resolution.dp`: the
    /// model thickness must be a whole number (at least 2) of it, and it must not be coarser
    /// than the fluid (default: 4 particles across the model thickness, more where the fluid is
    /// finer than a quarter of it; see [`Baffle::solid_spacing`]).
    #[serde(default)]
    pub dp: Option<f64>,
    /// Height of the rigid base (slot clamp) (m, default: 0.026).
    #[serde(default = "default_base_height")]
    pub base_height: f64,
    /// Young's modulus E of the physical baffle (Pa, default: 30e6).
    #[serde(default = "default_youngs_modulus")]
    pub youngs_modulus: f64,
    /// Density ρ_s of the physical baffle (kg/m³, default: 1250).
    #[serde(default = "default_solid_density")]
    pub density: f64,
    /// Poisson ratio ν_s (default: 0.47).
    #[serde(default = "default_poisson_ratio")]
    pub poisson_ratio: f64,
    /// The solid's gradient operator (docs/method.md §3.3): `"quadratic"` (default), exact for a
    /// bent beam's displacement, or `"linear"`, SPHinXsys's kernel-gradient correction (the
    /// only one before; a baffle 4 particles across is then too soft).
    #[serde(default)]
    pub gradient: crate::solid::SolidGradient,
}

fn default_mode() -> BaffleMode {
    BaffleMode::Fixed
}
fn default_baffle_x() -> f64 {
    0.5
}
fn default_baffle_height() -> f64 {
    0.2
}
fn default_baffle_thickness() -> f64 {
    0.006
}
fn default_base_height() -> f64 {
    0.026
}
fn default_youngs_modulus() -> f64 {
    30.0e6
}
fn default_solid_density() -> f64 {
    1250.0
}
fn default_poisson_ratio() -> f64 {
    0.47
}

/// Measurement points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probes {
    /// Left wave gauge x, η_l (m, default: 0.032).
    #[serde(default = "default_left_gauge")]
    pub left_gauge: f64,
    /// Right wave gauge x, η_r (m, default: 0.968; must lie in `[0, L]`, so tanks shorter than
    /// 0.968 m set it).
    #[serde(default = "default_right_gauge")]
    pub right_gauge: f64,
    /// Further free-surface gauges between them (m, default: none).
    #[serde(default)]
    pub heights: Vec<f64>,
    /// Velocity probes `[x, y]` (m, default: none).
    #[serde(default)]
    pub velocity: Vec<[f64; 2]>,
    /// Baffle deformation probes: heights above the tank bottom (m) of the centre-line points
    /// whose horizontal displacement relative to the base is measured (default: 0.05, 0.10,
    /// 0.15, 0.195, docs/method.md §5). Read only when the baffle deforms or moves.
    #[serde(default = "default_deformation_probes")]
    pub deformation: Vec<f64>,
}

fn default_deformation_probes() -> Vec<f64> {
    vec![0.05, 0.10, 0.15, 0.195]
}

fn default_left_gauge() -> f64 {
    0.032
}
fn default_right_gauge() -> f64 {
    0.968
}

impl Default for Probes {
    fn default() -> Self {
        Self {
            left_gauge: default_left_gauge(),
            right_gauge: default_right_gauge(),
            heights: Vec::new(),
            velocity: Vec::new(),
            deformation: default_deformation_probes(),
        }
    }
}

/// What `simulate` writes and for how long it runs by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval between probe samples (s, default: 0.01).
    #[serde(default = "default_interval")]
    pub interval: f64,
    /// Default simulated duration (s, default: 30).
    #[serde(default = "default_duration")]
    pub duration: f64,
}

fn default_interval() -> f64 {
    0.01
}
fn default_duration() -> f64 {
    30.0
}

impl Default for Output {
    fn default() -> Self {
        Self { interval: default_interval(), duration: default_duration() }
    }
}

/// The control problem (docs/method.md §5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Control {
    /// Uncontrolled warm-up from rest, with the baffle fixed, before control starts; the
    /// warm-start state is taken at this time (s, default: 20 as docs/method.md §5 says; only test
    /// cases shorten it).
    #[serde(default = "default_warmup_time")]
    pub warmup_time: f64,
    /// Whether the observation ends with the excitation's phase, `cos ω_e t` and `sin ω_e t` on
    /// its clock (docs/method.md §5; default false: the 65 or 61 values without it). Written to
    /// TOML only when set, so that a case without it keeps its hashes.
    #[serde(default, skip_serializing_if = "is_false")]
    pub observe_phase: bool,
}

fn default_warmup_time() -> f64 {
    20.0
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl Default for Control {
    fn default() -> Self {
        Self { warmup_time: default_warmup_time(), observe_phase: false }
    }
}

/// The variants `slosh eval --sweep` runs (default, when `variants` is empty: docs/method.md §1's
/// frequencies 0.9, 1.1 and 1.3 Hz at the case's depth, then depths 0.15 and 0.25 m at its
/// frequency).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    #[serde(default)]
    pub variants: Vec<SweepVariant>,
}

impl Sweep {
    fn is_default(&self) -> bool {
        self.variants.is_empty()
    }
}

/// One variant of the sweep: the case with another excitation frequency, depth or reference
/// speed (each defaults to the case's own).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepVariant {
    /// Excitation frequency f_e (Hz).
    #[serde(default)]
    pub frequency: Option<f64>,
    /// Water depth d (m); only for a case without `fluid.blocks`.
    #[serde(default)]
    pub depth: Option<f64>,
    /// U_ref (m/s) for this variant alone, as `fluid.reference_speed` sets it for a case: for a
    /// variant whose water outruns 2 sqrt(g d).
    #[serde(default)]
    pub reference_speed: Option<f64>,
}

// ---------------------------------------------------------------------------------------------
// Errors

/// Why a case could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// Malformed TOML, an unknown key or a value of the wrong type. `message` is toml/serde's own
    /// (it names the key, the expected type and the line); `path` is the file, when there is one.
    #[error("{}", parse_message(path.as_deref(), message))]
    Parse { path: Option<PathBuf>, message: String },
    /// A value outside its allowed range: `field` is the dotted path (`fluid.blocks[1].y[0]`),
    /// `value` the value as written, `allowed` says what it must be.
    #[error("case field `{field}` = {value} is out of range: {allowed}")]
    Range { field: String, value: String, allowed: String },
    /// The case file could not be read.
    #[error("cannot read case file {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn parse_message(path: Option<&Path>, message: &str) -> String {
    match path {
        Some(path) => format!("case file {}: {message}", path.display()),
        None => format!("invalid case: {message}"),
    }
}

impl CaseError {
    fn range(
        field: impl Into<String>,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Range { field: field.into(), value: value.into(), allowed: allowed.into() }
    }
}

// ---------------------------------------------------------------------------------------------
// Loading

impl Case {
    /// Parses a case from TOML text and validates it ([`Case::validate`]).
    pub fn from_toml_str(s: &str) -> Result<Case, CaseError> {
        let case = parse_toml(s, None)?;
        case.validate()?;
        Ok(case)
    }

    /// Reads, parses and validates a case file. Parse errors name the file.
    pub fn load(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| CaseError::Io { path: path.to_path_buf(), source })?;
        let case = parse_toml(&text, Some(path))?;
        case.validate()?;
        Ok(case)
    }

    /// The case file at `path`; where no file is there and `path` is the name of a shipped case
    /// (`baseline`, `baseline_medium`, …, with or without `.toml`, see [`BUILTIN_CASES`]), that
    /// built-in case.
    pub fn load_or_builtin(path: &Path) -> Result<Case, CaseError> {
        if !path.exists() {
            let name = path.to_str().unwrap_or("");
            let stem = name.strip_suffix(".toml").unwrap_or(name);
            if let Some((_, text)) = BUILTIN_CASES.iter().find(|(n, _)| *n == stem) {
                return Case::from_toml_str(text);
            }
        }
        Case::load(path)
    }

    /// The built-in default case: the coarse baseline ([`DEFAULT_CASE_TOML`],
    /// `assets/cases/baseline_coarse.toml`).
    pub fn default_case() -> Case {
        Case::from_toml_str(DEFAULT_CASE_TOML)
            .expect("the built-in default case is valid (guarded by a unit test)")
    }

    /// A copy of this case at particle spacing `dp`. If the baffle's model thickness
    /// (`model_thickness`, else `thickness`) would be thinner than `2 dp`, the copy sets
    /// `model_thickness = 2 dp` (docs/method.md §2; the physical `thickness` is unchanged). A
    /// thickening already in the case is kept at finer `dp`.
    pub fn with_dp(&self, dp: f64) -> Case {
        let mut case = self.clone();
        case.resolution.dp = dp;
        if let Some(baffle) = &mut case.baffle {
            let model = baffle.model_thickness.unwrap_or(baffle.thickness);
            if model < 2.0 * dp {
                baffle.model_thickness = Some(2.0 * dp);
            }
        }
        case
    }

    /// Checks every number of the case: finite, inside its range, and consistent with the rest
    /// (water and probes inside the tank, the baffle at least `2 dp` thick, ...). The error names
    /// the first offending field by its dotted path and says what is allowed.
    /// U_ref (m/s): `fluid.reference_speed` where the case sets it, else the default 2 sqrt(g d).
    pub fn reference_speed(&self) -> f64 {
        self.fluid.reference_speed.unwrap_or_else(|| self.spec_reference_speed())
    }

    /// docs/method.md §3.2's U_ref = 2 sqrt(g d) (m/s).
    pub fn spec_reference_speed(&self) -> f64 {
        2.0 * (self.gravity.g.max(1e-6) * self.fluid.depth).sqrt()
    }

    pub fn validate(&self) -> Result<(), CaseError> {
        if self.name.trim().is_empty() {
            return Err(CaseError::range("name", "\"\"", "must not be empty"));
        }
        self.tank.validate()?;
        self.fluid.validate(&self.tank)?;
        self.resolution.validate(&self.tank)?;
        self.gravity.validate()?;
        self.excitation.validate(&self.tank)?;
        if let Some(baffle) = &self.baffle {
            baffle.validate(&self.tank, self.resolution.dp)?;
        }
        self.probes.validate(&self.tank)?;
        self.output.validate()?;
        self.control.validate()?;
        self.sweep.validate(self)
    }
}

fn parse_toml(s: &str, path: Option<&Path>) -> Result<Case, CaseError> {
    toml::from_str(s).map_err(|e: toml::de::Error| CaseError::Parse {
        path: path.map(Path::to_path_buf),
        message: e.to_string().trim_end().to_string(),
    })
}

mod effective;
pub use effective::EffectiveBaffle;
pub(crate) use effective::SPACING_SLACK;
mod validate;

#[cfg(test)]
mod tests;
