//! What the pipeline's stages share: the options, each stage's record, the context
//! they record into, the results the report reads, and the report's context. The
//! stages (`mod.rs`, `measured`, `uncertainty`) and the report's sections use it; it
//! uses none of them.

use crate::coefficients::{write_atomic, CoefficientFile};
use crate::front::options::{for_people, Front};
use crate::identify::IdentifyReport;
use crate::ingest::Campaign;
use crate::present::report::Block;
use crate::simulate::TurningMetrics;
use crate::studies::compare::Comparison;
use crate::studies::reduce::{Preset, Reduction};
use crate::studies::sensitivity::{RankOptions, Ranking, Scenario, TurningParameters};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Options of a pipeline run.
#[derive(Debug, Clone)]
pub struct PipelineOptions {
    /// Coefficient files added to every configuration's identified model for the
    /// maneuvers (azimuth thrusters, a rudder, ship mass and inertia).
    pub extra: Vec<CoefficientFile>,
    /// Their paths, for the report.
    pub extra_paths: Vec<String>,
    /// The simulator's set-up (ship data, mass, inertia, x_G, thruster modes), applied
    /// to each configuration's identified file together with the extra files, as `pmm
    /// simulate` applies it ([`Setup::apply`](crate::simulate::setup::Setup::apply)):
    /// else a campaign's own mass would stand beside the set-up's `mass`, a conflict in the merge.
    pub setup: crate::simulate::setup::Setup,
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
    /// The reference turn's uncertainty study (None: not run).
    pub uncertainty: Option<crate::studies::uncertainty::Options>,
    /// A free-running record to set beside each configuration's model (None: none).
    pub measured: Option<MeasuredInput>,
    /// The course-stability maneuvers run on every valid configuration (the spiral and
    /// the pull-out; empty: none, and no stage is recorded).
    pub stability: Vec<crate::simulate::setup::Setup>,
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

/// `pmm run`'s text with the options that library messages name spelled as its flags.
pub(super) fn flags(text: &str) -> String {
    crate::front::options::render(text, Front::Flags)
}

pub(super) struct Ctx<'a> {
    pub(super) out: &'a Path,
    pub(super) stages: Vec<StageRecord>,
}

impl Ctx<'_> {
    pub(super) fn write(
        &self,
        rel: &str,
        text: &str,
        outputs: &mut Vec<String>,
    ) -> Result<(), String> {
        let p = self.out.join(rel);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d)
                .map_err(|e| format!("{}: {}", d.display(), crate::core::strict::io_text(&e)))?;
        }
        write_atomic(&p, flags(text).as_bytes())
            .map_err(|e| format!("{}: {}", p.display(), crate::core::strict::io_text(&e)))?;
        outputs.push(rel.to_string());
        Ok(())
    }

    pub(super) fn rel(&self, p: &Path) -> String {
        p.strip_prefix(self.out)
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned()
    }

    pub(super) fn record(&mut self, stage: &str, r: Result<Vec<String>, String>) -> bool {
        let (status, outputs) = match r {
            Ok(o) => (Status::Ok, o),
            Err(e) => (Status::Failed(for_people(&e, Front::Flags)), Vec::new()),
        };
        let ok = status == Status::Ok;
        self.stages.push(StageRecord {
            stage: stage.into(),
            status,
            outputs,
        });
        ok
    }

    /// A stage that ran per configuration: what the good configurations wrote, or every
    /// bad one's error (`config: error`, one per line).
    pub(super) fn record_configs(
        &mut self,
        stage: &str,
        outs: Vec<String>,
        errs: Vec<String>,
    ) -> bool {
        self.record(
            stage,
            if errs.is_empty() {
                Ok(outs)
            } else {
                Err(errs.join("\n"))
            },
        )
    }

    /// Marks a stage that ran as not valid (unless it failed).
    pub(super) fn invalidate(&mut self, stage: &str, why: &str) {
        if let Some(s) = self.stages.iter_mut().rev().find(|s| s.stage == stage) {
            if s.status == Status::Ok {
                s.status = Status::Invalid(flags(why));
            }
        }
    }

    pub(super) fn skip(&mut self, stage: &str, why: &str) {
        self.stages.push(StageRecord {
            stage: stage.into(),
            status: Status::Skipped(flags(why)),
            outputs: Vec::new(),
        });
    }
}

/// A reduced model of one configuration: its turn against the full model's, and the
/// NRMS of each record's reconstruction by the full and the reduced model.
pub(super) struct Reduced {
    pub(super) config: String,
    pub(super) reduction: Reduction,
    /// The full model's turn.
    pub(super) full_turn: TurningParameters,
    /// The reduced model's turn.
    pub(super) reduced_turn: TurningParameters,
    pub(super) nrms: Vec<crate::studies::reduce::RunNrms>,
}

/// Per configuration results of the maneuver stages.
#[derive(Default)]
pub(super) struct Results {
    pub(super) simulated: Vec<(String, TurningMetrics)>,
    pub(super) validity: Vec<(String, crate::simulate::RunValidity)>,
    pub(super) ranked: Vec<(String, Ranking)>,
    pub(super) reduced: Vec<Reduced>,
    pub(super) comparison: Option<(String, String, Comparison)>,
    pub(super) uncertain: Vec<(String, crate::studies::uncertainty::Study)>,
    pub(super) measured: Vec<MeasuredResult>,
    pub(super) stability: Vec<StabilityRun>,
}

/// A configuration's maneuver model.
pub(super) type Models = Vec<(String, Vec<CoefficientFile>)>;

pub(super) fn f3(x: f64) -> String {
    format!("{x:.3}")
}

pub(super) fn opt3(x: Option<f64>) -> String {
    x.map_or("–".into(), f3)
}

pub(super) fn plot_block(out: &Path, rel: &str, caption: &str) -> Option<Block> {
    std::fs::read_to_string(out.join(rel))
        .ok()
        .map(|svg| Block::Plot {
            file: rel.into(),
            caption: caption.into(),
            svg,
        })
}

/// One configuration's course-stability run.
pub(super) struct StabilityRun {
    pub(super) config: String,
    /// The maneuver's word (`spiral`, `pullout`).
    pub(super) word: &'static str,
    /// The maneuver in words.
    pub(super) description: String,
    /// Its measures, lines and figures.
    pub(super) measures: crate::simulate::output::Measures,
}

/// One configuration's model on the record.
pub(super) struct MeasuredResult {
    pub(super) config: String,
    pub(super) maneuver: crate::simulate::Maneuver,
    pub(super) simulated: crate::simulate::output::Measures,
    pub(super) measured: crate::simulate::output::Measures,
}

/// A free-running record for `pmm run`.
#[derive(Debug, Clone)]
pub struct MeasuredInput {
    /// The record, read and scaled.
    pub record: crate::simulate::Measured,
    /// Its path, for the report.
    pub path: String,
}

/// What every section may draw on.
#[derive(Clone, Copy)]
pub(super) struct ReportCtx<'a> {
    pub out: &'a Path,
    pub stages: &'a [StageRecord],
    pub identified: Option<(&'a Campaign, &'a IdentifyReport)>,
    pub res: &'a Results,
    pub opts: &'a PipelineOptions,
    pub campaign_path: &'a Path,
}
