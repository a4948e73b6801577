//! Features of a record that the picks do not expect, reported beside them rather than
//! hidden: a cycle's peak after its shut-in, a pressure that rises during a shut-in, a record
//! without any shut-in, and gaps in time. (Time that does not increase is an error of
//! [`crate::Record::validate`], not an oddity.)

use serde::{Deserialize, Serialize};

use crate::cycles::Cycle;
use crate::fit::median;
use crate::interpret::{CycleSummary, Options};
use crate::Record;

/// A time step longer than this many times the record's median step is a gap. 10: far
/// beyond the jitter of a logger's clock, short of the pause of a logger that stopped.
pub const GAP_FACTOR: f64 = 10.0;

/// At most this many gaps are listed one by one; one more oddity counts the rest.
pub const MAX_GAPS_LISTED: usize = 10;

/// At most this many rises per shut-in are listed one by one; one more oddity counts the
/// rest.
pub const MAX_RISES_LISTED: usize = 5;

/// What is odd.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OddityKind {
    /// A cycle's highest pressure comes after its pump stopped (the pressure kept rising
    /// while shut in); the peak, and the FBP if it is that cycle's, is not a pumping
    /// pressure.
    PeakAfterShutIn,
    /// The pressure rises during a shut-in by more than the noise.
    RiseDuringShutIn,
    /// The rate never falls to the shut-in threshold after the injection starts: no
    /// shut-in in the record, so no ISIP and no closure.
    NoShutIn,
    /// A time step longer than [`GAP_FACTOR`] times the median step.
    TimeGap,
}

/// One oddity of a record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Oddity {
    /// What is odd.
    pub kind: OddityKind,
    /// Start of the time range concerned, s, on the record's clock.
    pub from: f64,
    /// End of the time range concerned, s (equal to `from` for an instant).
    pub to: f64,
    /// The cycle concerned, 1-based, if one is.
    pub cycle: Option<usize>,
    /// The oddity in a sentence, with its numbers (pressures in MPa, times in s).
    pub message: String,
}

/// Robust standard deviation of the noise of `p`, Pa: `1.4826 MAD / sqrt(6)` of the second
/// differences `p[i+1] - 2 p[i] + p[i-1]` (white noise of s.d. `s` gives second differences
/// of s.d. `sqrt(6) s`; a smooth trend gives almost none). 0 with fewer than 3 samples.
fn noise_sd(p: &[f64]) -> f64 {
    if p.len() < 3 {
        return 0.0;
    }
    let mut d: Vec<f64> = p
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
        .collect();
    1.4826 * median(&mut d) / 6f64.sqrt()
}

/// Every oddity of `record`, in the order: no shut-in, per cycle (peak after shut-in, rises
/// during shut-in), gaps.
pub(crate) fn find(
    record: &Record,
    cycles: &[Cycle],
    summaries: &[CycleSummary],
    o: &Options,
) -> Vec<Oddity> {
    let (t, q) = (&record.time, &record.rate);
    let n = record.len();
    let mut out = Vec::new();
    if cycles.iter().all(|c| c.shut_in >= n) {
        if let Some(first) = cycles.first() {
            let q_min = q.iter().copied().fold(f64::INFINITY, f64::min);
            out.push(Oddity {
                kind: OddityKind::NoShutIn,
                from: t[first.start],
                to: t[n - 1],
                cycle: None,
                message: format!(
                    "no shut-in: the rate stays above the pumping threshold from {:.1} s to the end of the record at {:.1} s (lowest rate of the record {:.3e} m3/s), so there is no ISIP and no closure",
                    t[first.start],
                    t[n - 1],
                    q_min
                ),
            });
        }
    }
    for (c, s) in cycles.iter().zip(summaries) {
        if let Some(t_si) = s.shut_in {
            if s.peak.time > t_si {
                out.push(Oddity {
                    kind: OddityKind::PeakAfterShutIn,
                    from: t_si,
                    to: s.peak.time,
                    cycle: Some(s.number),
                    message: format!(
                        "cycle {}: the peak, {:.3} MPa at {:.1} s, comes {:.1} s after the shut-in at {:.1} s (the pressure kept rising with the pump stopped)",
                        s.number,
                        s.peak.pressure / 1e6,
                        s.peak.time,
                        s.peak.time - t_si,
                        t_si
                    ),
                });
            }
        }
        out.extend(rises_during_shut_in(record, c, s.number, o));
    }
    out.extend(gaps(t));
    out
}

/// The rises of the pressure during `c`'s shut-in, from `isip_skip` after the shut-in (water
/// hammer) to the cycle's end, that exceed the noise. On a moving average over `sustain`
/// samples, a rise starts at a running minimum when the average climbs above it by more
/// than the tolerance `noise_factor` times the noise s.d. of [`noise_sd`] (floored at
/// `min_tolerance` of the shut-in's pressure range), and ends at its highest value when the
/// average falls back from there by more than the tolerance (or at the shut-in's end). At
/// most [`MAX_RISES_LISTED`] are listed, one more oddity counting the rest.
fn rises_during_shut_in(record: &Record, c: &Cycle, number: usize, o: &Options) -> Vec<Oddity> {
    let (t, p) = (&record.time, &record.pressure);
    if c.shut_in >= c.end {
        return Vec::new();
    }
    let Some(from) = (c.shut_in..c.end).find(|&i| t[i] - t[c.shut_in] >= o.isip_skip) else {
        return Vec::new();
    };
    let seg = &p[from..c.end];
    let w = o.sustain.max(1);
    if seg.len() < w + 2 {
        return Vec::new();
    }
    let smooth: Vec<f64> = seg
        .windows(w)
        .map(|v| v.iter().sum::<f64>() / w as f64)
        .collect();
    let (lo, hi) = seg
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let tol = (o.noise_factor * noise_sd(seg)).max(o.min_tolerance * (hi - lo));
    if tol.is_nan() || tol <= 0.0 {
        return Vec::new();
    }
    // Rises as (start, top) indices into `smooth`.
    let mut found: Vec<(usize, usize)> = Vec::new();
    let (mut low, mut rising) = (0usize, None::<(usize, usize)>);
    for j in 0..smooth.len() {
        match rising {
            None => {
                if smooth[j] < smooth[low] {
                    low = j;
                }
                if smooth[j] - smooth[low] > tol {
                    rising = Some((low, j));
                }
            }
            Some((a, mut top)) => {
                if smooth[j] > smooth[top] {
                    top = j;
                }
                if smooth[top] - smooth[j] > tol {
                    found.push((a, top));
                    rising = None;
                    low = j;
                } else {
                    rising = Some((a, top));
                }
            }
        }
    }
    found.extend(rising);
    // The centre sample of each averaging window.
    let at = |k: usize| from + k + w / 2;
    let mut out: Vec<Oddity> = found
        .iter()
        .take(MAX_RISES_LISTED)
        .map(|&(a, b)| Oddity {
            kind: OddityKind::RiseDuringShutIn,
            from: t[at(a)],
            to: t[at(b)],
            cycle: Some(number),
            message: format!(
                "cycle {number}: the pressure rises by {:.3} MPa during the shut-in, from {:.3} MPa at {:.1} s to {:.3} MPa at {:.1} s (noise tolerance {:.1} kPa; the shut-in runs from {:.1} s to {:.1} s)",
                (smooth[b] - smooth[a]) / 1e6,
                smooth[a] / 1e6,
                t[at(a)],
                smooth[b] / 1e6,
                t[at(b)],
                tol / 1e3,
                t[c.shut_in],
                t[c.end - 1]
            ),
        })
        .collect();
    if found.len() > MAX_RISES_LISTED {
        let rest = &found[MAX_RISES_LISTED..];
        out.push(Oddity {
            kind: OddityKind::RiseDuringShutIn,
            from: t[at(rest[0].0)],
            to: t[at(rest[rest.len() - 1].1)],
            cycle: Some(number),
            message: format!(
                "cycle {number}: {} more rises of the pressure during the shut-in",
                rest.len()
            ),
        });
    }
    out
}

/// Steps of `t` longer than [`GAP_FACTOR`] times the median step.
fn gaps(t: &[f64]) -> Vec<Oddity> {
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let med = median(&mut steps);
    if med.is_nan() || med <= 0.0 {
        return Vec::new();
    }
    let found: Vec<usize> = (1..t.len())
        .filter(|&i| t[i] - t[i - 1] > GAP_FACTOR * med)
        .collect();
    let mut out: Vec<Oddity> = found
        .iter()
        .take(MAX_GAPS_LISTED)
        .map(|&i| Oddity {
            kind: OddityKind::TimeGap,
            from: t[i - 1],
            to: t[i],
            cycle: None,
            message: format!(
                "gap in time: {:.3} s between samples {} and {i} ({:.1} times the median step of {:.3} s)",
                t[i] - t[i - 1],
                i - 1,
                (t[i] - t[i - 1]) / med,
                med
            ),
        })
        .collect();
    if found.len() > MAX_GAPS_LISTED {
        let rest = &found[MAX_GAPS_LISTED..];
        out.push(Oddity {
            kind: OddityKind::TimeGap,
            from: t[rest[0] - 1],
            to: t[rest[rest.len() - 1]],
            cycle: None,
            message: format!(
                "{} more gaps in time longer than {GAP_FACTOR} times the median step of {med:.3} s",
                rest.len()
            ),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_and_noise() {
        let mut t: Vec<f64> = (0..50).map(f64::from).collect();
        for v in &mut t[20..] {
            *v += 30.0;
        }
        let g = gaps(&t);
        assert_eq!(g.len(), 1);
        assert_eq!((g[0].from, g[0].to), (19.0, 50.0));
        assert!(g[0].message.contains("31.000 s between samples 19 and 20"));
        // A step of 9 times the median is not a gap.
        t[20..].iter_mut().for_each(|v| *v -= 22.0);
        assert!(gaps(&t).is_empty());
        // Alternating +-1 on a line: second differences of 4, s.d. 1.4826 * 4 / sqrt(6).
        let p: Vec<f64> = (0..40)
            .map(|i| 3.0 * i as f64 + if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!((noise_sd(&p) - 1.4826 * 4.0 / 6f64.sqrt()).abs() < 1e-12);
    }
}
