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
//! | uncertainty | `uncertainty/<config>/uncertainty.json`, `samples.csv`, `variance.csv`, `uncertainty-*.svg/.png` |
//! | measured (given measured records) | `measured/<config>/trajectory.csv`, `metrics.json` (with `measured`), `measured-*.svg/.png` |
//! | stability (asked for) | `stability/<config>/spiral/`, `stability/<config>/pullout/`: `trajectory.csv`, `metrics.json`, `spiral.svg/.png`, `pull-out.svg/.png` |
//! | reduce | `reduce/<config>/reduced.coefficients.json`, `reduction.json` |
//! | report | `report.html`, `report.md`, `report.tex`, `report-tables.tex`, `run.json` |
//!
//! A stage that fails is reported with why, and the stages that need it are skipped
//! with that reason; what earlier stages wrote stays. Nothing is cached: every run
//! recomputes everything, and the same input gives the same files.

use crate::core::strict::file_stem;
use std::path::{Path, PathBuf};

mod measured;
mod sections;
mod stability;
mod stage;
mod uncertainty;

use stage::{flags, Ctx, Models, Reduced, Results};
pub use stage::{MeasuredInput, Outcome, PipelineOptions, StageRecord, Status};

use crate::coefficients::{merge, CoefficientFile};
use crate::identify::{identify_campaign_with, IdentifyOptions, IdentifyReport};
use crate::ingest::{read_campaign, Campaign};
use crate::present::report::Document;
use crate::simulate::{simulate, turning_metrics, ShipModel, TurningMetrics};
use crate::studies::compare::{compare, increment, TestAmplitudes};
use crate::studies::reduce::{preset, Preset};
use crate::studies::sensitivity::{rank, Deviation};

/// What stops a pipeline run (every stage's own failure is recorded in its
/// [`StageRecord`] instead).
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The output folder cannot be created.
    #[error("{}: cannot create the output folder: {}", path.display(), crate::core::strict::io_text(source))]
    Output {
        /// The folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The report cannot be written.
    #[error("the report cannot be written: {0}")]
    Report(String),
}

/// Runs the pipeline on a campaign manifest into `out`; `progress(stage)` is called as
/// each stage starts. Errors only when the output folder cannot be written.
///
/// # Errors
/// [`PipelineError::Output`] when the output folder cannot be created, [`PipelineError::Report`] when the report cannot be written; a stage's own failure is recorded in its [`StageRecord`] instead.
pub fn run(
    campaign_path: &Path,
    out: &Path,
    opts: &PipelineOptions,
    progress: &dyn Fn(&str),
) -> Result<Outcome, PipelineError> {
    std::fs::create_dir_all(out).map_err(|source| PipelineError::Output {
        path: out.to_path_buf(),
        source,
    })?;
    let mut cx = Ctx {
        out,
        stages: Vec::new(),
    };
    let mut res = Results::default();
    progress("identify");
    let identified = identify_stage(&mut cx, campaign_path);
    let Some((campaign, report)) = identified else {
        for s in [
            "plots",
            "compare",
            "simulate",
            "rank",
            "uncertainty",
            "reduce",
        ] {
            cx.skip(s, "identify failed");
        }
        return finish(cx, None, &res, opts, campaign_path);
    };
    progress("plots");
    plots_stage(&mut cx, &campaign, &report);
    let files = report.coefficient_files(&campaign);
    let configs: Vec<String> = files.keys().cloned().collect();
    progress("compare");
    compare_stage(&mut cx, &files, &configs, opts, &mut res);
    // Each configuration's model: identified + the extra files (+ `<config>.mmg`).
    let with_extra = |f: &CoefficientFile| {
        let mut v = vec![f.clone()];
        v.extend(opts.extra.iter().cloned());
        v
    };
    let mut models: Vec<(String, Vec<CoefficientFile>)> = configs
        .iter()
        .map(|c| (c.clone(), with_extra(&files[c])))
        .collect();
    for (c, f) in report.mmg_files(&campaign) {
        models.push((format!("{c}.mmg"), with_extra(&f)));
    }
    progress("simulate");
    let Some((models, skipped)) = simulate_stage(&mut cx, models, opts, &mut res) else {
        return finish(cx, Some((&campaign, &report)), &res, opts, campaign_path);
    };
    progress("rank");
    rank_stage(&mut cx, &models, &skipped, opts, &mut res);
    progress("uncertainty");
    uncertainty::uncertainty_stage(&mut cx, &models, &skipped, opts, &mut res);
    if opts.measured.is_some() {
        progress("measured");
        measured::measured_stage(&mut cx, &models, opts, &mut res);
    }
    if !opts.stability.is_empty() {
        progress("stability");
        stability::stability_stage(&mut cx, &models, &skipped, opts, &mut res);
    }
    progress("reduce");
    reduce_stage(&mut cx, &models, &skipped, &report, opts, &mut res);
    finish(cx, Some((&campaign, &report)), &res, opts, campaign_path)
}

/// Reads and identifies the campaign, writing each configuration's coefficient file,
/// diagnostics and table.
fn identify_stage(cx: &mut Ctx, campaign_path: &Path) -> Option<(Campaign, IdentifyReport)> {
    let campaign = read_campaign(campaign_path);
    match campaign {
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
                            &format!("identify/{}.coefficients.json", file_stem(&config)),
                            &serde_json::to_string_pretty(&file).expect("json"),
                            &mut outputs,
                        )?;
                        cx.write(
                            &format!("identify/{}.diagnostics.json", file_stem(&config)),
                            &serde_json::to_string_pretty(&o.report.diagnostics(&c, &config))
                                .expect("json"),
                            &mut outputs,
                        )?;
                        if let Some(g) = o.report.reference_group(&config, c.reference_speed) {
                            cx.write(
                                &format!("identify/{}.md", file_stem(&config)),
                                &crate::present::table::render(
                                    g,
                                    &config,
                                    crate::present::table::TableFormat::Markdown,
                                ),
                                &mut outputs,
                            )?;
                        }
                    }
                    // The MMG model of each configuration with `static_table.mmg`.
                    for (config, file) in o.report.mmg_files(&c) {
                        cx.write(
                            &format!("identify/{}.mmg.coefficients.json", file_stem(&config)),
                            &serde_json::to_string_pretty(&file).expect("json"),
                            &mut outputs,
                        )?;
                        if let Some(fit) = o.report.mmg.iter().find(|m| m.config == config) {
                            cx.write(
                                &format!("identify/{}.mmg.diagnostics.json", file_stem(&config)),
                                &serde_json::to_string_pretty(fit).expect("json"),
                                &mut outputs,
                            )?;
                        }
                    }
                    Ok(outputs)
                })();
                cx.record("identify", r).then_some((c, o.report))
            }
        }
    }
}

/// The fit and polynomial plots of every run.
fn plots_stage(cx: &mut Ctx, campaign: &Campaign, report: &IdentifyReport) {
    let out = cx.out;
    let plots_dir = out.join("plots");
    let r = std::fs::create_dir_all(&plots_dir)
        .map_err(|e| e.to_string())
        .and_then(|_| {
            crate::present::plot::campaign_plots(&plots_dir, report, campaign)
                .map_err(|e| e.to_string())
        })
        .map(|v| v.iter().map(|p| cx.rel(p)).collect());
    cx.record("plots", r);
}

/// The first two configurations compared, with the increment set.
fn compare_stage(
    cx: &mut Ctx,
    files: &std::collections::BTreeMap<String, CoefficientFile>,
    configs: &[String],
    opts: &PipelineOptions,
    res: &mut Results,
) {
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
}

/// The reference maneuver of every configuration, written with its validity. Returns
/// the configurations whose turn is valid and why the others are not ranked, or None
/// when the stage failed.
fn simulate_stage(
    cx: &mut Ctx,
    models: Models,
    opts: &PipelineOptions,
    res: &mut Results,
) -> Option<(Models, Vec<String>)> {
    let out = cx.out;
    let mut sim_outputs = Vec::new();
    let mut sim_errors = Vec::new();
    // Configurations whose reference turn diverged: not ranked, not reduced.
    let mut diverged: Vec<(String, String)> = Vec::new();
    let mut applied: Models = Vec::new();
    for (config, fs) in models {
        let r = (|| -> Result<(TurningMetrics, crate::simulate::RunValidity), String> {
            let fs = opts.setup.apply(fs).map_err(|e| e.to_string())?;
            let model = ShipModel::from_files(&fs).map_err(|e| match e {
                crate::simulate::SimError::NoMass => {
                    format!(
                        "{e} (for `pmm run`: in the campaign's `ship`, or in a file it runs with)"
                    )
                }
                e => e.to_string(),
            })?;
            let (maneuver, options) = (&opts.scenario.maneuver, &opts.scenario.options);
            let run = simulate(&model, maneuver, options).map_err(|e| e.to_string())?;
            let measures = crate::simulate::output::measure(&model, maneuver, options, &run);
            let dir = out.join(format!("simulate/{}", file_stem(&config)));
            for p in crate::simulate::output::write(&dir, &run, &measures, flags)
                .map_err(|e| format!("{}: {e}", dir.display()))?
            {
                sim_outputs.push(cx.rel(&p));
            }
            let beam = crate::simulate::output::outline_beam(&fs, model.lpp);
            for p in crate::present::plot::maneuver_plots(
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
            let m = (measures.turning().cloned())
                .unwrap_or_else(|| turning_metrics(&run, model.lpp, model.u0));
            applied.push((config.clone(), fs));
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
    if !cx.record_configs("simulate", sim_outputs, sim_errors) {
        cx.skip("rank", "simulate failed");
        cx.skip("uncertainty", "simulate failed");
        cx.skip("reduce", "simulate failed");
        return None;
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
            .then(|| format!("{config}: not ranked, studied for uncertainty or reduced: its reference turn diverged"))
    };
    let models: Vec<(String, Vec<CoefficientFile>)> = applied
        .into_iter()
        .filter(|(c, _)| not_valid(c).is_none())
        .collect();
    let skipped: Vec<String> = diverged.iter().filter_map(|(c, _)| not_valid(c)).collect();
    Some((models, skipped))
}

/// Mucha's ranking of every valid configuration.
fn rank_stage(
    cx: &mut Ctx,
    models: &Models,
    skipped: &[String],
    opts: &PipelineOptions,
    res: &mut Results,
) {
    let out = cx.out;
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in models {
        match rank(fs, &[], &opts.scenario, &opts.rank, &|_, _| {}) {
            Ok(r) => {
                let base = format!("rank/{}", file_stem(config));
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
                let bars: Vec<crate::present::plot::Bar> = r
                    .rows
                    .iter()
                    .filter(|row| row.deviation.is_some())
                    .take(25)
                    .map(|row| crate::present::plot::Bar {
                        label: row.name.clone(),
                        value: row.deviation.map_or(f64::INFINITY, |d| d.error),
                        highlight: row.significant,
                    })
                    .collect();
                let plot = crate::present::plot::bar_chart(
                    &out.join(&base),
                    "sensitivity",
                    &format!(
                        "{config}: the 25 most sensitive derivatives, +{} %",
                        crate::core::text::num(opts.rank.perturbations[0] * 100.0)
                    ),
                    "error [%]",
                    &bars,
                    Some(r.threshold),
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
    cx.record_configs("rank", outs, errs);
    if !skipped.is_empty() {
        cx.invalidate("rank", &skipped.join("\n"));
    }
}

/// The reduced model of every valid configuration, against the full one.
fn reduce_stage(
    cx: &mut Ctx,
    models: &Models,
    skipped: &[String],
    report: &IdentifyReport,
    opts: &PipelineOptions,
    res: &mut Results,
) {
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in models {
        let p = opts.preset.unwrap_or_else(|| {
            let thr = fs
                .iter()
                .any(|f| !f.azimuth_thrusters.is_empty() || f.derivatives.by_name("Yd").is_some());
            if thr {
                Preset::Integrated
            } else {
                Preset::BareHull
            }
        });
        let full = merge(fs).map_err(|e| e.to_string());
        let mmg_only = full
            .as_ref()
            .is_ok_and(|f| f.derivatives.is_empty() && f.mmg.is_some());
        let r = (|| -> Result<_, String> {
            // An MMG model has no thesis preset: its ranking says what to drop.
            let red = if mmg_only {
                let ranking = res
                    .ranked
                    .iter()
                    .find(|(c, _)| c == config)
                    .ok_or("an MMG model is reduced by its ranking, and it has none")?;
                let mut names = Vec::new();
                for r in &ranking.1.rows {
                    crate::studies::reduce::RankedName::add(&mut names, &r.name, r.significant);
                }
                crate::studies::reduce::from_ranking(fs, &names, &[]).map_err(|e| e.to_string())?
            } else {
                preset(fs, p).map_err(|e| e.to_string())?
            };
            let full = full?;
            let f = opts
                .scenario
                .turning_parameters(&full)
                .map_err(|e| format!("the full model {e}"))?;
            let g = opts
                .scenario
                .turning_parameters(&red.file)
                .map_err(|e| format!("the reduced model {e}"))?;
            let runs = report.runs.iter().filter(|r| {
                &r.spec.config == config
                    && crate::core::motion::same_speed(r.spec.motion.speed, full.reference_speed)
            });
            let nrms = crate::studies::reduce::reconstruction(runs, &full, &red.file);
            let base = format!("reduce/{}", file_stem(config));
            cx.write(
                &format!("{base}/reduced.coefficients.json"),
                &serde_json::to_string_pretty(&red.file).expect("json"),
                &mut outs,
            )?;
            let j = serde_json::json!({
                "preset": if mmg_only { None } else { Some(p) },
                "reduction": &red,
                "turning": {"full": f, "reduced": g, "deviation": Deviation::between(&g, &f, &opts.rank.weights)},
                "reconstruction": nrms,
            });
            cx.write(
                &format!("{base}/reduction.json"),
                &serde_json::to_string_pretty(&j).expect("json"),
                &mut outs,
            )?;
            Ok(Reduced {
                config: config.clone(),
                reduction: red,
                full_turn: f,
                reduced_turn: g,
                nrms,
            })
        })();
        match r {
            Ok(x) => res.reduced.push(x),
            Err(e) => errs.push(format!("{config}: {e}")),
        }
    }
    cx.record_configs("reduce", outs, errs);
    if !skipped.is_empty() {
        cx.invalidate("reduce", &skipped.join("\n"));
    }
}

fn finish(
    mut cx: Ctx,
    identified: Option<(&Campaign, &IdentifyReport)>,
    res: &Results,
    opts: &PipelineOptions,
    campaign_path: &Path,
) -> Result<Outcome, PipelineError> {
    let out = cx.out;
    let title = identified
        .map(|(c, _)| c.name.clone())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| campaign_path.display().to_string());
    let sections = sections::sections(&stage::ReportCtx {
        out,
        stages: &cx.stages,
        identified,
        res,
        opts,
        campaign_path,
    });
    let doc = Document {
        title: format!("pmm report — {title}"),
        sections,
    };
    let mut outputs = Vec::new();
    let r = cx
        .write("report.html", &doc.to_html(), &mut outputs)
        .and_then(|_| cx.write("report.md", &doc.to_markdown(), &mut outputs))
        .and_then(|_| cx.write("report.tex", &doc.to_latex(), &mut outputs))
        .and_then(|_| cx.write("report-tables.tex", &doc.to_latex_tables(), &mut outputs))
        .map(|_| outputs);
    let failed = r.as_ref().err().cloned();
    cx.record("report", r);
    let run_json = serde_json::to_string_pretty(&cx.stages).expect("json");
    let mut o = Vec::new();
    cx.write("run.json", &run_json, &mut o)
        .map_err(PipelineError::Report)?;
    if let Some(why) = failed {
        return Err(PipelineError::Report(why));
    }
    Ok(Outcome {
        stages: cx.stages,
        report: out.join("report.html"),
    })
}
