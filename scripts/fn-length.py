#!/usr/bin/env python3
"""Lists the longest Rust functions under the given directories and fails when one is
longer than the limit (issue 11: no function in `sim` longer than about 150 lines).

usage: scripts/fn-length.py [--max N] [--top K] [--skip-tests] DIR_OR_FILE...

A function's length is the number of lines from its `fn` line to the line of its closing
brace. Braces are matched on a tokenised text: comments, string literals (raw strings
included) and character literals are skipped, so a `{` in a string or a doc comment does
not count. With `--skip-tests`, functions inside a `#[cfg(test)]` module or marked
`#[test]` are not judged (they are listed still). Exit status: 0 all within the limit,
1 some longer, 2 usage error.
"""

import argparse
import os
import re
import sys

FN = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")


def blank_out(text):
    """`text` with comments, strings and char literals replaced by spaces (newlines kept),
    so braces and `fn` can be found by position."""
    out = list(text)
    i, n = 0, len(text)

    def blank(a, b):
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "

    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            blank(i, j)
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
            blank(i, j)
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = '"' + hashes
            j = text.find(end, i + 2 + len(hashes))
            j = n if j < 0 else j + len(end)
            blank(i, j)
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            blank(i, j + 1)
            i = j + 1
        elif c == "'":
            m = re.match(r"'(\\(x[0-9a-fA-F]{2}|u\{[0-9a-fA-F]+\}|.)|[^\\'\n])'", text[i:])
            if m:
                blank(i, i + m.end())
                i += m.end()
            else:
                i += 1  # a lifetime
        else:
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, length, in_test) of every function with a body in `path`."""
    text = open(path, encoding="utf-8").read()
    code = blank_out(text)
    line_of = [0] * (len(code) + 1)
    line = 1
    for k, ch in enumerate(code):
        line_of[k] = line
        if ch == "\n":
            line += 1
    line_of[len(code)] = line
    # Test regions: the body of a `#[cfg(test)]` item, and `#[test]` functions.
    test_spans = []
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(pub\s+)?mod\s+\w+\s*\{", code):
        end = match_brace(code, m.end() - 1)
        test_spans.append((m.start(), end))
    found = []
    for m in FN.finditer(code):
        # The body starts at the first `{` not inside the signature's parentheses, unless
        # a `;` ends the declaration first (a trait method without a body).
        j, depth = m.end(), 0
        while j < len(code):
            ch = code[j]
            if ch in "([<":
                depth += 1
            elif ch in ")]>" and depth:
                depth -= 1
            elif ch == ";" and depth == 0:
                j = -1
                break
            elif ch == "{" and depth == 0:
                break
            j += 1
        if j < 0 or j >= len(code):
            continue
        end = match_brace(code, j)
        before = code[max(0, m.start() - 200) : m.start()]
        in_test = any(a <= m.start() < b for a, b in test_spans) or bool(
            re.search(r"#\[test\][\s\S]*$", before)
            and "fn " not in before[before.rfind("#[test]") :]
        )
        found.append((m.group(1), line_of[m.start()], line_of[end] - line_of[m.start()] + 1, in_test))
    return found


def match_brace(code, open_at):
    depth = 0
    for k in range(open_at, len(code)):
        if code[k] == "{":
            depth += 1
        elif code[k] == "}":
            depth -= 1
            if depth == 0:
                return k
    return len(code) - 1


def rust_files(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, dirs, files in os.walk(p):
            dirs.sort()
            for f in sorted(files):
                if f.endswith(".rs"):
                    yield os.path.join(root, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max", type=int, default=150)
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--skip-tests", action="store_true")
    ap.add_argument("paths", nargs="+")
    args = ap.parse_args()
    rows = []
    for path in rust_files(args.paths):
        for name, line, length, in_test in functions(path):
            rows.append((length, f"{path}:{line}", name, in_test))
    if not rows:
        print("fn-length: no functions found", file=sys.stderr)
        return 2
    rows.sort(key=lambda r: (-r[0], r[1]))
    too_long = [r for r in rows if r[0] > args.max and not (args.skip_tests and r[3])]
    for length, where, name, in_test in rows[: args.top]:
        mark = " (test)" if in_test else ""
        print(f"{length:5} {where} {name}{mark}")
    if too_long:
        print(f"fn-length: {len(too_long)} function(s) longer than {args.max} lines:", file=sys.stderr)
        for length, where, name, _ in too_long:
            print(f"  {where} {name}: {length} lines", file=sys.stderr)
        return 1
    print(f"ok: no function longer than {args.max} lines ({len(rows)} functions)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
