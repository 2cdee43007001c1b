#!/usr/bin/env python3
"""The workspace's structure, checked (CI runs it; anyone can: `python3 scripts/check_structure.py`).

1. Crates point one way: app -> games, device, physics; games -> physics; device -> physics;
   physics -> nothing of ours (read from each member's Cargo.toml `[dependencies]`).
2. The app's folders (`app/src/<folder>/`) import each other only as `ALLOWED` says, which is the
   table in `app/src/lib.rs` and ARCHITECTURE.md; an import outside it, or a cycle, fails.
3. Within each library crate, its top-level modules import each other without a cycle.
4. No source file over `MAX_FILE_LINES` lines, except those ARCHITECTURE.md lists under
   "Long files" with the reason; no function over `MAX_FN_LINES` lines in the rooms where the
   redesign asked for short ones (`FN_LIMITED`), except those listed there as `path::fn`.

`--list` prints each app folder's imports and each crate's module graph.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CRATES = {
    "rehab-physics": set(),
    "rehab-games": {"rehab-physics"},
    "rehab-device": {"rehab-physics"},
    "rehab-app": {"rehab-physics", "rehab-games", "rehab-device"},
}
CRATE_DIRS = {"rehab-physics": "physics", "rehab-games": "games", "rehab-device": "device",
              "rehab-app": "app"}

# Which app folder may use which (the table in app/src/lib.rs).
ALLOWED = {
    "patient": set(),
    "recording": {"patient"},
    "render": set(),
    "audio": set(),
    "live": {"recording", "patient"},
    "analysis": {"recording"},
    "replay": {"live", "recording", "render", "patient"},
    "clinic": {"analysis", "recording"},
    "ward": set(),
    "ui": {"live", "clinic", "recording", "render", "audio", "analysis", "replay", "ward",
           "patient"},
    "cli": {"live", "clinic", "recording", "render", "audio", "analysis", "replay", "ui", "ward",
            "patient"},
}

MAX_FILE_LINES = 600
MAX_FN_LINES = 80
FN_LIMITED = ["device/src/control_loop", "app/src/ui", "app/src/clinic/report"]


def code_lines(path: Path) -> list[str]:
    """The file's lines with `//` comments and string literals blanked (braces in them ignored)."""
    out = []
    for line in path.read_text(encoding="utf-8").split("\n"):
        line = re.sub(r'"(?:\\.|[^"\\])*"', '""', line)
        line = re.sub(r"'(?:\\.|[^'\\])'", "' '", line)
        i = line.find("//")
        out.append(line[:i] if i >= 0 else line)
    return out


def cargo_deps(manifest: Path) -> set[str]:
    deps, section = set(), None
    for line in manifest.read_text(encoding="utf-8").split("\n"):
        m = re.match(r"^\[(.+)\]\s*$", line.strip())
        if m:
            section = m.group(1)
            continue
        if section == "dependencies":
            m = re.match(r"^(rehab-[a-z]+)\b", line.strip())
            if m:
                deps.add(m.group(1))
    return deps


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def module_of(src: Path, file: Path) -> str | None:
    """The top-level module a file belongs to (`None` for lib.rs/main.rs and bin targets)."""
    rel = file.relative_to(src).parts
    if rel[0] in ("lib.rs", "main.rs", "bin"):
        return None
    return rel[0].removesuffix(".rs")


def crate_graph(src: Path) -> dict[str, dict[str, list[str]]]:
    """module -> imported module -> files that import it (`crate::X` paths, `use super::X` at the
    top of a folder's own files is within the module and not counted)."""
    graph: dict[str, dict[str, list[str]]] = {}
    for file in sorted(src.rglob("*.rs")):
        mod = module_of(src, file)
        if mod is None:
            continue
        graph.setdefault(mod, {})
        text = "\n".join(code_lines(file))
        # A `#[cfg(test)]` module's imports are the tests', not the module's.
        cut = re.search(r"^#\[cfg\(test\)\]\s*\nmod tests", text, re.M)
        if cut:
            text = text[: cut.start()]
        for other in set(re.findall(r"\bcrate::([a-z_][a-z0-9_]*)", text)):
            if other != mod:
                graph[mod].setdefault(other, []).append(str(file.relative_to(ROOT)))
        for group in re.findall(r"\bcrate::\{([^}]*)\}", text):
            for other in re.findall(r"\b([a-z_][a-z0-9_]*)\b", group):
                if other != mod:
                    graph[mod].setdefault(other, []).append(str(file.relative_to(ROOT)))
    return graph


def long_file_exceptions() -> dict[str, str]:
    """`path: reason` rows of ARCHITECTURE.md's "Long files" table."""
    text = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    m = re.search(r"^## Long files\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    if not m:
        return {}
    rows = {}
    for line in m.group(1).split("\n"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0].startswith("`") and cells[1]:
            rows[cells[0].strip("`")] = cells[1]
    return rows


def long_functions(file: Path) -> list[tuple[str, int, int]]:
    """(name, first line, length) of every `fn` longer than `MAX_FN_LINES` lines."""
    lines = code_lines(file)
    found = []
    i = 0
    while i < len(lines):
        m = re.match(r"^\s*(?:pub(?:\([a-z]+\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?fn\s+"
                     r"([a-z_][a-z0-9_]*)", lines[i])
        if not m:
            i += 1
            continue
        depth, opened, j = 0, False, i
        while j < len(lines):
            for ch in lines[j]:
                if ch == "{":
                    depth += 1
                    opened = True
                elif ch == "}":
                    depth -= 1
                elif ch == ";" and not opened and depth == 0:
                    break  # a declaration without a body (a trait method)
            else:
                if opened and depth <= 0:
                    break
                j += 1
                continue
            break
        length = j - i + 1
        if opened and length > MAX_FN_LINES:
            found.append((m.group(1), i + 1, length))
        i += 1
    return found


def main() -> int:
    errors: list[str] = []
    listing = "--list" in sys.argv

    for crate, allowed in CRATES.items():
        deps = cargo_deps(ROOT / CRATE_DIRS[crate] / "Cargo.toml")
        for d in sorted(deps - allowed):
            errors.append(f"{crate} depends on {d}: against the crates' direction "
                          f"({crate} may use {', '.join(sorted(allowed)) or 'none of ours'})")

    app_src = ROOT / "app/src"
    app = crate_graph(app_src)
    for folder in sorted(app):
        if folder not in ALLOWED:
            errors.append(f"app/src/{folder}: not a documented room of the app (add it to "
                          "ALLOWED here, app/src/lib.rs and ARCHITECTURE.md)")
            continue
        for other, files in sorted(app[folder].items()):
            if other not in ALLOWED:
                continue
            if other not in ALLOWED[folder]:
                errors.append(f"app/src/{folder} uses {other} ({', '.join(sorted(set(files)))}): "
                              f"{folder} may use {', '.join(sorted(ALLOWED[folder])) or 'nothing'}")
    cycle = find_cycle({f: set(o for o in d if o in ALLOWED) for f, d in app.items()})
    if cycle:
        errors.append("a cycle between app folders: " + " -> ".join(cycle))
    if listing:
        for folder in sorted(app):
            print(f"app/src/{folder}: {', '.join(sorted(app[folder])) or '-'}")

    for crate in ("rehab-physics", "rehab-games", "rehab-device"):
        graph = crate_graph(ROOT / CRATE_DIRS[crate] / "src")
        cycle = find_cycle({m: set(d) for m, d in graph.items()})
        if cycle:
            errors.append(f"a module cycle in {crate}: " + " -> ".join(cycle))
        if listing:
            for mod in sorted(graph):
                print(f"{crate}::{mod}: {', '.join(sorted(graph[mod])) or '-'}")

    exceptions = long_file_exceptions()
    for d in ("physics/src", "device/src", "games/src", "app/src", "tests/src"):
        for file in sorted((ROOT / d).rglob("*.rs")):
            rel = str(file.relative_to(ROOT))
            n = len(file.read_text(encoding="utf-8").split("\n")) - 1
            if n > MAX_FILE_LINES and rel not in exceptions:
                errors.append(f"{rel}: {n} lines (over {MAX_FILE_LINES}; split it, or say why "
                              "in ARCHITECTURE.md's \"Long files\")")
    # Functions over the limit in the limited rooms: "path::fn" -> (first line, length).
    long_fns: dict[str, tuple[int, int]] = {}
    for room in FN_LIMITED:
        path = ROOT / room
        files = sorted(path.rglob("*.rs")) if path.is_dir() else [path.with_suffix(".rs")]
        for file in files:
            if file.exists():
                for name, line, length in long_functions(file):
                    long_fns[f"{file.relative_to(ROOT)}::{name}"] = (line, length)
    for rel in sorted(exceptions):
        path = ROOT / rel.split("::")[0]
        if not path.exists():
            errors.append(f"ARCHITECTURE.md's \"Long files\" names {rel}, which does not exist")
        elif "::" in rel and rel not in long_fns:
            errors.append(f"ARCHITECTURE.md's \"Long files\" names {rel}, which is no longer "
                          f"over {MAX_FN_LINES} lines (or not in a limited room): remove the row")
        elif "::" not in rel and len(path.read_text(encoding="utf-8").split("\n")) - 1 <= MAX_FILE_LINES:
            errors.append(f"ARCHITECTURE.md's \"Long files\" names {rel}, which is no longer "
                          f"over {MAX_FILE_LINES} lines: remove the row")
    for key, (line, length) in sorted(long_fns.items()):
        if key not in exceptions:
            file, name = key.split("::")
            errors.append(f"{file}:{line}: fn {name} is {length} lines (at most {MAX_FN_LINES} "
                          "in its room)")

    for e in errors:
        print(e)
    if errors:
        print(f"structure check: {len(errors)} problem(s)")
        return 1
    print("structure check: crates, app rooms, module cycles, file and function lengths ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
