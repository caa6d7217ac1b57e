//! Unit tests of the ranking: Tab. 6.7's error as the sum of its weighted columns.
use crate::studies::sensitivity::{Deviation, TurningParameters, Weights};

/// The reference table's header and rows.
fn reference_table() -> (Vec<String>, Vec<Vec<String>>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/reference/osv-turning-sensitivity.csv"
    );
    let text = std::fs::read_to_string(path).expect("reference table");
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (head, rows)
}

/// Tab. 6.7 (via `shared/reference/osv-turning-sensitivity.csv`): the error is the
/// sum of the weighted columns, and each weighted column follows from the turning
/// columns and Tab. 6.6 "original" within what their 3-decimal rounding allows.
#[test]
fn error_metric_reproduces_table_6_7() {
    let (head, rows) = reference_table();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let get = |r: &Vec<String>, n: &str| r[col(n)].parse::<f64>().unwrap();
    let params = |r: &Vec<String>| TurningParameters {
        advance_l: get(r, "advance_over_lpp"),
        tactical_l: get(r, "tactical_diameter_over_lpp"),
        turning_l: get(r, "turning_diameter_over_lpp"),
        drift_deg: 0.0,
    };
    let original = params(rows.iter().find(|r| r[0] == "original").unwrap());
    let w = Weights::default();
    let mut checked = 0;
    for r in rows.iter().filter(|r| !r[col("error_percent")].is_empty()) {
        let table = Deviation {
            advance: get(r, "weighted_advance"),
            tactical: get(r, "weighted_tactical"),
            turning: get(r, "weighted_turning"),
            error: get(r, "error_percent"),
        };
        // The error is the sum of the weighted deviations, to 3 decimals.
        let sum = table.advance + table.tactical + table.turning;
        assert!(
            (sum - table.error).abs() <= 0.0015,
            "{}: {sum} vs {}",
            r[0],
            table.error
        );
        // Each weighted deviation from the rounded columns: within the bound that
        // ±0.0005 on the value and on the original give.
        let d = Deviation::between(&params(r), &original, &w);
        let bound = |wk: f64, p: f64, p0: f64| {
            wk * 100.0 * 0.0005 * (2.0 * p0 + (p - p0).abs()) / (p0 * p0) + 0.0005
        };
        let p = params(r);
        for (mine, theirs, wk, v, v0) in [
            (
                d.advance,
                table.advance,
                w.advance,
                p.advance_l,
                original.advance_l,
            ),
            (
                d.tactical,
                table.tactical,
                w.tactical,
                p.tactical_l,
                original.tactical_l,
            ),
            (
                d.turning,
                table.turning,
                w.turning,
                p.turning_l,
                original.turning_l,
            ),
        ] {
            assert!(
                (mine - theirs).abs() <= bound(wk, v, v0),
                "{}: {mine:.4} vs {theirs:.3}",
                r[0]
            );
        }
        // And the error from the unrounded parameters that the weighted columns imply
        // is the table's error to 3 decimals.
        let implied = |wd: f64, v: f64, v0: f64, wk: f64| {
            // |v − v0|/v0 = wd/(100 wk); the sign from the rounded values.
            let s = if v >= v0 { 1.0 } else { -1.0 };
            v0 * (1.0 + s * wd / (100.0 * wk))
        };
        let unrounded = TurningParameters {
            advance_l: implied(table.advance, p.advance_l, original.advance_l, w.advance),
            tactical_l: implied(
                table.tactical,
                p.tactical_l,
                original.tactical_l,
                w.tactical,
            ),
            turning_l: implied(table.turning, p.turning_l, original.turning_l, w.turning),
            drift_deg: 0.0,
        };
        let e = Deviation::between(&unrounded, &original, &w).error;
        assert!(
            (e - table.error).abs() <= 0.0015,
            "{}: {e} vs {}",
            r[0],
            table.error
        );
        checked += 1;
    }
    assert_eq!(checked, 6);
}

#[test]
fn weights_scale_the_error() {
    let o = TurningParameters {
        advance_l: 1.0,
        tactical_l: 2.0,
        turning_l: 4.0,
        drift_deg: 0.0,
    };
    let p = TurningParameters {
        advance_l: 1.1,
        tactical_l: 1.8,
        turning_l: 4.4,
        drift_deg: 3.0,
    };
    let d = Deviation::between(&p, &o, &Weights::default());
    assert!((d.advance - 4.0).abs() < 1e-12);
    assert!((d.tactical - 4.0).abs() < 1e-12);
    assert!((d.turning - 2.0).abs() < 1e-12);
    assert!((d.error - 10.0).abs() < 1e-12);
}
