#!/usr/bin/env python3
"""Lists the longest functions of src/ (lines from `fn` to its closing brace at the same
indent) and the longest files: the sizes issue 13 bounds (files 800, functions 120)."""
import pathlib, re, sys

top = int(sys.argv[1]) if len(sys.argv) > 1 else 10
funcs, files = [], []
for p in sorted(pathlib.Path("src").rglob("*.rs")):
    lines = p.read_text().split("\n")
    files.append((len(lines), str(p)))
    in_test = False
    for i, l in enumerate(lines):
        if l.startswith("#[cfg(test)]"):
            in_test = True
        m = re.match(r"^(\s*)(pub(\([a-z]+\))? )?(const )?fn (\w+)", l)
        if not m or in_test:
            continue
        ind = m.group(1)
        j = i
        while j < len(lines) and not (lines[j] == ind + "}" ):
            if j > i and re.match(r"^" + ind + r"[^\s)}/#]", lines[j]):
                break
            j += 1
        funcs.append((j - i + 1, f"{p}:{i+1} {m.group(5)}"))
for n, f in sorted(funcs, reverse=True)[:top]:
    print(f"{n:5d}  {f}")
print()
for n, f in sorted(files, reverse=True)[:5]:
    print(f"{n:5d}  {f}")
