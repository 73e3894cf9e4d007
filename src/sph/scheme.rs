//! The constants of the scheme, each defined once (docs/method.md §3): the CPU passes read them
//! here, and the GPU's shaders get them as WGSL constants in front of their prelude
//! ([`wgsl_constants`]) or, scaled, in `Params`.

/// Weight threshold α of the kernel correction: `B = w Â⁻¹ + (1 - w) I` with
/// `w = det / (det + max(α - det, 0))` (docs/method.md §3.2).
pub const CORRECTION_ALPHA: f32 = 0.5;

/// The viscous term's regulariser, as a fraction of `h`: `r + 0.01 h` in its denominator
/// (docs/method.md §3.2, §3.4).
pub const VISCOUS_REGULARISER: f32 = 0.01;

/// The Riemann dissipation's limiter factor: `D(u) = ρ0 c0 u min(3 max(u, 0)/c0, 1)`
/// (docs/method.md §3.2).
pub const RIEMANN_LIMITER: f32 = 3.0;

/// The CFL numbers of the fixed steps (docs/method.md §3.6): advection `Dt = 0.25 h / U`,
/// acoustic `dt = 0.6 h / (c0 + U)`, solid `dt_s = 0.6 h_s / (c_s + U)` with the linear
/// gradient and `0.3 h_s / (c_s + U)` with the quadratic one (`SolidGradient`): the dry
/// baffle of the default case holds at 0.4 and blows up at 0.5 with the quadratic weights, and
/// 0.3 keeps a margin under the fluid's load.
pub const ADVECTION_CFL: f32 = 0.25;
pub const ACOUSTIC_CFL: f32 = 0.6;
pub const SOLID_CFL: f32 = 0.6;
pub const SOLID_CFL_QUADRATIC: f32 = 0.3;

/// The constants the shaders use directly, as WGSL declarations (each f32 written so that it
/// parses back to the same value).
pub fn wgsl_constants() -> String {
    [("CORRECTION_ALPHA", CORRECTION_ALPHA), ("RIEMANN_LIMITER", RIEMANN_LIMITER)]
        .iter()
        .map(|(name, value)| format!("const {name}: f32 = {value:?};\n"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wgsl_constants_parse_back_to_the_same_values() {
        let text = wgsl_constants();
        for (name, value) in [("CORRECTION_ALPHA", CORRECTION_ALPHA), ("RIEMANN_LIMITER", 3.0)] {
            let line = text.lines().find(|l| l.contains(name)).expect("declared");
            let literal = line.trim_end_matches(';').rsplit(' ').next().unwrap();
            assert_eq!(literal.parse::<f32>().unwrap(), value, "{line}");
        }
    }
}
