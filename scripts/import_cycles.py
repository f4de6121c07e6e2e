#!/usr/bin/env python3
"""import_cycles.py [ROOT]: the import circles between the source files of each workspace crate.

A file (module) depends on another when its non-test code names a path into it: a `use` line
or an inline path `crate::a::b::Item`, `super::x`, `self::x` (test modules, `#[cfg(test)]`,
are left out; a re-export `pub use` counts, as it is an import too). Paths resolve to the
deepest module file that exists; a path into a folder's `mod.rs` names that folder's module.
Prints every strongly connected component of two or more files, and last
'N import circles'. Exit status 1 when there is one.
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
PATH = re.compile(r"\b(crate|super|self)((?:::[A-Za-z_][A-Za-z_0-9]*)+)")
USE_GROUP = re.compile(r"\buse\s+(crate|super|self)((?:::[A-Za-z_][A-Za-z_0-9]*)*)::\{([^;]*)\}", re.S)


def strip_comments(src):
    src = re.sub(r"/\*.*?\*/", "", src, flags=re.S)
    return "\n".join(l.split("//")[0] for l in src.split("\n"))


def drop_test_modules(src):
    out, lines, i = [], src.split("\n"), 0
    while i < len(lines):
        if re.match(r"\s*#\[cfg\(test\)\]", lines[i]):
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            if j < len(lines) and re.match(r"\s*(pub\s+)?mod\s+\w+\s*\{", lines[j]):
                depth, k = 0, j
                while k < len(lines):
                    depth += lines[k].count("{") - lines[k].count("}")
                    if depth <= 0 and k > j:
                        break
                    k += 1
                i = k + 1
                continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


def module_of(src_dir, f):
    rel = f.relative_to(src_dir).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return tuple(parts)


def cycles_in(src_dir):
    files = sorted(src_dir.rglob("*.rs"))
    modules = {module_of(src_dir, f): f for f in files}
    # bin targets (main.rs, src/bin) are their own crates: only lib.rs's tree is one crate
    modules = {m: f for m, f in modules.items() if f.name != "main.rs" and "bin" not in f.parts}
    edges = {m: set() for m in modules}

    def resolve(here, kind, segs):
        if kind == "crate":
            base = []
        elif kind == "self":
            base = list(here)
        else:
            base = list(here[:-1])
            while segs and segs[0] == "super":
                base, segs = base[:-1], segs[1:]
        path = base + segs
        while path and tuple(path) not in modules:
            path = path[:-1]
        return tuple(path)

    for m, f in modules.items():
        src = drop_test_modules(strip_comments(f.read_text()))
        found = []
        for g in USE_GROUP.finditer(src):
            prefix = [s for s in g.group(2).split("::") if s]
            for item in g.group(3).split(","):
                item = item.strip().split(" as ")[0]
                segs = [s for s in re.split(r"::|\{|\}", item) if s.strip()]
                found.append((g.group(1), prefix + [s.strip() for s in segs[:2]]))
        for p in PATH.finditer(src):
            found.append((p.group(1), [s for s in p.group(2).split("::") if s]))
        for kind, segs in found:
            target = resolve(m, kind, segs)
            if target != m and target in modules and target != ():
                # an item of a parent module (its mod.rs) used by a child is not a circle of files
                # unless the parent's file uses the child too; keep the edge either way
                edges[m].add(target)
    # Tarjan's strongly connected components
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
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

    sys.setrecursionlimit(10000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    # the crate root re-exports its modules (`pub use`): edges out of lib.rs are not circles
    return [c for c in out], edges


def main():
    total = 0
    for src_dir in sorted(root.glob("crates/*/src")):
        crate = src_dir.parent.name
        comps, edges = cycles_in(src_dir)
        for comp in comps:
            # a circle through the crate root only (its re-exports) is not counted
            inner = [c for c in comp if c != ()]
            if len(inner) < 2:
                continue
            total += 1
            names = ["::".join(c) or "lib" for c in comp]
            print(f"{crate}: " + " <-> ".join(names))
    print(f"{total} import circles")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
