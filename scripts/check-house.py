#!/usr/bin/env python3
"""The house rules that the compiler and clippy do not check.

1. No module imports a sibling that imports it back. For every crate under crates/, reads each module's references to other modules of the same
crate (`crate::a::b`, `super::x`, `self::x`, items re-exported by a `pub use`), keeps the edges
between siblings (two modules with the same parent, or their descendants), and reports every
cycle among the siblings of one parent. A parent and its own children may refer to each other
(a `mod.rs` re-exports, a child uses the parent's types): that is a tree, not a circle.
2. No Rust source file is over 800 lines.
3. `clippy::too_many_arguments` is allowed nowhere but in the Python bindings (crates/pmp-py),
   whose signatures are Python's keyword arguments.

    scripts/check-house.py [ROOT]    exit status 1 if any rule is broken
"""

import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
PATH = re.compile(r"\b(crate|super|self)((?:::\w+)+)")
GROUP = re.compile(r"\b(crate|super|self)((?:::\w+)*)::\{([^;]*?)\}", re.S)
PUB_USE = re.compile(r"pub(?:\(crate\))?\s+use\s+([^;]+);", re.S)


def modules(src):
    """Module path (tuple) → file, for one crate's src/."""
    out = {}
    for f in src.rglob("*.rs"):
        rel = f.relative_to(src).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "mod" or (len(parts) == 1 and parts[0] in ("lib", "main")):
            parts = parts[:-1]
        out[tuple(parts)] = f
    return out


def strip_comments(text):
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r'"(?:\\.|[^"\\])*"', '""', text)


def resolve(base, path, mods, reexports):
    """The module a path refers to: the longest module prefix, through re-exports."""
    full = list(base) + path
    for _ in range(8):  # re-export chains are short
        for n in range(len(full), -1, -1):
            if tuple(full[:n]) in mods:
                head, rest = tuple(full[:n]), full[n:]
                break
        if rest and (head, rest[0]) in reexports:
            full = list(reexports[(head, rest[0])]) + rest[1:]
            continue
        return head
    return head


def expand(kind, path, inner, here):
    """Paths named by `kind::path::{inner}` (one level of braces)."""
    names = []
    depth, cur = 0, ""
    for ch in inner + ",":
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        if ch == "," and depth == 0:
            names.append(cur.strip())
            cur = ""
        else:
            cur += ch
    out = []
    for n in names:
        n = re.sub(r"\s+as\s+\w+$", "", n)
        first = re.split(r"::\{", n)[0]
        segs = [s for s in (path.split("::") + first.split("::")) if s and s != "self"]
        out.append((kind, segs))
    return out


def base_of(kind, here):
    if kind == "crate":
        return ()
    if kind == "self":
        return here
    return here[:-1]


def check_crate(src):
    mods = modules(src)
    texts = {m: strip_comments(f.read_text()) for m, f in mods.items()}
    reexports = {}
    for m, text in texts.items():
        for use in PUB_USE.findall(text):
            for kind, segs in expand_use(use, m):
                if segs:
                    target = list(base_of(kind, m)) + segs[:-1] if kind else list(m) + segs[:-1]
                    reexports[(m, segs[-1])] = tuple(target)
    edges = set()
    for m, text in texts.items():
        refs = []
        for kind, path, inner in GROUP.findall(text):
            refs += expand(kind, path, inner, m)
        for kind, path in PATH.findall(text):
            refs.append((kind, [s for s in path.split("::") if s]))
        for kind, segs in refs:
            t = resolve(base_of(kind, m), segs, mods, reexports)
            edges.add((m, t))
    # Sibling edges: the first differing components under the common parent.
    sib = {}
    for a, b in edges:
        n = 0
        while n < min(len(a), len(b)) and a[n] == b[n]:
            n += 1
        if n == len(a) or n == len(b):
            continue  # ancestor and descendant
        parent = a[:n]
        sib.setdefault(parent, set()).add((a[n], b[n], a, b))
    problems = []
    for parent, es in sib.items():
        graph = {}
        why = {}
        for x, y, a, b in es:
            graph.setdefault(x, set()).add(y)
            why.setdefault((x, y), (a, b))
        for cycle in cycles(graph):
            inside = sorted((x, y) for (x, y) in why if x in cycle and y in cycle)
            steps = ", ".join(f"{'::'.join(why[e][0])} uses {'::'.join(why[e][1])}" for e in inside)
            problems.append(f"{src.parent.name}: {'::'.join(parent) or 'crate'}: {' ⇄ '.join(cycle)} ({steps})")
    return problems


def expand_use(use, here):
    use = use.strip()
    m = re.match(r"(crate|super|self)((?:::\w+)*)::\{(.*)\}$", use, re.S)
    if m:
        return expand(m.group(1), m.group(2), m.group(3), here)
    m = re.match(r"(crate|super|self)((?:::\w+)+?)(?:\s+as\s+\w+)?$", use)
    if m:
        return [(m.group(1), [s for s in m.group(2).split("::") if s])]
    m = re.match(r"(\w+)((?:::\w+)*)::\{(.*)\}$", use, re.S)
    if m and (tuple(here) + (m.group(1),)) in MODS_HINT:
        return expand("self", m.group(1) + m.group(2), m.group(3), here)
    m = re.match(r"(\w+)((?:::\w+)+?)(?:\s+as\s+\w+)?$", use)
    if m and (tuple(here) + (m.group(1),)) in MODS_HINT:
        return [("self", [m.group(1)] + [s for s in m.group(2).split("::") if s])]
    return []


def cycles(graph):
    """Strongly connected components with more than one node (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


MODS_HINT = set()
problems = []
crates = sorted((root / "crates").glob("*/src")) + [root / "src"]
for src in crates:
    MODS_HINT = set(modules(src))
    problems += check_crate(src)
for p in problems:
    print("import cycle:", p)
MAX_LINES = 800
sources = [f for d in ("crates", "src", "tests", "benches", "examples") for f in sorted((root / d).rglob("*.rs"))]
sources = [f for f in sources if "target" not in f.relative_to(root).parts]
long = [(f, n) for f in sources if (n := len(f.read_text().splitlines())) > MAX_LINES]
for f, n in long:
    print(f"too long: {f.relative_to(root)}: {n} lines (at most {MAX_LINES})")
allowed = root / "crates" / "pmp-py"
many = [f for f in sources if "too_many_arguments" in f.read_text() and allowed not in f.parents]
for f in many:
    print(f"too_many_arguments allowed in {f.relative_to(root)} (only the Python bindings may)")
print(
    f"{len(crates)} crates, {len(sources)} files: {len(problems)} import cycle(s) between sibling modules, "
    f"{len(long)} file(s) over {MAX_LINES} lines, {len(many)} file(s) allowing too_many_arguments"
)
sys.exit(1 if problems or long or many else 0)
