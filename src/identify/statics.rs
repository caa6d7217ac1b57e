//! Static captive tests (drift, rudder, drift-and-rudder, circular motion): least
//! squares over all static runs of a configuration, in the fixed prime system of the
//! reference speed U0 (spec §3), each derivative with its standard error and the
//! regression's joint covariance, residual and condition number; a run far off the fit
//! is named.
//!
//! Each run is a steady state: u = U cos β, v = −U sin β, r, δ (U the carriage speed),
//! and its X, Y, N are regressed on the monomials of the chosen terms, F = Σ T_k m_k,
//! so that T_k is the SI derivative and T′_k = T_k / prime scale (Tab. 5.1–5.2).

use crate::core::terms::{Force, MotionState, Term, Var};
use crate::identify::report::GroupResult;
use crate::identify::report::Identified;
use crate::identify::report::IdentifyError;
use crate::identify::report::Method;
use crate::identify::report::StaticFit;
use crate::identify::report::Warning;
use crate::identify::report::WarningKind;
use crate::ingest::{Campaign, StaticRun};
use nalgebra::{DMatrix, DVector};

impl StaticFit {
    /// The regression as a group of its own (for the tables and the coefficient file of
    /// a configuration without PMM runs).
    pub fn as_group(&self) -> GroupResult {
        GroupResult {
            config: self.config.clone(),
            speed: self.speed,
            derivatives: self.derivatives.clone(),
            t0_source: String::new(),
            t0_by_run: Vec::new(),
            trv_by_run: Vec::new(),
            runs: Vec::new(),
            srm_by_run: Vec::new(),
            covariance: self.covariance.clone(),
        }
    }

    /// The regression's quality for people: residual and condition number per force.
    pub fn summary(&self) -> String {
        let f = |i: usize| {
            format!(
                "{} residual RMS {}, condition {}",
                ["X′", "Y′", "N′"][i],
                crate::core::text::num_sig(self.residual_rms[i], 3),
                crate::core::text::num_sig(self.condition[i], 3)
            )
        };
        format!(
            "static regression over {} runs: {}; {}; {}",
            self.runs.len(),
            f(0),
            f(1),
            f(2)
        )
    }
}

/// The default terms of a force for these runs: Y and N: 0, v, vvv, d, ddd, vvd, vdd; X:
/// 0, vv, dd, vd — each only where runs vary what it needs (v terms drift runs, d terms
/// rudder runs, mixed terms drift-and-rudder runs); with circular runs r, rrr, vvr, vrr
/// (X: rr, vr); with runs at several speeds u, uu, uuu for X (as many as the speeds
/// allow) and u, ud for Y and N.
pub fn static_terms(runs: &[&StaticRun], u0: f64, force: Force) -> Vec<Term> {
    let drift = runs.iter().any(|r| r.beta != 0.0);
    let rudder = runs.iter().any(|r| r.delta != 0.0);
    let both = runs.iter().any(|r| r.beta != 0.0 && r.delta != 0.0);
    let turn = runs.iter().any(|r| r.r != 0.0);
    let mut speeds: Vec<f64> = Vec::new();
    for r in runs {
        if !speeds.iter().any(|s| (s - r.speed).abs() <= 1e-6 * u0) {
            speeds.push(r.speed);
        }
    }
    use Var::{D, R, U, V};
    let mut monos: Vec<&[Var]> = vec![&[]];
    let (lateral, x) = (force != Force::X, force == Force::X);
    if drift {
        monos.extend(if x {
            vec![&[V, V][..]]
        } else {
            vec![&[V][..], &[V, V, V]]
        });
    }
    if rudder {
        monos.extend(if x {
            vec![&[D, D][..]]
        } else {
            vec![&[D][..], &[D, D, D]]
        });
    }
    if both {
        monos.extend(if x {
            vec![&[V, D][..]]
        } else {
            vec![&[V, V, D][..], &[V, D, D]]
        });
    }
    if turn {
        monos.extend(if x {
            vec![&[R, R][..], &[V, R]]
        } else {
            vec![&[R][..], &[R, R, R], &[V, V, R], &[V, R, R]]
        });
    }
    if speeds.len() >= 2 {
        if x {
            let us: [&[Var]; 3] = [&[U], &[U, U], &[U, U, U]];
            monos.extend(us.into_iter().take(speeds.len() - 1));
        } else if lateral {
            monos.push(&[U]);
            if rudder {
                monos.push(&[U, D]);
            }
        }
    }
    monos.into_iter().map(|m| Term::of(force, m)).collect()
}

/// The motion state of a static run (SI).
fn state(r: &StaticRun, u0: f64) -> MotionState {
    MotionState {
        du: r.speed * r.beta.cos() - u0,
        v: -r.speed * r.beta.sin(),
        r: r.r,
        udot: 0.0,
        vdot: 0.0,
        rdot: 0.0,
        d: r.delta,
    }
}

/// Above this condition number (column-equilibrated) the runs do not determine the
/// terms.
const SINGULAR: f64 = 1e8;

/// A standardized residual above this names the run.
const OUTLIER: f64 = 3.0;

/// The regression of every configuration's static runs.
pub(super) fn identify_statics(
    campaign: &Campaign,
    warnings: &mut Vec<Warning>,
    errors: &mut Vec<IdentifyError>,
) -> Vec<StaticFit> {
    let mut out = Vec::new();
    for note in &campaign.static_options.notes {
        warnings.push(Warning {
            run: None,
            kind: WarningKind::Record,
            message: note.clone(),
        });
    }
    for config in campaign.configs() {
        let runs: Vec<&StaticRun> = campaign
            .static_runs
            .iter()
            .filter(|r| r.config == config)
            .collect();
        if runs.is_empty() {
            continue;
        }
        match fit_config(campaign, &config, &runs, warnings) {
            Ok(f) => out.push(f),
            Err(e) => errors.push(e),
        }
    }
    out
}

fn fit_config(
    campaign: &Campaign,
    config: &str,
    runs: &[&StaticRun],
    warnings: &mut Vec<Warning>,
) -> Result<StaticFit, IdentifyError> {
    let (lpp, rho, u0) = (
        campaign.ship.lpp,
        campaign.ship.rho,
        campaign.reference_speed,
    );
    let mut derivatives = Vec::new();
    let mut blocks: Vec<DMatrix<f64>> = Vec::new();
    let mut residual_rms = [0.0; 3];
    let mut condition = [0.0; 3];
    let from = format!("{} static runs", runs.len());
    for f in Force::ALL {
        let terms = campaign.static_options.terms[f.index()]
            .clone()
            .unwrap_or_else(|| static_terms(runs, u0, f));
        if terms.is_empty() {
            continue;
        }
        let scales: Vec<f64> = terms.iter().map(|t| t.prime_scale(rho, lpp, u0)).collect();
        let (n, p) = (runs.len(), terms.len());
        let norm = Term::constant(f).prime_scale(rho, lpp, u0);
        // Nondimensional columns (monomial × prime scale / force scale): O(1) entries.
        let a = DMatrix::from_fn(n, p, |i, k| {
            terms[k].monomial(&state(runs[i], u0)) * scales[k] / norm
        });
        let y = DVector::from_fn(n, |i, _| runs[i].forces[f.index()] / norm);
        let svd = a.clone().svd(true, true);
        let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
        let cond = if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        };
        if n <= p || cond.is_nan() || cond >= SINGULAR {
            let weak = weakest(&svd, &terms);
            return Err(IdentifyError::Options(crate::core::problem::Problem::new(format!("config `{config}`: the {n} static runs do not determine the {} terms {} (condition number {}); the least determined are {weak}",
                ["X", "Y", "N"][f.index()],
                terms.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "),
                crate::core::text::num_sig(cond, 3)
            ), "add runs that vary what they need (drift-rudder runs for vvd, vdd; circular runs for r terms; runs at several speeds for u terms), or choose fewer terms in static_table.terms")));
        }
        let x = svd.solve(&y, 0.0).expect("u and v computed");
        let resid = &y - &a * &x;
        let s2 = resid.norm_squared() / (n - p) as f64;
        let inv = {
            let v = svd.v_t.as_ref().expect("computed").transpose();
            let d = DMatrix::from_diagonal(&svd.singular_values.map(|s| 1.0 / (s * s)));
            &v * d * v.transpose()
        };
        residual_rms[f.index()] = (resid.norm_squared() / n as f64).sqrt();
        condition[f.index()] = cond;
        residual_checks(config, f, runs, (&resid, s2, norm, p), warnings);
        for (k, t) in terms.iter().enumerate() {
            derivatives.push(Identified {
                term: t.clone(),
                si: x[k] * scales[k],
                nd: x[k],
                se: (s2 * inv[(k, k)]).max(0.0).sqrt(),
                from: from.clone(),
                method: Method::Static,
                spread: None,
            });
        }
        blocks.push(inv * s2);
    }
    let total: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut covariance = vec![vec![0.0; total]; total];
    let mut at = 0;
    for b in &blocks {
        for i in 0..b.nrows() {
            for j in 0..b.ncols() {
                covariance[at + i][at + j] = b[(i, j)];
            }
        }
        at += b.nrows();
    }
    Ok(StaticFit {
        config: config.to_string(),
        speed: u0,
        derivatives,
        covariance,
        residual_rms,
        condition,
        runs: runs.iter().map(|r| r.id.clone()).collect(),
        validity: envelope(runs, u0, lpp),
    })
}

/// A run more than [`OUTLIER`] σ off the regression is named; where the runs' forces
/// are record means, a regression whose residuals are far above their noise is too.
fn residual_checks(
    config: &str,
    f: Force,
    runs: &[&StaticRun],
    (resid, s2, norm, p): (&DVector<f64>, f64, f64, usize),
    warnings: &mut Vec<Warning>,
) {
    let n = runs.len();
    for (i, r) in runs.iter().enumerate() {
        let z = resid[i] / s2.sqrt();
        if z.abs() > OUTLIER {
            warnings.push(Warning {
                run: Some(r.id.clone()),
                kind: WarningKind::Residual,
                message: format!(
                    "static run {} (line {}, β = {}°, δ = {}°, U = {} m/s) is {}σ off the {} regression",
                    r.id,
                    r.line,
                    crate::core::text::num_sig(r.beta.to_degrees(), 4),
                    crate::core::text::num_sig(r.delta.to_degrees(), 4),
                    crate::core::text::num_sig(r.speed, 5),
                    crate::core::text::fixed(z, 1),
                    ["X", "Y", "N"][f.index()]
                ),
            });
        }
    }
    // Runs whose forces are record means carry their noise: a fit far off it
    // misses terms.
    if let Some(se) = runs
        .iter()
        .map(|r| r.se.map(|s| s[f.index()] / norm))
        .collect::<Option<Vec<f64>>>()
    {
        let chi = (0..n)
            .map(|i| (resid[i] / se[i].max(f64::MIN_POSITIVE)).powi(2))
            .sum::<f64>()
            / (n - p) as f64;
        if chi > 9.0 {
            warnings.push(Warning {
                run: None,
                kind: WarningKind::Residual,
                message: format!(
                    "config `{config}`: the static {} regression leaves residuals {}× the records' own noise: its terms miss what the runs show; add terms (static_table.terms) or check the runs named above",
                    ["X", "Y", "N"][f.index()],
                    crate::core::text::num_sig(chi.sqrt(), 3)
                ),
            });
        }
    }
}

/// The terms that the smallest singular direction weighs most.
fn weakest(svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, terms: &[Term]) -> String {
    let Some(vt) = &svd.v_t else {
        return String::new();
    };
    let k = svd.singular_values.imin();
    let row = vt.row(k);
    let mut idx: Vec<usize> = (0..terms.len()).collect();
    idx.sort_by(|&a, &b| row[b].abs().total_cmp(&row[a].abs()));
    idx.iter()
        .take(2)
        .map(|&i| terms[i].name())
        .collect::<Vec<_>>()
        .join(" and ")
}

/// The motion the static runs covered.
fn envelope(runs: &[&StaticRun], u0: f64, lpp: f64) -> crate::coefficients::Validity {
    let range = |f: &dyn Fn(&StaticRun) -> f64| {
        let (lo, hi) = runs
            .iter()
            .map(|r| f(r))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        Some([lo, hi])
    };
    crate::coefficients::Validity {
        u: range(&|r| (r.speed * r.beta.cos() - u0) / u0),
        v: range(&|r| -r.speed * r.beta.sin() / u0),
        r: range(&|r| r.r * lpp / u0),
        d: range(&|r| r.delta),
    }
}
