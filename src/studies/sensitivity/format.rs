//! The cells the ranking tables share.

/// A value to `digits` decimals, or empty.
pub(super) fn cell(x: Option<f64>, digits: usize) -> String {
    x.map_or(String::new(), |v| crate::core::text::fixed(v, digits))
}

/// A perturbation p as people write it: `+10 %`.
pub(super) fn percent(p: f64) -> String {
    let s = crate::core::text::num(p * 100.0);
    if p >= 0.0 {
        format!("+{s}%")
    } else {
        format!("{s}%")
    }
}
