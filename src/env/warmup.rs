//! Warm-start states (docs/method.md §5): the uncontrolled run from rest to `control.warmup_time`
//! (20 s) with the baffle fixed, computed once per case and resolution and cached on disk.
//!
//! A cache file holds the full fluid state at the warm-start time, the advection-step count (the
//! clock), `η_b` (the largest `max(|η_l - d|, |η_r - d|)` of the warm-up run, the reward's offset)
//! and the warm-up's `η_mean` (last 10 periods). It is keyed by a hash of everything that changes
//! it: the case as the warm-up runs it (tank, water, resolution, gravity, excitation, baffle
//! geometry, gauges, warm-up time), [`PHYSICS_VERSION`] and [`FORMAT_VERSION`].
//!
//! File layout (little-endian):
//! ```text
//! magic "SLOSHWS\0" | format version u32 | physics version u32 | key u64 | payload length u64
//! | payload checksum u64 (FNV-1a) | payload
//! payload: case name (u32 length + UTF-8) | steps u64 | time f64 | η_b f64 | η_mean f64 (NaN =
//! none) | fluid count u64 | pos, vel (2 f32 each) | ρ, p, Dρ/Dt | force, prior force (2 f32)
//! | correction (4 f32: xx yx xy yy) | volume, one field after the other
//! ```
//! A file of another format or physics version, for another case, truncated or corrupted is
//! refused with a [`WarmStartError::Refused`] that names the file and the reason.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::analysis::{eta_mean, period_amplitudes};
use crate::case::{BaffleMode, Case};
use crate::math::{Mat2, Vec2};
use crate::simulate::ETA_MEAN_PERIODS;
use crate::sph::measure::free_surface_height;
use crate::sph::simulation::{GuardError, TankSimulation};
use crate::sph::state::FluidParticles;

/// Version of the solver's results as far as a stored state is concerned. Bump it whenever a
/// change in `src/sph` or `src/solid` changes what a warm-up computes: every cached state then
/// gets a new key and is recomputed.
pub const PHYSICS_VERSION: u32 = 1;
/// Version of the file layout above.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"SLOSHWS\0";
const HEADER_LEN: usize = 8 + 4 + 4 + 8 + 8 + 8;

/// Why a warm start could not be read, written or computed.
#[derive(Debug, thiserror::Error)]
pub enum WarmStartError {
    #[error("warm start {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file exists but cannot be used: `reason` says why.
    #[error("warm start {} refused: {reason}", path.display())]
    Refused { path: PathBuf, reason: String },
    #[error("warm-up of case {case} failed: {source}")]
    Guard {
        case: String,
        #[source]
        source: GuardError,
    },
}

/// A stored warm-start state.
#[derive(Debug, Clone)]
pub struct WarmStart {
    /// The cache key it was computed for ([`warmup_key`]).
    pub key: u64,
    /// Name of the case it was computed for.
    pub case_name: String,
    /// Advection steps from rest (the clock: `time = steps · Dt`).
    pub steps: u64,
    /// Simulated time of the state (s).
    pub time: f64,
    /// Largest `max(|η_l - d|, |η_r - d|)` of the warm-up run (m).
    pub eta_b: f64,
    /// `η_mean` of the warm-up run over its last 10 excitation periods (m); none when the run is
    /// shorter or the tank is not shaken.
    pub eta_mean: Option<f64>,
    pub fluid: FluidParticles,
}

/// The case as the warm-up runs it: the baffle, if any, held fixed (docs/method.md §5).
pub fn warmup_case(case: &Case) -> Case {
    let mut c = case.clone();
    if let Some(b) = c.baffle.as_mut() {
        b.mode = BaffleMode::Fixed;
    }
    c
}

/// The cache key of a case's warm start: a hash of the warm-up case without what cannot change
/// it (name, output settings, the sweep's variants, the extra probes, the fixed baffle's material
/// and gradient operator, whether the observation carries the excitation's phase),
/// with [`PHYSICS_VERSION`] and [`FORMAT_VERSION`].
pub fn warmup_key(case: &Case) -> u64 {
    let mut c = warmup_case(case);
    c.name = "warmup".into();
    c.output = Default::default();
    c.sweep = Default::default();
    c.probes.heights.clear();
    c.probes.velocity.clear();
    c.control.observe_phase = false;
    if let Some(b) = c.baffle.as_mut() {
        let defaults: crate::case::Baffle =
            toml::from_str("").expect("every baffle field has a default");
        b.youngs_modulus = defaults.youngs_modulus;
        b.density = defaults.density;
        b.poisson_ratio = defaults.poisson_ratio;
        b.gradient = defaults.gradient;
    }
    let text = toml::to_string(&c).expect("a case serializes to TOML");
    let mut bytes =
        format!("slosh warm start\nformat {FORMAT_VERSION}\nphysics {PHYSICS_VERSION}\n")
            .into_bytes();
    bytes.extend_from_slice(text.as_bytes());
    fnv1a64(&bytes)
}

/// Where the warm start of `case` lives in `cache_dir`.
pub fn cache_path(cache_dir: &Path, case: &Case) -> PathBuf {
    let name: String = case
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' })
        .collect();
    cache_dir.join(format!("warmup-{name}-{:016x}.bin", warmup_key(case)))
}

/// The cached file of `case` if there is one: its own [`cache_path`], else a file of another
/// case with the same key (`warmup-*-KEY.bin`: a case that differs only in what the warm-up does
/// not see, e.g. its name or the baffle's mode, shares the state).
pub fn find_cached(cache_dir: &Path, case: &Case) -> Option<PathBuf> {
    let own = cache_path(cache_dir, case);
    if own.exists() {
        return Some(own);
    }
    let suffix = format!("-{:016x}.bin", warmup_key(case));
    let mut found: Vec<PathBuf> = std::fs::read_dir(cache_dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("warmup-") && n.ends_with(&suffix))
        })
        .collect();
    found.sort();
    found.into_iter().next()
}

/// Runs the warm-up of `case` from rest: the baffle fixed, to `case.control.warmup_time`,
/// sampling the gauges every `case.output.interval`. Calls `progress(t)` after every sample.
pub fn compute(case: &Case, mut progress: impl FnMut(f64)) -> Result<WarmStart, WarmStartError> {
    let warm = warmup_case(case);
    let mut sim = TankSimulation::new(&warm);
    let (h, dp) = (sim.params.h, sim.params.dp);
    let (xl, xr) = (case.probes.left_gauge as f32, case.probes.right_gauge as f32);
    let d = case.fluid.depth;
    let t_end = case.control.warmup_time;
    let dt = sim.params.advection_dt as f64;
    let sample_every = super::tank::output_steps(case, dt);
    let (mut t, mut eta_l) = (Vec::new(), Vec::new());
    let mut eta_b = 0.0f64;
    loop {
        if sim.steps().is_multiple_of(sample_every) {
            let l = free_surface_height(&sim.fluid, xl, h, dp) as f64;
            let r = free_surface_height(&sim.fluid, xr, h, dp) as f64;
            eta_b = eta_b.max((l - d).abs()).max((r - d).abs());
            t.push(sim.time());
            eta_l.push(l);
            progress(sim.time());
        }
        if sim.time() + 0.5 * dt > t_end {
            break;
        }
        sim.step(None)
            .map_err(|source| WarmStartError::Guard { case: case.name.clone(), source })?;
    }
    let amplitudes = if case.excitation.amplitude > 0.0 {
        period_amplitudes(&t, &eta_l, 1.0 / case.excitation.frequency, 0.0)
    } else {
        Vec::new()
    };
    Ok(WarmStart {
        key: warmup_key(case),
        case_name: case.name.clone(),
        steps: sim.steps(),
        time: sim.time(),
        eta_b,
        eta_mean: eta_mean(&amplitudes, ETA_MEAN_PERIODS),
        fluid: sim.fluid,
    })
}

/// Reads the warm start of `case` from `cache_dir`, or computes and stores it when there is none
/// (calling `progress(t)` during the run). A file that is there but refused is an error: it is
/// never silently replaced (delete it or run `slosh warmup --force`).
pub fn load_or_compute(
    case: &Case,
    cache_dir: &Path,
    progress: impl FnMut(f64),
) -> Result<(WarmStart, PathBuf), WarmStartError> {
    let path = cache_path(cache_dir, case);
    if let Some(found) = find_cached(cache_dir, case) {
        return Ok((load(&found, case)?, found));
    }
    let warm = compute(case, progress)?;
    store(&path, &warm)?;
    Ok((warm, path))
}

/// Writes `warm` to `path` atomically (a temporary file renamed into place), so a killed run
/// never leaves a half-written state under the final name.
pub fn store(path: &Path, warm: &WarmStart) -> Result<(), WarmStartError> {
    let io = |source| WarmStartError::Io { path: path.to_path_buf(), source };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let bytes = encode(warm);
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    let mut file = std::fs::File::create(&tmp).map_err(io)?;
    file.write_all(&bytes).and_then(|_| file.sync_all()).map_err(io)?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads the warm start at `path` and checks it belongs to `case`: format and physics version,
/// key, length, checksum and particle count.
pub fn load(path: &Path, case: &Case) -> Result<WarmStart, WarmStartError> {
    let bytes = std::fs::read(path)
        .map_err(|source| WarmStartError::Io { path: path.to_path_buf(), source })?;
    let refuse = |reason: String| WarmStartError::Refused { path: path.to_path_buf(), reason };
    let warm = decode(&bytes, warmup_key(case)).map_err(refuse)?;
    let expected = TankSimulation::new(&warmup_case(case)).fluid.len();
    if warm.fluid.len() != expected {
        return Err(refuse(format!(
            "it holds {} fluid particles, the case has {expected}",
            warm.fluid.len()
        )));
    }
    Ok(warm)
}

/// FNV-1a, 64 bits: the cache key's hash and the payload checksum.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

fn encode(w: &WarmStart) -> Vec<u8> {
    let mut p = Vec::new();
    let name = w.case_name.as_bytes();
    p.extend_from_slice(&(name.len() as u32).to_le_bytes());
    p.extend_from_slice(name);
    p.extend_from_slice(&w.steps.to_le_bytes());
    p.extend_from_slice(&w.time.to_le_bytes());
    p.extend_from_slice(&w.eta_b.to_le_bytes());
    p.extend_from_slice(&w.eta_mean.unwrap_or(f64::NAN).to_le_bytes());
    let f = &w.fluid;
    p.extend_from_slice(&(f.len() as u64).to_le_bytes());
    let mut values: Vec<f32> = Vec::with_capacity(16 * f.len());
    let xy = |v: &Vec2| [v.x, v.y];
    values.extend(f.pos.iter().chain(&f.vel).flat_map(xy));
    values.extend(f.rho.iter().chain(&f.p).chain(&f.drho_dt));
    values.extend(f.force.iter().chain(&f.force_prior).flat_map(xy));
    values.extend(f.correction.iter().flat_map(|m| [m.xx, m.yx, m.xy, m.yy]));
    values.extend(&f.volume);
    p.extend(values.iter().flat_map(|v| v.to_le_bytes()));

    let mut out = Vec::with_capacity(HEADER_LEN + p.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&PHYSICS_VERSION.to_le_bytes());
    out.extend_from_slice(&w.key.to_le_bytes());
    out.extend_from_slice(&(p.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(&p).to_le_bytes());
    out.extend_from_slice(&p);
    out
}

/// A little-endian reader over a byte slice that reports running out as "truncated".
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let end = self.at + N;
        let chunk = self.bytes.get(self.at..end).ok_or_else(|| {
            format!(
                "truncated: the file ends at byte {} while reading byte {end}",
                self.bytes.len()
            )
        })?;
        self.at = end;
        Ok(chunk.try_into().expect("chunk of N bytes"))
    }
    fn u32(&mut self) -> Result<u32, String> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Result<u64, String> {
        self.take().map(u64::from_le_bytes)
    }
    fn f64(&mut self) -> Result<f64, String> {
        self.take().map(f64::from_le_bytes)
    }
    fn f32s(&mut self, n: usize) -> Result<Vec<f32>, String> {
        (0..n).map(|_| self.take().map(f32::from_le_bytes)).collect()
    }
    fn vec2s(&mut self, n: usize) -> Result<Vec<Vec2>, String> {
        let v = self.f32s(2 * n)?;
        Ok(v.chunks(2).map(|c| Vec2::new(c[0], c[1])).collect())
    }
}

fn decode(bytes: &[u8], expected_key: u64) -> Result<WarmStart, String> {
    let mut r = Reader { bytes, at: 0 };
    if r.take::<8>().ok().as_ref() != Some(MAGIC) {
        return Err("not a slosh warm-start file (its first bytes are not \"SLOSHWS\")".into());
    }
    let format = r.u32()?;
    if format != FORMAT_VERSION {
        return Err(format!(
            "it has file format version {format}, this build reads version {FORMAT_VERSION}"
        ));
    }
    let physics = r.u32()?;
    if physics != PHYSICS_VERSION {
        return Err(format!(
            "it was computed by physics version {physics}, this build is physics version \
             {PHYSICS_VERSION}; recompute it (slosh warmup --force)"
        ));
    }
    let key = r.u64()?;
    if key != expected_key {
        return Err(format!(
            "it was computed for another case or resolution (key {key:016x}, this case's key is \
             {expected_key:016x})"
        ));
    }
    let len = r.u64()?;
    let checksum = r.u64()?;
    let payload = &bytes[HEADER_LEN..];
    if (payload.len() as u64) < len {
        return Err(format!(
            "truncated: the header announces {len} bytes of state, the file holds {}",
            payload.len()
        ));
    }
    if payload.len() as u64 > len {
        return Err(format!(
            "{} bytes follow the {len} bytes of state the header announces",
            payload.len() as u64 - len
        ));
    }
    let actual = fnv1a64(payload);
    if actual != checksum {
        return Err(format!(
            "corrupted: the checksum of its contents is {actual:016x}, the header says \
             {checksum:016x}"
        ));
    }
    let mut r = Reader { bytes: payload, at: 0 };
    let name_len = r.u32()? as usize;
    let name_bytes = payload.get(r.at..r.at + name_len).ok_or("truncated case name")?;
    let case_name = String::from_utf8_lossy(name_bytes).into_owned();
    r.at += name_len;
    let steps = r.u64()?;
    let time = r.f64()?;
    let eta_b = r.f64()?;
    let eta_mean = Some(r.f64()?).filter(|v| !v.is_nan());
    let n = r.u64()? as usize;
    if n.checked_mul(4 * 16).is_none_or(|b| b > payload.len()) {
        return Err(format!("it claims {n} fluid particles, more than its size can hold"));
    }
    let pos = r.vec2s(n)?;
    let vel = r.vec2s(n)?;
    let rho = r.f32s(n)?;
    let p = r.f32s(n)?;
    let drho_dt = r.f32s(n)?;
    let force = r.vec2s(n)?;
    let force_prior = r.vec2s(n)?;
    let c = r.f32s(4 * n)?;
    let correction = c.chunks(4).map(|m| Mat2 { xx: m[0], yx: m[1], xy: m[2], yy: m[3] }).collect();
    let volume = r.f32s(n)?;
    if r.at != payload.len() {
        return Err(format!("{} unread bytes after the state", payload.len() - r.at));
    }
    let fluid =
        FluidParticles { pos, vel, rho, p, drho_dt, force, force_prior, correction, volume };
    Ok(WarmStart { key, case_name, steps, time, eta_b, eta_mean, fluid })
}
