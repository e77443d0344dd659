#!/usr/bin/env python3
"""List every non-test Rust function on the core path with its line count.

Scans verify/**/src and the src/ of control, codegen, generated, ffi, python and
mutate (from the repository root, or
the directory given as the first argument). Test code is skipped: files named
tests.rs or under a tests/ directory, and `#[cfg(test)]` items (modules or
functions). A function's length runs from its `fn` line to its closing brace,
found by brace matching with strings, chars and comments stripped.

Usage: tests/compare/fn_lengths.py [ROOT] [--top N] [--limit L]
Prints the longest N functions (default 15); exits 1 if any exceeds L lines
(default: no limit).
"""

import argparse
import re
import sys
from pathlib import Path

FN_RE = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?(?:extern\s+\"[^\"]*\"\s+)?fn\s+([A-Za-z_][A-Za-z0-9_]*)")


def strip_code(text):
    """Blank out comments, strings and char literals, keeping newlines."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c == "/" and nxt == "*":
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
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'":
            m = re.match(r"'(\\.[^']*|[^'\\])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:  # lifetime
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def block_end(lines, start):
    """Index of the line closing the first `{` block at or after `start`, or None
    if a `;` ends the item first (a declaration without a body)."""
    depth, opened = 0, False
    for k in range(start, len(lines)):
        for ch in lines[k]:
            if ch == "{":
                depth, opened = depth + 1, True
            elif ch == "}":
                depth -= 1
                if opened and depth == 0:
                    return k
            elif ch == ";" and not opened and depth == 0:
                return None
    return None


def functions(path):
    """Yield (name, first line number, line count) for non-test fns in `path`."""
    lines = strip_code(path.read_text()).split("\n")
    skip_until = -1
    pending_test = False
    for k, line in enumerate(lines):
        if k <= skip_until:
            continue
        stripped = line.strip()
        if re.match(r"#\[cfg\((all\()?test", stripped) or stripped.startswith("#[test]"):
            pending_test = True
            continue
        if stripped.startswith("#["):
            continue
        if pending_test and stripped:
            pending_test = False
            end = block_end(lines, k)
            if end is not None:
                skip_until = end
            continue
        m = FN_RE.match(line)
        if m:
            end = block_end(lines, k)
            if end is not None:
                yield m.group(1), k + 1, end - k + 1


def sources(root):
    """Core-path Rust sources below `root`, test files excluded."""
    dirs = [p for p in (root / "verify").glob("**/src") if "target" not in p.parts]
    dirs += [root / d / "src" for d in ("control", "codegen", "generated", "ffi", "python", "mutate")]
    for d in sorted(set(dirs)):
        for f in sorted(d.rglob("*.rs")):
            rel = f.relative_to(root)
            if f.name == "tests.rs" or "tests" in rel.parts:
                continue
            yield f, rel


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("root", nargs="?", default=str(Path(__file__).resolve().parents[2]))
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--limit", type=int, default=None)
    args = ap.parse_args()
    root = Path(args.root)
    rows = []
    for f, rel in sources(root):
        for name, line, count in functions(f):
            rows.append((count, f"{rel}:{line}", name))
    rows.sort(key=lambda r: (-r[0], r[1]))
    print(f"{'lines':>5}  {'function':<32} place")
    for count, place, name in rows[: args.top]:
        print(f"{count:>5}  {name:<32} {place}")
    if args.limit is not None:
        over = [r for r in rows if r[0] > args.limit]
        if over:
            print(f"{len(over)} function(s) over {args.limit} lines", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
