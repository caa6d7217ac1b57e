//! The notebooks are committed without outputs and are written on the Python package.
//! `.ci/run` installs the package and executes them (scripts/render-notebooks.py, which
//! fails on an error or a notebook without an inline figure, and renders them to
//! target/notebooks/, ignored by git).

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

/// The notebooks run on the Python package and draw inline: no shelling out to the
/// binary, no Agg back-end, no figures saved to a folder instead of shown.
#[test]
fn notebooks_use_the_package_and_show_their_figures() {
    for nb in notebooks() {
        let text = std::fs::read_to_string(&nb).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let code: String = v["cells"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["cell_type"] == "code")
            .flat_map(|c| c["source"].as_array().unwrap().iter())
            .map(|l| l.as_str().unwrap())
            .collect();
        assert!(code.contains("import pmm"), "{}", nb.display());
        for banned in ["subprocess", "matplotlib.use(", "savefig", "PMM_BIN"] {
            assert!(
                !code.contains(banned),
                "{}: `{banned}`: the notebooks call the pmm package and show figures inline",
                nb.display()
            );
        }
        assert!(code.contains("plt.show()"), "{}: no figure", nb.display());
    }
}
