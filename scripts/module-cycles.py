#!/usr/bin/env python3
"""Finds dependency cycles between the modules of each crate (no cycle is the rule, ARCHITECTURE.md).

A module depends on another when its file names an item of it by path: `crate::a::b::Item`,
`super::Item`, `self::x::Item`, in `use` lines and in code. An item named through a module that
re-exports it (`pub use child::Item`) counts as the defining module's. Edges between a module and
its own ancestors or descendants are a module tree's shape, not a cycle; an edge between two
subtrees is lifted to the two siblings under their common parent, and a cycle among siblings is
reported. Usage: scripts/module-cycles.py [CRATE_SRC_DIR ...]  (default: every crates/*/src);
exit code 1 when a cycle is found.
"""
import os, re, sys

def modules_of(src):
    mods = {}
    for root, _, files in os.walk(src):
        for f in files:
            if not f.endswith('.rs'):
                continue
            rel = os.path.relpath(os.path.join(root, f), src)[:-3].split(os.sep)
            if rel[-1] in ('lib', 'main', 'mod'):
                rel = rel[:-1]
            mods[tuple(rel)] = os.path.join(root, f)
    return mods

def strip(text):
    text = re.sub(r'//[^\n]*', '', text)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    return text

PATH = re.compile(r'\b((?:crate|super|self)(?:::\w+)+)')
USE_GROUP = re.compile(r'\buse\s+((?:crate|super|self)(?:::\w+)*)::\{([^}]*)\}', re.S)
PUB_USE = re.compile(r'\bpub(?:\([^)]*\))?\s+use\s+([\w:]+)::(?:\{([^}]*)\}|(\w+))\s*;', re.S)

def resolve(mod, parts, mods):
    """The module path that `parts` (a path from `mod`) lands in, and the rest."""
    at = list(mod)
    i = 0
    if parts[0] == 'crate':
        at, i = [], 1
    while i < len(parts) and parts[i] in ('super', 'self'):
        if parts[i] == 'super':
            at = at[:-1]
        i += 1
    while i < len(parts) and tuple(at + [parts[i]]) in mods:
        at.append(parts[i])
        i += 1
    return tuple(at), parts[i:]

def main():
    srcs = sys.argv[1:] or sorted(os.path.join('crates', c, 'src') for c in os.listdir('crates'))
    found = False
    for src in srcs:
        mods = modules_of(src)
        texts = {m: strip(open(p).read()) for m, p in mods.items()}
        # Re-exports: (module, name) -> the defining module.
        reexport = {}
        for m, t in texts.items():
            for base, group, single in PUB_USE.findall(t):
                parts = base.split('::')
                if parts[0] not in ('crate', 'super', 'self'):
                    parts = ['self'] + parts
                target, rest = resolve(m, parts, mods)
                if rest:
                    continue
                for name in (group.split(',') if group else [single]):
                    name = name.strip().split(' as ')[-1].strip()
                    if name and name != 'self':
                        reexport[(m, name)] = target
        edges = set()
        for m, t in texts.items():
            refs = [p.split('::') for p in PATH.findall(t)]
            for base, group in USE_GROUP.findall(t):
                for name in group.split(','):
                    name = name.strip().split(' as ')[0].strip()
                    if name and name not in ('self', '*'):
                        refs.append(base.split('::') + name.split('::'))
            for parts in refs:
                target, rest = resolve(m, parts, mods)
                if rest and (target, rest[0]) in reexport:
                    target = reexport[(target, rest[0])]
                n = 0
                while n < min(len(m), len(target)) and m[n] == target[n]:
                    n += 1
                if n == len(m) or n == len(target):
                    continue  # an ancestor or a descendant
                edges.add((m[:n + 1], target[:n + 1]))
        # Cycles among siblings: strongly connected components of more than one module.
        graph = {}
        for a, b in edges:
            graph.setdefault(a, set()).add(b)
        index, low, stack, on, comps, counter = {}, {}, [], set(), [], [0]
        def visit(v):
            index[v] = low[v] = counter[0]; counter[0] += 1
            stack.append(v); on.add(v)
            for w in graph.get(v, ()):
                if w not in index:
                    visit(w); low[v] = min(low[v], low[w])
                elif w in on:
                    low[v] = min(low[v], index[w])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop(); on.discard(w); comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    comps.append(comp)
        for v in list(graph):
            if v not in index:
                visit(v)
        for comp in comps:
            found = True
            names = sorted('::'.join(c) for c in comp)
            print(f'{src}: a cycle between {", ".join(names)}')
    if not found:
        print('no module cycles in', ', '.join(srcs))
    return 1 if found else 0

sys.exit(main())
