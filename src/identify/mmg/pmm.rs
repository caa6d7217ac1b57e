//! Step 7: the hull's r terms and the added masses m_y, J_z from the configuration's
//! PMM runs (sway, yaw, combined sway-yaw), with the propeller and rudder the static
//! steps identified.
//!
//! Each run's analysed force records are its Fourier series of order K
//! ([`crate::core::fourier`]). Along the run's prescribed motion the MMG forces are
//! evaluated on a uniform grid of θ (64 points a period) and projected on the same
//! harmonics, which on whole periods is what the least-squares fit of a record does.
//! The harmonics of each channel then satisfy, run by run,
//!
//! ```text
//! F_meas,k − P_k[F_known] = Σ_j c_j P_k[φ_j]
//! ```
//!
//! with `F_known` the hull's v terms, the propeller, the rudder (δ = 0 at the PMM
//! runs' rate) and the added masses' known parts, and `φ_j` the unknowns' regressors:
//! `q r′`, `q v′² r′`, `q v′ r′²`, `q r′³` and `−v̇·½ρL³` in Y (m′_y); the same times L
//! and `−ṙ·½ρL⁵` in N (J′_z); `q v′ r′`, `q r′²` in X, whose `m_y v r` takes the m_y
//! just found (q = ½ρL²U², U² = u² + v², pmm's prime system). Every row is divided by
//! the run's ½ρL²U_run² (× L for N), so runs at different speeds weigh alike.
//!
//! A term enters only when the runs excite it: the r terms and J_z need yaw or
//! sway-yaw runs, v′²r′ and v′r′² (and X′vr) sway-yaw runs, m_y sway or sway-yaw runs;
//! the others stay borrowed and say so. Standard errors propagate each record's
//! Fourier-coefficient covariance (σ²(BᵀB)⁻¹) through the least squares, scaled by the
//! reduced χ² of the rows when that exceeds 1 (the Birge ratio, as in the Particle
//! Data Group's averages); records without noise estimate fall back to the rows'
//! residual variance.

use super::data::{push_with, Ctx, MmgIdentifyError, MmgValue};
use super::steps::block;
use crate::core::motion::TestKind;
use crate::devices::mmg::{Mmg, MmgBlock, MmgCovariance};
use crate::identify::run_fit::RunFit;
use nalgebra::{DMatrix, DVector};

/// Grid points per period for the projections.
const GRID: usize = 512;
/// The largest condition number of the column-normalized regression accepted.
const MAX_CONDITION: f64 = 1e8;

/// What the PMM step found: the fitted values in pmm's prime and the runs' |r′|max.
pub(super) struct PmmTerms {
    /// (parameter name, value in pmm's prime).
    pub(super) values: Vec<(String, f64)>,
    /// The largest |r′| the runs reached.
    pub(super) r_max: f64,
    /// What stayed borrowed, for the notes.
    pub(super) borrowed: Vec<&'static str>,
    /// The runs the values come from, as their `from` says.
    pub(super) from: String,
}

/// One grid point of a run: the motion and the known forces.
struct Sample {
    q: f64,
    /// L \[m\].
    l: f64,
    vp: f64,
    rp: f64,
    u: f64,
    v: f64,
    r: f64,
    udot: f64,
    vdot: f64,
    rdot: f64,
    /// Hull (v terms only) + propeller + rudder, X Y N \[N, N m\].
    known: [f64; 3],
}

/// A run's grid: its samples, its series' harmonics per channel, its prime scale.
struct RunGrid<'a> {
    fit: &'a RunFit,
    samples: Vec<Sample>,
    cos_sin: Vec<(Vec<f64>, Vec<f64>)>,
    q_run: f64,
}

/// The r-dependent hull parameters (pmm's names) the PMM step may fit, zeroed in the
/// model that gives the known forces.
const R_TERMS: [&str; 10] = [
    "Xvr", "Xrr", "Yr", "Yvvr", "Yvrr", "Yrrr", "Nr", "Nvvr", "Nvrr", "Nrrr",
];

/// Step 7 (see the module). `block` holds the static steps' values (MMG prime); `rps`
/// is the PMM runs' propeller rate. Returns None when no run is a sway, yaw or sway-yaw
/// run of the configuration.
pub(super) fn pmm_terms(
    ctx: &Ctx,
    block: &MmgBlock,
    fits: &[&RunFit],
    rho: f64,
    rps: f64,
    out: (
        &mut Vec<MmgValue>,
        &mut Vec<(String, f64)>,
        &mut Vec<MmgCovariance>,
    ),
) -> Result<Option<PmmTerms>, MmgIdentifyError> {
    let (values, rms, covs) = out;
    let step = "PMM r terms";
    let runs: Vec<&RunFit> = fits
        .iter()
        .copied()
        .filter(|f| f.spec.motion.kind != TestKind::Surge)
        .collect();
    if runs.is_empty() {
        return Ok(None);
    }
    let has = |k: &[TestKind]| runs.iter().any(|f| k.contains(&f.spec.motion.kind));
    let (yaw, sway_yaw) = (
        has(&[TestKind::Yaw, TestKind::SwayYaw]),
        has(&[TestKind::SwayYaw]),
    );
    let sway = has(&[TestKind::Sway, TestKind::SwayYaw]);
    let mut zeroed = block.clone();
    for name in R_TERMS {
        if let Some(p) = zeroed.parameter_mut(&format!("mmg.hull.{name}")) {
            *p = p.scaled(0.0);
        }
    }
    let model = Mmg::new(&zeroed, ctx.lpp, rho, Some(ctx.draft))
        .map_err(|e| ctx.err(step, e.to_string(), "check the static steps' values"))?;
    let grids: Vec<RunGrid> = runs
        .iter()
        .map(|f| grid(f, &model, ctx.lpp, rho, rps))
        .collect();
    let l = ctx.lpp;
    let q3 = 0.5 * rho * l.powi(3);
    let [mx, my_borrowed, jz_borrowed] = model.added;
    let from = format!("{} PMM runs ({})", runs.len(), kinds(&runs).join(", "));
    let to_mmg = ctx.lpp / ctx.draft;
    let mut found: Vec<(String, f64)> = Vec::new();
    // Y: the r terms and m′_y.
    let mut cols = r_columns(1, yaw, sway_yaw);
    let my_col = |s: &Sample| -s.vdot * q3;
    if sway {
        cols.push(("my", &my_col));
    }
    let known_y =
        |s: &Sample| s.known[1] - mx * s.u * s.r - if sway { 0.0 } else { my_borrowed * s.vdot };
    let y = solve(ctx, step, &grids, 1, 1.0, &cols, &known_y)?;
    let my = y.value("my").map_or(my_borrowed, |m| m * q3);
    y.record(&from, to_mmg, "Y", (values, rms, covs), &mut found);
    // N: the r terms and J′_z.
    let mut cols = r_columns(2, yaw, sway_yaw);
    let jz_col = |s: &Sample| -s.rdot * q3 * l * l;
    if yaw {
        cols.push(("Jz", &jz_col));
    }
    let known_n = |s: &Sample| s.known[2] - if yaw { 0.0 } else { jz_borrowed * s.rdot };
    let n = solve(ctx, step, &grids, 2, l, &cols, &known_n)?;
    n.record(&from, to_mmg, "N", (values, rms, covs), &mut found);
    // X: X′rr, X′vr, with the m_y just found in m_y v r.
    let known_x = |s: &Sample| s.known[0] + my * s.v * s.r - mx * s.udot;
    let x = solve(
        ctx,
        step,
        &grids,
        0,
        1.0,
        &r_columns(0, yaw, sway_yaw),
        &known_x,
    )?;
    x.record(&from, to_mmg, "X", (values, rms, covs), &mut found);
    let borrowed = R_TERMS
        .iter()
        .chain(&["my", "Jz"])
        .filter(|name| !found.iter().any(|(n, _)| n.ends_with(&format!(".{name}"))))
        .copied()
        .collect();
    let r_max = grids
        .iter()
        .flat_map(|g| g.samples.iter().map(|s| s.rp.abs()))
        .fold(0.0, f64::max);
    Ok(Some(PmmTerms {
        values: found,
        r_max,
        borrowed,
        from,
    }))
}

/// The hull's r-term regressors of channel `c` (0 X, 1 Y, 2 N) that the runs excite:
/// the r terms with yaw or sway-yaw runs, the v-r cross terms with sway-yaw runs.
fn r_columns(c: usize, yaw: bool, sway_yaw: bool) -> Vec<Column<'static>> {
    let mut cols: Vec<Column<'static>> = Vec::new();
    match c {
        0 => {
            if yaw {
                cols.push(("Xrr", &|s: &Sample| s.q * s.rp * s.rp));
            }
            if sway_yaw {
                cols.push(("Xvr", &|s: &Sample| s.q * s.vp * s.rp));
            }
        }
        1 => {
            if yaw {
                cols.push(("Yr", &|s: &Sample| s.q * s.rp));
                cols.push(("Yrrr", &|s: &Sample| s.q * s.rp.powi(3)));
            }
            if sway_yaw {
                cols.push(("Yvvr", &|s: &Sample| s.q * s.vp * s.vp * s.rp));
                cols.push(("Yvrr", &|s: &Sample| s.q * s.vp * s.rp * s.rp));
            }
        }
        _ => {
            if yaw {
                cols.push(("Nr", &|s: &Sample| s.q * s.l * s.rp));
                cols.push(("Nrrr", &|s: &Sample| s.q * s.l * s.rp.powi(3)));
            }
            if sway_yaw {
                cols.push(("Nvvr", &|s: &Sample| s.q * s.l * s.vp * s.vp * s.rp));
                cols.push(("Nvrr", &|s: &Sample| s.q * s.l * s.vp * s.rp * s.rp));
            }
        }
    }
    cols
}

/// A regressor: its pmm name and its dimensional value at a sample.
type Column<'a> = (&'static str, &'a dyn Fn(&Sample) -> f64);

/// The run kinds present, for `from`.
fn kinds(runs: &[&RunFit]) -> Vec<&'static str> {
    let mut k: Vec<&'static str> = runs.iter().map(|f| f.spec.motion.kind.as_str()).collect();
    k.sort_unstable();
    k.dedup();
    k
}

/// The run's grid of θ over one period, with the known forces.
fn grid<'a>(fit: &'a RunFit, model: &Mmg, lpp: f64, rho: f64, rps: f64) -> RunGrid<'a> {
    let m = &fit.spec.motion;
    let order = fit.fits[0].series.order();
    let mut samples = Vec::with_capacity(GRID);
    let mut cos_sin = Vec::with_capacity(GRID);
    for j in 0..GRID {
        let theta = std::f64::consts::TAU * j as f64 / GRID as f64;
        let t = m.phase_time + theta / m.omega;
        let st = m.state(t);
        let (u, v, r) = (m.speed + st.du, st.v, st.r);
        let speed2 = u * u + v * v;
        let speed = speed2.sqrt();
        let s0 = model.state(u, v, r, 0.0, rps);
        let known: [f64; 3] = std::array::from_fn(|c| s0.hull[c] + s0.propeller[c] + s0.rudder[c]);
        samples.push(Sample {
            q: 0.5 * rho * lpp * lpp * speed2,
            l: lpp,
            vp: v / speed,
            rp: r * lpp / speed,
            u,
            v,
            r,
            udot: st.udot,
            vdot: st.vdot,
            rdot: st.rdot,
            known,
        });
        let (c, s): (Vec<f64>, Vec<f64>) = (1..=order)
            .map(|k| {
                let (s, c) = (k as f64 * theta).sin_cos();
                (c, s)
            })
            .unzip();
        cos_sin.push((c, s));
    }
    RunGrid {
        fit,
        samples,
        cos_sin,
        q_run: 0.5 * rho * lpp * lpp * m.speed * m.speed,
    }
}

impl RunGrid<'_> {
    /// The harmonics `[A0, A1, B1, …]` of a function of the samples.
    fn project(&self, f: &dyn Fn(&Sample) -> f64) -> Vec<f64> {
        let order = self.cos_sin[0].0.len();
        let mut out = vec![0.0; 2 * order + 1];
        for (s, (c, sn)) in self.samples.iter().zip(&self.cos_sin) {
            let y = f(s);
            out[0] += y;
            for k in 0..order {
                out[1 + 2 * k] += 2.0 * y * c[k];
                out[2 + 2 * k] += 2.0 * y * sn[k];
            }
        }
        out.iter().map(|x| x / GRID as f64).collect()
    }

    /// The measured series' harmonics of channel `c`, in the same order.
    fn measured(&self, c: usize) -> Vec<f64> {
        let s = &self.fit.fits[c].series;
        let mut out = vec![s.a0];
        for k in 0..s.order() {
            out.push(s.a[k]);
            out.push(s.b[k]);
        }
        out
    }
}

/// One channel's least squares.
struct ChannelFit {
    names: Vec<&'static str>,
    x: DVector<f64>,
    cov: DMatrix<f64>,
    rms: f64,
}

impl ChannelFit {
    fn value(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|n| *n == name)
            .map(|i| self.x[i])
    }

    /// Pushes the values (MMG prime), the residual and the covariance block.
    fn record(
        &self,
        from: &str,
        to_mmg: f64,
        channel: &str,
        (values, rms, covs): (
            &mut Vec<MmgValue>,
            &mut Vec<(String, f64)>,
            &mut Vec<MmgCovariance>,
        ),
        found: &mut Vec<(String, f64)>,
    ) {
        if self.names.is_empty() {
            return;
        }
        let full: Vec<String> = self.names.iter().map(|n| param_name(n)).collect();
        for (i, name) in full.iter().enumerate() {
            push_with(
                values,
                name,
                self.x[i] * to_mmg,
                Some(self.cov[(i, i)].sqrt() * to_mmg),
                from.to_string(),
                "pmm",
            );
            found.push((name.clone(), self.x[i]));
        }
        rms.push((format!("hull {channel}, PMM runs' harmonics"), self.rms));
        let names: Vec<&str> = full.iter().map(String::as_str).collect();
        covs.push(block(&names, &self.cov, &vec![to_mmg; names.len()]));
    }
}

/// The block's name of a PMM step's parameter.
fn param_name(n: &str) -> String {
    match n {
        "my" | "Jz" => format!("mmg.added_mass.{n}"),
        _ => format!("mmg.hull.{n}"),
    }
}

/// The least squares of channel `c` over every run's harmonics (see the module).
fn solve(
    ctx: &Ctx,
    step: &'static str,
    grids: &[RunGrid],
    c: usize,
    lever: f64,
    cols: &[Column],
    known: &dyn Fn(&Sample) -> f64,
) -> Result<ChannelFit, MmgIdentifyError> {
    let names: Vec<&'static str> = cols.iter().map(|(n, _)| *n).collect();
    if cols.is_empty() {
        return Ok(ChannelFit {
            names,
            x: DVector::zeros(0),
            cov: DMatrix::zeros(0, 0),
            rms: 0.0,
        });
    }
    let per = grids[0].measured(c).len();
    let rows = grids.len() * per;
    let mut a = DMatrix::zeros(rows, cols.len());
    let mut y = DVector::zeros(rows);
    let mut sigma = DMatrix::zeros(rows, rows);
    let mut noise_known = true;
    for (g, grid) in grids.iter().enumerate() {
        let scale = 1.0 / (grid.q_run * lever);
        let meas = grid.measured(c);
        let kn = grid.project(known);
        for k in 0..per {
            y[g * per + k] = (meas[k] - kn[k]) * scale;
        }
        for (j, (_, f)) in cols.iter().enumerate() {
            for (k, p) in grid.project(f).into_iter().enumerate() {
                a[(g * per + k, j)] = p * scale;
            }
        }
        let fit = &grid.fit.fits[c];
        noise_known &= fit.sigma2.is_finite() && fit.sigma2 > 0.0;
        for i in 0..per {
            for k in 0..per {
                sigma[(g * per + i, g * per + k)] =
                    fit.sigma2 * fit.unscaled_covariance[(i, k)] * scale * scale;
            }
        }
    }
    let condition = condition(&a);
    if condition.is_nan() || condition > MAX_CONDITION || rows <= cols.len() {
        return Err(ctx.err(
            step,
            format!(
                "the PMM runs do not determine {} together (condition number {})",
                names
                    .iter()
                    .map(|n| param_name(n))
                    .collect::<Vec<_>>()
                    .join(", "),
                crate::core::text::num_sig(condition, 3)
            ),
            "add yaw runs at two r̂ or more, and sway-yaw runs at two v̂/r̂ ratios or more",
        ));
    }
    let ata_inv = (a.transpose() * &a)
        .try_inverse()
        .expect("a well-conditioned normal matrix inverts");
    let m = &ata_inv * a.transpose();
    let x = &m * &y;
    let r = &y - &a * &x;
    let dof = (rows - cols.len()) as f64;
    let cov = if noise_known {
        let chi2 = sigma.clone().try_inverse().map_or(f64::INFINITY, |inv| {
            (r.transpose() * inv * &r)[(0, 0)] / dof
        });
        let meas = &m * sigma * m.transpose();
        if chi2.is_finite() {
            meas * chi2.max(1.0)
        } else {
            ata_inv * (r.norm_squared() / dof)
        }
    } else {
        ata_inv * (r.norm_squared() / dof)
    };
    // M Σ Mᵀ is symmetric but for rounding; the file's blocks are exactly so.
    let cov = (&cov + cov.transpose()) * 0.5;
    Ok(ChannelFit {
        names,
        x,
        cov,
        rms: (r.norm_squared() / rows as f64).sqrt(),
    })
}

/// The condition number of `a` with its columns scaled to unit norm.
fn condition(a: &DMatrix<f64>) -> f64 {
    let mut a = a.clone();
    for mut col in a.column_iter_mut() {
        let n = col.norm();
        if n > 0.0 {
            col /= n;
        }
    }
    let sv = a.singular_values();
    let max = sv.max();
    let min = sv.min();
    if min > 0.0 {
        max / min
    } else {
        f64::INFINITY
    }
}
