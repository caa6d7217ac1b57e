//! The pipeline's course-stability stage (asked for with `stability`): every valid
//! configuration's spiral and pull-out (IMO MSC.137(76) and its explanatory notes,
//! MSC/Circ.1053), written with their figures, and the report's section with the loop
//! and the residual yaw rates.
//!
//! Each maneuver is whatever its module measures: the stage knows only the set-ups it
//! is given, runs each through the simulator, and shows each run's lines and figures.
//! A new maneuver in that list needs no line here.

use super::stage::{
    flags, plot_block, Ctx, Models, PipelineOptions, ReportCtx, Results, StabilityRun,
};
use crate::core::strict::file_stem;
use crate::present::report::{Block, Section};
use crate::simulate::{output, simulate, ShipModel};

/// Runs each asked-for maneuver on every valid configuration.
pub(super) fn stability_stage(
    cx: &mut Ctx,
    models: &Models,
    skipped: &[String],
    opts: &PipelineOptions,
    res: &mut Results,
) {
    if opts.stability.is_empty() {
        return;
    }
    let out = cx.out;
    let mut outs = Vec::new();
    let mut errs = Vec::new();
    for (config, fs) in models {
        // One model per configuration, whichever maneuvers it runs.
        let model = match ShipModel::from_files(fs) {
            Ok(m) => m,
            Err(e) => {
                errs.push(format!("{config}: {e}"));
                continue;
            }
        };
        for setup in &opts.stability {
            let r = (|| -> Result<StabilityRun, String> {
                let (maneuver, options) = setup.plan(fs).map_err(|e| e.to_string())?;
                let run = simulate(&model, &maneuver, &options).map_err(|e| e.to_string())?;
                let measures = output::measure(&model, &maneuver, &options, &run);
                let word = maneuver.logic().word();
                let dir = out.join(format!("stability/{}/{word}", file_stem(config)));
                let description = output::describe(&maneuver);
                let mut written = output::write(&dir, &run, &measures, flags)
                    .map_err(|e| format!("{}: {e}", dir.display()))?;
                written.extend(
                    crate::present::plot::maneuver_figures(
                        &dir,
                        &measures.figures,
                        &format!("{config}: {description}"),
                    )
                    .map_err(|e| e.to_string())?,
                );
                outs.extend(written.iter().map(|p| cx.rel(p)));
                if !run.validity.is_valid() {
                    return Err(format!(
                        "the {word} is not valid: {}",
                        run.validity.messages().join("; ")
                    ));
                }
                Ok(StabilityRun {
                    config: config.clone(),
                    word,
                    description,
                    measures,
                })
            })();
            match r {
                Ok(s) => res.stability.push(s),
                Err(e) => errs.push(format!("{config}: {e}")),
            }
        }
    }
    cx.record_configs("stability", outs, errs);
    if !skipped.is_empty() {
        cx.invalidate("stability", &skipped.join("\n"));
    }
}

/// One section: each configuration's course-stability runs, their measures in words,
/// their warnings, and their figures.
pub(super) fn stability_sections(r: &ReportCtx, sections: &mut Vec<Section>) {
    let ReportCtx { out, res, .. } = *r;
    if res.stability.is_empty() {
        return;
    }
    let mut blocks = vec![Block::Text(
        "The spiral gives the steady turns and the width and height of any instability loop (none: course-stable); the pull-out releases the rudder after a turn to each side, and a residual yaw rate that differs between the sides is the loop's height (IMO MSC.137(76), MSC/Circ.1053).".into(),
    )];
    for s in &res.stability {
        let mut lines: Vec<String> = vec![format!("{}: {}", s.config, s.description)];
        lines.extend(s.measures.lines.iter().map(|l| flags(l)));
        blocks.push(Block::List(lines));
        for f in &s.measures.figures {
            blocks.extend(plot_block(
                out,
                &format!(
                    "stability/{}/{}/{}.svg",
                    file_stem(&s.config),
                    s.word,
                    f.stem
                ),
                &format!("{}: {}", s.config, s.description),
            ));
        }
    }
    sections.push(Section {
        title: "Course stability".into(),
        blocks,
    });
}
