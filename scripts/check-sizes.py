#!/usr/bin/env python3
"""The size limits of the study drivers (DESIGN.md, STYLE.md "Study drivers").

In the C++ files under the given folders (default: studies/src):
  - no function longer than --function-lines (100) lines,
  - no lambda longer than --lambda-lines (30) lines,
  - no file longer than --file-lines (700) lines.
A function's or a lambda's length counts the lines from its opening brace to
its closing brace, both included. Prints every breach as
`file:line: <what> is N lines, limit M` and exits 1 if there is one, 0 if
not, 2 on bad usage.

The parser is a brace matcher over the text with comments, string and
character literals blanked out: a brace opens a function when the text
before it (back to the last ';', '{' or '}') ends in a parameter list and
does not start with a control keyword; it is a lambda when that text holds a
capture list '[...]' right before the parameter list (or before the brace).
"""
import argparse
import os
import re
import sys

CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|return)\b")
# The tail of a function's head: ") const", ") override", ") noexcept",
# ") -> T", ") mutable", ") : member(init)" (a constructor's initializer list
# is handled by the ':' search below).
HEAD_TAIL = re.compile(r"\)\s*(const|override|final|noexcept|mutable|volatile|&|&&|\s)*"
                       r"(->\s*[\w:<>,\s\*&]+)?\s*$")
LAMBDA = re.compile(r"\[[^\[\]]*\]\s*(\([^()]*(\([^()]*\)[^()]*)*\))?\s*"
                    r"(mutable|noexcept|\s)*(->\s*[\w:<>,\s\*&]+)?\s*$")


def blank(text):
    """The text with comments and literals replaced by spaces, lines kept."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append('""' + "".join(ch if ch == "\n" else " " for ch in text[i + 2:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            # A digit separator (1'000) is not a literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and j - i > 3:
                out.append(c)
                i += 1
                continue
            out.append(c + " " * (j - i - 2) + c if j - i >= 2 else c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def blocks(path):
    """Yields (kind, first_line, lines) for every function and lambda body."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = blank(f.read())
    stack = []  # (kind, line) per open brace
    head_start = 0
    line = 1
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c == "{":
            head = text[head_start:i]
            kind = "block"
            flat = " ".join(head.split())
            if LAMBDA.search(flat):
                kind = "lambda"
            elif not CONTROL.match(flat):
                # A constructor's initializer list: cut at the last ") :".
                core = re.sub(r"\)\s*:\s*[^;]*$", ")", flat) if re.search(r"\)\s*:", flat) else flat
                if HEAD_TAIL.search(core) and "(" in core and \
                        all(k in ("scope", "class") for k, _ in stack):
                    kind = "function"
                elif re.search(r"\b(namespace|extern)\b", flat) or not stack:
                    kind = "scope" if not HEAD_TAIL.search(core) else kind
                if re.search(r"\b(class|struct|union|enum)\b", flat) and kind == "block":
                    kind = "class"
                if re.search(r"\bnamespace\b", flat):
                    kind = "scope"
            stack.append((kind, line))
            head_start = i + 1
        elif c == "}":
            if stack:
                kind, first = stack.pop()
                if kind in ("function", "lambda"):
                    yield kind, first, line - first + 1
            head_start = i + 1
        elif c == ";":
            head_start = i + 1
        elif c == ")" or c == "(":
            pass


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("folders", nargs="*", default=["studies/src"])
    p.add_argument("--function-lines", type=int, default=100)
    p.add_argument("--lambda-lines", type=int, default=30)
    p.add_argument("--file-lines", type=int, default=700)
    p.add_argument("--list", action="store_true", help="print every function's size too")
    a = p.parse_args()
    breaches = 0
    for folder in a.folders:
        if not os.path.isdir(folder):
            print(f"check-sizes: '{folder}' is not a folder", file=sys.stderr)
            return 2
        for root, _, files in os.walk(folder):
            for name in sorted(files):
                if not name.endswith((".cc", ".h", ".cpp", ".hpp")):
                    continue
                path = os.path.join(root, name)
                with open(path, encoding="utf-8", errors="replace") as f:
                    total = sum(1 for _ in f)
                if total > a.file_lines:
                    print(f"{path}:1: file is {total} lines, limit {a.file_lines}")
                    breaches += 1
                for kind, first, lines in blocks(path):
                    limit = a.function_lines if kind == "function" else a.lambda_lines
                    if a.list:
                        print(f"{path}:{first}: {kind} {lines}")
                    if lines > limit:
                        print(f"{path}:{first}: {kind} is {lines} lines, limit {limit}")
                        breaches += 1
    if breaches:
        print(f"check-sizes: {breaches} breach(es)", file=sys.stderr)
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
