//! Range checks of every case field: each error names the field's dotted path and what is
//! allowed.

use super::*;
// ---------------------------------------------------------------------------------------------
// Range checks

/// One end of an allowed range, optionally named after the field it comes from. Whether it is a
/// lower or an upper bound depends on where [`check`] gets it.
#[derive(Clone, Copy)]
struct Limit<'a> {
    value: f64,
    inclusive: bool,
    name: Option<&'a str>,
}

impl Limit<'_> {
    /// "1", or "tank.height (0.7)" when named.
    fn text(&self) -> String {
        match self.name {
            Some(name) => format!("{name} ({})", fmt_bound(self.value)),
            None => fmt_bound(self.value),
        }
    }
}

fn open(value: f64) -> Option<Limit<'static>> {
    Some(Limit { value, inclusive: false, name: None })
}

fn closed(value: f64) -> Option<Limit<'static>> {
    Some(Limit { value, inclusive: true, name: None })
}

/// The same bound, shown as `name (value)` in messages.
fn named<'a>(name: &'a str, limit: Option<Limit>) -> Option<Limit<'a>> {
    limit.map(|l| Limit { name: Some(name), ..l })
}

/// Checks that `value` is finite and within `lo` and `hi` (`None` leaves that side unbounded).
fn check(field: &str, value: f64, lo: Option<Limit>, hi: Option<Limit>) -> Result<(), CaseError> {
    let lo_op = |l: &Limit| if l.inclusive { "≥" } else { ">" };
    let hi_op = |l: &Limit| if l.inclusive { "≤" } else { "<" };
    let interval = match (&lo, &hi) {
        (Some(lo), Some(hi)) => Some(format!(
            "{}{}, {}{}",
            if lo.inclusive { "[" } else { "(" },
            fmt_bound(lo.value),
            fmt_bound(hi.value),
            if hi.inclusive { "]" } else { ")" }
        )),
        (Some(lo), None) => Some(format!("{} {}", lo_op(lo), lo.text())),
        (None, Some(hi)) => Some(format!("{} {}", hi_op(hi), hi.text())),
        (None, None) => None,
    };
    // A two-sided range (or a non-finite value) also shows the whole allowed range.
    let show_interval = (lo.is_some() && hi.is_some()) || !value.is_finite();
    let fail = |what: String| {
        let allowed = match &interval {
            Some(interval) if show_interval => format!("{what}; allowed: {interval}"),
            _ => what,
        };
        Err(CaseError::range(field, fmt_num(value), allowed))
    };
    if !value.is_finite() {
        return fail("must be a finite number".into());
    }
    if let Some(lo) = lo {
        if value < lo.value || (!lo.inclusive && value == lo.value) {
            return fail(format!("must be {} {}", lo_op(&lo), lo.text()));
        }
    }
    if let Some(hi) = hi {
        if value > hi.value || (!hi.inclusive && value == hi.value) {
            return fail(format!("must be {} {}", hi_op(&hi), hi.text()));
        }
    }
    Ok(())
}

/// A number as the user wrote it (shortest round-trip form; exponent form when very large or
/// very small).
fn fmt_num(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (x.abs() >= 1e7 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A derived number, rounded to `digits` significant digits to hide float noise.
pub(super) fn fmt_sig(x: f64, digits: usize) -> String {
    if !x.is_finite() || x == 0.0 {
        return fmt_num(x);
    }
    let rounded: f64 = format!("{x:.*e}", digits.saturating_sub(1)).parse().unwrap_or(x);
    fmt_num(rounded)
}

/// A bound in a message.
fn fmt_bound(x: f64) -> String {
    fmt_sig(x, 10)
}

fn fmt_pair(p: [f64; 2]) -> String {
    format!("[{}, {}]", fmt_num(p[0]), fmt_num(p[1]))
}

/// Relative slack for "at least 2 dp", so that `model_thickness = 2 dp` written in decimal passes.
const THICKNESS_SLACK: f64 = 1e-9;

const BAFFLE_WHY: &str = "the baffle must be at least 2 dp thick so the fluid on its two sides \
                          never interacts through it (docs/method.md §2)";

impl Tank {
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        check("tank.length", self.length, open(0.0), closed(100.0))?;
        check("tank.height", self.height, open(0.0), closed(100.0))?;
        if !(1..=8).contains(&self.wall_layers) {
            let value = self.wall_layers.to_string();
            return Err(CaseError::range("tank.wall_layers", value, "must be in 1..=8"));
        }
        Ok(())
    }
}

impl Fluid {
    pub(super) fn validate(&self, tank: &Tank) -> Result<(), CaseError> {
        let top = named("tank.height", open(tank.height));
        check("fluid.depth", self.depth, open(0.0), top)?;
        check("fluid.density", self.density, closed(1.0), closed(1e5))?;
        check("fluid.viscosity", self.viscosity, closed(0.0), closed(10.0))?;
        let factor = self.sound_speed_factor;
        check("fluid.sound_speed_factor", factor, closed(1.0), closed(100.0))?;
        if let Some(speed) = self.reference_speed {
            check("fluid.reference_speed", speed, open(0.0), closed(1000.0))?;
        }
        for (i, block) in self.blocks.iter().enumerate() {
            block.validate(&format!("fluid.blocks[{i}]"), tank)?;
        }
        Ok(())
    }
}

impl WaterBlock {
    pub(super) fn validate(&self, field: &str, tank: &Tank) -> Result<(), CaseError> {
        let right = named("tank.length", closed(tank.length));
        let top = named("tank.height", closed(tank.height));
        for (axis, extent, end) in [("x", self.x, right), ("y", self.y, top)] {
            for (k, &v) in extent.iter().enumerate() {
                check(&format!("{field}.{axis}[{k}]"), v, closed(0.0), end)?;
            }
            if extent[0] >= extent[1] {
                let allowed = format!("must have {axis}[0] < {axis}[1]");
                return Err(CaseError::range(format!("{field}.{axis}"), fmt_pair(extent), allowed));
            }
        }
        let name = format!("{field}.surface_amplitude");
        let amplitude = self.surface_amplitude;
        let height = self.y[1] - self.y[0];
        let below = named("-(y[1] - y[0])", open(-height));
        check(&name, amplitude, below, named("the block height y[1] - y[0]", open(height)))?;
        let room = tank.height - self.y[1];
        if amplitude.abs() > room {
            let allowed = format!(
                "|surface_amplitude| must be ≤ tank.height - y[1] ({}) so the crest stays inside \
                 the tank",
                fmt_bound(room)
            );
            return Err(CaseError::range(name, fmt_num(amplitude), allowed));
        }
        Ok(())
    }
}

impl Resolution {
    pub(super) fn validate(&self, tank: &Tank) -> Result<(), CaseError> {
        let max_dp = tank.length.min(tank.height) / 4.0;
        let max_dp = named("min(tank.length, tank.height)/4", closed(max_dp));
        check("resolution.dp", self.dp, open(0.0), max_dp)?;
        let ratio = self.smoothing_ratio;
        check("resolution.smoothing_ratio", ratio, closed(1.0), closed(2.0))
    }
}

impl Gravity {
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        check("gravity.g", self.g, closed(0.0), closed(100.0))?;
        check("gravity.ramp_time", self.ramp_time, closed(0.0), closed(1e3))
    }
}

impl Excitation {
    pub(super) fn validate(&self, tank: &Tank) -> Result<(), CaseError> {
        let half = named("tank.length/2", closed(tank.length / 2.0));
        check("excitation.amplitude", self.amplitude, closed(0.0), half)?;
        check("excitation.frequency", self.frequency, open(0.0), closed(100.0))?;
        check("excitation.ramp_time", self.ramp_time, closed(0.0), closed(1e3))
    }
}

impl Baffle {
    pub(super) fn validate(&self, tank: &Tank, dp: f64) -> Result<(), CaseError> {
        check("baffle.thickness", self.thickness, open(0.0), None)?;
        let two_dp = 2.0 * dp;
        let too_thin = |l: f64| l < two_dp * (1.0 - THICKNESS_SLACK);
        match self.model_thickness {
            Some(model) => {
                let field = "baffle.model_thickness";
                check(field, model, named("baffle.thickness", closed(self.thickness)), None)?;
                if too_thin(model) {
                    let allowed =
                        format!("must be ≥ 2 resolution.dp ({}): {BAFFLE_WHY}", fmt_bound(two_dp));
                    return Err(CaseError::range(field, fmt_num(model), allowed));
                }
            }
            None if too_thin(self.thickness) => {
                let value = format!("unset (baffle.thickness = {})", fmt_num(self.thickness));
                let allowed = format!(
                    "set `baffle.model_thickness` ≥ 2 dp ({}): {BAFFLE_WHY}; E and ρ_s are then \
                     scaled to keep the bending stiffness EI and the mass per height",
                    fmt_bound(two_dp)
                );
                return Err(CaseError::range("baffle.model_thickness", value, allowed));
            }
            None => {}
        }
        if let Some(solid_dp) = self.dp {
            self.validate_solid_spacing(solid_dp, dp)?;
        }
        let half = self.model_thickness.unwrap_or(self.thickness) / 2.0;
        let left = named("half the model thickness", open(half));
        let right = named("tank.length - half the model thickness", open(tank.length - half));
        check("baffle.x_center", self.x_center, left, right)?;
        let top = named("tank.height", closed(tank.height));
        check("baffle.height", self.height, open(0.0), top)?;
        let base_top = named("baffle.height", open(self.height));
        check("baffle.base_height", self.base_height, closed(0.0), base_top)?;
        check("baffle.youngs_modulus", self.youngs_modulus, open(0.0), closed(1e12))?;
        check("baffle.density", self.density, open(0.0), closed(1e5))?;
        check("baffle.poisson_ratio", self.poisson_ratio, closed(0.0), open(0.5))
    }

    /// `baffle.dp`: positive, not coarser than the fluid, and a whole number (≥ 2) of it across
    /// the model thickness.
    fn validate_solid_spacing(&self, solid_dp: f64, fluid_dp: f64) -> Result<(), CaseError> {
        let field = "baffle.dp";
        check(field, solid_dp, open(0.0), named("resolution.dp", closed(fluid_dp)))?;
        let thickness = self.effective().thickness;
        let across = thickness / solid_dp;
        let whole = across.round();
        if whole < 2.0 || (across - whole).abs() > SPACING_SLACK * whole {
            let allowed = format!(
                "must divide the model thickness ({} m) into a whole number of at least 2 \
                 particles across (it gives {}); the default, unset, is 4 across",
                fmt_bound(thickness),
                fmt_sig(across, 6)
            );
            return Err(CaseError::range(field, fmt_num(solid_dp), allowed));
        }
        Ok(())
    }
}

impl Probes {
    pub(super) fn validate(&self, tank: &Tank) -> Result<(), CaseError> {
        let right = named("tank.length", closed(tank.length));
        check("probes.left_gauge", self.left_gauge, closed(0.0), right)?;
        check("probes.right_gauge", self.right_gauge, closed(0.0), right)?;
        for (i, &x) in self.heights.iter().enumerate() {
            check(&format!("probes.heights[{i}]"), x, closed(0.0), right)?;
        }
        let top = named("tank.height", closed(tank.height));
        for (i, &y) in self.deformation.iter().enumerate() {
            check(&format!("probes.deformation[{i}]"), y, closed(0.0), top)?;
        }
        for (i, &p) in self.velocity.iter().enumerate() {
            let [x, y] = p;
            if !(x > 0.0 && x < tank.length && y > 0.0 && y < tank.height) {
                let allowed = format!(
                    "must be {}inside the tank interior (0, {}) × (0, {})",
                    if x.is_finite() && y.is_finite() { "" } else { "finite and " },
                    fmt_bound(tank.length),
                    fmt_bound(tank.height)
                );
                return Err(CaseError::range(
                    format!("probes.velocity[{i}]"),
                    fmt_pair(p),
                    allowed,
                ));
            }
        }
        Ok(())
    }
}

impl Output {
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        check("output.interval", self.interval, open(0.0), closed(10.0))?;
        check("output.duration", self.duration, open(0.0), closed(1e5))
    }
}

impl Control {
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        check("control.warmup_time", self.warmup_time, open(0.0), closed(1e4))
    }
}

impl Sweep {
    pub(super) fn validate(&self, case: &Case) -> Result<(), CaseError> {
        for (i, v) in self.variants.iter().enumerate() {
            let field = |name: &str| format!("sweep.variants[{i}].{name}");
            if let Some(f) = v.frequency {
                check(&field("frequency"), f, open(0.0), closed(100.0))?;
            }
            if let Some(d) = v.depth {
                check(&field("depth"), d, open(0.0), named("tank.height", open(case.tank.height)))?;
                if !case.fluid.blocks.is_empty() && d != case.fluid.depth {
                    let allowed = "must be fluid.depth: the case sets fluid.blocks";
                    return Err(CaseError::range(field("depth"), fmt_num(d), allowed));
                }
            }
            if let Some(speed) = v.reference_speed {
                check(&field("reference_speed"), speed, open(0.0), closed(1000.0))?;
            }
        }
        Ok(())
    }
}
