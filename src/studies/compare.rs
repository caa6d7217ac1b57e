//! Difference analysis of two configurations (thesis Sec. 6.4.1–6.4.2): which
//! derivatives a working bow tunnel propeller changes, and by how much in force.
//!
//! For every derivative in either set: A, B, B − A, B/A, and the change of its force
//! contribution at the tests' amplitudes relative to the channel's amplitude,
//! `|ΔT'| · |m'(amplitudes)| / F'_c`, where m' is the term's monomial at the amplitudes
//! of the test it comes from (Δu → u', v → v', r → r', a rate ẋ → ω'x', δ → δ̂) and F'_c
//! the largest |force'| of configuration A in channel c over the four tests. The
//! increment B − A is itself a coefficient set (`increment.coefficients.json`), so a
//! model can be hull + increment.
//!
//! Sets with an `mmg` block add a row for each MMG parameter (B's block in A's prime
//! system): its force change is the largest change of A's MMG force over the four
//! tests' states and a rudder sweep when that parameter alone takes B's value, relative
//! to A's channel amplitude over the same states (one parameter at a time, since the
//! MMG model is not a sum of terms; there is no MMG increment).

use crate::coefficients::{CoefficientFile, Derivative};
use crate::core::terms::{Factor, MotionState, Term, Var};
use serde::Serialize;

/// Prime amplitudes of the tests (defaults: the thesis's Tab. 6.1 at ω' = 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TestAmplitudes {
    /// u' of the surge test.
    pub u: f64,
    /// v' of the sway test.
    pub v: f64,
    /// r' of the yaw test.
    pub r: f64,
    /// (v', r') of the combined test.
    pub sway_yaw: (f64, f64),
    /// ω'.
    pub omega: f64,
    /// δ amplitude \[rad\] for rudder or azimuth terms.
    pub delta: f64,
}

impl Default for TestAmplitudes {
    fn default() -> Self {
        TestAmplitudes {
            u: 0.1,
            v: 0.35,
            r: 0.3,
            sway_yaw: (-0.35, 0.3),
            omega: 2.0,
            delta: 35f64.to_radians(),
        }
    }
}

/// One row of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Derivative name.
    pub name: String,
    /// Value in A (nondimensional; 0 when absent).
    pub a: f64,
    /// Value in B.
    pub b: f64,
    /// B − A.
    pub difference: f64,
    /// B / A (None where A is 0).
    pub ratio: Option<f64>,
    /// Change of the force contribution relative to the channel's amplitude.
    pub force_change: f64,
    /// Above the threshold and, where both standard errors are known, beyond 2σ.
    pub significant: bool,
}

/// A comparison, rows sorted by `force_change`, largest first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Rows.
    pub rows: Vec<Row>,
    /// The threshold of `significant`.
    pub threshold: f64,
    /// The channel amplitudes F'_X, F'_Y, F'_N used.
    pub channel_amplitude: [f64; 3],
    /// The channel amplitudes of A's MMG model (when A has an `mmg` block).
    pub mmg_channel_amplitude: Option<[f64; 3]>,
}

/// The prime state of a test at phase θ.
fn test_state(kind: usize, amp: &TestAmplitudes, theta: f64) -> MotionState {
    let (s, c) = theta.sin_cos();
    let w = amp.omega;
    let (u, v, r) = match kind {
        0 => (amp.u, 0.0, 0.0),
        1 => (0.0, amp.v, 0.0),
        2 => (0.0, 0.0, amp.r),
        _ => (0.0, amp.sway_yaw.0, amp.sway_yaw.1),
    };
    MotionState {
        du: u * c,
        v: v * c,
        r: r * c,
        udot: -u * w * s,
        vdot: -v * w * s,
        rdot: -r * w * s,
        d: 0.0,
    }
}

/// The magnitude of a term's prime monomial at the amplitudes of its test.
pub fn monomial_amplitude(t: &Term, amp: &TestAmplitudes) -> f64 {
    let has = |v: Var| t.power(v) > 0;
    let (u, v, r) = if has(Var::V) || has(Var::Vdot) {
        if has(Var::R) || has(Var::Rdot) {
            (amp.u, amp.sway_yaw.0, amp.sway_yaw.1)
        } else {
            (amp.u, amp.v, amp.r)
        }
    } else {
        (amp.u, amp.v, amp.r)
    };
    t.factors()
        .iter()
        .map(|f: &Factor| match f.var {
            Var::U => u,
            Var::V => v,
            Var::R => r,
            Var::Udot => amp.omega * u,
            Var::Vdot => amp.omega * v,
            Var::Rdot => amp.omega * r,
            Var::D => amp.delta,
        })
        .map(f64::abs)
        .product()
}

/// Why a significance threshold cannot be used; `None` when it can.
pub fn bad_threshold(threshold: f64) -> Option<String> {
    (!(threshold.is_finite() && threshold >= 0.0)).then(|| {
        format!(
            "{}: give a fraction of the channel amplitude, 0 or more",
            crate::core::text::option_is("threshold", crate::core::text::num(threshold))
        )
    })
}

/// Why two sets cannot be compared (or the threshold cannot be used), as a sentence that says what to do; `None` when they can. Sets compare in one prime system: the
/// same reference speed and speed scaling.
pub fn incomparable(a: &CoefficientFile, b: &CoefficientFile, threshold: f64) -> Option<String> {
    if let Some(why) = bad_threshold(threshold) {
        return Some(why);
    }
    // MMG-only sets are nondimensional with the instantaneous speed: any U0 compares.
    let abkowitz = !a.derivatives.is_empty() || !b.derivatives.is_empty();
    if abkowitz
        && (a.speed_scaling != b.speed_scaling
            || !crate::core::motion::same_speed(a.reference_speed, b.reference_speed))
    {
        return Some("the two sets differ in reference_speed or speed_scaling: compare sets of one prime system".into());
    }
    None
}

/// Compares B with A.
pub fn compare(
    a: &CoefficientFile,
    b: &CoefficientFile,
    amp: &TestAmplitudes,
    threshold: f64,
) -> Comparison {
    let (ta, tb) = (&a.derivatives, &b.derivatives);
    // Channel amplitudes: A's largest |force'| over the four tests.
    let mut channel = [0.0f64; 3];
    for kind in 0..4 {
        for i in 0..64 {
            let s = test_state(kind, amp, 2.0 * std::f64::consts::PI * i as f64 / 64.0);
            let mut f = [0.0; 3];
            for (t, d) in ta {
                f[t.force().index()] += d.nd * t.monomial(&s);
            }
            for c in 0..3 {
                channel[c] = channel[c].max(f[c].abs());
            }
        }
    }
    let mut names: Vec<Term> = ta.keys().cloned().collect();
    for t in tb.keys() {
        if !ta.contains_key(t) {
            names.push(t.clone());
        }
    }
    let mut rows: Vec<Row> = names
        .iter()
        .map(|t| {
            let da = ta.get(t);
            let db = tb.get(t);
            let (va, vb) = (da.map_or(0.0, |d| d.nd), db.map_or(0.0, |d| d.nd));
            let diff = vb - va;
            let scale = channel[t.force().index()].max(f64::MIN_POSITIVE);
            let force_change = (diff * monomial_amplitude(t, amp)).abs() / scale;
            let beyond_noise = match (da.and_then(|d| d.se), db.and_then(|d| d.se)) {
                (Some(sa), Some(sb)) => diff.abs() > 2.0 * sa.hypot(sb),
                _ => true,
            };
            Row {
                name: t.name(),
                a: va,
                b: vb,
                difference: diff,
                ratio: (va != 0.0).then(|| vb / va),
                force_change,
                significant: force_change > threshold && beyond_noise,
            }
        })
        .collect();
    let mmg = mmg_rows(a, b, amp, threshold);
    let mmg_channel_amplitude = mmg.as_ref().map(|(c, _)| *c);
    rows.extend(mmg.into_iter().flat_map(|(_, r)| r));
    rows.sort_by(|x, y| y.force_change.total_cmp(&x.force_change));
    Comparison {
        rows,
        threshold,
        channel_amplitude: channel,
        mmg_channel_amplitude,
    }
}

/// A's MMG force `[X′, Y′, N′]` (pmm's prime at U0: ½ρL²U0², × L for N; hull,
/// propeller, rudder, less the added masses' inertia) at the five tests' states: the
/// four of [`test_state`] at δ = 0 and a rudder sweep δ = δ̂ cos θ straight ahead.
fn mmg_forces(
    model: &crate::devices::mmg::Mmg,
    file: &CoefficientFile,
    amp: &TestAmplitudes,
) -> Vec<[f64; 3]> {
    let (l, u0) = (file.ship.lpp, file.reference_speed);
    let q = 0.5 * file.ship.rho * l * l * u0 * u0;
    let n = model.rps(0.0);
    let mut out = Vec::with_capacity(5 * 64);
    for kind in 0..5 {
        for i in 0..64 {
            let theta = std::f64::consts::TAU * i as f64 / 64.0;
            let (s, delta) = if kind < 4 {
                (test_state(kind, amp, theta), 0.0)
            } else {
                (
                    test_state(0, &TestAmplitudes { u: 0.0, ..*amp }, theta),
                    amp.delta * theta.cos(),
                )
            };
            let (u, v, r) = (u0 * (1.0 + s.du), s.v * u0, s.r * u0 / l);
            let acc = u0 * u0 / l;
            let f = model.hydrodynamic(
                (u, v, r),
                delta,
                n,
                [s.udot * acc, s.vdot * acc, s.rdot * acc / l],
            );
            out.push([f[0] / q, f[1] / q, f[2] / (q * l)]);
        }
    }
    out
}

/// The MMG rows (when A has an `mmg` block): each parameter of A's block (but the
/// given dimensions), B's value in A's prime system, and as its force change the
/// largest change of A's MMG force over the five tests' states when that one parameter
/// takes B's value, relative to the channel's amplitude (A's largest |force′| over the
/// same states). Returns (the channel amplitudes, the rows).
fn mmg_rows(
    a: &CoefficientFile,
    b: &CoefficientFile,
    amp: &TestAmplitudes,
    threshold: f64,
) -> Option<([f64; 3], Vec<Row>)> {
    use crate::devices::mmg::{is_dimension, Mmg};
    let ba = a.mmg.as_ref()?;
    let prepare = |block: &crate::devices::mmg::MmgBlock| {
        Mmg::new(block, a.ship.lpp, a.ship.rho, a.ship.draft).ok()
    };
    let base = mmg_forces(&prepare(ba)?, a, amp);
    let mut channel = [0.0f64; 3];
    for f in &base {
        for c in 0..3 {
            channel[c] = channel[c].max(f[c].abs());
        }
    }
    let bb = b
        .mmg
        .as_ref()
        .map(|bb| bb.in_prime(ba.prime, b.ship.lpp, b.ship.draft.unwrap_or(b.ship.lpp)));
    let rows = ba
        .parameters()
        .into_iter()
        .filter(|(n, _)| !is_dimension(n))
        .map(|(name, pa)| {
            let pb = bb.as_ref().and_then(|bb| bb.parameter(&name));
            let (va, vb) = (pa.value(), pb.map_or(0.0, |p| p.value()));
            let mut changed = ba.clone();
            if let Some(p) = changed.parameter_mut(&name) {
                *p = p.with_value(vb);
            }
            // A value B's model cannot take (a rate, a K_T that no longer crosses
            // zero) changes the force without bound.
            let force_change = match prepare(&changed) {
                Some(m) => mmg_forces(&m, a, amp)
                    .iter()
                    .zip(&base)
                    .flat_map(|(x, y)| {
                        (0..3).map(move |c| (x[c] - y[c]).abs() / channel[c].max(f64::MIN_POSITIVE))
                    })
                    .fold(0.0, f64::max),
                None => f64::INFINITY,
            };
            let beyond_noise = match (pa.se(), pb.and_then(|p| p.se())) {
                (Some(sa), Some(sb)) => (vb - va).abs() > 2.0 * sa.hypot(sb),
                _ => true,
            };
            Row {
                name,
                a: va,
                b: vb,
                difference: vb - va,
                ratio: (va != 0.0).then(|| vb / va),
                force_change,
                significant: force_change > threshold && beyond_noise && va != vb,
            }
        })
        .collect();
    Some((channel, rows))
}

/// The increment B − A as a coefficient set (A's ship and conventions), so that
/// A + increment = B term by term.
pub fn increment(a: &CoefficientFile, b: &CoefficientFile) -> CoefficientFile {
    let (ta, tb) = (&a.derivatives, &b.derivatives);
    let mut derivatives = crate::coefficients::Derivatives::default();
    let mut all: Vec<Term> = ta.keys().cloned().collect();
    for t in tb.keys() {
        if !ta.contains_key(t) {
            all.push(t.clone());
        }
    }
    // A term is known where each parent has a variance for it or does not have it.
    let known: Vec<Term> = all
        .iter()
        .filter(|t| {
            [&ta, &tb]
                .iter()
                .all(|m| m.get(*t).is_none_or(|d| d.se.is_some()))
        })
        .cloned()
        .collect();
    let covariance = crate::coefficients::increment_covariance(a, b, &known);
    for t in all {
        let va = ta.get(&t).map_or(0.0, |d| d.nd);
        let vb = tb.get(&t).map_or(0.0, |d| d.nd);
        let se = match (ta.get(&t).and_then(|d| d.se), tb.get(&t).and_then(|d| d.se)) {
            (Some(x), Some(y)) => Some(x.hypot(y)),
            _ => None,
        };
        derivatives.insert(
            t.clone(),
            Derivative {
                prior: None,
                nd: vb - va,
                si: None,
                se,
                from: Some(format!("{} − {}", b.name, a.name)),
                method: Some("increment".into()),
            },
        );
    }
    // With a joint covariance, se is the square root of its diagonal.
    if let Some(c) = &covariance {
        c.set_se(&mut derivatives);
    }
    CoefficientFile {
        format: a.format.clone(),
        speed_scaling: a.speed_scaling,
        rigid_body: a.rigid_body,
        // B − A holds where both parents were identified.
        validity: match (a.validity, b.validity) {
            (Some(x), Some(y)) => Some(x.intersect(&y)),
            (x, y) => x.or(y),
        },
        covariance,
        ..CoefficientFile::new(
            format!("increment: {} − {}", b.name, a.name),
            a.ship.clone(),
            a.reference_speed,
            derivatives,
        )
    }
}

impl Comparison {
    /// Writes `comparison.csv` ([`Comparison::to_csv`]) and
    /// `increment.coefficients.json` (the set B − A of [`increment`]) into `dir`
    /// (created), atomically; returns the two paths.
    ///
    /// # Errors
    /// [`crate::coefficients::WriteError`] when a file cannot be written into `dir`.
    pub fn write_files(
        &self,
        dir: &std::path::Path,
        increment: &CoefficientFile,
    ) -> Result<[std::path::PathBuf; 2], crate::coefficients::WriteError> {
        use crate::coefficients::WriteError;
        let p = self.write_csv(dir)?;
        let q = dir.join("increment.coefficients.json");
        increment.write(&q).map_err(WriteError::at(&q))?;
        Ok([p, q])
    }

    /// Writes `comparison.csv` alone into `dir` (created), atomically; returns its path.
    ///
    /// # Errors
    /// [`crate::coefficients::WriteError`] when the file cannot be written into `dir`.
    pub fn write_csv(
        &self,
        dir: &std::path::Path,
    ) -> Result<std::path::PathBuf, crate::coefficients::WriteError> {
        use crate::coefficients::{write_atomic, WriteError};
        std::fs::create_dir_all(dir).map_err(WriteError::at(dir))?;
        let p = dir.join("comparison.csv");
        write_atomic(&p, self.to_csv().as_bytes()).map_err(WriteError::at(&p))?;
        Ok(p)
    }

    /// `comparison.csv`: `name, a, b, difference, ratio, force_change, significant`.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("name,a,b,difference,ratio,force_change,significant\n");
        for r in &self.rows {
            s.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                r.name,
                r.a,
                r.b,
                r.difference,
                r.ratio.map_or(String::new(), |x| x.to_string()),
                r.force_change,
                r.significant
            ));
        }
        s
    }

    /// A table for people: the derivatives (× 1e5) and the MMG parameters (as they
    /// are), each ranked by force change (in %).
    pub fn to_table(&self, top: usize) -> String {
        let (mmg, terms): (Vec<&Row>, Vec<&Row>) =
            self.rows.iter().partition(|r| r.name.starts_with("mmg."));
        let mut s = String::new();
        let sig = format!(
            "significant: > {:.0} % of the channel's amplitude and beyond 2σ where known",
            100.0 * self.threshold
        );
        if !terms.is_empty() {
            s.push_str(&format!(
                "derivatives ranked by the change of their force contribution (× 1e5; {sig})\n"
            ));
            table(&mut s, &terms[..terms.len().min(top)], &|x| {
                format!("{:.3}", x * 1e5)
            });
        }
        if !mmg.is_empty() {
            s.push_str(&format!(
                "MMG parameters ranked by the change of A's force when each alone takes B's value ({sig})\n"
            ));
            table(&mut s, &mmg[..mmg.len().min(top)], &|x| {
                crate::core::text::num_sig(x, 4)
            });
        }
        s
    }
}

/// Rows of [`Comparison::to_table`], values written by `value`.
fn table(s: &mut String, rows: &[&Row], value: &dyn Fn(f64) -> String) {
    let w = rows
        .iter()
        .map(|r| r.name.chars().count())
        .max()
        .unwrap_or(4)
        .max(10);
    s.push_str(&format!(
        "  {:<w$} {:>12} {:>12} {:>12} {:>8} {:>9}  \n",
        "term", "A", "B", "B − A", "B/A", "ΔF [%]"
    ));
    for r in rows {
        let change = if r.force_change.is_finite() {
            format!("{:.2}", 100.0 * r.force_change)
        } else {
            "no model".into()
        };
        s.push_str(&format!(
            "  {:<w$} {:>12} {:>12} {:>12} {:>8} {:>9}  {}\n",
            r.name,
            value(r.a),
            value(r.b),
            value(r.difference),
            r.ratio.map_or("—".into(), |x| format!("{x:.3}")),
            change,
            if r.significant { "significant" } else { "" }
        ));
    }
}
