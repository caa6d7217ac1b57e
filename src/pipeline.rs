//! The whole pipeline in one call (`pmm run`): identify every configuration, plot the
//! fits, compare the first two configurations, simulate the reference maneuver, rank
//! the derivatives (Mucha), reduce, and write a report.
//!
//! Each stage writes under the output folder with stable names:
//!
//! | stage | outputs |
//! |---|---|
//! | identify | `identify/<config>.coefficients.json`, `.diagnostics.json`, `.md` |
//! | plots | `plots/<run>-fit.svg/.png`, `plots/<run>-polynomial.svg/.png` |
//! | compare | `compare/comparison.csv`, `compare/increment.coefficients.json` |
//! | simulate | `simulate/<config>/trajectory.csv`, `metrics.json`, `track.svg/.png`, `histories.svg/.png` |
//! | rank | `rank/<config>/sensitivity.csv`, `.json`, `.md`, `.svg/.png` |
//! | reduce | `reduce/<config>/reduced.coefficients.json`, `reduction.json` |
//! | report | `report.html`, `report.md`, `report.tex`, `run.json` |
//!
//! A stage that fails is reported with why, and the stages that need it are skipped
//! with that reason; what earlier stages wrote stays. Nothing is cached: every run
//! recomputes everything, and the same input gives the same files.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::coefficients::{merge, write_atomic, CoefficientFile};
use crate::compare::{compare, increment, Comparison, TestAmplitudes};
use crate::identify::{identify_campaign_with, record_nrms, IdentifyOptions, IdentifyReport};
use crate::ingest::{read_campaign, Campaign};
use crate::reduce::{preset, Preset, Reduction};
use crate::report::{Block, Document, Section, Table};
use crate::sensitivity::{rank, Deviation, RankOptions, Ranking, Scenario, TurningParameters};
use crate::simulate::{simulate, turning_metrics, ShipModel, TurningMetrics};

/// Options of a pipeline run.
#[derive(Debug, Clone)]
pub struct PipelineOptions {
    /// Coefficient files added to every configuration's identified model for the
    /// maneuvers (azimuth thrusters, a rudder, ship mass and inertia).
    pub extra: Vec<CoefficientFile>,
    /// Their paths, for the report.
    pub extra_paths: Vec<String>,
    /// The reference maneuver (a turning circle).
    pub scenario: Scenario,
    /// How the maneuver was asked for, for the report.
    pub scenario_text: String,
    /// Reduced structure (default: integrated when the model has azimuth thrusters,
    /// else bare-hull).
    pub preset: Option<Preset>,
    /// Sensitivity ranking.
    pub rank: RankOptions,
    /// Significance threshold of the comparison (fraction of the channel amplitude).
    pub compare_threshold: f64,
    /// The command line, for the report.
    pub command: String,
}

/// How a stage ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "lowercase", tag = "status", content = "why")]
pub enum Status {
    /// Done.
    Ok,
    /// Failed, with why.
    Failed(String),
    /// Not run, with why.
    Skipped(String),
    /// Ran and wrote its files, but a result is not valid (a diverged maneuver), with
    /// why; the stages after it do not use that result.
    Invalid(String),
}

/// One stage's record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageRecord {
    /// Stage name.
    pub stage: String,
    /// How it ended.
    #[serde(flatten)]
    pub status: Status,
    /// Files written, relative to the output folder.
    pub outputs: Vec<String>,
}

/// What a pipeline run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The stages in order.
    pub stages: Vec<StageRecord>,
    /// The HTML report.
    pub report: PathBuf,
}

impl Outcome {
    /// True when every stage ran and none failed.
    pub fn all_ok(&self) -> bool {
        self.stages.iter().all(|s| s.status == Status::Ok)
    }
}

struct Ctx<'a> {
    out: &'a Path,
    stages: Vec<StageRecord>,
}

impl Ctx<'_> {
    fn write(&self, rel: &str, text: &str, outputs: &mut Vec<String>) -> Result<(), String> {
        let p = self.out.join(rel);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
        }
        write_atomic(&p, text.as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
        outputs.push(rel.to_string());
        Ok(())
    }

    fn rel(&self, p: &Path) -> String {
        p.strip_prefix(self.out)
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned()
    }

    fn record(&mut self, stage: &str, r: Result<Vec<String>, String>) -> bool {
        let (status, outputs) = match r {
            Ok(o) => (Status::Ok, o),
            Err(e) => (Status::Failed(e), Vec::new()),
        };
        let ok = status == Status::Ok;
        self.stages.push(StageRecord {
            stage: stage.into(),
            status,
            outputs,
        });
        ok
    }

    /// Marks a stage that ran as not valid (unless it failed).
    fn invalidate(&mut self, stage: &str, why: &str) {
        if let Some(s) = self.stages.iter_mut().rev().find(|s| s.stage == stage) {
            if s.status == Status::Ok {
                s.status = Status::Invalid(why.into());
            }
        }
    }

    fn skip(&mut self, stage: &str, why: &str) {
        self.stages.push(StageRecord {
            stage: stage.into(),
            status: Status::Skipped(why.into()),
            outputs: Vec::new(),
        });
    }
}

/// A reduced model of one configuration: its turn against the full model's, and the
/// NRMS of each record's reconstruction by the full and the reduced model.
type Reduced = (
    String,
    Reduction,
    TurningParameters,
    TurningParameters,
    Vec<(String, [f64; 3], [f64; 3])>,
);

/// Per configuration results of the maneuver stages.
#[derive(Default)]
struct Results {
    simulated: Vec<(String, TurningMetrics)>,
    validity: Vec<(String, crate::simulate::RunValidity)>,
    ranked: Vec<(String, Ranking)>,
    reduced: Vec<Reduced>,
    comparison: Option<(String, String, Comparison)>,
}

/// Runs the pipeline on a campaign manifest into `out`; `progress(stage)` is called as
/// each stage starts. Errors only when the output folder cannot be written.
pub fn run(
    campaign_path: &Path,
    out: &Path,
    opts: &PipelineOptions,
    progress: &dyn Fn(&str),
) -> Result<Outcome, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let mut cx = Ctx {
        out,
        stages: Vec::new(),
    };
    let mut res = Results::default();
    progress("identify");
    let campaign = read_campaign(campaign_path);
    let identified: Option<(Campaign, IdentifyReport)> = match campaign {
        Err(es) => {
            cx.record(
                "identify",
                Err(es
                    .iter()
                    .map(|e| e.to_string())
                    .collect::<Vec<_>>()
                    .join("\n")),
            );
            None
        }
        Ok(c) => {
            let o = identify_campaign_with(&c, &IdentifyOptions::default(), &|_, _| {});
            if !o.errors.is_empty() {
                cx.record(
                    "identify",
                    Err(o
                        .errors
                        .iter()
                        .map(|e| e.to_string())
                        .collect::<Vec<_>>()
                        .join("\n")),
                );
                None
            } else {
                let mut outputs = Vec::new();
                let r = (|| {
                    for (config, file) in o.report.coefficient_files(&c) {
                        cx.write(
                            &format!("identify/{config}.coefficients.json"),
                            &serde_json::to_string_pretty(&file).expect("json"),
                            &mut outputs,
                        )?;
                        cx.write(
                            &format!("identify/{config}.diagnostics.json"),
                            &serde_json::to_string_pretty(&o.report.diagnostics(&c, &config))
                                .expect("json"),
                            &mut outputs,
                        )?;
                        if let Some(g) = o.report.reference_group(&config, c.reference_speed) {
                            cx.write(
                                &format!("identify/{config}.md"),
                                &crate::table::render(
                                    g,
                                    &config,
                                    crate::table::TableFormat::Markdown,
                                ),
                                &mut outputs,
                            )?;
                        }
                    }
                    Ok(outputs)
                })();
                cx.record("identify", r).then_some((c, o.report))
            }
        }
    };
    let Some((campaign, report)) = identified else {
        for s in ["plots", "compare", "simulate", "rank", "reduce"] {
            cx.skip(s, "identify failed");
        }
        return finish(cx, None, &res, opts, campaign_path);
    };
    progress("plots");
    let plots_dir = out.join("plots");
    let r = std::fs::create_dir_all(&plots_dir)
        .map_err(|e| e.to_string())
        .and_then(|_| {
            crate::plot::campaign_plots(&plots_dir, &report, &campaign).map_err(|e| e.to_string())
        })
        .map(|v| v.iter().map(|p| cx.rel(p)).collect());
    cx.record("plots", r);
    let files = report.coefficient_files(&campaign);
    let configs: Vec<String> = files.keys().cloned().collect();
    progress("compare");
    if configs.len() >= 2 {
        let (a, b) = (&files[&configs[0]], &files[&configs[1]]);
        let cmp = compare(a, b, &TestAmplitudes::default(), opts.compare_threshold);
        let mut outputs = Vec::new();
        let r = cx
            .write("compare/comparison.csv", &cmp.to_csv(), &mut outputs)
            .and_then(|_| {
                cx.write(
                    "compare/increment.coefficients.json",
                    &serde_json::to_string_pretty(&increment(a, b)).expect("json"),
                    &mut outputs,
                )
            })
            .map(|_| outputs);
        if cx.record("compare", r) {
            res.comparison = Some((configs[0].clone(), configs[1].clone(), cmp));
        }
    } else {
        cx.skip("compare", "the campaign has one configuration");
    }
    // The maneuver model of each configuration: identified + the extra files.
    let models: Vec<(String, Vec<CoefficientFile>)> = configs
        .iter()
        .map(|c| {
            let mut v = vec![files[c].clone()];
            v.extend(opts.extra.iter().cloned());
            (c.clone(), v)
        })
        .collect();
    progress("simulate");
    let mut sim_outputs = Vec::new();
    let mut sim_errors = Vec::new();
    // Configurations whose reference turn diverged: not ranked, not reduced.
    let mut diverged: Vec<(String, String)> = Vec::new();
    for (config, fs) in &models {
        let r = (|| -> Result<(TurningMetrics, crate::simulate::RunValidity), String> {
            let model = ShipModel::from_files(fs).map_err(|e| match e {
                crate::simulate::SimError::Model(m) if m.contains("ship.mass") => {
                    format!("{m} (for `pmm run`: in the campaign's `ship`, or in a --with file)")
                }
                e => e.to_string(),
            })?;
            let (maneuver, options) = (&opts.scenario.maneuver, &opts.scenario.options);
            let run = simulate(&model, maneuver, options).map_err(|e| e.to_string())?;
            let measures = crate::simulate::output::measure(&model, maneuver, options, &run);
            let dir = out.join(format!("simulate/{config}"));
            for p in crate::simulate::output::write(&dir, &run, &measures)
                .map_err(|e| format!("{}: {e}", dir.display()))?
            {
                sim_outputs.push(cx.rel(&p));
            }
            let beam = fs
                .iter()
                .find_map(|f| f.ship.beam)
                .unwrap_or(model.lpp / 6.5);
            for p in crate::plot::maneuver_plots(
                &dir,
                &run,
                model.lpp,
                beam,
                &format!("{config}: {}", opts.scenario_text),
            )
            .map_err(|e| e.to_string())?
            {
                sim_outputs.push(cx.rel(&p));
            }
            let m = measures
                .turning
                .unwrap_or_else(|| turning_metrics(&run, model.lpp, model.u0));
            Ok((m, run.validity))
        })();
        match r {
            Ok((m, v)) => {
                if let Some(d) = &v.diverged {
                    diverged.push((config.clone(), d.message.clone()));
                }
                res.validity.push((config.clone(), v));
                res.simulated.push((config.clone(), m));
            }
            Err(e) => sim_errors.push(format!("{config}: {e}")),
        }
    }
    let sim_ok = sim_errors.is_empty();
    cx.record(
        "simulate",
        if sim_ok {
            Ok(sim_outputs)
        } else {
            Err(sim_errors.join("\n"))
        },
    );
    if !sim_ok {
        cx.skip("rank", "simulate failed");
        cx.skip("reduce", "simulate failed");
        return finish(cx, Some((&campaign, &report)), &res, opts, campaign_path);
    }
    if !diverged.is_empty() {
        let why = diverged
            .iter()
            .map(|(c, m)| format!("{c}: the reference turn diverged ({m})"))
            .collect::<Vec<_>>()
            .join("\n");
        cx.invalidate("simulate", &why);
    }
    let not_valid = |config: &str| {
        diverged
            .iter()
            .any(|(c, _)| c == config)
            .then(|| format!("{config}: not ranked or reduced: its reference turn diverged"))
    };
    let models: Vec<(String, Vec<CoefficientFile>)> = models
        .into_iter()
        .filter(|(c, _)| not_valid(c).is_none())
        .collect();
    let skipped: Vec<String> = diverged.iter().filter_map(|(c, _)| not_valid(c)).collect();
    progress("rank");
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in &models {
        match rank(fs, &[], &opts.scenario, &opts.rank, &|_, _| {}) {
            Ok(r) => {
                let base = format!("rank/{config}");
                let w = cx
                    .write(&format!("{base}/sensitivity.csv"), &r.to_csv(), &mut outs)
                    .and_then(|_| {
                        cx.write(
                            &format!("{base}/sensitivity.json"),
                            &serde_json::to_string_pretty(&r).expect("json"),
                            &mut outs,
                        )
                    })
                    .and_then(|_| {
                        cx.write(
                            &format!("{base}/sensitivity.md"),
                            &r.to_markdown(),
                            &mut outs,
                        )
                    });
                let bars: Vec<crate::plot::Bar> = r
                    .rows
                    .iter()
                    .filter(|row| row.deviation.is_some())
                    .take(25)
                    .map(|row| crate::plot::Bar {
                        label: row.name.clone(),
                        value: row.deviation.map_or(f64::INFINITY, |d| d.error),
                        highlight: row.significant,
                    })
                    .collect();
                let plot = crate::plot::bar_chart(
                    &out.join(&base),
                    "sensitivity",
                    &format!(
                        "{config}: the 25 most sensitive derivatives, +{} %",
                        crate::text::num(opts.rank.perturbations[0] * 100.0)
                    ),
                    "error [%]",
                    &bars,
                    r.threshold,
                )
                .map_err(|e| e.to_string());
                match w.and(plot) {
                    Ok(ps) => {
                        outs.extend(ps.iter().map(|p| cx.rel(p)));
                        res.ranked.push((config.clone(), r));
                    }
                    Err(e) => errs.push(format!("{config}: {e}")),
                }
            }
            Err(e) => errs.push(format!("{config}: {e}")),
        }
    }
    cx.record(
        "rank",
        if errs.is_empty() {
            Ok(outs)
        } else {
            Err(errs.join("\n"))
        },
    );
    if !skipped.is_empty() {
        cx.invalidate("rank", &skipped.join("\n"));
    }
    progress("reduce");
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in &models {
        let p = opts.preset.unwrap_or_else(|| {
            let thr = fs
                .iter()
                .any(|f| !f.azimuth_thrusters.is_empty() || f.derivatives.contains_key("Yd"));
            if thr {
                Preset::Integrated
            } else {
                Preset::BareHull
            }
        });
        let r = (|| -> Result<_, String> {
            let red = preset(fs, p).map_err(|e| e.to_string())?;
            let full = merge(fs).map_err(|e| e.to_string())?;
            let f = opts
                .scenario
                .turning_parameters(&full)
                .map_err(|e| format!("the full model {e}"))?;
            let g = opts
                .scenario
                .turning_parameters(&red.file)
                .map_err(|e| format!("the reduced model {e}"))?;
            let (mf, mr) = (full.model(), red.file.model());
            let nrms: Vec<(String, [f64; 3], [f64; 3])> = report
                .runs
                .iter()
                .filter(|r| {
                    &r.spec.config == config
                        && (r.spec.motion.speed - full.reference_speed).abs() < 1e-9
                })
                .map(|r| {
                    (
                        r.spec.id.clone(),
                        record_nrms(&mf, r, true),
                        record_nrms(&mr, r, true),
                    )
                })
                .collect();
            let base = format!("reduce/{config}");
            cx.write(
                &format!("{base}/reduced.coefficients.json"),
                &serde_json::to_string_pretty(&red.file).expect("json"),
                &mut outs,
            )?;
            let j = serde_json::json!({
                "preset": p,
                "reduction": &red,
                "turning": {"full": f, "reduced": g, "deviation": Deviation::between(&g, &f, &opts.rank.weights)},
                "reconstruction": nrms.iter().map(|(run, a, b)| serde_json::json!({"run": run, "full": a, "reduced": b})).collect::<Vec<_>>(),
            });
            cx.write(
                &format!("{base}/reduction.json"),
                &serde_json::to_string_pretty(&j).expect("json"),
                &mut outs,
            )?;
            Ok((red, f, g, nrms))
        })();
        match r {
            Ok((red, f, g, n)) => res.reduced.push((config.clone(), red, f, g, n)),
            Err(e) => errs.push(format!("{config}: {e}")),
        }
    }
    cx.record(
        "reduce",
        if errs.is_empty() {
            Ok(outs)
        } else {
            Err(errs.join("\n"))
        },
    );
    if !skipped.is_empty() {
        cx.invalidate("reduce", &skipped.join("\n"));
    }
    finish(cx, Some((&campaign, &report)), &res, opts, campaign_path)
}

fn f3(x: f64) -> String {
    format!("{x:.3}")
}

fn opt3(x: Option<f64>) -> String {
    x.map_or("–".into(), f3)
}

fn plot_block(out: &Path, rel: &str, caption: &str) -> Option<Block> {
    std::fs::read_to_string(out.join(rel))
        .ok()
        .map(|svg| Block::Plot {
            file: rel.into(),
            caption: caption.into(),
            svg,
        })
}

fn finish(
    mut cx: Ctx,
    identified: Option<(&Campaign, &IdentifyReport)>,
    res: &Results,
    opts: &PipelineOptions,
    campaign_path: &Path,
) -> Result<Outcome, String> {
    let out = cx.out;
    let mut sections = Vec::new();
    let title = identified
        .map(|(c, _)| c.name.clone())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| campaign_path.display().to_string());
    // Validity first: what a reader must know before reading any number.
    let mut validity = Vec::new();
    for s in &cx.stages {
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
    // Stages so far (the report stage itself is added below).
    let stage_lines: Vec<String> = cx
        .stages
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
            let (with_se, rows) = crate::table::cells(g);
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
                "r′",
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
                &format!("simulate/{c}/track.svg"),
                &format!("{c}: track"),
            ));
        }
        sections.push(Section {
            title: "Turning circles".into(),
            blocks,
        });
    }
    for (c, r) in &res.ranked {
        let sig = r.significant();
        let mut blocks = vec![
            Block::Text(format!(
                "Each derivative scaled by {} %, the same turning circle simulated; error = {}·Δadvance + {}·Δtactical + {}·Δturning (% of the unperturbed turn: advance {:.3} L, tactical {:.3} L, turning {:.3} L). Significant above {} %: {}.",
                crate::text::num(r.rows.first().map_or(0.0, |x| x.perturbation * 100.0)),
                r.weights.advance, r.weights.tactical, r.weights.turning,
                r.original.advance_l, r.original.tactical_l, r.original.turning_l,
                r.threshold,
                if sig.is_empty() { "none".into() } else { sig.join(", ") }
            )),
            Block::Table(Table {
                caption: format!("{c}: the 15 most sensitive derivatives (Tab. 6.7 layout)"),
                header: ["derivative", "advance/L", "w·Δ", "tactical D/L", "w·Δ", "turning D/L", "w·Δ", "error [%]"].map(String::from).to_vec(),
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
            &format!("rank/{c}/sensitivity.svg"),
            &format!("{c}: sensitivity ranking"),
        ));
        sections.push(Section {
            title: format!("Sensitivity — {c}"),
            blocks,
        });
    }
    for (c, red, f, g, nrms) in &res.reduced {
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
            rows: nrms
                .iter()
                .map(|(run, a, b)| {
                    vec![
                        run.clone(),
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
    if let Some((c, report)) = identified {
        let mut blocks = Vec::new();
        for r in &c.runs {
            if report.runs.iter().any(|f| f.spec.id == r.id) {
                blocks.extend(plot_block(out, &format!("plots/{}-fit.svg", r.id), &format!("run {}: record (black), Fourier regression (blue), identified model (red) over the last period", r.id)));
            }
        }
        sections.push(Section {
            title: "Fits".into(),
            blocks,
        });
    }
    let doc = Document {
        title: format!("pmm report — {title}"),
        sections,
    };
    let mut outputs = Vec::new();
    let r = cx
        .write("report.html", &doc.to_html(), &mut outputs)
        .and_then(|_| cx.write("report.md", &doc.to_markdown(), &mut outputs))
        .and_then(|_| cx.write("report.tex", &doc.to_latex(), &mut outputs))
        .map(|_| outputs);
    let ok = cx.record("report", r);
    let run_json = serde_json::to_string_pretty(&cx.stages).expect("json");
    let mut o = Vec::new();
    cx.write("run.json", &run_json, &mut o)?;
    if !ok {
        return Err("the report could not be written".into());
    }
    Ok(Outcome {
        stages: cx.stages,
        report: out.join("report.html"),
    })
}
