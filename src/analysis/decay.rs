//! The free decay of a record: its damped frequency and damping ratio, fitted from its extrema.

use std::f64::consts::PI;

use serde::Serialize;

/// A damped oscillation fitted to a record: `x ≈ c + A e^{-ζ ω_n t} cos(ω_d t + φ)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decay {
    /// Damped frequency f_d (Hz).
    pub damped_frequency_hz: f64,
    /// Undamped natural frequency f_n = f_d / sqrt(1 - ζ²) (Hz).
    pub natural_frequency_hz: f64,
    /// Damping ratio ζ (dimensionless; negative for a growing record).
    pub damping_ratio: f64,
    /// Full cycles the fit used (half the extrema).
    pub cycles: usize,
    /// Half the crest-to-trough height of the first and the last pair of extrema (the signal's
    /// unit).
    pub first_amplitude: f64,
    pub last_amplitude: f64,
}

/// Fits a freely ringing-down oscillation to `x(t)`, whatever its still level `c`.
///
/// The record is cut into lobes where `x - mean(x)` changes sign, with a dead band of a tenth of
/// its largest excursion so that noise near a crossing does not cut a lobe in two; each lobe's
/// extremum (crest or trough) is taken. A damped cosine's extrema are evenly spaced by half the
/// damped period, so `T_d / 2` is the least-squares slope of the extremum times against their
/// index (the record's mean, which a decaying record shifts, does not enter). Each pair of
/// neighbouring extrema gives an amplitude, half its crest-to-trough height, and the decay rate
/// `σ = ζ ω_n` is the least-squares slope of its logarithm against the pair's mid-time;
/// `ζ = σ / sqrt(σ² + ω_d²)`. `None` with fewer than 3 full cycles (6 extrema).
pub fn fit_decay(t: &[f64], x: &[f64]) -> Option<Decay> {
    assert_eq!(t.len(), x.len(), "fit_decay: t and x lengths differ");
    if t.len() < 2 || x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let band = 0.1 * x.iter().fold(0.0f64, |m, v| m.max((v - mean).abs()));
    // Extrema of the lobes: (time, value), alternating crest and trough.
    let mut extrema: Vec<(f64, f64)> = Vec::new();
    let mut lobe: Option<(bool, usize)> = None; // (crest?, index of the extremum so far)
    for (i, &v) in x.iter().enumerate() {
        let above = v - mean > band;
        let below = v - mean < -band;
        match lobe {
            Some((crest, k)) if (crest && below) || (!crest && above) => {
                extrema.push((t[k], x[k]));
                lobe = Some((!crest, i));
            }
            Some((crest, k)) if (crest && v > x[k]) || (!crest && v < x[k]) => {
                lobe = Some((crest, i));
            }
            Some(_) => {}
            None if above || below => lobe = Some((above, i)),
            None => {}
        }
    }
    // The first lobe may be cut by the record's start and the last is still open: drop both.
    if extrema.len() < 7 {
        return None;
    }
    let extrema = &extrema[1..];
    let slope = |points: &[(f64, f64)]| {
        let n = points.len() as f64;
        let (mx, my) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
        let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(sxy, sxx), p| {
            (sxy + (p.0 - mx) * (p.1 - my), sxx + (p.0 - mx).powi(2))
        });
        sxy / sxx
    };
    let times: Vec<(f64, f64)> = extrema.iter().enumerate().map(|(k, e)| (k as f64, e.0)).collect();
    let period = 2.0 * slope(&times);
    let pairs: Vec<(f64, f64)> = extrema
        .windows(2)
        .map(|w| (0.5 * (w[0].0 + w[1].0), 0.5 * (w[0].1 - w[1].1).abs()))
        .collect();
    if pairs.iter().any(|p| p.1 <= 0.0) {
        return None;
    }
    let log: Vec<(f64, f64)> = pairs.iter().map(|p| (p.0, p.1.ln())).collect();
    let sigma = -slope(&log);
    let omega_d = 2.0 * PI / period;
    let zeta = sigma / sigma.hypot(omega_d);
    Some(Decay {
        damped_frequency_hz: 1.0 / period,
        natural_frequency_hz: 1.0 / period / (1.0 - zeta * zeta).sqrt(),
        damping_ratio: zeta,
        cycles: extrema.len() / 2,
        first_amplitude: pairs[0].1,
        last_amplitude: pairs[pairs.len() - 1].1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::tests::{rel, sampled};

    #[test]
    fn a_damped_cosine_gives_back_its_frequency_and_damping_ratio() {
        for zeta in [0.005, 0.02, 0.08] {
            let wn = 2.0 * PI * 1.15;
            let wd = wn * (1.0f64 - zeta * zeta).sqrt();
            let (t, x) = sampled(200.0, 10.0, |t| {
                0.2 + 0.01 * (-zeta * wn * t).exp() * (wd * t + 0.4).cos()
            });
            let d = fit_decay(&t, &x).unwrap();
            assert!(rel(d.damped_frequency_hz, wd / (2.0 * PI)) < 2e-3, "{d:?}");
            assert!(rel(d.natural_frequency_hz, 1.15) < 2e-3, "{d:?}");
            assert!(rel(d.damping_ratio, zeta) < 0.05, "{zeta}: {d:?}");
            // The dead band (a tenth of the first excursion) ends the count once the decay
            // passes it: after about 4 cycles at ζ = 0.08.
            let cycles = if zeta < 0.05 { 9 } else { 3 };
            assert!(d.cycles >= cycles && d.last_amplitude < d.first_amplitude, "{d:?}");
        }
        // Noise of a twentieth of the amplitude (a particle-level gauge) changes little.
        let noise = |t: f64| 5e-4 * ((t * 1e3).sin() * 43758.5453).fract();
        let (wn, zeta) = (2.0 * PI * 1.15, 0.01);
        let (t, x) = sampled(200.0, 8.0, |t| {
            0.2 + 0.01 * (-zeta * wn * t).exp() * (wn * t).cos() + noise(t)
        });
        let d = fit_decay(&t, &x).unwrap();
        assert!(rel(d.damped_frequency_hz, 1.15) < 5e-3, "{d:?}");
        assert!((d.damping_ratio - zeta).abs() < 0.003, "{d:?}");
        let (t, x) = sampled(100.0, 2.0, |t| (2.0 * PI * 1.1 * t).sin());
        assert!(fit_decay(&t, &x).is_none(), "two cycles are too few");
    }
}
