//! The pipeline's uncertainty stage: the reference turn of every valid configuration
//! with its 95 % bands from the identification's covariance (`crate::studies::uncertainty`),
//! and its report section beside Mucha's ranking.

use super::stage::{plot_block, Ctx, Models, PipelineOptions, ReportCtx, Results};
use crate::core::strict::file_stem;
use crate::present::report::Block;
use crate::present::report::{Section, Table};
use crate::studies::uncertainty::{headline, study, Source, Study};
use std::path::Path;

/// The identification's covariance, as it is.
const COVARIANCE: Source<'static> = Source::Covariance {
    assume_se: None,
    nearest_psd: false,
};

/// Runs the study of every valid configuration's reference turn.
pub(super) fn uncertainty_stage(
    cx: &mut Ctx,
    models: &Models,
    skipped: &[String],
    opts: &PipelineOptions,
    res: &mut Results,
) {
    let Some(uopts) = &opts.uncertainty else {
        cx.skip("uncertainty", "not asked for (0 uncertainty samples)");
        return;
    };
    let out = cx.out;
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in models {
        let (maneuver, options) = (&opts.scenario.maneuver, &opts.scenario.options);
        let s = match study(fs, maneuver, options, &COVARIANCE, uopts, &|_, _| {}) {
            Ok(s) => s,
            Err(e) => {
                errs.push(format!("{config}: {e}"));
                continue;
            }
        };
        let base = format!("uncertainty/{}", file_stem(config));
        let json = serde_json::to_string_pretty(&s.to_json()).expect("json") + "\n";
        let w = cx
            .write(&format!("{base}/uncertainty.json"), &json, &mut outs)
            .and_then(|_| cx.write(&format!("{base}/samples.csv"), &s.samples_csv(), &mut outs))
            .and_then(|_| {
                cx.write(
                    &format!("{base}/variance.csv"),
                    &s.variance_csv(),
                    &mut outs,
                )
            });
        let title = format!(
            "{config}: {} samples — {}",
            s.samples.len(),
            opts.scenario_text
        );
        let lpp = fs.first().map_or(1.0, |f| f.ship.lpp);
        let plots = crate::present::plot::uncertainty_plots(&out.join(&base), &s, lpp, &title)
            .map_err(|e| e.to_string());
        match w.and(plots) {
            Ok(ps) => {
                outs.extend(ps.iter().map(|p| cx.rel(p)));
                res.uncertain.push((config.clone(), s));
            }
            Err(e) => errs.push(format!("{config}: {e}")),
        }
    }
    cx.record_configs("uncertainty", outs, errs);
    if !skipped.is_empty() {
        cx.invalidate("uncertainty", &skipped.join("\n"));
    }
}

/// The measures a report table shows (SI, the ones a user decides on).
const SHOWN: [&str; 7] = [
    "advance_m",
    "transfer_m",
    "tactical_diameter_m",
    "turning_diameter_m",
    "drift_deg",
    "speed_ratio",
    "overshoot1_deg",
];

/// One section per configuration: the bands of the measures and which derivative's
/// uncertainty matters, beside its place in Mucha's ranking.
pub(super) fn uncertainty_sections(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { out, res, .. } = *r;
    for (c, s) in &res.uncertain {
        sections.push(section(out, c, s, res));
    }
}

fn section(out: &Path, c: &str, s: &Study, res: &Results) -> Section {
    let g = |x: f64| crate::core::text::num_sig(x, 5);
    let mut text = s.lines(0)[0].clone();
    text.push('.');
    for n in s.distribution.notes.iter().chain(&s.warnings) {
        let n = crate::core::strict::people(n);
        let mut c = n.chars();
        text.push(' ');
        text.extend(c.next().map(|f| f.to_ascii_uppercase()));
        text.push_str(c.as_str());
        text.push('.');
    }
    let rows = s
        .stats
        .iter()
        .filter(|(k, _)| SHOWN.contains(&k.as_str()))
        .map(|(k, st)| {
            vec![
                crate::present::plot::measure_label(k),
                g(st.nominal),
                g(st.mean),
                crate::core::text::num_sig(st.std, 3),
                g(st.p2_5),
                g(st.p97_5),
                st.linear_std
                    .map_or("–".into(), |l| crate::core::text::num_sig(l, 3)),
            ]
        })
        .collect();
    let mut blocks = vec![
        Block::Text(text),
        Block::Table(Table {
            caption: format!("{c}: the reference turn's measures over the samples"),
            header: [
                "measure",
                "nominal",
                "mean",
                "std",
                "p2.5",
                "p97.5",
                "first-order std",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }),
    ];
    if let Some(h) = headline(&s.keys) {
        if let Some((_, shares)) = s.variance.iter().find(|(k, _)| k == h) {
            let mucha = res.ranked.iter().find(|(x, _)| x == c).map(|(_, r)| r);
            let place = |name: &str| {
                mucha
                    .and_then(|r| r.rows.iter().position(|row| row.name == name))
                    .map_or("–".into(), |i| (i + 1).to_string())
            };
            blocks.push(Block::Table(Table {
                caption: format!(
                    "{c}: which derivative's uncertainty matters for the {} (first-order share of its variance), beside its place in Mucha's ranking",
                    crate::present::plot::measure_label(h)
                ),
                header: ["derivative", "share [%]", "alone [%]", "∂/∂nd", "Mucha rank"]
                    .map(String::from)
                    .to_vec(),
                rows: shares
                    .iter()
                    .take(10)
                    .map(|v| {
                        vec![
                            v.name.clone(),
                            crate::core::text::fixed(100.0 * v.share, 1),
                            crate::core::text::fixed(100.0 * v.alone, 1),
                            crate::core::text::num_sig(v.sensitivity, 3),
                            place(&v.name),
                        ]
                    })
                    .collect(),
            }));
        }
    }
    for (stem, caption) in [
        (
            "uncertainty-track",
            "track with the 95 % region of the samples",
        ),
        ("uncertainty-histories", "histories with their 95 % bands"),
        ("uncertainty-variance", "shares of the variance"),
    ] {
        blocks.extend(plot_block(
            out,
            &format!("uncertainty/{}/{stem}.svg", file_stem(c)),
            &format!("{c}: {caption}"),
        ));
    }
    Section {
        title: format!("Maneuver uncertainty — {c}"),
        blocks,
    }
}
