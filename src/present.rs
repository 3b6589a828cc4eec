//! Plain-text rendering of stage results for the CLI: matrices with labelled rows and
//! columns, fixed-width numbers, nothing that depends on the terminal.

use nalgebra::DMatrix;

/// Formats a number in 10 characters: fixed point for moderate magnitudes, scientific
/// otherwise; exact zeros print as `0`.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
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
            "A (2×2)\n          c1          c2\n  r1  1.0000     -0.5000\n  r2       0  12345.6780\n"
        );
    }
}
