//! The pressure record of a test.

use crate::{Column, Location, XlotError};

/// The fewest samples a [`Record`] may have.
pub const MIN_SAMPLES: usize = 10;

/// The record of a test: three vectors of the same length, one entry per sample.
///
/// Build it with [`Record::new`], which validates it; the fields are public for reading.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Time of each sample, s, strictly increasing (any origin).
    pub time: Vec<f64>,
    /// Pressure at the gauge, Pa, absolute, compression-positive.
    pub pressure: Vec<f64>,
    /// Injection rate, m3/s, positive into the well (flow-back negative).
    pub rate: Vec<f64>,
}

impl Record {
    /// A validated record: equal lengths, at least [`MIN_SAMPLES`] samples, every value
    /// finite, time strictly increasing. Errors name the sample (0-based) and the column.
    pub fn new(time: Vec<f64>, pressure: Vec<f64>, rate: Vec<f64>) -> Result<Self, XlotError> {
        if time.len() != pressure.len() || time.len() != rate.len() {
            return Err(XlotError::LengthMismatch {
                time: time.len(),
                pressure: pressure.len(),
                rate: rate.len(),
            });
        }
        let r = Record {
            time,
            pressure,
            rate,
        };
        r.validate()?;
        Ok(r)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether the record has no sample (never true for a validated record).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Check the record as [`Record::new`] does (for a record whose fields were changed).
    pub fn validate(&self) -> Result<(), XlotError> {
        let n = self.time.len();
        if self.pressure.len() != n || self.rate.len() != n {
            return Err(XlotError::LengthMismatch {
                time: n,
                pressure: self.pressure.len(),
                rate: self.rate.len(),
            });
        }
        if n < MIN_SAMPLES {
            return Err(XlotError::TooFewSamples {
                n,
                min: MIN_SAMPLES,
            });
        }
        for i in 0..n {
            for (column, v) in [
                ("time", self.time[i]),
                ("pressure", self.pressure[i]),
                ("rate", self.rate[i]),
            ] {
                if !v.is_finite() {
                    return Err(XlotError::NotFinite {
                        at: Location::Sample(i),
                        column: Column::Record(column),
                        value: v,
                    });
                }
            }
            if i > 0 && self.time[i] <= self.time[i - 1] {
                return Err(XlotError::TimeNotIncreasing {
                    at: Location::Sample(i),
                    column: Column::Record("time"),
                    time: self.time[i],
                    previous: self.time[i - 1],
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64).collect()
    }

    #[test]
    fn validation_names_sample_and_column() {
        assert!(Record::new(ramp(12), ramp(12), ramp(12)).is_ok());
        let e = Record::new(ramp(12), ramp(11), ramp(12)).unwrap_err();
        assert!(
            matches!(e, XlotError::LengthMismatch { pressure: 11, .. }),
            "{e}"
        );
        let e = Record::new(ramp(5), ramp(5), ramp(5)).unwrap_err();
        assert!(matches!(e, XlotError::TooFewSamples { n: 5, .. }), "{e}");
        let mut p = ramp(12);
        p[7] = f64::NAN;
        let e = Record::new(ramp(12), p, ramp(12)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "sample 7, column `pressure`: value NaN is not finite"
        );
        let mut t = ramp(12);
        t[4] = 3.0;
        let e = Record::new(t, ramp(12), ramp(12)).unwrap_err();
        assert!(
            matches!(
                e,
                XlotError::TimeNotIncreasing {
                    at: Location::Sample(4),
                    ..
                }
            ),
            "{e}"
        );
    }
}
