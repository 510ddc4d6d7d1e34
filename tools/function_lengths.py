#!/usr/bin/env python3
"""Function bodies longer than a limit, in the C++ files of the given folders.

    tools/function_lengths.py [--max 60] [--list] FOLDER...

A function is a definition at namespace level (free functions, member functions defined outside
their class, constructors); lambdas and local classes count towards the function they are in. Its
length runs from the first line of its header to its closing brace. Exits 1 when one is longer
than --max, naming file, line and function, so that mapping stays a pipeline of small steps (a
test runs it on src/mapping).
"""
import argparse
import os
import re
import sys

NOT_A_FUNCTION = re.compile(r"^(namespace|struct|class|enum|union|extern|using|typedef|template\s*<[^>]*>\s*(struct|class))\b")


def code_chars(text):
    """The text with comments and string or character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text[i] in "\"'":
            q, i = text[i], i + 1
            while i < n and text[i] != q:
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append(q + q)
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, length in lines) of each namespace-level function definition."""
    text = code_chars(open(path, encoding="utf-8").read())
    text = re.sub(r"(?m)^\s*#.*$", "", text)  # preprocessor lines end no statement
    stack, found = [], []  # stack of ("ns" | "fn" | "other" | "init", start line, name)
    statement, start, line = "", None, 1
    for ch in text:
        if ch == "\n":
            line += 1
        # A brace inside parentheses (a default argument `= {}`) or right after a name in a
        # constructor's member initialisers (`x_{v}`) is part of the header, not a body.
        inside_parens = statement.count("(") > statement.count(")")
        initialiser = re.search(r"\)\s*:\s*[^;{]*[\w>]\s*$", statement) is not None
        if ch == "{" and (inside_parens or initialiser) and all(kind == "ns" for kind, _, _ in stack):
            stack.append(("init", line, ""))
            statement += ch
            continue
        if ch == "}" and stack and stack[-1][0] == "init":
            stack.pop()
            statement += ch
            continue
        if ch == "{":
            head = " ".join(statement.split())
            if re.match(r"^(inline\s+)?namespace\b", head) or head.startswith('extern ""'):
                stack.append(("ns", line, ""))
            elif all(kind == "ns" for kind, _, _ in stack) and "(" in head and not NOT_A_FUNCTION.match(head) \
                    and not head.endswith(("=", ",")):
                names = re.findall(r"([~\w:]+)\s*\(", head)
                stack.append(("fn", start or line, names[0] if names else "?"))
            else:
                stack.append(("other", line, ""))
            statement, start = "", None
        elif ch == "}":
            if stack:
                kind, first, name = stack.pop()
                if kind == "fn":
                    found.append((name, first, line - first + 1))
            statement, start = "", None
        elif ch == ";":
            statement, start = "", None
        else:
            if start is None and not ch.isspace():
                start = line
            statement += ch
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max", type=int, default=60)
    ap.add_argument("--list", action="store_true", help="print every function's length")
    ap.add_argument("folders", nargs="+")
    a = ap.parse_args()
    too_long, count = [], 0
    for folder in a.folders:
        for dirpath, _, files in os.walk(folder):
            for f in sorted(files):
                if not f.endswith((".cpp", ".h")):
                    continue
                path = os.path.join(dirpath, f)
                for name, first, length in functions(path):
                    count += 1
                    if a.list:
                        print(f"{length:4d}  {path}:{first}  {name}")
                    if length > a.max:
                        too_long.append(f"{path}:{first}: {name} is {length} lines (at most {a.max})")
    for t in too_long:
        print(t, file=sys.stderr)
    if too_long:
        return 1
    print(f"function_lengths: all {count} functions in {' '.join(a.folders)} are at most {a.max} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
