//! `pmm._pmm`: the Python package's extension module. It holds no logic of its own:
//! each function converts its arguments, calls the function of the `pmm` library that
//! the CLI command of the same name calls, and hands the results back as the CLI writes
//! them (JSON text of the same serializers, columns of f64), so that a number is the
//! same bit for bit in Python and in the CLI's files. The Python code in `pmm/` turns
//! them into polars frames and typed objects.

use std::path::{Path, PathBuf};

use pmm::front::folder::Staging;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pmm::coefficients::{merge, CoefficientFile};
use pmm::front::options::{for_people, render, Front, OPTIONS};
use pmm::identify::{identify_campaign_with, IdentifyOptions, IdentifyReport};
use pmm::ingest::Campaign;
use pmm::simulate::setup::{Setup, SetupError, Word};

create_exception!(
    _pmm,
    PmmError,
    PyValueError,
    "An error of pmm: the message as the CLI prints it, and the fields `kind`, `file`, `run`, `row`, `column`, `value`, `unit`, `fix` (None where the error does not concern one), and `errors` (every error, as dicts of those fields, when several runs failed)."
);

/// The Python exception of library errors: the first one's message and fields, and all
/// of them in `errors`.
fn raise(py: Python<'_>, errors: &[&dyn pmm::core::problem::Explain]) -> PyErr {
    // An error while a folder is staged names the folder it was to be (the call ends
    // here, and the staging folder is removed).
    let staged = STAGED.with(|s| s.borrow_mut().take());
    let shown = |text: &str| match &staged {
        Some(names) => names.text(text),
        None => text.to_string(),
    };
    let all: Vec<pmm::front::error::ErrorFields> = errors
        .iter()
        .map(|e| {
            let mut f = pmm::front::error::fields(*e);
            f.message = shown(&f.message);
            f.facts.file = f.facts.file.as_deref().map(shown);
            f
        })
        .collect();
    let message = all
        .iter()
        .map(|f| for_people(&f.message, Front::Keywords))
        .collect::<Vec<_>>()
        .join("\n");
    let err = PmmError::new_err(message);
    let set = || -> PyResult<()> {
        let v = err.value(py);
        let first = field_dict(py, &all.first().cloned().unwrap_or_default())?;
        for (k, x) in first.iter() {
            let key: String = k.extract()?;
            // The exception's own message is every error's; `errors` keeps each one's.
            if key != "message" {
                v.setattr(key.as_str(), x)?;
            }
        }
        v.setattr("errors", fields_list(py, &all)?)?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// [`raise`] of a list of one library error type (every bad run of a campaign).
fn raise_all<E: pmm::core::problem::Explain + 'static>(py: Python<'_>, errors: &[E]) -> PyErr {
    let refs: Vec<&dyn pmm::core::problem::Explain> = errors.iter().map(|e| e as _).collect();
    raise(py, &refs)
}

/// One error's fields as a dict: kind, message (for people), file, run, row, column,
/// value, unit, fix.
fn field_dict<'py>(
    py: Python<'py>,
    f: &pmm::front::error::ErrorFields,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", f.kind)?;
    d.set_item("message", for_people(&f.message, Front::Keywords))?;
    let x = &f.facts;
    d.set_item("file", &x.file)?;
    d.set_item("run", &x.run)?;
    d.set_item("row", x.row)?;
    d.set_item("column", &x.column)?;
    d.set_item("value", &x.value)?;
    d.set_item("unit", &x.unit)?;
    d.set_item("fix", x.fix.as_deref().map(keywords))?;
    Ok(d)
}

fn fields_list<'py>(
    py: Python<'py>,
    all: &[pmm::front::error::ErrorFields],
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for f in all {
        list.append(field_dict(py, f)?)?;
    }
    Ok(list)
}

/// `map_err` of one library error.
fn py_err<E: pmm::core::problem::Explain + 'static>(py: Python<'_>) -> impl Fn(E) -> PyErr + '_ {
    move |e| raise(py, &[&e])
}

/// The output folder `out` staged (`pmm::front::folder`): refused, before any
/// computation, when it is a file or holds files pmm did not write (unless `force`).
fn stage(py: Python<'_>, out: Option<&Path>, force: bool) -> PyResult<Option<Staging>> {
    let staging = out
        .map(|o| Staging::begin(o, force))
        .transpose()
        .map_err(py_err(py))?;
    STAGED.with(|s| *s.borrow_mut() = staging.as_ref().map(Staging::names));
    Ok(staging)
}

thread_local! {
    /// How the folder this thread stages now is named in messages, for [`raise`].
    static STAGED: std::cell::RefCell<Option<pmm::front::folder::Shown>> = const { std::cell::RefCell::new(None) };
}

/// Publishes a staged folder whole, with `outputs.json` naming the call `function`
/// and the files it read (`inputs`, with every record a manifest among them names).
fn publish(
    py: Python<'_>,
    staging: Option<Staging>,
    function: &str,
    inputs: &[PathBuf],
) -> PyResult<()> {
    let Some(staging) = staging else {
        return Ok(());
    };
    let mut call = vec![format!("pmm.{function}")];
    call.extend(inputs.iter().map(|p| p.display().to_string()));
    call.push(format!("out={}", staging.target().display()));
    let read = pmm::front::folder::inputs_of(inputs, staging.target());
    let published = staging.publish(&call, &read).map_err(py_err(py));
    STAGED.with(|s| s.borrow_mut().take());
    published.map(|_| ())
}

/// The model arguments that are files.
fn model_paths<'a>(models: impl IntoIterator<Item = &'a ModelArg>) -> Vec<PathBuf> {
    models
        .into_iter()
        .filter_map(|m| match m {
            ModelArg::Path(p) => Some(p.clone()),
            ModelArg::Text(_) => None,
        })
        .collect()
}

/// A set-up option error.
fn option_error(py: Python<'_>, message: String) -> PyErr {
    raise(py, &[&SetupError::Options(message.into())])
}

/// `text` with the options that library messages name spelled as this package's
/// keywords (`⟨trim=False⟩` as `trim=False`).
fn keywords(text: &str) -> String {
    render(text, Front::Keywords)
}

/// The JSON text of a result, its messages' options spelled as keywords.
fn json<T: serde::Serialize + ?Sized>(v: &T) -> String {
    keywords(&serde_json::to_string(v).expect("pmm's results serialize"))
}

// ---------------------------------------------------------------- identification

/// An identified campaign (`pmm identify`): the report, the campaign it came from, and
/// the runs that failed (when identified with `partial=True`).
#[pyclass(module = "pmm._pmm", frozen)]
struct Identification {
    campaign: Campaign,
    report: IdentifyReport,
    errors: Vec<pmm::front::error::ErrorFields>,
}

#[pymethods]
impl Identification {
    /// The coefficient files, one per configuration: (config, the file as JSON text).
    fn coefficient_files(&self) -> Vec<(String, String)> {
        self.report
            .coefficient_files(&self.campaign)
            .iter()
            .map(|(config, file)| (config.clone(), json(file)))
            .collect()
    }

    /// A configuration's diagnostics (`<config>.diagnostics.json`) as JSON text.
    fn diagnostics(&self, config: &str) -> String {
        json(&self.report.diagnostics(&self.campaign, config))
    }

    /// The warnings as JSON text (a list of `{run, kind, message}`).
    fn warnings(&self) -> String {
        json(&self.report.warnings)
    }

    /// The configurations of the campaign, in order of appearance.
    fn configs(&self) -> Vec<String> {
        self.campaign.configs()
    }

    /// The runs that were fitted, with their configuration, test and speed [m/s].
    fn runs(&self) -> Vec<(String, String, String, f64)> {
        self.report
            .runs
            .iter()
            .map(|r| {
                (
                    r.spec.id.clone(),
                    r.spec.config.clone(),
                    r.spec.motion.kind.to_string(),
                    r.spec.motion.speed,
                )
            })
            .collect()
    }

    /// A run's analysed window as columns (SI): `t`, and for each of X, Y, N the
    /// record, the Fourier regression and the identified model.
    fn fit<'py>(&self, py: Python<'py>, run: &str) -> PyResult<Bound<'py, PyDict>> {
        let fit = self
            .report
            .runs
            .iter()
            .find(|r| r.spec.id == run)
            .ok_or_else(|| {
                let runs: Vec<&str> = self
                    .report
                    .runs
                    .iter()
                    .map(|r| r.spec.id.as_str())
                    .collect();
                raise(
                    py,
                    &[&pmm::identify::IdentifyError::Options(
                        format!("no fitted run `{run}`; the runs are {}", runs.join(", ")).into(),
                    )],
                )
            })?;
        let model = self.report.model_of_run(run).unwrap_or_default();
        let c = fit.columns(&model);
        let d = PyDict::new(py);
        d.set_item("t", &c.time)?;
        for f in pmm::core::terms::Force::ALL {
            let i = f.index();
            let l = f.letter();
            d.set_item(format!("{l}_record"), &c.record[i])?;
            d.set_item(format!("{l}_regression"), &c.regression[i])?;
            d.set_item(format!("{l}_model"), &c.model[i])?;
        }
        Ok(d)
    }

    /// The failed runs (of a partial identification), as dicts of error fields.
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        fields_list(py, &self.errors)
    }

    /// Writes `<config>.coefficients.json` and `<config>.diagnostics.json` into `dir`,
    /// as `pmm identify --out` does (published whole, with `outputs.json`); returns the
    /// paths.
    #[pyo3(signature = (dir, force=false))]
    fn write(&self, py: Python<'_>, dir: PathBuf, force: bool) -> PyResult<Vec<String>> {
        let staging = stage(py, Some(&dir), force)?.expect("staged");
        let written = self
            .report
            .write_files(staging.dir(), &self.campaign)
            .map_err(py_err(py))?;
        let names = staging.names();
        let shown = written
            .iter()
            .map(|p| names.path(p).display().to_string())
            .collect();
        publish(
            py,
            Some(staging),
            "Identification.write",
            std::slice::from_ref(&self.campaign.path),
        )?;
        Ok(shown)
    }
}

/// `pmm identify CAMPAIGN [--order N] [--periods N] [--partial]`.
#[pyfunction]
#[pyo3(signature = (campaign, order=3, periods=None, partial=false))]
fn identify(
    py: Python<'_>,
    campaign: PathBuf,
    order: usize,
    periods: Option<usize>,
    partial: bool,
) -> PyResult<Identification> {
    let c = pmm::ingest::read_campaign(&campaign).map_err(|errors| raise_all(py, &errors))?;
    let opts = IdentifyOptions {
        order,
        periods,
        ..IdentifyOptions::default()
    };
    let outcome = py.detach(|| identify_campaign_with(&c, &opts, &|_, _| {}));
    if !outcome.errors.is_empty() && !partial {
        return Err(raise_all(py, &outcome.errors));
    }
    Ok(Identification {
        errors: outcome
            .errors
            .iter()
            .map(|e| pmm::front::error::fields(e))
            .collect(),
        campaign: c,
        report: outcome.report,
    })
}

// ---------------------------------------------------------------- records

/// `pmm inspect FILE [--omega W] [--time COLUMN] --json`: what pmm reads from a record
/// file (format, files, columns with units and ranges, sampling, periods of ω), as
/// JSON text.
#[pyfunction]
#[pyo3(signature = (file, omega=None, time=None, mat_columns=None))]
fn inspect(
    py: Python<'_>,
    file: PathBuf,
    omega: Option<f64>,
    time: Option<String>,
    mat_columns: Option<Vec<(String, Vec<String>)>>,
) -> PyResult<String> {
    if let Some(why) = omega.and_then(pmm::ingest::bad_omega) {
        return Err(option_error(py, why));
    }
    let matrices = mat_columns.unwrap_or_default();
    let v = pmm::ingest::inspect_json_with(&file, time.as_deref(), omega, &matrices)
        .map_err(py_err(py))?;
    Ok(json(&v))
}

// ---------------------------------------------------------------- coefficient files

/// A coefficient file, read and validated (`CoefficientFile::read`), as JSON text.
#[pyfunction]
fn read_coefficients(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let f = CoefficientFile::read(&path).map_err(py_err(py))?;
    Ok(json(&f))
}

/// Writes a coefficient file (given as a path or `(name, JSON text)`, validated as on
/// read) to `path`, as pmm writes every coefficient file.
#[pyfunction]
fn write_coefficients(py: Python<'_>, model: ModelArg, path: PathBuf) -> PyResult<()> {
    let [f]: [CoefficientFile; 1] = read_models(py, &[model])?
        .try_into()
        .expect("one file read");
    f.write(&path)
        .map_err(pmm::coefficients::WriteError::at(&path))
        .map_err(py_err(py))
}

// ---------------------------------------------------------------- set-up

/// The value a word names (`maneuver="zigzag"`), or the error `bad` makes with the
/// words there are.
fn one_of<T: Word>(w: &str, bad: &dyn Fn(&str) -> PyErr) -> PyResult<T> {
    T::from_word(w).ok_or_else(|| bad(&format!("write {}", T::choices())))
}

/// The [`Setup`] of Python keyword arguments (strict: an unknown key is an error).
fn setup_of(py: Python<'_>, kw: Option<&Bound<'_, PyDict>>) -> PyResult<Setup> {
    let mut s = Setup::default();
    let Some(kw) = kw else { return Ok(s) };
    let mut rudder_given = false;
    for (k, v) in kw.iter() {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let bad = |what: &str| {
            option_error(
                py,
                format!(
                    "{key}={}: {what}",
                    v.repr().map(|r| r.to_string()).unwrap_or_default()
                ),
            )
        };
        let word =
            || -> PyResult<String> { v.extract::<String>().map_err(|_| bad("give a string")) };
        let num = || -> PyResult<f64> { v.extract::<f64>().map_err(|_| bad("give a number")) };
        let flag =
            || -> PyResult<bool> { v.extract::<bool>().map_err(|_| bad("give True or False")) };
        let path =
            || -> PyResult<PathBuf> { v.extract::<PathBuf>().map_err(|_| bad("give a path")) };
        match key.as_str() {
            "maneuver" => s.maneuver = one_of(&word()?, &bad)?,
            "side" => s.side = one_of(&word()?, &bad)?,
            "integrator" => s.integrator = one_of(&word()?, &bad)?,
            "rudder" => {
                s.rudder = num()?;
                rudder_given = true;
            }
            "heading" => s.heading = Some(num()?),
            "heading_period" => s.heading_period = num()?,
            "rudder_step" => s.rudder_step = num()?,
            "hold" => s.hold = Some(num()?),
            "commands" => s.commands = Some(path()?),
            "step" => s.step = num()?,
            "output_step" => s.output_step = Some(num()?),
            "rtol" => s.tolerance.rtol = num()?,
            "atol" => s.tolerance.atol = num()?,
            "duration" => s.duration = num()?,
            "trim" => s.no_trim = !flag()?,
            "initial" => {
                let (u, v0, r) = v
                    .extract::<(f64, f64, f64)>()
                    .map_err(|_| bad("give (u, v, r): m/s, m/s, deg/s"))?;
                s.initial = Some([u, v0, r]);
            }
            "max_rudder" => s.max_rudder = Some(num()?),
            "rudder_rate" => s.rudder_rate = Some(num()?),
            "rudder_lag" => s.rudder_lag = Some(num()?),
            "corrector" => s.no_corrector = !flag()?,
            "crossflow" => {
                s.crossflow = Some(
                    v.extract::<(f64, f64)>()
                        .map_err(|_| bad("give two numbers (C1, C2)"))?,
                )
            }
            "thruster" => {
                s.thruster = match v.cast::<PyDict>() {
                    Ok(d) => d
                        .iter()
                        .map(|(n, m)| Ok(format!("{}={}", n.str()?, m.str()?)))
                        .collect::<PyResult<_>>()?,
                    Err(_) => v.extract::<Vec<String>>().map_err(|_| {
                        bad("give {NAME: MODE} or [\"NAME=MODE\", ...], MODE off, steered or fixed:DEG")
                    })?,
                }
            }
            "tunnel" => {
                s.tunnel = v.extract::<Vec<String>>().map_err(|_| {
                    bad("give [\"NAME=SETTING\", \"NAME=SETTING@T\", ...], e.g. [\"bow=0\", \"bow=1@120\"]")
                })?
            }
            "ship" => s.ship = Some(path()?),
            "mass" => s.mass = Some(num()?),
            "izz" => s.izz = Some(num()?),
            "xg" => s.xg = Some(num()?),
            _ => {
                return Err(option_error(
                    py,
                    format!(
                        "unknown option `{key}`; the simulator's options are {}",
                        OPTIONS.iter().map(|(key, _)| *key).collect::<Vec<_>>().join(", ")
                    ),
                ))
            }
        }
    }
    if !rudder_given {
        s.rudder = s.maneuver.default_rudder();
    }
    Ok(s)
}

/// A model argument: a coefficient file's path, or a file in memory as
/// `(name, JSON text)` (a `pmm.Coefficients` that was not read from disk).
#[derive(FromPyObject)]
enum ModelArg {
    Path(PathBuf),
    Text((String, String)),
}

/// The coefficient files of the model arguments, read and validated as the CLI reads
/// its files.
fn read_models(py: Python<'_>, models: &[ModelArg]) -> PyResult<Vec<CoefficientFile>> {
    models
        .iter()
        .map(|m| match m {
            ModelArg::Path(p) => CoefficientFile::read(p),
            ModelArg::Text((name, text)) => {
                CoefficientFile::parse(text, std::path::Path::new(name))
            }
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(py_err(py))
}

/// The loaded files and the maneuver of a set-up.
fn plan(
    py: Python<'_>,
    models: &[ModelArg],
    kw: Option<&Bound<'_, PyDict>>,
) -> PyResult<(
    Vec<CoefficientFile>,
    pmm::simulate::Maneuver,
    pmm::simulate::RunOptions,
)> {
    let setup = setup_of(py, kw)?;
    let files = setup.apply(read_models(py, models)?).map_err(py_err(py))?;
    let (maneuver, opts) = setup.plan(&files).map_err(py_err(py))?;
    Ok((files, maneuver, opts))
}

// ---------------------------------------------------------------- simulation

/// `pmm simulate MODELS... [options] [--out DIR]`: the trajectory's columns
/// (`TRAJECTORY_COLUMNS`), metrics.json as JSON text, the lines for people, and
/// whether the run is valid.
#[pyfunction]
#[pyo3(signature = (models, out=None, force=false, **options))]
fn simulate<'py>(
    py: Python<'py>,
    models: Vec<ModelArg>,
    out: Option<PathBuf>,
    force: bool,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    use pmm::simulate::{output, simulate, ShipModel};
    let staging = stage(py, out.as_deref(), force)?;
    let (files, maneuver, opts) = plan(py, &models, options)?;
    let model = ShipModel::from_files(&files).map_err(py_err(py))?;
    let run = py
        .detach(|| simulate(&model, &maneuver, &opts))
        .map_err(py_err(py))?;
    let measures = output::measure(&model, &maneuver, &opts, &run);
    if let Some(st) = &staging {
        let dir = st.dir();
        output::write(dir, &run, &measures, keywords)
            .map_err(pmm::coefficients::WriteError::at(dir))
            .map_err(py_err(py))?;
    }
    publish(py, staging, "simulate", &model_paths(&models))?;
    let d = PyDict::new(py);
    let rows: Vec<[f64; 10]> = run.states.iter().map(output::trajectory_row).collect();
    let columns = PyDict::new(py);
    for (k, name) in output::TRAJECTORY_COLUMNS.iter().enumerate() {
        columns.set_item(name, rows.iter().map(|r| r[k]).collect::<Vec<f64>>())?;
    }
    d.set_item("trajectory", columns)?;
    let devices = PyDict::new(py);
    for (name, settings) in &run.tunnel_settings {
        devices.set_item(name, settings.clone())?;
    }
    d.set_item("tunnel_settings", devices)?;
    d.set_item("metrics", json(&measures.metrics))?;
    d.set_item("lines", measures.lines.clone())?;
    d.set_item("valid", measures.valid)?;
    Ok(d)
}

// ---------------------------------------------------------------- comparison

/// `pmm compare A B [--threshold T] [--out DIR]`: the comparison as JSON text and the
/// increment B − A as coefficient-file JSON text.
#[pyfunction]
#[pyo3(signature = (a, b, threshold=0.05, out=None, force=false))]
fn compare(
    py: Python<'_>,
    a: ModelArg,
    b: ModelArg,
    threshold: f64,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<(String, String)> {
    use pmm::studies::compare::{compare, incomparable, increment, TestAmplitudes};
    let staging = stage(py, out.as_deref(), force)?;
    let inputs = model_paths([&a, &b]);
    let [fa, fb]: [CoefficientFile; 2] = read_models(py, &[a, b])?
        .try_into()
        .expect("two files read");
    if let Some(why) = incomparable(&fa, &fb, threshold) {
        return Err(option_error(py, why));
    }
    let c = compare(&fa, &fb, &TestAmplitudes::default(), threshold);
    let inc = increment(&fa, &fb);
    if let Some(st) = &staging {
        c.write_files(st.dir(), &inc).map_err(py_err(py))?;
    }
    publish(py, staging, "compare", &inputs)?;
    Ok((json(&c), json(&inc)))
}

// ---------------------------------------------------------------- sensitivity

/// `pmm sensitivity MODELS... [--terms ...] [--perturbation P] [--measure KEY] ...`:
/// Mucha's ranking, or the ranking by one measure of any other maneuver (or by the
/// measure named), as JSON text (what `sensitivity.json` holds).
#[pyfunction]
#[pyo3(signature = (models, terms=Vec::new(), perturbation=0.1, both_signs=false, weights=(0.4, 0.4, 0.2), threshold=5.0, threads=0, measure=None, **options))]
#[allow(clippy::too_many_arguments)]
fn sensitivity(
    py: Python<'_>,
    models: Vec<ModelArg>,
    terms: Vec<String>,
    perturbation: f64,
    both_signs: bool,
    weights: (f64, f64, f64),
    threshold: f64,
    threads: usize,
    measure: Option<String>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    use pmm::studies::sensitivity::{
        rank, rank_by_measure, select, MeasureScenario, RankOptions, Scenario, Weights,
    };
    let (files, maneuver, run_opts) = plan(py, &models, options)?;
    let by_measure = measure.is_some() || !maneuver.logic().measured_as_turn();
    let model = merge(&files).map_err(py_err(py))?;
    let terms = select(&model, &terms).map_err(py_err(py))?;
    let mut perturbations = vec![perturbation];
    if both_signs {
        perturbations.push(-perturbation);
    }
    let opts = RankOptions {
        perturbations,
        weights: Weights {
            advance: weights.0,
            tactical: weights.1,
            turning: weights.2,
        },
        threshold,
        threads,
    };
    if by_measure {
        let sc = MeasureScenario {
            maneuver,
            options: run_opts,
            measure,
        };
        let ranking = py
            .detach(|| rank_by_measure(&files, &terms, &sc, &opts, &|_, _| {}))
            .map_err(py_err(py))?;
        return Ok(json(&ranking));
    }
    let sc = Scenario::new(maneuver, run_opts).map_err(py_err(py))?;
    let ranking = py
        .detach(|| rank(&files, &terms, &sc, &opts, &|_, _| {}))
        .map_err(py_err(py))?;
    Ok(json(&ranking))
}

// ---------------------------------------------------------------- reduction

/// `pmm reduce MODELS... --preset NAME | --from sensitivity.csv [--keep ...]`: the
/// reduction (kept, dropped, absent, notes) and the reduced coefficient file, as JSON
/// text.
#[pyfunction]
#[pyo3(signature = (models, preset=None, ranking=None, keep=Vec::new()))]
fn reduce(
    py: Python<'_>,
    models: Vec<ModelArg>,
    preset: Option<String>,
    ranking: Option<PathBuf>,
    keep: Vec<String>,
) -> PyResult<(String, String)> {
    use pmm::studies::reduce::{reduce, Structure};
    let files = read_models(py, &models)?;
    let keep: Vec<pmm::core::terms::Term> = keep
        .iter()
        .map(|n| {
            n.parse()
                .map_err(|e| option_error(py, format!("keep `{n}`: {e}; use a name of spec §1")))
        })
        .collect::<PyResult<_>>()?;
    let structure = match (&ranking, &preset) {
        (Some(p), None) => Structure::Ranking(p),
        (None, Some(name)) => Structure::Preset(name),
        _ => {
            return Err(option_error(
                py,
                "give either ranking=\"DIR/sensitivity.csv\" or preset=NAME (bare-hull, bow-thruster, integrated)".into(),
            ))
        }
    };
    let r = reduce(&files, structure, &keep).map_err(py_err(py))?;
    Ok((json(&r), json(&r.file)))
}

// ---------------------------------------------------------------- uncertainty

/// `pmm uncertainty MODELS... [--samples N] [--seed S] [--method bootstrap --campaign
/// C] ...`: the study as `uncertainty.json`, `samples.csv` and `variance.csv` hold it
/// (JSON text, CSV text, CSV text).
#[pyfunction]
#[pyo3(signature = (models=Vec::new(), samples=1000, seed=1, threads=0, assume_se=None, nearest_psd=false, keep_outside=false, ranking=true, method="covariance", campaign=None, config=None, block=1, **options))]
#[allow(clippy::too_many_arguments)]
fn uncertainty(
    py: Python<'_>,
    models: Vec<ModelArg>,
    samples: usize,
    seed: u64,
    threads: usize,
    assume_se: Option<f64>,
    nearest_psd: bool,
    keep_outside: bool,
    ranking: bool,
    method: &str,
    campaign: Option<PathBuf>,
    config: Option<String>,
    block: usize,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<(String, String, String)> {
    use pmm::studies::uncertainty::{study, BootstrapBase, Options, Source};
    let bad = |m: &str| Err(option_error(py, m.into()));
    let base = match (method, &campaign) {
        ("covariance", Some(_)) => return bad("campaign= is for method=\"bootstrap\"; with the covariance, give the coefficient files"),
        ("covariance", None) if block != 1 || config.is_some() => {
            return bad("block= and config= are for method=\"bootstrap\" (with campaign=)")
        }
        ("covariance", None) if models.is_empty() => return bad("give the model's coefficient files"),
        ("covariance", None) => None,
        ("bootstrap", None) => return bad("method=\"bootstrap\" needs campaign=\"CAMPAIGN.json\" (the records it resamples)"),
        ("bootstrap", Some(_)) if assume_se.is_some() || nearest_psd => {
            return bad("assume_se= and nearest_psd= shape the covariance's draws; method=\"bootstrap\" resamples the records instead")
        }
        ("bootstrap", Some(p)) if block >= 1 => Some(
            BootstrapBase::read(p, config.as_deref()).map_err(py_err(py))?,
        ),
        ("bootstrap", Some(_)) => return bad("block=0: give a block length of 1 sample or more"),
        (m, _) => return Err(option_error(py, format!("method=\"{m}\": write \"covariance\" or \"bootstrap\""))),
    };
    let setup = setup_of(py, options)?;
    let mut files = read_models(py, &models)?;
    if let Some(b) = &base {
        files.insert(0, b.file().map_err(py_err(py))?);
    }
    let files = setup.apply(files).map_err(py_err(py))?;
    let (maneuver, run_opts) = setup.plan(&files).map_err(py_err(py))?;
    let source = match &base {
        Some(b) => b.source(block),
        None => Source::Covariance {
            assume_se,
            nearest_psd,
        },
    };
    let opts = Options {
        samples,
        seed,
        threads,
        keep_outside,
        decompose: ranking,
        ..Options::default()
    };
    let s = py
        .detach(|| study(&files, &maneuver, &run_opts, &source, &opts, &|_, _| {}))
        .map_err(py_err(py))?;
    Ok((json(&s.to_json()), s.samples_csv(), s.variance_csv()))
}

// ---------------------------------------------------------------- free-running

/// A model argument's label: a path's file stem, or the given name.
fn model_label(m: &ModelArg) -> String {
    match m {
        ModelArg::Path(p) => p
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("model")
            .trim_end_matches(".json")
            .trim_end_matches(".coefficients")
            .to_string(),
        ModelArg::Text((name, _)) => name.clone(),
    }
}

/// `pmm validate MODEL... --free MANIFEST [--out DIR]`: every model (one file each) on
/// every record; returns (summary.json text, summary.csv text, the warnings).
#[pyfunction]
#[pyo3(signature = (models, free, out=None, force=false, **options))]
fn validate(
    py: Python<'_>,
    models: Vec<ModelArg>,
    free: PathBuf,
    out: Option<PathBuf>,
    force: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<(String, String, Vec<String>)> {
    use pmm::studies::free::{FreeModel, ValidationOptions};
    let staging = stage(py, out.as_deref(), force)?;
    let campaign = pmm::ingest::read_free_campaign(&free).map_err(|e| raise_all(py, &e))?;
    let setup = setup_of(py, options)?;
    let mut list = Vec::new();
    for m in &models {
        let files = setup
            .apply(read_models(py, std::slice::from_ref(m))?)
            .map_err(py_err(py))?;
        list.push(FreeModel {
            label: model_label(m),
            files,
        });
    }
    let Some(first) = list.first() else {
        return Err(option_error(py, "give at least one model".into()));
    };
    let (_, run) = setup.plan(&first.files).map_err(py_err(py))?;
    let v = py
        .detach(|| pmm::studies::free::validate(&list, &campaign, &ValidationOptions { run }))
        .map_err(py_err(py))?;
    if let Some(st) = &staging {
        pmm::present::validation::write(st.dir(), &v, &free, &keywords).map_err(py_err(py))?;
    }
    let mut inputs = model_paths(&models);
    inputs.push(free.clone());
    publish(py, staging, "validate", &inputs)?;
    let warnings = v.warnings.iter().map(|w| keywords(w)).collect();
    Ok((json(&v.to_json()), v.to_csv(), warnings))
}

/// `pmm plan PLAN.json`: the plan as JSON text (`plan.json`), `plan.md`, `runs.csv`,
/// the manifest of the planned runs, the check of `check` (JSON text, or None) and the
/// warnings; with `out`, every file `pmm plan --out` writes.
#[pyfunction]
#[pyo3(name = "plan", signature = (plan, out=None, force=false, campaigns=20, band_samples=200, seed=1, threads=0, check=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn plan_campaign(
    py: Python<'_>,
    plan: PathBuf,
    out: Option<PathBuf>,
    force: bool,
    campaigns: usize,
    band_samples: usize,
    seed: u64,
    threads: usize,
    check: Option<PathBuf>,
) -> PyResult<(String, String, String, String, Option<String>, Vec<String>)> {
    use pmm::studies::plan::{make_plan, write, PlanSpec, Prediction};
    let staging = stage(py, out.as_deref(), force)?;
    let spec = PlanSpec::read(&plan).map_err(py_err(py))?;
    let prior = CoefficientFile::read(&spec.prior).map_err(py_err(py))?;
    // The campaign to check is read before the Monte Carlo: a bad one fails at once.
    let campaign = check
        .as_deref()
        .map(pmm::ingest::read_campaign)
        .transpose()
        .map_err(|e| raise_all(py, &e))?;
    let prediction = Prediction {
        campaigns,
        seed,
        band_samples,
        threads,
    };
    let made = py
        .detach(|| make_plan(&spec, &prior, &prediction))
        .map_err(py_err(py))?;
    let checked = campaign
        .as_ref()
        .map(|c| pmm::studies::plan::check(&made, c));
    if let Some(st) = &staging {
        write::write(&made, st.dir()).map_err(py_err(py))?;
        if let Some(c) = &checked {
            write::write_check(c, st.dir()).map_err(py_err(py))?;
        }
        let tested = checked.as_ref().and_then(|c| c.tested_box());
        pmm::present::plot::plan_plots(st.dir(), &made, tested).map_err(py_err(py))?;
    }
    let mut inputs = vec![plan.clone(), spec.prior.clone()];
    inputs.extend(check.iter().cloned());
    publish(py, staging, "plan", &inputs)?;
    let manifest = write::manifest(&made).map_err(py_err(py))?;
    Ok((
        serde_json::to_string_pretty(&made).expect("a plan serializes"),
        write::markdown(&made),
        write::runs_csv(&made.runs),
        serde_json::to_string_pretty(&manifest).expect("a manifest serializes"),
        checked.map(|c| serde_json::to_string_pretty(&c).expect("a check serializes")),
        made.warnings.iter().map(|w| keywords(w)).collect(),
    ))
}

/// `pmm verify DIR`: the folder's `outputs.json` as JSON text and the differences
/// between the folder and it (empty: the folder is as published).
#[pyfunction]
fn verify(py: Python<'_>, dir: PathBuf) -> PyResult<(String, Vec<String>, Vec<String>)> {
    let v = pmm::front::folder::verify(&dir).map_err(py_err(py))?;
    let text = serde_json::to_string_pretty(&v.record).expect("a record serializes");
    Ok((
        text,
        v.differences.iter().map(|d| d.to_string()).collect(),
        v.inputs_changed,
    ))
}

/// `pmm identify MANIFEST` on free-running records: the prior updated from them;
/// returns (the updated coefficient file, the diagnostics, [(record, smoothed CSV)],
/// the table's lines, the warnings).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn update_free(
    py: Python<'_>,
    manifest: PathBuf,
) -> PyResult<(
    String,
    String,
    Vec<(String, String)>,
    Vec<String>,
    Vec<String>,
)> {
    use pmm::studies::free::update::{update, UpdateOptions};
    let c = pmm::ingest::read_free_campaign(&manifest).map_err(|e| raise_all(py, &e))?;
    let Some(prior_path) = &c.prior else {
        return Err(option_error(
            py,
            format!(
                "{}: the manifest names no `prior` to update",
                manifest.display()
            ),
        ));
    };
    let prior = CoefficientFile::read(prior_path).map_err(py_err(py))?;
    let opts = UpdateOptions {
        estimate: c.estimate.clone(),
        assume_se: c.assume_se,
        prior_se: c.prior_se.clone(),
        output_error: c.output_error,
        ..UpdateOptions::default()
    };
    let up = py
        .detach(|| update(&prior, &c.tested, &c.records, &opts))
        .map_err(py_err(py))?;
    let smoothed = up
        .smoothed
        .iter()
        .map(|s| (s.id.clone(), pmm::studies::free::smoothed_csv(s)))
        .collect();
    Ok((
        json(&up.file),
        json(&up.diagnostics()),
        smoothed,
        up.lines().iter().map(|l| keywords(l)).collect(),
        up.warnings.iter().map(|w| keywords(w)).collect(),
    ))
}

/// The extension module.
#[pymodule]
fn _pmm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PmmError", m.py().get_type::<PmmError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "TRAJECTORY_COLUMNS",
        pmm::simulate::output::TRAJECTORY_COLUMNS.to_vec(),
    )?;
    m.add(
        "WARNING_KINDS",
        pmm::identify::WarningKind::ALL
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>(),
    )?;
    // The simulator's keywords (pmm::front::options::OPTIONS): the pytest suite passes
    // each to check that the parser above has an arm for it.
    m.add(
        "SIMULATOR_OPTIONS",
        OPTIONS.iter().map(|(key, _)| *key).collect::<Vec<_>>(),
    )?;
    m.add_class::<Identification>()?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(read_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(write_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(reduce, m)?)?;
    m.add_function(wrap_pyfunction!(uncertainty, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(plan_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(update_free, m)?)?;
    Ok(())
}
