//! The report's sections, in reading order: validity first, then the inputs, the
//! stages, the identification, the comparison, the turns, the rankings, the maneuver
//! uncertainty, the reduced models and the fits.

use super::stage::{f3, opt3, plot_block, ReportCtx, Status};
use crate::core::strict::file_stem;
use crate::present::report::{Block, Section, Table};
use crate::studies::sensitivity::{Deviation, Ranked};

/// Every section of the report, in order.
pub(super) fn sections(r: &ReportCtx) -> Vec<Section> {
    let mut sections = Vec::new();

    validity(r, &mut sections);
    headline(r, &mut sections);
    inputs(r, &mut sections);
    stages(r, &mut sections);
    identification(r, &mut sections);
    comparison(r, &mut sections);
    turning(r, &mut sections);
    ranking(r, &mut sections);
    super::uncertainty::uncertainty_sections(r, &mut sections);
    super::measured::measured_sections(r, &mut sections);
    super::stability::stability_sections(r, &mut sections);
    reduction(r, &mut sections);
    fits(r, &mut sections);
    sections
}

/// The validity of the results first: stages not valid or failed, and each
/// simulated turn's divergence and envelope findings.
fn validity(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { stages, res, .. } = *r;
    // Validity first: what a reader must know before reading any number.
    let mut validity = Vec::new();
    for s in stages {
        match &s.status {
            Status::Invalid(w) => validity.push(format!("{} — NOT VALID: {w}", s.stage)),
            Status::Failed(w) => validity.push(format!("{} — FAILED: {w}", s.stage)),
            _ => {}
        }
    }
    for (config, v) in &res.validity {
        for m in v.messages() {
            validity.push(format!("{config}: {m}"));
        }
    }
    sections.push(Section {
        title: "Validity of the results".into(),
        blocks: vec![if validity.is_empty() {
            Block::Text("Every stage ran; every simulated maneuver stayed finite, below the divergence bounds and inside the motion the derivatives were identified from.".into())
        } else {
            Block::List(validity)
        }],
    });
}

/// The headline numbers, on the first page with the validity: each configuration's
/// linear derivatives with their standard errors, and each turn's measures with the
/// IMO MSC.137(76) verdicts (a diverged turn: not valid, no verdict).
fn headline(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx {
        identified, res, ..
    } = *r;
    let mut blocks = Vec::new();
    if !res.simulated.is_empty() {
        let rows = res
            .simulated
            .iter()
            .map(|(c, m)| {
                let valid = res
                    .validity
                    .iter()
                    .find(|(v, _)| v == c)
                    .is_none_or(|(_, v)| v.is_valid());
                let verdict = |x: Option<f64>, limit: f64| match (valid, x) {
                    (false, _) => "not valid".to_string(),
                    (true, None) => "–".to_string(),
                    (true, Some(x)) => {
                        format!("{:.2} {}", x, if x <= limit { "pass" } else { "FAIL" })
                    }
                };
                vec![
                    c.clone(),
                    verdict(m.advance_l, 4.5),
                    verdict(m.tactical_diameter_l, 5.0),
                    if valid {
                        f3(m.turning_diameter_l)
                    } else {
                        "not valid".into()
                    },
                ]
            })
            .collect();
        blocks.push(Block::Table(Table {
            caption: format!(
                "Turning circle ({}): measures and IMO MSC.137(76) verdicts (advance ≤ 4.5 L, tactical diameter ≤ 5 L)",
                r.opts.scenario_text
            ),
            header: ["config", "advance/L", "tactical D/L", "turning D/L"]
                .map(String::from)
                .to_vec(),
            rows,
        }));
    }
    if let Some((c, report)) = identified {
        let names = ["Yv", "Yr", "Nv", "Nr", "Yvdot", "Nrdot"];
        let mut rows = Vec::new();
        for config in c.configs() {
            let Some(g) = report.reference_group(&config, c.reference_speed) else {
                continue;
            };
            let mut row = vec![config.clone()];
            for n in names {
                row.push(
                    g.derivatives
                        .iter()
                        .find(|d| d.term.name() == n)
                        .map_or("–".into(), |d| {
                            format!("{:.1} ± {:.1}", d.nd * 1e5, d.se * 1e5)
                        }),
                );
            }
            rows.push(row);
        }
        let mut header = vec!["config".to_string()];
        header.extend(names.iter().map(|n| n.to_string()));
        blocks.push(Block::Table(Table {
            caption: "Key derivatives × 10⁵ ± one standard error (prime system, U0)".into(),
            header,
            rows,
        }));
    }
    if !blocks.is_empty() {
        sections.push(Section {
            title: "Headline numbers".into(),
            blocks,
        });
    }
}

/// The inputs: manifest, command, maneuver, ship and runs.
fn inputs(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx {
        identified,
        opts,
        campaign_path,
        ..
    } = *r;
    // Inputs.
    let mut inputs = vec![Block::List(vec![
        format!("campaign manifest: {}", campaign_path.display()),
        format!(
            "pmm {} — command: {}",
            env!("CARGO_PKG_VERSION"),
            opts.command
        ),
        format!(
            "maneuver: {}; models added to each configuration: {}",
            opts.scenario_text,
            if opts.extra_paths.is_empty() {
                "none".into()
            } else {
                opts.extra_paths.join(", ")
            }
        ),
    ])];
    if let Some((c, _)) = identified {
        inputs.push(Block::Text(format!(
            "Ship: Lpp {} m, ρ {} kg/m³; reference speed U0 = {} m/s.",
            c.ship.lpp, c.ship.rho, c.reference_speed
        )));
        inputs.push(Block::Table(Table {
            caption: "Runs".into(),
            header: [
                "id",
                "config",
                "test",
                "U [m/s]",
                "ω [rad/s]",
                "ω′",
                "û [m/s]",
                "v̂ [m/s]",
                "r̂ [rad/s]",
                "file",
                "format",
            ]
            .map(String::from)
            .to_vec(),
            rows: c
                .runs
                .iter()
                .map(|r| {
                    let m = &r.motion;
                    vec![
                        r.id.clone(),
                        r.config.clone(),
                        m.kind.to_string(),
                        format!("{}", m.speed),
                        format!("{:.6}", m.omega),
                        format!("{:.3}", m.omega_prime(c.ship.lpp)),
                        format!("{:.4}", m.u_amp),
                        format!("{:.4}", m.v_amp),
                        format!("{:.5}", m.r_amp),
                        r.file
                            .file_name()
                            .map(|f| f.to_string_lossy().into_owned())
                            .unwrap_or_default(),
                        r.format.name().into(),
                    ]
                })
                .collect(),
        }));
    }
    sections.push(Section {
        title: "Inputs".into(),
        blocks: inputs,
    });
}

/// How each stage ended.
fn stages(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { stages, .. } = *r;
    // Stages so far (the report stage itself is added below).
    let stage_lines: Vec<String> = stages
        .iter()
        .map(|s| match &s.status {
            Status::Ok => format!("{}: ok ({} files)", s.stage, s.outputs.len()),
            Status::Failed(w) => format!("failed — {}: {w}", s.stage),
            Status::Skipped(w) => format!("{}: skipped ({w})", s.stage),
            Status::Invalid(w) => format!("{}: ran, not valid ({w})", s.stage),
        })
        .collect();
    sections.push(Section {
        title: "Stages".into(),
        blocks: vec![Block::List(stage_lines)],
    });
}

/// Warnings, derivatives (Tab. 6.2/6.3 layout) and reconstruction.
fn identification(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { identified, .. } = *r;
    if let Some((c, report)) = identified {
        let warn: Vec<String> = report.warnings.iter().map(|w| w.to_string()).collect();
        sections.push(Section {
            title: "Warnings".into(),
            blocks: vec![if warn.is_empty() {
                Block::Text("No physics or data warnings.".into())
            } else {
                Block::List(warn)
            }],
        });
        for config in c.configs() {
            let Some(g) = report.reference_group(&config, c.reference_speed) else {
                continue;
            };
            let (with_se, rows) = crate::present::table::cells(g);
            let head = if with_se { "× 1e5 ± se" } else { "× 1e5" };
            sections.push(Section {
                title: format!("Derivatives — {config}"),
                blocks: vec![
                    Block::Text(format!(
                        "Nondimensional derivatives (prime system, U = {} m/s) laid out as Tab. 6.2/6.3; X0, Y0, N0 from run `{}`.",
                        g.speed, g.t0_source
                    )),
                    Block::Table(Table {
                        caption: format!("{config}: hydrodynamic derivatives {head}"),
                        header: vec!["X".into(), head.into(), "Y".into(), head.into(), "N".into(), head.into()],
                        rows: rows
                            .iter()
                            .map(|r| r.iter().flat_map(|(n, v)| [n.clone(), v.clone()]).collect())
                            .collect(),
                    }),
                ],
            });
        }
        sections.push(Section {
            title: "Reconstruction".into(),
            blocks: vec![Block::Table(Table {
                caption: "RMS of record − identified model over the analysed window, relative to the record's range".into(),
                header: ["run", "X", "Y", "N"].map(String::from).to_vec(),
                rows: report
                    .reconstruction
                    .iter()
                    .map(|r| vec![r.run.clone(), format!("{:.2e}", r.nrms[0]), format!("{:.2e}", r.nrms[1]), format!("{:.2e}", r.nrms[2])])
                    .collect(),
            })],
        });
    }
}

/// The comparison of the first two configurations.
fn comparison(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { res, .. } = *r;
    if let Some((a, b, cmp)) = &res.comparison {
        sections.push(Section {
            title: format!("Comparison — {a} against {b}"),
            blocks: vec![Block::Table(Table {
                caption: format!(
                    "The 20 largest changes of a force contribution at the tests' amplitudes (significant above {} of the channel's amplitude)",
                    cmp.threshold
                ),
                header: ["derivative", &format!("{a} × 1e5"), &format!("{b} × 1e5"), "ratio", "force change", "significant"].map(String::from).to_vec(),
                rows: cmp
                    .rows
                    .iter()
                    .take(20)
                    .map(|r| vec![
                        r.name.clone(),
                        format!("{:.3}", r.a * 1e5),
                        format!("{:.3}", r.b * 1e5),
                        r.ratio.map_or("–".into(), |x| format!("{x:.3}")),
                        format!("{:.4}", r.force_change),
                        if r.significant { "yes" } else { "" }.into(),
                    ])
                    .collect(),
            })],
        });
    }
}

/// The reference turning circle of every configuration.
fn turning(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { out, res, opts, .. } = *r;
    if !res.simulated.is_empty() {
        let mut blocks = vec![Block::Table(Table {
            caption: format!("Turning circle: {}", opts.scenario_text),
            header: [
                "config",
                "advance/L",
                "tactical D/L",
                "turning D/L",
                "drift [°]",
                "U/U0",
                "r′ = rL/U",
            ]
            .map(String::from)
            .to_vec(),
            rows: res
                .simulated
                .iter()
                .map(|(c, m)| {
                    vec![
                        c.clone(),
                        opt3(m.advance_l),
                        opt3(m.tactical_diameter_l),
                        f3(m.turning_diameter_l),
                        f3(m.drift_deg),
                        f3(m.speed_ratio),
                        f3(m.r_prime),
                    ]
                })
                .collect(),
        })];
        for (c, _) in &res.simulated {
            blocks.extend(plot_block(
                out,
                &format!("simulate/{}/track.svg", file_stem(c)),
                &format!("{c}: track"),
            ));
        }
        sections.push(Section {
            title: "Turning circles".into(),
            blocks,
        });
    }
}

/// Mucha's ranking of every valid configuration.
fn ranking(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { out, res, .. } = *r;
    for (c, r) in &res.ranked {
        let sig = r.significant();
        let mut blocks = vec![
            Block::Text(format!(
                "Each {} scaled by {} %, the same turning circle simulated; error = {}·Δadvance + {}·Δtactical + {}·Δturning (% of the unperturbed turn: advance {:.3} L, tactical {:.3} L, turning {:.3} L). Significant above {} %: {}.",
                r.subject(),
                crate::core::text::num(r.rows.first().map_or(0.0, |x| x.perturbation * 100.0)),
                r.weights.advance, r.weights.tactical, r.weights.turning,
                r.original.advance_l, r.original.tactical_l, r.original.turning_l,
                r.threshold,
                if sig.is_empty() { "none".into() } else { sig.join(", ") }
            )),
            Block::Table(Table {
                caption: format!("{c}: the 15 most sensitive {}s (Tab. 6.7 layout)", r.subject()),
                header: [r.subject(), "advance/L", "w·Δ", "tactical D/L", "w·Δ", "turning D/L", "w·Δ", "error [%]"].map(String::from).to_vec(),
                rows: r
                    .rows
                    .iter()
                    .take(15)
                    .map(|row| {
                        let p = row.parameters;
                        let d = row.deviation;
                        vec![
                            row.name.clone(),
                            opt3(p.map(|p| p.advance_l)),
                            opt3(d.map(|d| d.advance)),
                            opt3(p.map(|p| p.tactical_l)),
                            opt3(d.map(|d| d.tactical)),
                            opt3(p.map(|p| p.turning_l)),
                            opt3(d.map(|d| d.turning)),
                            d.map_or_else(|| row.failure.clone().unwrap_or_default(), |d| f3(d.error)),
                        ]
                    })
                    .collect(),
            }),
        ];
        blocks.extend(plot_block(
            out,
            &format!("rank/{}/sensitivity.svg", file_stem(c)),
            &format!("{c}: sensitivity ranking"),
        ));
        sections.push(Section {
            title: format!("Sensitivity — {c}"),
            blocks,
        });
    }
}

/// The reduced models against the full ones.
fn reduction(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { res, opts, .. } = *r;
    for x in &res.reduced {
        let (c, red, f, g) = (&x.config, &x.reduction, &x.full_turn, &x.reduced_turn);
        let d = Deviation::between(g, f, &opts.rank.weights);
        let mut blocks = vec![
            Block::Text(format!(
                "{} — kept {} derivatives: {}.",
                red.file.name,
                red.kept.len(),
                red.kept.join(", ")
            )),
            Block::Table(Table {
                caption: format!("{c}: reduced against full model"),
                header: [
                    "model",
                    "advance/L",
                    "tactical D/L",
                    "turning D/L",
                    "drift [°]",
                ]
                .map(String::from)
                .to_vec(),
                rows: vec![
                    vec![
                        "full".into(),
                        f3(f.advance_l),
                        f3(f.tactical_l),
                        f3(f.turning_l),
                        f3(f.drift_deg),
                    ],
                    vec![
                        "reduced".into(),
                        f3(g.advance_l),
                        f3(g.tactical_l),
                        f3(g.turning_l),
                        f3(g.drift_deg),
                    ],
                ],
            }),
            Block::Text(format!(
                "Weighted error of the reduced turn against the full: {:.3} %.",
                d.error
            )),
        ];
        for n in &red.notes {
            blocks.push(Block::Text(n.clone()));
        }
        blocks.push(Block::Table(Table {
            caption: format!(
                "{c}: reconstruction NRMS of each record, means removed (full → reduced)"
            ),
            header: [
                "run",
                "X full",
                "X reduced",
                "Y full",
                "Y reduced",
                "N full",
                "N reduced",
            ]
            .map(String::from)
            .to_vec(),
            rows: x
                .nrms
                .iter()
                .map(|n| {
                    let (a, b) = (n.full, n.reduced);
                    vec![
                        n.run.clone(),
                        format!("{:.4}", a[0]),
                        format!("{:.4}", b[0]),
                        format!("{:.4}", a[1]),
                        format!("{:.4}", b[1]),
                        format!("{:.4}", a[2]),
                        format!("{:.4}", b[2]),
                    ]
                })
                .collect(),
        }));
        sections.push(Section {
            title: format!("Reduced model — {c}"),
            blocks,
        });
    }
}

/// The fit plot of every run.
fn fits(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx {
        out, identified, ..
    } = *r;
    if let Some((c, report)) = identified {
        let mut blocks = Vec::new();
        for r in &c.runs {
            if report.runs.iter().any(|f| f.spec.id == r.id) {
                blocks.extend(plot_block(out, &format!("plots/{}-fit.svg", file_stem(&r.id)), &format!("run {}: record (black), Fourier regression (blue), identified model (red) over the last period", r.id)));
            }
        }
        sections.push(Section {
            title: "Fits".into(),
            blocks,
        });
    }
}
