#!/usr/bin/env python3
"""Executes the notebooks in notebooks/ on the installed `pmm` package and renders the
executed ones to target/notebooks/<name>.html (figures inline), with an index.html:
generated files, ignored by git, rebuilt by every run.

usage: scripts/render-notebooks.py [NOTEBOOK...]   (from anywhere; default: all)

Fails (status 1) when a notebook raises, or when one shows no figure: the notebooks are
meant to be read as pictures, and a figure that does not render inline is a bug.
.ci/run runs this after the pytest suite; the HTML is what a person opens.
"""
import html
import pathlib
import sys
import time

import nbformat
from nbclient import NotebookClient
from nbconvert import HTMLExporter

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "target" / "notebooks"


def figures(nb):
    return sum(1 for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
               if "image/png" in o.get("data", {}))


def errors(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]


def main(args):
    paths = [pathlib.Path(a).resolve() for a in args] or sorted((ROOT / "notebooks").glob("*.ipynb"))
    OUT.mkdir(parents=True, exist_ok=True)
    exporter = HTMLExporter()
    rendered, failed = [], []
    for path in paths:
        start = time.monotonic()
        nb = nbformat.read(path, as_version=4)
        title = next((c.source.splitlines()[0].lstrip("# ") for c in nb.cells if c.cell_type == "markdown"), path.stem)
        try:
            NotebookClient(nb, timeout=900, kernel_name="python3",
                           resources={"metadata": {"path": str(path.parent)}}).execute()
        except Exception as e:  # the cell's traceback is in the message
            failed.append(f"{path.name}: {e}")
            continue
        n = figures(nb)
        if n == 0 or errors(nb):
            failed.append(f"{path.name}: {n} inline figures, {len(errors(nb))} errors")
            continue
        body, _ = exporter.from_notebook_node(nb, resources={"metadata": {"name": title}})
        target = OUT / (path.stem + ".html")
        target.write_text(body)
        rendered.append((target.name, title, n))
        print(f"{path.name}: executed in {time.monotonic() - start:.0f} s, {n} figures -> {target.relative_to(ROOT)}")
    items = "\n".join(f'<li><a href="{html.escape(f)}">{html.escape(t)}</a> ({n} figures)</li>' for f, t, n in rendered)
    (OUT / "index.html").write_text(
        "<!doctype html><meta charset='utf-8'><title>pmm notebooks</title>\n"
        "<h1>pmm notebooks, executed</h1>\n<p>Written by scripts/make-notebooks.py, executed and rendered by "
        "scripts/render-notebooks.py on the pmm Python package.</p>\n"
        f"<ul>\n{items}\n</ul>\n")
    for f in failed:
        print("FAILED", f, file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
