#!/usr/bin/env python3
"""Lists C++ functions longer than a limit and fails when there is one.

House style (STYLE.md, issue 15): no function in src/ or tools/ over 80 lines. This check is a
heuristic brace matcher, not a parser: comments, string and character literals and raw strings
are blanked out, then every `{` is classified by the text before it (namespace, class/struct/
union/enum, function when the head has a `)` and is not an initialiser, else a block). A
function's length counts the lines from its opening to its closing brace, both included, so
lambdas and nested blocks count towards the function that holds them.

Usage:
    tools/check_function_length.py [--max-lines N] [FOLDER_OR_FILE ...]

FOLDER_OR_FILE defaults to src and tools (relative to the current folder); folders are searched
recursively for .cpp, .cc, .hpp and .h files. Prints one line per long function,
`LINES PATH:LINE NAME`, longest first, and exits 1 when there is any, 0 otherwise (2 for a
missing path).
"""

import argparse
import pathlib
import re
import sys

SUFFIXES = (".cpp", ".cc", ".hpp", ".h")


def blank(text):
    """The same text with comments and literals replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i)
            j = n if j < 0 else j + 2
        elif text.startswith('R"', i) and re.match(r'R"([^(\s]*)\(', text[i:]):
            delimiter = re.match(r'R"([^(\s]*)\(', text[i:]).group(1)
            j = text.find(")" + delimiter + '"', i)
            j = n if j < 0 else j + len(delimiter) + 2
        elif text[i] in "\"'" and not (text[i] == "'" and i > 0 and text[i - 1].isalnum()):
            # A ' after a digit or letter is a digit separator (1'000), not a literal.
            quote, j = text[i], i + 1
            while j < n and text[j] != quote and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
        else:
            out.append(text[i])
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", text[i:j]))
        i = j
    return "".join(out)


def kind_of(head, inside_function):
    """What the `{` after `head` opens: 'fn', 'ns', 'cls' or 'blk'."""
    if inside_function:
        return "blk"
    if re.search(r"\bnamespace\b", head) or re.search(r'\bextern\s*$', head.strip() + " "):
        return "ns"
    if re.search(r"\b(class|struct|union|enum)\b[^()]*$", head):
        return "cls"
    if ")" in head and not re.search(r"=\s*$", head.strip()):
        return "fn"
    return "blk"


def long_functions(path, limit):
    """(lines, first line, name) of every function in `path` longer than `limit` lines."""
    text = blank(path.read_text(errors="replace"))
    stack, last, found = [], 0, []
    for m in re.finditer(r"[{};]", text):
        pos = m.start()
        if m.group() == "{":
            head = text[last:pos]
            kind = kind_of(head, any(k == "fn" for k, _, _ in stack))
            stack.append((kind, pos, head))
        elif m.group() == "}" and stack:
            kind, start, head = stack.pop()
            if kind == "fn":
                first = text.count("\n", 0, start) + 1
                lines = text.count("\n", 0, pos) + 1 - first + 1
                names = re.findall(r"([~\w:]+)\s*\(", head)
                if lines > limit:
                    found.append((lines, first, names[0] if names else "?"))
        last = pos + 1
    return found


def sources(paths):
    for p in paths:
        if p.is_file():
            yield p
        else:
            yield from sorted(f for f in p.rglob("*") if f.suffix in SUFFIXES and f.is_file())


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("paths", nargs="*", type=pathlib.Path,
                        default=[pathlib.Path("src"), pathlib.Path("tools")])
    parser.add_argument("--max-lines", type=int, default=80,
                        help="longest allowed function, lines (default 80)")
    args = parser.parse_args(argv)
    missing = [str(p) for p in args.paths if not p.exists()]
    if missing:
        print("check_function_length: no such file or folder: " + ", ".join(missing),
              file=sys.stderr)
        return 2
    report = []
    for f in sources(args.paths):
        for lines, first, name in long_functions(f, args.max_lines):
            report.append((lines, f, first, name))
    for lines, f, first, name in sorted(report, key=lambda r: (-r[0], str(r[1]), r[2])):
        print(f"{lines:5d} {f}:{first} {name}")
    if report:
        print(f"check_function_length: {len(report)} function(s) over {args.max_lines} lines",
              file=sys.stderr)
    return 1 if report else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
