//! Order statistics for error summaries: [`median`], [`percentile`] and the empirical CDF
//! [`Ecdf`].
//!
//! Definition used throughout (Hyndman & Fan 1996, "type 7"; the default of R's `quantile`
//! and NumPy's `percentile`): sort the n values as x_(0) <= ... <= x_(n-1), let
//! h = (n - 1) p / 100; then P_p = x_(floor h) + (h - floor h) (x_(floor h + 1) - x_(floor h)),
//! i.e. linear interpolation between the two order statistics around rank h. P_0 is the
//! minimum, P_100 the maximum, P_50 the usual median (mean of the two middle values for even n).
//! The arithmetic is `common::stats::percentile_sorted`; unlike `common::stats` (which leaves
//! non-finite values out), the report rejects an empty input or a non-finite value with an
//! error.

use crate::ReportsError;

/// Rejects an empty slice or any non-finite value; `what` names the input in the error.
fn check_finite(what: &str, values: &[f64]) -> Result<(), ReportsError> {
    if values.is_empty() {
        return Err(ReportsError::Empty { what: what.into() });
    }
    if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ReportsError::NonFinite {
            what: what.into(),
            index,
            value,
        });
    }
    Ok(())
}

/// The values sorted ascending (a copy); errors on empty input or a non-finite value.
pub fn sorted_finite(what: &str, values: &[f64]) -> Result<Vec<f64>, ReportsError> {
    check_finite(what, values)?;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    Ok(sorted)
}

/// Type-7 percentile of already sorted, finite, non-empty values; `p_percent` in [0, 100]
/// (`common::stats::percentile_sorted`, the definition above).
fn percentile_of_sorted(sorted: &[f64], p_percent: f64) -> f64 {
    common::stats::percentile_sorted(sorted, p_percent).unwrap_or(f64::NAN)
}

/// The `p_percent`-th percentile (type 7, see the module docs) of `values`.
///
/// `p_percent` must lie in [0, 100]; `values` must be non-empty and finite. Order of the
/// input does not matter.
pub fn percentile(values: &[f64], p_percent: f64) -> Result<f64, ReportsError> {
    if !(0.0..=100.0).contains(&p_percent) {
        return Err(ReportsError::invalid(
            "percentile: p_percent",
            format!("{p_percent} is outside [0, 100]"),
        ));
    }
    let sorted = sorted_finite("percentile: values", values)?;
    Ok(percentile_of_sorted(&sorted, p_percent))
}

/// The median, i.e. [`percentile`] at 50 %: the middle value for odd n, the mean of the two
/// middle values for even n.
pub fn median(values: &[f64]) -> Result<f64, ReportsError> {
    let sorted = sorted_finite("median: values", values)?;
    Ok(percentile_of_sorted(&sorted, 50.0))
}

/// Distribution-free confidence interval of the median at level `confidence` (e.g. 0.95):
/// the order statistics `[x_(j), x_(n+1-j)]` with the largest `j` such that
/// `P(B < j) <= (1 - confidence) / 2` for `B ~ Binomial(n, 1/2)`, which cover the true
/// median with probability at least `confidence` for any continuous distribution. `None`
/// when `n` is too small for that level (n < 6 at 95%) or a value is not finite.
pub fn median_ci(values: &[f64], confidence: f64) -> Option<(f64, f64)> {
    let sorted = sorted_finite("median_ci", values).ok()?;
    let n = sorted.len();
    if n == 0 || !(0.0..1.0).contains(&confidence) {
        return None;
    }
    let tail = (1.0 - confidence) / 2.0;
    // P(B = k) in log space: ln C(n, k) - n ln 2, summed from k = 0 upwards.
    let ln2n = n as f64 * std::f64::consts::LN_2;
    let (mut ln_c, mut cdf, mut j) = (0.0_f64, 0.0_f64, 0usize);
    for k in 0..n {
        // cdf = P(B <= k - 1) before adding k: j = k is allowed while P(B < k) <= tail.
        if cdf > tail {
            break;
        }
        j = k;
        cdf += (ln_c - ln2n).exp();
        ln_c += ((n - k) as f64).ln() - ((k + 1) as f64).ln();
    }
    if j == 0 {
        return None;
    }
    Some((sorted[j - 1], sorted[n - j]))
}

/// Empirical cumulative distribution function of a sample:
/// F(x) = #{i : x_i <= x} / n, a right-continuous step function from 0 to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Ecdf {
    sorted: Vec<f64>,
}

impl Ecdf {
    /// Builds the ECDF of `values` (non-empty, finite).
    pub fn new(values: &[f64]) -> Result<Self, ReportsError> {
        Ok(Ecdf {
            sorted: sorted_finite("Ecdf: values", values)?,
        })
    }

    /// Number of samples n.
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// Always false: an ECDF is built from at least one sample.
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    /// The samples in ascending order.
    pub fn sorted(&self) -> &[f64] {
        &self.sorted
    }

    /// F(x) = fraction of samples <= x, in [0, 1]. NaN maps to NaN.
    pub fn eval(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        let count = self.sorted.partition_point(|&v| v <= x);
        count as f64 / self.sorted.len() as f64
    }

    /// Type-7 percentile of the sample (see the module docs), `p_percent` in [0, 100].
    pub fn percentile(&self, p_percent: f64) -> Result<f64, ReportsError> {
        if !(0.0..=100.0).contains(&p_percent) {
            return Err(ReportsError::invalid(
                "Ecdf::percentile: p_percent",
                format!("{p_percent} is outside [0, 100]"),
            ));
        }
        Ok(percentile_of_sorted(&self.sorted, p_percent))
    }

    /// The corners of the step function, ready to draw as a polyline: starting at
    /// (x_(0), 0), for each distinct value x a vertical rise at x to F(x), then a horizontal
    /// run to the next distinct value. Ties collapse into one rise.
    pub fn step_points(&self) -> Vec<(f64, f64)> {
        let n = self.sorted.len() as f64;
        let mut points = Vec::with_capacity(2 * self.sorted.len());
        let mut prev_f = 0.0;
        let mut i = 0;
        while i < self.sorted.len() {
            let x = self.sorted[i];
            let mut j = i;
            while j < self.sorted.len() && self.sorted[j] == x {
                j += 1;
            }
            let f = j as f64 / n;
            points.push((x, prev_f));
            points.push((x, f));
            prev_f = f;
            i = j;
        }
        points
    }
}

#[cfg(test)]
mod median_ci_tests {
    use super::median_ci;

    #[test]
    fn order_statistics_of_the_binomial_tables() {
        // n = 100 at 95%: x_(40) and x_(61) (P(B <= 39) = 0.0176, P(B <= 40) = 0.0284).
        let v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        assert_eq!(median_ci(&v, 0.95), Some((40.0, 61.0)));
        // n = 6: the extremes cover with 1 - 2/64; n = 5 cannot reach 95%.
        let v: Vec<f64> = (1..=6).map(f64::from).collect();
        assert_eq!(median_ci(&v, 0.95), Some((1.0, 6.0)));
        assert_eq!(median_ci(&v[..5], 0.95), None);
        assert_eq!(median_ci(&[], 0.95), None);
        assert_eq!(median_ci(&[1.0, f64::NAN], 0.5), None);
    }
}
