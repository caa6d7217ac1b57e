//! The pipeline's measured stage (`pmm run` given measured records): every valid configuration's
//! model on a free-running record's rudder history from its approach, both measured by
//! the maneuver the record shows, and the report section that sets them side by side.

use super::stage::{
    flags, plot_block, Ctx, MeasuredResult, Models, PipelineOptions, ReportCtx, Results,
};
use crate::core::strict::file_stem;
use crate::present::report::Block;
use crate::present::report::{Section, Table};
use crate::simulate::output;
use crate::simulate::ShipModel;

/// Runs every valid configuration's model on the record.
pub(super) fn measured_stage(
    cx: &mut Ctx,
    models: &Models,
    opts: &PipelineOptions,
    res: &mut Results,
) {
    let Some(input) = &opts.measured else {
        return;
    };
    let m = &input.record;
    let maneuver = m.maneuver();
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in models {
        let r = (|| -> Result<MeasuredResult, String> {
            let model = ShipModel::from_files(fs).map_err(|e| e.to_string())?;
            let b = m
                .beside(&model, &maneuver, &opts.scenario.options)
                .map_err(|e| e.to_string())?;
            let dir = cx.out.join(format!("measured/{}", file_stem(config)));
            for p in output::write(&dir, &b.run, &b.metrics(&input.path), flags)
                .map_err(|e| format!("{}: {e}", dir.display()))?
            {
                outs.push(cx.rel(&p));
            }
            let title = format!(
                "{config}: measured and simulated — {}",
                output::describe(&maneuver)
            );
            for p in crate::present::plot::measured_plots(&dir, &m.run, &b.run, &title)
                .map_err(|e| e.to_string())?
            {
                outs.push(cx.rel(&p));
            }
            Ok(MeasuredResult {
                config: config.clone(),
                maneuver: maneuver.clone(),
                simulated: b.simulated,
                measured: b.measured,
            })
        })();
        match r {
            Ok(x) => res.measured.push(x),
            Err(e) => errs.push(format!("{config}: {e}")),
        }
    }
    cx.record_configs("measured", outs, errs);
}

/// One section per configuration: the record's measures beside the model's.
pub(super) fn measured_sections(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { out, res, opts, .. } = *r;
    let Some(input) = &opts.measured else {
        return;
    };
    for x in &res.measured {
        let (a, b) = (
            output::measures_only(&x.measured),
            output::measures_only(&x.simulated),
        );
        let rows = a
            .as_object()
            .into_iter()
            .flatten()
            .filter(|(k, _)| !k.ends_with("_l"))
            .map(|(k, v)| {
                let f = |v: Option<&serde_json::Value>| {
                    v.and_then(|v| v.as_f64())
                        .map_or("–".into(), |x| crate::core::text::num_sig(x, 5))
                };
                vec![
                    crate::present::plot::measure_label(k),
                    f(Some(v)),
                    f(b.get(k)),
                ]
            })
            .collect();
        let mut blocks = vec![
            Block::Text(format!(
                "`{}`: {} (execute at t = {} s of the record), simulated on the record's rudder history from its approach.",
                input.path,
                output::describe(&x.maneuver),
                crate::core::text::fixed(input.record.execute_s, 2)
            )),
            Block::Table(Table {
                caption: format!("{}: measured and simulated", x.config),
                header: ["measure", "measured", "simulated"].map(String::from).to_vec(),
                rows,
            }),
        ];
        blocks.extend(plot_block(
            out,
            &format!("measured/{}/measured-histories.svg", file_stem(&x.config)),
            &format!("{}: measured and simulated histories", x.config),
        ));
        sections.push(Section {
            title: format!("Measured beside simulated — {}", x.config),
            blocks,
        });
    }
}
