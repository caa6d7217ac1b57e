//! The notebooks execute (nbclient, Python kernel) against this build of `pmm`, and are
//! committed without outputs. `.ci/run` installs `notebooks/requirements.txt`.

use std::path::PathBuf;

fn notebooks() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("notebooks");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ipynb"))
        .collect();
    v.sort();
    v
}

#[test]
fn notebooks_are_committed_without_outputs() {
    let nbs = notebooks();
    assert!(nbs.len() >= 2, "{nbs:?}");
    for nb in nbs {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&nb).unwrap()).unwrap();
        for c in v["cells"].as_array().unwrap() {
            if c["cell_type"] == "code" {
                assert!(
                    c["outputs"].as_array().unwrap().is_empty() && c["execution_count"].is_null(),
                    "{}: a code cell carries outputs; clear them (scripts/make-notebooks.py writes them clean)",
                    nb.display()
                );
            }
        }
    }
}

#[test]
fn notebooks_execute() {
    let probe = std::process::Command::new("python3")
        .args([
            "-c",
            "import nbclient, nbformat, ipykernel, polars, matplotlib",
        ])
        .output()
        .expect("python3 is needed to run the notebooks");
    assert!(
        probe.status.success(),
        "the notebooks need their Python packages: pip install -r notebooks/requirements.txt (.ci/run does it)\n{}",
        String::from_utf8_lossy(&probe.stderr)
    );
    let script = r#"
import sys, nbformat
from nbclient import NotebookClient
path = sys.argv[1]
nb = nbformat.read(path, as_version=4)
NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": sys.argv[2]}}).execute()
print("executed", path, sum(1 for c in nb.cells if c.cell_type == "code"), "code cells")
"#;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("notebooks");
    for nb in notebooks() {
        let out = std::process::Command::new("python3")
            .args(["-c", script])
            .arg(&nb)
            .arg(&dir)
            .env("PMM_BIN", env!("CARGO_BIN_EXE_pmm"))
            .env("MPLBACKEND", "Agg")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{} failed:\n{}\n{}",
            nb.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
