//! Plain-text rendering for every presenter (the CLI, the report, the generated crate's
//! README): the one number formatter (six significant digits, the same text on every
//! machine, parseable back with `str::parse::<f64>`), axis ticks, matrices with labelled
//! rows and columns, numbered names. Nothing here depends on the terminal.

use nalgebra::DMatrix;

/// Six significant digits: fixed point for 1e-3 ≤ |x| < 1e6, otherwise scientific
/// (`1.23457e-5`); trailing zeros are dropped, zero prints as `0`, and non-finite values as
/// `inf`, `-inf`, `NaN`.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    significant(x, 1e-3..1e6, 6, 8, 5)
}

/// [`num`] of a figure that may be missing, "—" when it is (the tables' empty cell).
pub fn num_or_dash(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_string(), num)
}

/// `x` (finite, nonzero) in fixed point with `digits` significant digits (at most
/// `max_decimals` decimals) when |x| is in `fixed`, otherwise in scientific notation with
/// `mantissa_decimals` decimals; trailing zeros dropped.
fn significant(
    x: f64,
    fixed: std::ops::Range<f64>,
    digits: i32,
    max_decimals: i32,
    mantissa_decimals: usize,
) -> String {
    let a = x.abs();
    if fixed.contains(&a) {
        // Digits before the point: 1 for [1, 10), 0 for [0.1, 1), −1 for [0.01, 0.1), …
        let mag = a.log10().floor() as i32;
        let decimals = (digits - 1 - mag).clamp(0, max_decimals) as usize;
        trim_fixed(format!("{x:.decimals$}"))
    } else {
        let s = format!("{x:.mantissa_decimals$e}");
        match s.split_once('e') {
            Some((mantissa, exp)) => format!("{}e{exp}", trim_fixed(mantissa.to_string())),
            None => s,
        }
    }
}

/// Drops trailing zeros after a decimal point (and the point itself when nothing is left).
fn trim_fixed(s: String) -> String {
    if !s.contains('.') {
        return s;
    }
    let t = s.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.to_string()
    }
}

/// A short axis tick: at most 4 significant digits.
pub(crate) fn tick(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return num(x);
    }
    // Key points of log axes arrive as 0.009999999…: round to 4 digits first.
    let x: f64 = format!("{x:.3e}").parse().unwrap_or(x);
    significant(x, 1e-2..1e4, 4, 5, 2)
}

/// A matrix with a title, column labels on top and row labels on the left.
pub fn matrix(title: &str, m: &DMatrix<f64>, rows: &[String], cols: &[String]) -> String {
    let mut out = format!("{title} ({}×{})\n", m.nrows(), m.ncols());
    if m.is_empty() {
        out.push_str("  (empty)\n");
        return out;
    }
    let label = |labels: &[String], i: usize| {
        labels
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("{}", i + 1))
    };
    let rw = (0..m.nrows())
        .map(|i| label(rows, i).chars().count())
        .max()
        .unwrap_or(1);
    // Round-off (finite differences, orthogonalizations) below 1e-12 of the largest entry
    // prints as 0, so structural zeros read as zeros.
    let floor = 1e-12 * m.amax();
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| {
                    let x = m[(i, j)];
                    num(if x.abs() < floor { 0.0 } else { x })
                })
                .collect()
        })
        .collect();
    let widths: Vec<usize> = (0..m.ncols())
        .map(|j| {
            let c = cells
                .iter()
                .map(|r| r[j].chars().count())
                .max()
                .unwrap_or(1);
            c.max(label(cols, j).chars().count())
        })
        .collect();
    out.push_str(&format!("  {:rw$}", ""));
    for (j, w) in widths.iter().enumerate() {
        out.push_str(&format!("  {:>w$}", label(cols, j)));
    }
    out.push('\n');
    for (i, r) in cells.iter().enumerate() {
        out.push_str(&format!("  {:<rw$}", label(rows, i)));
        for (j, w) in widths.iter().enumerate() {
            out.push_str(&format!("  {:>w$}", r[j]));
        }
        out.push('\n');
    }
    out
}

/// Labels `prefix1 … prefixN`.
pub fn numbered(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}{i}")).collect()
}

pub use crate::linalg::rows;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_significant_digits() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(1.0), "1");
        assert_eq!(num(-79.30922226579865), "-79.3092");
        assert_eq!(num(152348.50002577412), "152349");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(3.552713678800501e-15), "3.55271e-15");
        assert_eq!(num(1e-5), "1e-5");
        assert_eq!(num(2.154e6), "2.154e6");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(num(f64::NAN), "NaN");
        for x in [
            1.234567e-7,
            -9.87654321,
            123456.7,
            0.00123456,
            1e300,
            -5e-300,
        ] {
            let back: f64 = num(x).parse().unwrap();
            assert!((back - x).abs() <= 5e-6 * x.abs(), "{x} → {}", num(x));
        }
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(1e-5), "1e-5");
        assert_eq!(tick(2.0), "2");
        assert_eq!(tick(-1500.0), "-1500");
        assert_eq!(tick(0.009999999999), "0.01");
    }

    #[test]
    fn matrix_is_labelled_and_aligned() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, -0.5, 0.0, 12345.678]);
        let s = matrix(
            "A",
            &m,
            &["r1".into(), "r2".into()],
            &["c1".into(), "c2".into()],
        );
        assert_eq!(
            s,
            "A (2×2)\n      c1       c2\n  r1   1     -0.5\n  r2   0  12345.7\n"
        );
    }
}
