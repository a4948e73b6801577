//! Least-squares lines, medians and the departure of a curve from a line.

/// A least-squares line `y = intercept + slope x` with the standard deviation of its
/// residuals (same unit as `y`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Line {
    pub intercept: f64,
    pub slope: f64,
    pub sigma: f64,
}

impl Line {
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// The least-squares line through `(x[i], y[i])`; `None` with fewer than 3 points or a
/// constant `x`. Centred sums, so that large offsets (absolute times, absolute pressures)
/// cost no precision.
pub(crate) fn fit_line(x: &[f64], y: &[f64]) -> Option<Line> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for i in 0..n {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
    }
    if sxx <= 0.0 || !sxx.is_finite() {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss: f64 = (0..n)
        .map(|i| (y[i] - intercept - slope * x[i]).powi(2))
        .sum();
    Some(Line {
        intercept,
        slope,
        sigma: (ss / (nf - 2.0)).sqrt(),
    })
}

/// The median of `v` (sorted in place); NaN for an empty slice.
pub(crate) fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Which side of the line a departure is looked for on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// The curve falls below the line (a pressurisation that slows down).
    Below,
    /// The curve rises above the line (a decline that slows down).
    Above,
}

/// Where `y` departs from `line` on `side`, within `range`; `None` if it does not.
///
/// Detection: the first run of `sustain` consecutive samples beyond the line by more than
/// `tol` after which the curve never comes back across the line itself before the end of
/// `range` (a transient the curve recovers from, such as the dip of a rate change or a
/// pump stroke, is not a departure: a leak-off, a reopening or a closure is permanent).
/// Returned: the first sample of that run. A smooth departure exceeds `tol` only some
/// samples after it begins, so the pick lags a curved departure (for a parabola `c tau^2`
/// by `sqrt(tol / c)`). The pick is not walked back towards the line: a fitted line's
/// slight bias would make such a walk run far back into the linear part.
pub(crate) fn first_departure(
    x: &[f64],
    y: &[f64],
    line: &Line,
    range: std::ops::Range<usize>,
    tol: f64,
    side: Side,
    sustain: usize,
) -> Option<usize> {
    let sustain = sustain.max(1);
    // Signed deviation, positive on the side looked for.
    let dev = |i: usize| {
        let d = y[i] - line.at(x[i]);
        match side {
            Side::Below => -d,
            Side::Above => d,
        }
    };
    // crossed[i]: the curve comes back across the line at or after i (within range).
    let end = range.end;
    let mut back_after = vec![false; end.saturating_sub(range.start) + 1];
    for i in range.clone().rev() {
        back_after[i - range.start] = dev(i) < 0.0 || back_after[i + 1 - range.start];
    }
    let mut run = 0usize;
    for i in range.clone() {
        if dev(i) > tol {
            run += 1;
            if run >= sustain && !back_after[i + 1 - range.start] {
                return Some(i + 1 - run);
            }
        } else {
            run = 0;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_recovers_exact_data() {
        let x: Vec<f64> = (0..20).map(|i| 1e3 + i as f64).collect();
        let y: Vec<f64> = x.iter().map(|x| 2e7 - 3.5 * x).collect();
        let l = fit_line(&x, &y).unwrap();
        assert!((l.slope + 3.5).abs() < 1e-9 && (l.intercept - 2e7).abs() < 1e-5);
        assert!(l.sigma < 1e-6);
        assert!(fit_line(&x[..2], &y[..2]).is_none());
        assert!(fit_line(&[1.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0]).is_none());
    }

    #[test]
    fn median_and_departure() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        let x: Vec<f64> = (0..30).map(f64::from).collect();
        // On the line y = x up to 14, then 1 below; one isolated dip at 5 and a dip of
        // 4 samples at 8..12 that comes back above the line.
        let mut y: Vec<f64> = x
            .iter()
            .map(|&x| if x < 15.0 { x } else { x - 1.0 })
            .collect();
        y[5] -= 2.0;
        for v in &mut y[8..12] {
            *v -= 2.0;
        }
        y[12] += 0.1;
        let line = Line {
            intercept: 0.0,
            slope: 1.0,
            sigma: 0.0,
        };
        assert_eq!(
            first_departure(&x, &y, &line, 0..30, 0.5, Side::Below, 3),
            Some(15)
        );
        assert_eq!(
            first_departure(&x, &y, &line, 0..30, 0.5, Side::Below, 1),
            Some(15)
        );
        assert_eq!(
            first_departure(&x, &y, &line, 0..30, 0.5, Side::Above, 3),
            None
        );
        // Cut before the recovery at 12, the dip at 8 is a departure.
        assert_eq!(
            first_departure(&x, &y, &line, 0..12, 0.5, Side::Below, 3),
            Some(8)
        );
    }
}
