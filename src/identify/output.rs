//! What identification writes: the coefficient files (spec §3, with the validity
//! envelope) and the diagnostics.

use crate::coefficients::{CoefficientFile, Derivative};
use crate::core::terms::Force;
use crate::identify::groups::same_speed;
use crate::identify::report::GroupResult;
use crate::identify::report::IdentifyReport;
use crate::ingest::Campaign;
use std::collections::BTreeMap;

impl IdentifyReport {
    /// The `<config>.diagnostics.json` of a configuration: each run's fits (series,
    /// standard errors, residuals, convergence), the groups, the reconstruction, the
    /// polynomial route and the warnings.
    pub fn diagnostics(
        &self,
        campaign: &crate::ingest::Campaign,
        config: &str,
    ) -> serde_json::Value {
        let report = self;
        let runs: Vec<serde_json::Value> = report
        .runs
        .iter()
        .filter(|r| r.spec.config == config)
        .map(|r| {
            let channels: serde_json::Map<String, serde_json::Value> = Force::ALL
                .iter()
                .map(|f| {
                    let fit = &r.fits[f.index()];
                    (
                        f.letter().to_string(),
                        serde_json::json!({
                            "series": fit.series,
                            "standard_errors": fit.standard_errors(),
                            "residual_rms": fit.residual_rms,
                            "signal_rms": fit.signal_rms,
                            "samples": fit.samples,
                            "convergence": r.convergence[f.index()],
                        }),
                    )
                })
                .collect();
            serde_json::json!({
                "id": r.spec.id,
                "test": r.spec.motion.kind,
                "speed": r.spec.motion.speed,
                "omega": r.spec.motion.omega,
                "omega_prime": r.spec.motion.omega_prime(campaign.ship.lpp),
                "amplitude": {"u": r.spec.motion.u_amp, "v": r.spec.motion.v_amp, "r": r.spec.motion.r_amp},
                "phase_time": r.spec.motion.phase_time,
                "measured_motion": r.measured.as_ref().map(|m| m.to_json()),
                "channels": channels,
            })
        })
        .collect();
        let polynomials: Vec<serde_json::Value> = report
        .runs
        .iter()
        .filter(|r| r.spec.config == config)
        .filter_map(|r| crate::identify::polynomial::polynomial_route(r, campaign.ship.lpp, campaign.ship.rho))
        .flatten()
        .map(|p| serde_json::json!({"run": p.run, "test": p.test, "channel": p.force.letter().to_string(), "a_b_c_d": p.coef}))
        .collect();
        let groups: Vec<&crate::identify::report::GroupResult> = report
            .groups
            .iter()
            .filter(|g| g.config == config)
            .collect();
        let warnings: Vec<&crate::identify::report::Warning> = report.warnings.iter().collect();
        serde_json::json!({
            "campaign": campaign.path,
            "config": config,
            "reference_speed": campaign.reference_speed,
            "groups": groups,
            "runs": runs,
            "reconstruction": report.reconstruction,
            "polynomials": polynomials,
            "warnings": warnings,
        })
    }

    /// Writes each configuration's `<config>.coefficients.json` and
    /// `<config>.diagnostics.json` into `dir` (created), atomically; returns the paths,
    /// two per configuration.
    ///
    /// # Errors
    /// [`crate::coefficients::WriteError`] when a file cannot be written in `dir`.
    pub fn write_files(
        &self,
        dir: &std::path::Path,
        campaign: &Campaign,
    ) -> Result<Vec<std::path::PathBuf>, crate::coefficients::WriteError> {
        use crate::coefficients::{write_atomic, WriteError};
        std::fs::create_dir_all(dir).map_err(WriteError::at(dir))?;
        let mut written = Vec::new();
        for (config, file) in self.coefficient_files(campaign) {
            let stem = crate::core::strict::file_stem(&config);
            let p = dir.join(format!("{stem}.coefficients.json"));
            file.write(&p).map_err(WriteError::at(&p))?;
            let text = serde_json::to_string_pretty(&self.diagnostics(campaign, &config))
                .expect("diagnostics serialize");
            let d = dir.join(format!("{stem}.diagnostics.json"));
            write_atomic(&d, text.as_bytes()).map_err(WriteError::at(&d))?;
            written.extend([p, d]);
        }
        for (config, file) in self.mmg_files(campaign) {
            let stem = crate::core::strict::file_stem(&config);
            let p = dir.join(format!("{stem}.mmg.coefficients.json"));
            file.write(&p).map_err(WriteError::at(&p))?;
            let fit = self
                .mmg
                .iter()
                .find(|m| m.config == config)
                .expect("listed");
            let text = serde_json::to_string_pretty(fit).expect("diagnostics serialize");
            let d = dir.join(format!("{stem}.mmg.diagnostics.json"));
            write_atomic(&d, text.as_bytes()).map_err(WriteError::at(&d))?;
            written.extend([p, d]);
        }
        Ok(written)
    }

    /// The MMG coefficient file of each configuration identified with `static_table.mmg`
    /// (its `derivatives` empty: the MMG block holds the whole model).
    pub fn mmg_files(&self, campaign: &Campaign) -> BTreeMap<String, CoefficientFile> {
        self.mmg
            .iter()
            .map(|m| {
                let name = if campaign.name.is_empty() {
                    format!("{} (MMG)", m.config)
                } else {
                    format!("{} — {} (MMG)", campaign.name, m.config)
                };
                let file = CoefficientFile {
                    source: m.block.source.clone(),
                    notes: Some(serde_json::json!(m.notes)),
                    validity: Some(m.validity),
                    mmg: Some(m.block.clone()),
                    ..CoefficientFile::new(
                        name,
                        campaign.ship.clone(),
                        campaign.reference_speed,
                        Default::default(),
                    )
                };
                (m.config.clone(), file)
            })
            .collect()
    }

    /// The identified model of the group a run belongs to (its configuration and
    /// speed), in SI: what the reconstruction and the fit plots evaluate along the run.
    pub fn model_of_run(&self, run: &str) -> Option<crate::coefficients::Model> {
        self.groups
            .iter()
            .find(|g| g.runs.iter().any(|r| r == run))
            .map(GroupResult::model)
    }

    /// The group of a config at the reference speed (or its lowest speed).
    pub fn reference_group(&self, config: &str, reference_speed: f64) -> Option<&GroupResult> {
        let mine: Vec<&GroupResult> = self.groups.iter().filter(|g| g.config == config).collect();
        mine.iter()
            .find(|g| same_speed(g.speed, reference_speed))
            .or_else(|| mine.first())
            .copied()
    }

    /// The envelope of the motion the runs of `config` covered, in the prime system of
    /// the reference speed `u0` (spec §3 `validity`): Δu′ from the carriage speeds and
    /// the surge amplitudes, v′ and r′ from the sway and yaw amplitudes (±, whatever the
    /// amplitude's sign). PMM runs hold δ at zero, so no δ range is given.
    pub fn validity(&self, config: &str, lpp: f64, u0: f64) -> crate::coefficients::Validity {
        let mut u = [0.0f64; 2];
        let mut v = [0.0f64; 2];
        let mut r = [0.0f64; 2];
        let widen = |range: &mut [f64; 2], lo: f64, hi: f64| {
            range[0] = range[0].min(lo);
            range[1] = range[1].max(hi);
        };
        for run in self.runs.iter().filter(|r| r.spec.config == config) {
            let m = &run.spec.motion;
            let du = (m.speed - u0) / u0;
            let ua = m.u_amp.abs() / u0;
            widen(&mut u, du - ua, du + ua);
            let va = m.v_amp.abs() / u0;
            widen(&mut v, -va, va);
            let ra = m.r_amp.abs() * lpp / u0;
            widen(&mut r, -ra, ra);
        }
        crate::coefficients::Validity {
            u: Some(u),
            v: Some(v),
            r: Some(r),
            d: None,
        }
    }

    /// Coefficient files, one per configuration, at the reference speed.
    pub fn coefficient_files(&self, campaign: &Campaign) -> BTreeMap<String, CoefficientFile> {
        let mut out = BTreeMap::new();
        for config in campaign.configs() {
            let statics = self.statics.iter().find(|s| s.config == config);
            let Some(g) = self
                .reference_group(&config, campaign.reference_speed)
                .cloned()
                .or_else(|| statics.map(|s| s.as_group()))
            else {
                continue;
            };
            let (g, static_notes) = match (statics, g.runs.is_empty()) {
                (Some(s), false) => with_statics(g, s),
                _ => (g, Vec::new()),
            };
            let derivatives = g
                .derivatives
                .iter()
                .map(|d| {
                    (
                        d.term.clone(),
                        Derivative {
                            prior: None,
                            nd: d.nd,
                            si: Some(d.si),
                            se: Some(d.se),
                            from: Some(d.from.clone()),
                            method: Some(d.method.name().into()),
                        },
                    )
                })
                .collect();
            let name = if campaign.name.is_empty() {
                config.clone()
            } else {
                format!("{} — {config}", campaign.name)
            };
            // Dynamometer totals kept as totals (no mass given): the rigid body is in.
            let folded = campaign.runs.iter().any(|r| {
                r.config == config
                    && matches!(r.forces, crate::ingest::Forces::Total { body: None })
            });
            let mut notes = static_notes;
            if folded {
                notes.push("identified from dynamometer totals without the tested body's mass and inertia: the derivatives fold the rigid body in, the acceleration derivatives included (Yvdot holds −m′, Nrdot −I′z); identify again with model (or ship) mass, izz and xg for hydrodynamic derivatives".to_string());
            }
            if let Some(fs) = &campaign.full_scale {
                notes.push(format!(
                    "identified at model scale 1:{} (model Lpp {} m, U0 {} m/s) for the ship of Lpp {} m; `pmm scale` carries the set to the ship (Froude-similar speed {} m/s)",
                    crate::core::text::num_sig(fs.scale, 6),
                    crate::core::text::num_sig(campaign.ship.lpp, 6),
                    crate::core::text::num_sig(g.speed, 6),
                    crate::core::text::num_sig(fs.ship.lpp, 6),
                    crate::core::text::num_sig(g.speed * fs.scale.sqrt(), 6)
                ));
            }
            out.insert(
                config.clone(),
                CoefficientFile {
                    notes: (!notes.is_empty()).then(|| serde_json::json!(notes)),
                    rigid_body: if folded {
                        crate::coefficients::RigidBody::InDerivatives
                    } else {
                        crate::coefficients::RigidBody::Separate
                    },
                    validity: Some(match (statics, g.runs.is_empty()) {
                        (Some(st), true) => st.validity,
                        (Some(st), false) => self
                            .validity(&config, campaign.ship.lpp, g.speed)
                            .union(&st.validity),
                        (None, _) => self.validity(&config, campaign.ship.lpp, g.speed),
                    }),
                    covariance: g.covariance_block(),
                    ..CoefficientFile::new(name, campaign.ship.clone(), g.speed, derivatives)
                },
            );
        }
        out
    }
}

/// A PMM group with the static terms it does not give added (independent data: the
/// covariance is block-diagonal); a term both give keeps the PMM value, and a note says
/// so with both values.
fn with_statics(
    mut g: GroupResult,
    s: &crate::identify::report::StaticFit,
) -> (GroupResult, Vec<String>) {
    let mut notes = Vec::new();
    let n0 = g.derivatives.len();
    let mut added: Vec<usize> = Vec::new();
    for (k, d) in s.derivatives.iter().enumerate() {
        match g.derivatives.iter().find(|x| x.term == d.term) {
            Some(p) => notes.push(format!(
                "{}: PMM {} ± {}, static {} ± {}; the PMM value is kept",
                d.term.name(),
                crate::core::text::num_sig(p.nd, 5),
                crate::core::text::num_sig(p.se, 2),
                crate::core::text::num_sig(d.nd, 5),
                crate::core::text::num_sig(d.se, 2)
            )),
            None => {
                g.derivatives.push(d.clone());
                added.push(k);
            }
        }
    }
    let n = g.derivatives.len();
    if g.covariance.len() != n0 || g.covariance.iter().any(|r| r.len() != n0) {
        // No joint covariance to extend (the file then carries the se only).
        g.covariance = Vec::new();
        return (g, notes);
    }
    let mut cov = vec![vec![0.0; n]; n];
    for (row, old) in cov.iter_mut().zip(&g.covariance) {
        row[..n0].copy_from_slice(old);
    }
    for (a, &i) in added.iter().enumerate() {
        for (b, &j) in added.iter().enumerate() {
            cov[n0 + a][n0 + b] = s.covariance[i][j];
        }
    }
    g.covariance = cov;
    (g, notes)
}
