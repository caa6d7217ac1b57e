//! `pmm sensitivity`, `pmm replace` and `pmm reduce`: parse, call the library, print.

use super::{load_models, read_models, sim_setup, Format, SimArgs};
use crate::cli::args::pick_config;
use crate::cli::{create_dir, flag, write_error, write_file, CliError};
use pmm::coefficients::{merge, CoefficientFile};
use pmm::core::terms::Term;
use pmm::identify::{fit_run, IdentifyOptions};
use pmm::ingest::{read_campaign, read_record};
use pmm::present::plot::{bar_chart, Bar};
use pmm::studies::reduce::{self, Reduction, RunNrms};
use pmm::studies::sensitivity::{
    rank, rank_by_measure, replacement_study, select, Deviation, MeasureScenario, RankOptions,
    Ranked, Scenario, TurningParameters, Weights,
};
use std::path::{Path, PathBuf};

/// The turning-circle scenario of the simulator flags (zig-zags have no turning circle).
fn scenario(files: &[CoefficientFile], a: &SimArgs) -> Result<Scenario, CliError> {
    let (maneuver, options) = sim_setup(files, a)?;
    Ok(Scenario::new(maneuver, options)?)
}

fn weights(s: &str) -> Result<Weights, CliError> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            flag(format!(
                "--weights `{s}`: write three numbers ADVANCE,TACTICAL,TURNING"
            ))
        })?;
    match v[..] {
        [advance, tactical, turning] => Ok(Weights {
            advance,
            tactical,
            turning,
        }),
        _ => Err(flag(format!(
            "--weights `{s}`: write three numbers ADVANCE,TACTICAL,TURNING"
        ))),
    }
}

fn items(s: Option<&str>) -> Vec<String> {
    s.map(|s| {
        s.split(',')
            .map(|x| x.trim().to_string())
            .filter(|x| !x.is_empty())
            .collect()
    })
    .unwrap_or_default()
}

/// Options of `pmm sensitivity` besides the models and maneuver.
pub struct SensitivityCmd<'a> {
    pub terms: Option<&'a str>,
    pub perturbation: f64,
    pub both_signs: bool,
    pub weights: &'a str,
    pub threshold: f64,
    pub measure: Option<&'a str>,
    pub threads: usize,
    pub format: Format,
    pub out: Option<&'a Path>,
}

pub fn sensitivity(models: &[PathBuf], a: &SimArgs, c: &SensitivityCmd) -> Result<(), CliError> {
    let files = load_models(models, a)?;
    let (maneuver, options) = sim_setup(&files, a)?;
    if c.measure.is_some() || !maneuver.logic().measured_as_turn() {
        let sc = MeasureScenario {
            maneuver,
            options,
            measure: c.measure.map(str::to_string),
        };
        return by_measure(&files, &sc, c);
    }
    let sc = Scenario::new(maneuver, options)?;
    let model = merge(&files)?;
    let terms = select(&model, &items(c.terms))?;
    let opts = rank_options(c, weights(c.weights)?);
    let n = opts.perturbations.len()
        * if terms.is_empty() {
            model.derivatives.len()
        } else {
            terms.len()
        };
    let pb = super::bar(n as u64, "perturbed turning circles");
    let ranking = rank(&files, &terms, &sc, &opts, &|done, _| {
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    show(
        &ranking,
        c,
        "turn",
        &format!(
            "Sensitivity of the turning circle, {} % per derivative",
            pmm::core::text::num(c.perturbation * 100.0)
        ),
        "error [%] = weighted deviation of advance, tactical and turning diameter",
    )
}

/// The options of a ranking from the flags.
fn rank_options(c: &SensitivityCmd, weights: Weights) -> RankOptions {
    let mut perturbations = vec![c.perturbation];
    if c.both_signs {
        perturbations.push(-c.perturbation);
    }
    RankOptions {
        perturbations,
        weights,
        threshold: c.threshold,
        threads: c.threads,
    }
}

/// `pmm sensitivity` ranking by one measure of the maneuver.
fn by_measure(
    files: &[CoefficientFile],
    sc: &MeasureScenario,
    c: &SensitivityCmd,
) -> Result<(), CliError> {
    let model = merge(files)?;
    let terms = select(&model, &items(c.terms))?;
    let opts = rank_options(c, Weights::default());
    let n = opts.perturbations.len()
        * if terms.is_empty() {
            model.derivatives.len()
        } else {
            terms.len()
        };
    let pb = super::bar(
        n as u64,
        &format!("perturbed {}s", sc.maneuver.logic().word()),
    );
    let ranking = rank_by_measure(files, &terms, sc, &opts, &|done, _| {
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    show(
        &ranking,
        c,
        "run",
        &format!(
            "Sensitivity of the {}'s {}, {} % per derivative",
            ranking.maneuver,
            ranking.measure,
            pmm::core::text::num(c.perturbation * 100.0)
        ),
        &format!("error [%] = relative change of {}", ranking.measure),
    )
}

/// Either ranking on stdout in `--format`, its failed runs (each a perturbed `noun`) and
/// significant names on stderr, and with `--out` its CSV, JSON, Markdown and bar chart
/// (`title`, `xlabel`), each named on stderr.
fn show(
    ranking: &impl Ranked,
    c: &SensitivityCmd,
    noun: &str,
    title: &str,
    xlabel: &str,
) -> Result<(), CliError> {
    let json = || serde_json::to_string_pretty(ranking).expect("json");
    match c.format {
        Format::Table => print!("{}", ranking.to_table()),
        Format::Csv => print!("{}", ranking.to_csv()),
        Format::Markdown => print!("{}", ranking.to_markdown()),
        Format::Json => println!("{}", json()),
        Format::Latex => {
            return Err(flag(
                "--format latex writes identification tables (`pmm identify`); a ranking is written as table, csv, markdown or json",
            ))
        }
    }
    let entries = ranking.entries();
    let failed = ranking.failed();
    if !failed.is_empty() {
        eprintln!(
            "{} perturbed {noun}(s) failed and are not ranked:",
            failed.len()
        );
        for f in &failed {
            eprintln!("  {}", crate::cli::people(f));
        }
    }
    let sig = ranking.significant();
    eprintln!(
        "{} of {} runs significant (error > {} %): {}",
        entries.iter().filter(|r| r.significant).count(),
        entries.len(),
        c.threshold,
        if sig.is_empty() {
            "none".into()
        } else {
            sig.join(", ")
        }
    );
    let Some(dir) = c.out else { return Ok(()) };
    create_dir(dir)?;
    let mut written = vec![
        write_file(dir, "sensitivity.csv", &ranking.to_csv())?,
        write_file(dir, "sensitivity.json", &json())?,
        write_file(dir, "sensitivity.md", &ranking.to_markdown())?,
    ];
    let bars: Vec<Bar> = entries
        .iter()
        .filter_map(|r| {
            Some(Bar {
                // With both signs, each bar names its perturbation.
                label: if c.both_signs {
                    format!(
                        "{} {}%",
                        r.name,
                        pmm::core::text::num(r.perturbation * 100.0)
                    )
                } else {
                    r.name.to_string()
                },
                value: r.error?,
                highlight: r.significant,
            })
        })
        .collect();
    written.extend(bar_chart(
        dir,
        "sensitivity",
        title,
        xlabel,
        &bars,
        Some(c.threshold),
    )?);
    for p in written {
        eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
    }
    Ok(())
}

fn params_line(label: &str, p: &TurningParameters) -> String {
    format!(
        "{label:<10} advance/L {:.3}  tactical D/L {:.3}  turning D/L {:.3}  β {:.3}°",
        p.advance_l, p.tactical_l, p.turning_l, p.drift_deg
    )
}

fn deviation_line(d: &Deviation) -> String {
    format!(
        "weighted deviations: advance {:.3} %, tactical {:.3} %, turning {:.3} %; error {:.3} %",
        d.advance, d.tactical, d.turning, d.error
    )
}

pub fn replace(
    models: &[PathBuf],
    donors: &[PathBuf],
    terms: &str,
    a: &SimArgs,
    weights_s: &str,
    out: Option<&Path>,
) -> Result<(), CliError> {
    let files = load_models(models, a)?;
    let donor = read_models(donors)?;
    let sc = scenario(&files, a)?;
    let model = merge(&files)?;
    let terms = select(&model, &items(Some(terms)))?;
    let r = replacement_study(&files, &donor, &terms, &sc, &weights(weights_s)?)?;
    println!("replaced (nd): ");
    for t in &r.terms {
        println!("  {:<10} {:>14.6e} -> {:>14.6e}", t.name, t.before, t.after);
    }
    println!("{}", params_line("original", &r.original));
    println!("{}", params_line("replaced", &r.replaced));
    println!(
        "{}; drift change {:+.3}°",
        deviation_line(&r.deviation),
        r.drift_change_deg
    );
    if let Some(dir) = out {
        create_dir(dir)?;
        let p = write_file(
            dir,
            "replacement.json",
            &serde_json::to_string_pretty(&r).expect("json"),
        )?;
        let csv = format!(
            "case,advance_over_lpp,tactical_diameter_over_lpp,turning_diameter_over_lpp,drift_deg\noriginal,{},{},{},{}\nreplaced,{},{},{},{}\n",
            r.original.advance_l, r.original.tactical_l, r.original.turning_l, r.original.drift_deg,
            r.replaced.advance_l, r.replaced.tactical_l, r.replaced.turning_l, r.replaced.drift_deg
        );
        let q = write_file(dir, "replacement.csv", &csv)?;
        eprintln!(
            "wrote {} and {}",
            crate::cli::folder::shown(&p).display(),
            crate::cli::folder::shown(&q).display()
        );
    }
    Ok(())
}

/// Options of `pmm reduce` besides the models and maneuver.
pub struct ReduceCmd<'a> {
    pub from: Option<&'a Path>,
    pub preset: Option<&'a str>,
    pub keep: Option<&'a str>,
    pub campaign: Option<&'a Path>,
    pub config: Option<&'a str>,
    pub out: &'a Path,
}

/// What a reduction kept, dropped and noted, for people.
fn print_reduction(r: &Reduction, full: &CoefficientFile) {
    if !full.derivatives.is_empty() || full.mmg.is_none() {
        println!(
            "kept {} of {} derivatives: {}",
            r.kept.len(),
            full.derivatives.len(),
            r.kept.join(", ")
        );
    }
    if let Some(b) = &full.mmg {
        let all = b
            .parameters()
            .into_iter()
            .filter(|(n, _)| !pmm::devices::mmg::is_dimension(n))
            .count();
        let zeroed = r
            .dropped
            .iter()
            .filter(|d| d.name.starts_with("mmg."))
            .count();
        println!("kept {} of {all} MMG parameters", all - zeroed);
    }
    if !r.dropped.is_empty() {
        println!(
            "dropped: {}",
            r.dropped
                .iter()
                .map(|d| d.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if !r.absent.is_empty() {
        println!(
            "asked for but not in the model (left out): {}",
            r.absent.join(", ")
        );
    }
    for n in &r.notes {
        println!("note: {}", crate::cli::people(n));
    }
}

pub fn reduce_cmd(models: &[PathBuf], a: &SimArgs, c: &ReduceCmd) -> Result<(), CliError> {
    let files = load_models(models, a)?;
    let sc = scenario(&files, a)?;
    let full = merge(&files)?;
    let keep: Vec<Term> = items(c.keep)
        .iter()
        .map(|n| {
            n.parse::<Term>()
                .map_err(|e| flag(format!("--keep `{n}`: {e}; use a name of spec §1")))
        })
        .collect::<Result<_, _>>()?;
    let structure = match (c.from, c.preset) {
        (Some(p), None) => reduce::Structure::Ranking(p),
        (None, Some(name)) => reduce::Structure::Preset(name),
        _ => {
            return Err(flag(
                "give either --from DIR/sensitivity.csv or --preset NAME",
            ))
        }
    };
    let r: Reduction = reduce::reduce(&files, structure, &keep)?;
    create_dir(c.out)?;
    let path = c.out.join("reduced.coefficients.json");
    r.file.write(&path).map_err(write_error(&path))?;
    print_reduction(&r, &full);
    // How far the reduced model is from the full one: the turn ...
    let mut report = serde_json::json!({ "reduction": &r });
    let f = sc.turning_parameters(&full);
    let g = sc.turning_parameters(&r.file);
    match (f, g) {
        (Ok(f), Ok(g)) => {
            let d = Deviation::between(&g, &f, &Weights::default());
            println!("{}", params_line("full", &f));
            println!("{}", params_line("reduced", &g));
            println!(
                "reduced vs full, {}; drift change {:+.3}°",
                deviation_line(&d),
                g.drift_deg - f.drift_deg
            );
            report["turning"] = serde_json::json!({"full": f, "reduced": g, "deviation": d});
        }
        (f, g) => {
            let why = f
                .err()
                .map(|e| format!("the full model {e}"))
                .or(g.err().map(|e| format!("the reduced model {e}")))
                .unwrap_or_default();
            println!("turning circle not compared: {}", crate::cli::people(&why));
            report["turning"] = serde_json::json!({"error": why});
        }
    }
    // ... and the reconstruction of every record (Fig. 6.17's red curve).
    if let Some(cp) = c.campaign {
        let rows = reconstructions(cp, c.config, &full, &r.file)?;
        println!("reconstruction NRMS (RMS of record − model, means removed, over the record's range), full → reduced:");
        for n in &rows {
            let (run, nf, nr) = (&n.run, n.full, n.reduced);
            println!(
                "  {run:<22} X {:.4} → {:.4}   Y {:.4} → {:.4}   N {:.4} → {:.4}",
                nf[0], nr[0], nf[1], nr[1], nf[2], nr[2]
            );
        }
        report["reconstruction"] = serde_json::json!(rows);
    }
    let rp = write_file(
        c.out,
        "reduction.json",
        &serde_json::to_string_pretty(&report).expect("json"),
    )?;
    eprintln!(
        "wrote {} and {}",
        crate::cli::folder::shown(&path).display(),
        crate::cli::folder::shown(&rp).display()
    );
    Ok(())
}

/// NRMS of the full and reduced models along every run of one configuration at the
/// models' reference speed.
fn reconstructions(
    campaign: &Path,
    config: Option<&str>,
    full: &CoefficientFile,
    reduced: &CoefficientFile,
) -> Result<Vec<RunNrms>, CliError> {
    let campaign = read_campaign(campaign)?;
    let config = pick_config(&campaign, config)?;
    let u0 = full.reference_speed;
    let mut fits = Vec::new();
    let mut errors = Vec::new();
    for run in campaign
        .runs
        .iter()
        .filter(|r| r.config == config && pmm::core::motion::same_speed(r.motion.speed, u0))
    {
        match read_record(run)
            .map_err(CliError::from)
            .and_then(|rec| Ok(fit_run(run, &rec, &IdentifyOptions::default())?))
        {
            Ok(fit) => fits.push(fit),
            Err(e) => errors.push(e),
        }
    }
    if !errors.is_empty() {
        return Err(CliError::Many(errors));
    }
    if fits.is_empty() {
        return Err(flag(format!(
            "the campaign has no run of `{config}` at the models' reference speed {u0} m/s"
        )));
    }
    Ok(reduce::reconstruction(&fits, full, reduced))
}
