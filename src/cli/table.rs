//! Number formatting shared by the CLI's plain-text tables (`lqr`,
//! `margins`), so every table prints a value the same way.

/// A number for a fixed-width column: four decimals in a readable range
/// (10⁻³ ≤ |v| < 10⁵), else scientific with four significant digits; 0 as `0`.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}
