//! Error metrics of a simulated time series against tabulated reference points.

/// Linear interpolation of `series` (abscissae ascending) at `x`; `None` outside its range.
pub fn interpolate(series: &[(f64, f64)], x: f64) -> Option<f64> {
    let i = series.partition_point(|p| p.0 < x);
    if i == 0 {
        return (series.first()?.0 == x).then(|| series[0].1);
    }
    let (a, b) = (series[i - 1], *series.get(i)?);
    let w = if b.0 > a.0 {
        (x - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    Some(a.1 + w * (b.1 - a.1))
}

/// RMS relative error of `simulated` against `reference` at the reference abscissae shifted by
/// `shift` (the simulation read at `x - shift`), over the points the simulation covers. Before
/// its first sample the simulation is taken as at rest (the column before the gate opens).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    pub rms_relative: f64,
    pub shift: f64,
    pub points: usize,
}

pub fn rms_relative_error(simulated: &[(f64, f64)], reference: &[(f64, f64)], shift: f64) -> Fit {
    let (sum, n) = reference
        .iter()
        .filter_map(|&(x, y)| {
            let start = simulated.first()?.0;
            let s = interpolate(simulated, (x - shift).max(start))?;
            (y != 0.0).then(|| ((s - y) / y).powi(2))
        })
        .fold((0.0, 0usize), |(s, n), e| (s + e, n + 1));
    Fit {
        rms_relative: if n > 0 {
            (sum / n as f64).sqrt()
        } else {
            f64::NAN
        },
        shift,
        points: n,
    }
}

/// The time shift in `[-max_shift, max_shift]` (the gate-release offset) that minimises the
/// RMS relative error, found on a fine grid (the error is not smooth in the shift), using only
/// fits that keep every point of the unshifted comparison.
pub fn best_shift(simulated: &[(f64, f64)], reference: &[(f64, f64)], max_shift: f64) -> Fit {
    let unshifted = rms_relative_error(simulated, reference, 0.0);
    let steps = 400;
    (0..=steps)
        .map(|k| -max_shift + 2.0 * max_shift * k as f64 / steps as f64)
        .map(|s| rms_relative_error(simulated, reference, s))
        .filter(|f| f.points == unshifted.points && f.rms_relative.is_finite())
        .min_by(|a, b| a.rms_relative.total_cmp(&b.rms_relative))
        .unwrap_or(unshifted)
}

/// Relative L2 and Linf norms of `values - exact`.
pub fn relative_norms(values: &[f64], exact: &[f64]) -> (f64, f64) {
    let (mut diff2, mut norm2, mut diff_max, mut norm_max) = (0.0, 0.0, 0.0f64, 0.0f64);
    for (v, e) in values.iter().zip(exact) {
        diff2 += (v - e).powi(2);
        norm2 += e * e;
        diff_max = diff_max.max((v - e).abs());
        norm_max = norm_max.max(e.abs());
    }
    (
        (diff2 / norm2.max(f64::MIN_POSITIVE)).sqrt(),
        diff_max / norm_max.max(f64::MIN_POSITIVE),
    )
}
