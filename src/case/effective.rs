//! The baffle as the model builds it (docs/method.md §2): its model thickness with the stiffness
//! and mass per height kept, and its solid particle spacing, with their one-line summaries.

use std::fmt;

use super::validate::fmt_sig;
use super::{Baffle, BaffleMode};

/// Solid particles across the model thickness where the case does not set `baffle.dp`: the
/// paper's `dp_s = l/4`.
const DEFAULT_ACROSS: f64 = 4.0;

/// Relative slack for "a whole number of spacings", so that a spacing written in decimal passes.
pub(crate) const SPACING_SLACK: f64 = 1e-6;

/// The baffle as the model builds it: thickened to `model_thickness` when the case asks, with
/// `E` and `ρ_s` scaled to keep the bending stiffness `EI` and the mass per height (docs/method.md
/// §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffectiveBaffle {
    /// Model thickness l_eq (m).
    pub thickness: f64,
    /// E_eq = E (l/l_eq)³ (Pa).
    pub youngs_modulus: f64,
    /// ρ_eq = ρ_s l/l_eq (kg/m³).
    pub density: f64,
    /// Whether l_eq > l.
    pub thickened: bool,
}

impl Baffle {
    /// Whether the baffle deforms under the fluid load (moving elastic or active strain).
    pub fn is_elastic(&self) -> bool {
        matches!(self.mode, BaffleMode::MovingElastic | BaffleMode::ActiveStrain)
    }

    /// The solid's particles across the model thickness at fluid spacing `fluid_dp`: the
    /// thickness over `dp` where the case sets it, else 4, or more where the fluid is finer
    /// than a quarter of the thickness (the solid is never coarser than the fluid that it
    /// bounds).
    pub fn particles_across(&self, fluid_dp: f64) -> u32 {
        let thickness = self.effective().thickness;
        let n = match self.dp {
            Some(dp) => (thickness / dp).round(),
            None => (thickness / fluid_dp * (1.0 - SPACING_SLACK)).ceil().max(DEFAULT_ACROSS),
        };
        n.max(1.0) as u32
    }

    /// The solid's particle spacing dp_s (m) at fluid spacing `fluid_dp`: the model thickness
    /// over [`Baffle::particles_across`] (README, "The baffle's own particle spacing").
    pub fn solid_spacing(&self, fluid_dp: f64) -> f64 {
        self.effective().thickness / self.particles_across(fluid_dp) as f64
    }

    /// One line for the user on the solid's lattice at fluid spacing `fluid_dp`, e.g. "baffle
    /// particles: 4 across, dp_s = 2.5 mm (the fluid's dp = 5.0 mm)".
    pub fn spacing_summary(&self, fluid_dp: f64) -> String {
        format!(
            "baffle particles: {} across, dp_s = {} mm (the fluid's dp = {} mm)",
            self.particles_across(fluid_dp),
            fmt_mm(self.solid_spacing(fluid_dp)),
            fmt_mm(fluid_dp)
        )
    }

    /// The thickness, Young's modulus and density the model uses (docs/method.md §2):
    /// `l_eq = model_thickness` (default `thickness`), `E_eq = E (l/l_eq)³`, `ρ_eq = ρ_s l/l_eq`.
    pub fn effective(&self) -> EffectiveBaffle {
        let model = self.model_thickness.unwrap_or(self.thickness);
        let ratio = self.thickness / model;
        EffectiveBaffle {
            thickness: model,
            youngs_modulus: self.youngs_modulus * ratio.powi(3),
            density: self.density * ratio,
            thickened: model > self.thickness,
        }
    }

    /// One line for the user, naming the physical and the model thickness, e.g. "baffle thickened
    /// from 6.0 mm to 10.0 mm (docs/method.md §2): E_eq = 6.48 MPa, ρ_eq = 750 kg/m³ keep EI and
    /// mass per height" or "baffle thickness 6.0 mm as built (E = 30 MPa, ρ_s = 1250 kg/m³)".
    pub fn summary(&self) -> String {
        let eff = self.effective();
        if eff.thickened {
            format!(
                "baffle thickened from {} mm to {} mm (docs/method.md §2): E_eq = {}, ρ_eq = {} kg/m³ keep EI \
                 and mass per height",
                fmt_mm(self.thickness),
                fmt_mm(eff.thickness),
                fmt_pascal(eff.youngs_modulus),
                fmt_sig(eff.density, 4)
            )
        } else {
            eff.to_string()
        }
    }
}

impl fmt::Display for EffectiveBaffle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.thickened {
            write!(
                f,
                "baffle thickened to {} mm (docs/method.md §2): E_eq = {}, ρ_eq = {} kg/m³ keep EI and mass \
                 per height",
                fmt_mm(self.thickness),
                fmt_pascal(self.youngs_modulus),
                fmt_sig(self.density, 4)
            )
        } else {
            write!(
                f,
                "baffle thickness {} mm as built (E = {}, ρ_s = {} kg/m³)",
                fmt_mm(self.thickness),
                fmt_pascal(self.youngs_modulus),
                fmt_sig(self.density, 4)
            )
        }
    }
}

/// Metres as millimetres: "6.0", "1.5", or more digits when one decimal is not exact.
fn fmt_mm(metres: f64) -> String {
    let mm = metres * 1e3;
    if ((mm * 10.0).round() - mm * 10.0).abs() < 1e-6 {
        format!("{mm:.1}")
    } else {
        fmt_sig(mm, 4)
    }
}

/// A pressure or modulus in the unit that suits it: "6.48 MPa", "2 GPa".
fn fmt_pascal(pa: f64) -> String {
    let (scale, unit) = match pa.abs() {
        x if x >= 1e9 => (1e9, "GPa"),
        x if x >= 1e6 => (1e6, "MPa"),
        x if x >= 1e3 => (1e3, "kPa"),
        _ => (1.0, "Pa"),
    };
    format!("{} {unit}", fmt_sig(pa / scale, 4))
}
