#!/usr/bin/env python3
"""The sizes docs/architecture.md bounds: the longest functions (lines from the line of
`fn` to the line of the brace that closes its body) and the longest files of src/.

    scripts/function-lengths.py [TOP]            the TOP longest of src/ (default 10)
    scripts/function-lengths.py --file F.rs      every function of one file, in order

A function's extent comes from counting braces outside comments, strings and character
literals, so a signature over many lines, a `where` clause, generics and nested items all
count. Test modules (`#[cfg(test)]` and everything after it) are left out of src/'s
list; `--file` lists them too. tests/front/architecture.rs checks this script against a known
file."""
import pathlib
import re
import sys

FN = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?((const|async|unsafe|extern(\s+\"[^\"]*\")?)\s+)*fn\s+(\w+)")


def code_only(text):
    """The text with comments, strings and char literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 260]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = text.find('"' + hashes, i + len(hashes) + 2)
            end = n if end < 0 else end + 1 + len(hashes)
            out.append(re.sub(r"[^\n]", " ", text[i:end]))
            i = end
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        elif c == "'":
            # a char literal ('a', '\n', '\u{..}', '{'), not a lifetime ('a)
            m = re.match(r"'(\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'", text[i:i + 12])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path, with_tests=False):
    """(length, line, name) of every function with a body in the file."""
    text = pathlib.Path(path).read_text()
    code = code_only(text).split("\n")
    found = []
    for i, line in enumerate(code):
        if not with_tests and line.startswith("#[cfg(test)]"):
            break
        m = FN.match(line)
        if not m:
            continue
        depth, opened, j = 0, False, i
        while j < len(code):
            for ch in code[j] if j > i else code[j][m.end():]:
                if ch == "{":
                    depth, opened = depth + 1, True
                elif ch == "}":
                    depth -= 1
                elif ch == ";" and not opened and depth == 0:
                    opened = None  # a declaration without a body
                    break
            if opened is None or (opened and depth == 0):
                break
            j += 1
        if opened:
            found.append((j - i + 1, i + 1, m.group(6)))
    return found


def main(argv):
    if len(argv) > 1 and argv[1] == "--file":
        for n, line, name in functions(argv[2], with_tests=True):
            print(f"{n} {line} {name}")
        return
    top = int(argv[1]) if len(argv) > 1 else 10
    funcs, files = [], []
    for p in sorted(pathlib.Path("src").rglob("*.rs")):
        files.append((p.read_text().count("\n"), str(p)))
        for n, line, name in functions(p):
            funcs.append((n, f"{p}:{line} {name}"))
    for n, f in sorted(funcs, reverse=True)[:top]:
        print(f"{n:5d}  {f}")
    print()
    for n, f in sorted(files, reverse=True)[:top]:
        print(f"{n:5d}  {f}")


if __name__ == "__main__":
    main(sys.argv)
