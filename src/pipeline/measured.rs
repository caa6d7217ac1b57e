//! The pipeline's measured stage (`pmm run --measured`): every valid configuration's
//! model on a free-running record's rudder history from its approach, both measured by
//! the maneuver the record shows, and the report section that sets them side by side.

use super::sections::ReportCtx;
use super::*;
use crate::report::{Section, Table};
use crate::simulate::{output, Maneuver, Measured};

/// One configuration's model on the record.
pub(super) struct MeasuredResult {
    config: String,
    maneuver: Maneuver,
    simulated: output::Measures,
    measured: output::Measures,
}

/// A free-running record for `pmm run`.
#[derive(Debug, Clone)]
pub struct MeasuredInput {
    /// The record, read and scaled.
    pub record: Measured,
    /// Its path, for the report.
    pub path: String,
}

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
    let s0 = m.run.states[0];
    let schedule: Vec<(f64, f64)> = m.run.states.iter().map(|s| (s.t, s.delta)).collect();
    let mut run_opts = opts.scenario.options.clone();
    run_opts.duration = m.run.states.last().map_or(run_opts.duration, |s| s.t);
    run_opts.trim = false;
    run_opts.initial = Some([s0.u, s0.v, s0.r]);
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in models {
        let r = (|| -> Result<MeasuredResult, String> {
            let model = ShipModel::from_files(fs).map_err(|e| e.to_string())?;
            let sim = simulate(&model, &Maneuver::Schedule(schedule.clone()), &run_opts)
                .map_err(|e| e.to_string())?;
            let simulated = output::measure(&model, &maneuver, &run_opts, &sim);
            let measured = output::measure(&model, &maneuver, &run_opts, &m.run);
            let dir = cx.out.join(format!("measured/{config}"));
            let mut metrics = simulated.clone();
            if let serde_json::Value::Object(o) = &mut metrics.metrics {
                o.insert("measured".into(), output::measures_only(&measured));
                o.insert("measured_file".into(), serde_json::json!(input.path));
            }
            for p in output::write(&dir, &sim, &metrics)
                .map_err(|e| format!("{}: {e}", dir.display()))?
            {
                outs.push(cx.rel(&p));
            }
            let title = format!(
                "{config}: measured and simulated — {}",
                output::describe(&maneuver)
            );
            for p in crate::plot::measured_plots(&dir, &m.run, &sim, &title)
                .map_err(|e| e.to_string())?
            {
                outs.push(cx.rel(&p));
            }
            Ok(MeasuredResult {
                config: config.clone(),
                maneuver: maneuver.clone(),
                simulated,
                measured,
            })
        })();
        match r {
            Ok(x) => res.measured.push(x),
            Err(e) => errs.push(format!("{config}: {e}")),
        }
    }
    cx.record(
        "measured",
        if errs.is_empty() {
            Ok(outs)
        } else {
            Err(errs.join("\n"))
        },
    );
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
                        .map_or("–".into(), |x| crate::text::num_sig(x, 5))
                };
                vec![crate::plot::measure_label(k), f(Some(v)), f(b.get(k))]
            })
            .collect();
        let mut blocks = vec![
            Block::Text(format!(
                "`{}`: {} (execute at t = {} s of the record), simulated on the record's rudder history from its approach.",
                input.path,
                output::describe(&x.maneuver),
                crate::text::fixed(input.record.execute_s, 2)
            )),
            Block::Table(Table {
                caption: format!("{}: measured and simulated", x.config),
                header: ["measure", "measured", "simulated"].map(String::from).to_vec(),
                rows,
            }),
        ];
        blocks.extend(plot_block(
            out,
            &format!("measured/{}/measured-histories.svg", x.config),
            &format!("{}: measured and simulated histories", x.config),
        ));
        sections.push(Section {
            title: format!("Measured beside simulated — {}", x.config),
            blocks,
        });
    }
}
