#!/usr/bin/env python3
"""Every document the repository names is in the repository, and no file points at a tracker.

Run by ctest (Docs.*) on the tracked files of the source tree:
  links     every relative Markdown link or image, and every document a file cites by name, resolves
            (beside the citing file, at the repository's root, or in docs/);
  tracker   no source file, header, script or README says "issue N" or points outside the
            repository at notes a clone does not have.
Prints each problem as file:line: what, and exits 1 when there is one.
"""
import re
import subprocess
import sys
from pathlib import Path

TEXT = (".md", ".cpp", ".hpp", ".inc", ".c", ".py", ".sh", ".txt", ".cmake", ".yaml", ".in")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
CITED = re.compile(r"(?<![\w/.-])((?:[\w.-]+/)*[\w.-]+\.md)\b")
# A tracker's numbers, and the notes beside the repository that a clone does not have (the
# names are split so that this file does not match itself).
NOTES = "sha" + "red"
TRACKER = re.compile(r"\b[Ii]ssues? #?\d+|" + NOTES + "/reference|\\.\\./" + NOTES + r"\b")
# Files the commands write (a report beside the data), named in code and docs: not documents.
WRITTEN = {"report.md", "evaluation.md", "card.md"}


def tracked(root):
    out = subprocess.run(["git", "-C", str(root), "ls-files"], capture_output=True, text=True)
    if out.returncode != 0:  # not a git checkout (an exported tree): every file
        return [p.relative_to(root) for p in root.rglob("*") if p.is_file()]
    return [Path(line) for line in out.stdout.splitlines()]


def resolves(root, citing, target, strict=False):
    """A link resolves beside the citing file (as Markdown reads it); a name cited in prose or
    a comment may also be a path from the repository's root or a document in docs/."""
    target = target.split("#")[0]
    if not target:
        return True
    bases = (root / citing.parent,) if strict else (root / citing.parent, root, root / "docs")
    for base in bases:
        if (base / target).exists():
            return True
    return False


def check(root):
    problems = []
    for rel in tracked(root):
        if rel.suffix not in TEXT and rel.name not in ("Snakefile", "run"):
            continue
        if rel.parts[0] in ("build", "fuzz") and rel.parts[:2] != ("fuzz", "CMakeLists.txt"):
            if rel.parts[0] == "build" or "corpus" in rel.parts:
                continue
        if rel == Path("tests/docs/check_docs.py"):
            continue  # its self-test plants the problems it looks for
        path = root / rel
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        for n, line in enumerate(lines, 1):
            if TRACKER.search(line):
                problems.append(f"{rel}:{n}: points at a tracker or at notes outside the "
                                f"repository: {TRACKER.search(line).group(0)!r}")
            for target in LINK.findall(line) if rel.suffix == ".md" else []:
                if re.match(r"[a-z]+:", target) or target.startswith("#"):
                    continue
                if not resolves(root, rel, target, strict=True):
                    problems.append(f"{rel}:{n}: links to {target}, which is not in the repository")
            for target in CITED.findall(line):
                if Path(target).name in WRITTEN:
                    continue
                if not resolves(root, rel, target):
                    problems.append(f"{rel}:{n}: cites {target}, which is not in the repository")
    return problems


def self_test():
    """The checker on a tree made to hold each kind of problem, and the same names done right."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "docs").mkdir()
        (root / "docs" / "model.md").write_text("# Model\n![fig](fig.png)\n")
        (root / "docs" / "fig.png").write_bytes(b"")
        (root / "README.md").write_text("[model](docs/model.md), [gone](docs/gone.md)\n")
        planted_number = "iss" + "ue 12"
        (root / "a.cpp").write_text(f"// model.md §4.2 and notes.md; fixed in {planted_number}\n")
        (root / "b.sh").write_text(f"# the model is in ../{NOTES}/reference\n")
        got = sorted(check(root))
        want = sorted(["README.md:1: links to docs/gone.md, which is not in the repository",
                       "README.md:1: cites docs/gone.md, which is not in the repository",
                       "a.cpp:1: cites notes.md, which is not in the repository",
                       "a.cpp:1: points at a tracker or at notes outside the repository: "
                       f"'{planted_number}'",
                       "b.sh:1: points at a tracker or at notes outside the repository: "
                       f"'../{NOTES}'"])
        if got != want:
            print("self-test: expected", *want, "got", *got, sep="\n  ")
            return 1
    print("self-test: the five planted problems found, nothing else")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    problems = check(root)
    for p in problems:
        print(p)
    print(f"{len(problems)} problems", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
