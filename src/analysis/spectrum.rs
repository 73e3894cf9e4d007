//! Spectra of a record: the dominant frequency, the largest peaks and a report at the record's
//! own resolution (resampled to a uniform grid, Hann window, zero-padded FFT).

use std::cmp::Ordering;
use std::f64::consts::PI;

use serde::Serialize;

/// A magnitude spectrum at the record's own resolution, for a report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectrumReport {
    /// The record's duration (s).
    pub record_s: f64,
    /// Frequency resolution 1 / record (Hz): components closer than this are not told apart.
    pub resolution_hz: f64,
    /// Bin frequencies from `resolution_hz` up to the largest asked for (Hz).
    pub frequency_hz: Vec<f64>,
    /// Magnitude at each bin relative to the largest one (Hann window, mean removed).
    pub magnitude_relative: Vec<f64>,
}

/// The spectrum of `x` (taken as in [`dominant_frequency`]; its zero-padded bins interpolated at
/// the multiples of 1 / record) from 1 / record up to `max_hz`. `None` where
/// [`dominant_frequency`] gives `None`.
pub fn spectrum(t: &[f64], x: &[f64], max_hz: f64) -> Option<SpectrumReport> {
    assert_eq!(t.len(), x.len(), "spectrum: t and x lengths differ");
    let spectrum = Spectrum::of(t, x)?;
    let record = t[t.len() - 1] - t[0];
    let resolution = 1.0 / record;
    // Magnitude at frequency f, linear between the padded spectrum's bins.
    let at = |f: f64| {
        let k = f * spectrum.span;
        let k0 = (k.floor() as usize).min(spectrum.mag.len() - 2);
        let s = k - k0 as f64;
        spectrum.mag[k0] * (1.0 - s) + spectrum.mag[k0 + 1] * s
    };
    let bins = (max_hz / resolution).floor() as usize;
    let frequency_hz: Vec<f64> = (1..=bins).map(|k| k as f64 * resolution).collect();
    let magnitude: Vec<f64> = frequency_hz.iter().map(|&f| at(f)).collect();
    let largest = magnitude.iter().copied().fold(0.0f64, f64::max);
    let magnitude_relative = magnitude.iter().map(|m| m / largest).collect();
    Some(SpectrumReport {
        record_s: record,
        resolution_hz: resolution,
        frequency_hz,
        magnitude_relative,
    })
}

/// Frequency (Hz) of the largest spectral peak of `x`, excluding DC.
///
/// Non-uniform samples are first resampled linearly onto a uniform grid with the same number of
/// points; the mean is removed, a Hann window applied, the record zero-padded to a power of two
/// of at least four times its length, and the peak bin refined by a parabola through the log
/// magnitudes of it and its neighbours. `None` for fewer than 4 samples, times that are not
/// strictly increasing, non-finite values, or a constant signal.
pub fn dominant_frequency(t: &[f64], x: &[f64]) -> Option<f64> {
    assert_eq!(t.len(), x.len(), "dominant_frequency: t and x lengths differ");
    let spectrum = Spectrum::of(t, x)?;
    let (k, _) = spectrum.mag.iter().enumerate().skip(1).max_by(|a, b| a.1.total_cmp(b.1))?;
    Some(spectrum.refined_frequency(k))
}

/// A local maximum of a signal's spectrum (see [`spectral_peaks`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectralPeak {
    /// Frequency (Hz), refined as in [`dominant_frequency`].
    pub frequency_hz: f64,
    /// Magnitude relative to the largest peak (1 for the largest).
    pub relative_amplitude: f64,
}

/// The `count` largest local maxima of the spectrum of `x` (DC excluded, the spectrum taken as in
/// [`dominant_frequency`]) whose magnitude is at least `min_relative` times the largest one,
/// largest first. A sinusoid's relative amplitude is its amplitude relative to the largest one's;
/// the Hann window's side lobes stay below 0.03, so a `min_relative` above that lists only real
/// components. Empty where [`dominant_frequency`] gives `None`.
pub fn spectral_peaks(t: &[f64], x: &[f64], count: usize, min_relative: f64) -> Vec<SpectralPeak> {
    assert_eq!(t.len(), x.len(), "spectral_peaks: t and x lengths differ");
    let Some(spectrum) = Spectrum::of(t, x) else {
        return Vec::new();
    };
    let mag = &spectrum.mag;
    let mut peaks: Vec<usize> =
        (1..mag.len() - 1).filter(|&k| mag[k] > mag[k - 1] && mag[k] >= mag[k + 1]).collect();
    peaks.sort_by(|&a, &b| mag[b].total_cmp(&mag[a]));
    let Some(&largest) = peaks.first() else {
        return Vec::new();
    };
    peaks
        .into_iter()
        .take_while(|&k| mag[k] >= min_relative * mag[largest])
        .take(count)
        .map(|k| SpectralPeak {
            frequency_hz: spectrum.refined_frequency(k),
            relative_amplitude: mag[k] / mag[largest],
        })
        .collect()
}

/// Magnitude spectrum of a windowed, zero-padded record (bins 0 ..= size/2).
struct Spectrum {
    mag: Vec<f64>,
    /// The padded record's duration (s): bin k is at k / span Hz.
    span: f64,
}

impl Spectrum {
    fn of(t: &[f64], x: &[f64]) -> Option<Self> {
        let n = t.len();
        if n < 4
            || t.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(Ordering::Greater))
            || x.iter().any(|v| !v.is_finite())
        {
            return None;
        }
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        if !dt.is_finite() {
            return None;
        }
        let uniform = t.windows(2).all(|w| (w[1] - w[0] - dt).abs() <= 1e-6 * dt);
        let mut y = if uniform { x.to_vec() } else { resample_uniform(t, x, n) };

        let mean = y.iter().sum::<f64>() / n as f64;
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let spread = y.iter().fold(0.0f64, |m, v| m.max((v - mean).abs()));
        if spread <= 1e-12 * scale {
            return None;
        }
        for (i, v) in y.iter_mut().enumerate() {
            let hann = 0.5 - 0.5 * (2.0 * PI * i as f64 / (n - 1) as f64).cos();
            *v = (*v - mean) * hann;
        }

        let size = (4 * n).next_power_of_two();
        y.resize(size, 0.0);
        let mut im = vec![0.0; size];
        fft(&mut y, &mut im);
        let mag = (0..=size / 2).map(|k| y[k].hypot(im[k])).collect();
        Some(Self { mag, span: size as f64 * dt })
    }

    /// Frequency of bin `k` refined by a parabola through the log magnitudes of it and its
    /// neighbours.
    fn refined_frequency(&self, k: usize) -> f64 {
        let mag = &self.mag;
        let mut delta = 0.0;
        if k >= 1 && k + 1 < mag.len() {
            let ln = |m: f64| m.max(f64::MIN_POSITIVE).ln();
            let (a, b, c) = (ln(mag[k - 1]), ln(mag[k]), ln(mag[k + 1]));
            let curvature = a - 2.0 * b + c;
            if curvature < 0.0 {
                delta = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
            }
        }
        (k as f64 + delta) / self.span
    }
}

/// Linear interpolation of `(t, x)` onto `n` evenly spaced times from `t[0]` to the last time.
pub(super) fn resample_uniform(t: &[f64], x: &[f64], n: usize) -> Vec<f64> {
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let mut j = 0;
    (0..n)
        .map(|i| {
            let ti = t0 + (t1 - t0) * i as f64 / (n - 1) as f64;
            while j + 2 < t.len() && t[j + 1] < ti {
                j += 1;
            }
            let s = ((ti - t[j]) / (t[j + 1] - t[j])).clamp(0.0, 1.0);
            x[j] + s * (x[j + 1] - x[j])
        })
        .collect()
}

/// In-place iterative radix-2 decimation-in-time FFT, `X_k = Σ x_j e^{-2πi jk/N}`.
///
/// # Panics
/// If the lengths differ or are not a power of two.
pub(super) fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n, "fft needs equal power-of-two lengths");
    if n < 2 {
        return;
    }
    let shift = usize::BITS - n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> shift;
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let twiddles: Vec<(f64, f64)> = (0..n / 2)
        .map(|k| {
            let angle = -2.0 * PI * k as f64 / n as f64;
            (angle.cos(), angle.sin())
        })
        .collect();
    let mut len = 2;
    while len <= n {
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (wr, wi) = twiddles[k * stride];
                let (a, b) = (start + k, start + k + len / 2);
                let tr = wr * re[b] - wi * im[b];
                let ti = wr * im[b] + wi * re[b];
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len *= 2;
    }
}
