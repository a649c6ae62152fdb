#!/usr/bin/env python3
"""Function length in non-test C++ code (docs/development.md, "Function size").

A scan, not a parser: comments, string and character literals and preprocessor lines are blanked,
then every brace block whose head looks like a function definition (a parenthesised list before
the brace, not a control statement, class, namespace, lambda or initialiser) is measured from the
line of its head's brace to its closing brace. Lambdas count in the function that holds them.

  function_size.py [--limit N] [--allow FILE] [ROOT]
Prints each function above the limit (lines, file:line, head). With --allow, a function listed
there (one `path:name` per line, '#' comments) may stay above the limit; exit 1 when another one
is above it, or when an allowed one is gone or now within the limit (so the list only shrinks).
"""
import argparse
import re
import subprocess
import sys

CONTROL = re.compile(r"\b(if|for|while|switch|catch)\s*\(")
TYPE_HEAD = re.compile(r"\b(namespace|class|struct|enum|union)\b")


def blank(src: str) -> str:
    def keep_lines(m):
        return "\n" * m.group(0).count("\n")
    src = re.sub(r'R"([^(\s]*)\((.*?)\)\1"', lambda m: '""' + keep_lines(m), src, flags=re.S)
    src = re.sub(r"/\*.*?\*/", keep_lines, src, flags=re.S)
    src = re.sub(r"//[^\n]*", "", src)
    src = re.sub(r'"(\\.|[^"\\\n])*"', '""', src)
    src = re.sub(r"'(\\.|[^'\\\n])*'", "''", src)
    src = re.sub(r"^[ \t]*#[^\n]*(\\\n[^\n]*)*", keep_lines, src, flags=re.M)
    return src


def functions(path: str):
    src = blank(open(path, encoding="utf-8", errors="replace").read())
    stack, line, head = [], 1, ""
    for ch in src:
        if ch == "\n":
            line += 1
        if ch == "{":
            h = " ".join(head.split())
            name_part = h.split("(")[0]
            is_fn = ("(" in h and ")" in h and not TYPE_HEAD.search(name_part) and not h.endswith("=")
                     and not CONTROL.search(h[-200:]) and not h.rstrip().endswith("]")
                     and not re.search(r"\]\s*(\(.*\))?\s*(mutable)?\s*(noexcept)?\s*(->.*)?$", h))
            inside_fn = any(s[1] for s in stack)
            name = re.findall(r"([~\w:]+)\s*\(", h)
            stack.append((line, is_fn and not inside_fn, name[0] if name else "?"))
            head = ""
        elif ch == "}":
            if stack:
                start, is_fn, name = stack.pop()
                if is_fn:
                    yield line - start + 1, start, name
            head = ""
        elif ch == ";":
            head = ""
        else:
            head += ch


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--limit", type=int, default=120)
    ap.add_argument("--allow")
    ap.add_argument("root", nargs="?", default=".")
    a = ap.parse_args()
    files = subprocess.run(["git", "ls-files", "*.cpp", "*.hpp", "*.c", "*.h"], cwd=a.root, capture_output=True,
                           text=True, check=True).stdout.split()
    files = [f for f in files if not f.startswith("tests/")]
    allowed = set()
    if a.allow:
        for raw in open(a.allow, encoding="utf-8"):
            entry = raw.split("#")[0].strip()
            if entry:
                allowed.add(entry)
    long_ones, seen = [], set()
    for f in files:
        for n, start, name in functions(f"{a.root}/{f}"):
            if n > a.limit:
                long_ones.append((n, f, start, name))
    bad = 0
    for n, f, start, name in sorted(long_ones, reverse=True):
        key = f"{f}:{name}"
        ok = key in allowed
        seen.add(key)
        print(f"{'allowed' if ok else 'TOO LONG'} {n:4d} lines  {f}:{start}  {name}")
        bad += 0 if ok else 1
    for key in sorted(allowed - seen):
        print(f"STALE    {key}: within {a.limit} lines now (or gone): remove it from {a.allow}")
        bad += 1
    n_allowed = sum(1 for _, f, _, name in long_ones if f"{f}:{name}" in allowed)
    print(f"function_size: {len(long_ones)} of the functions in {len(files)} files above {a.limit} lines, "
          f"{n_allowed} of them allowed; {bad} problem(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
