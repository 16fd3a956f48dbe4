"""Every reference in the repository points at something in the repository.

Over the repository's text files (``*.py``, ``*.yaml``, ``*.md``, ``*.xml``, the other text configs and the
``.ci/`` scripts; outside ``.git``, ``.venv``, ``logs`` and build folders):
  (a) no citation of a design document that is not in the repository (the upper-case word S-P-E-C, the way
      section numbers of an external design file were once cited) and no tracker number (the word issue or
      issues, any case, followed by a number, with or without '#'): code and docs say what a thing is, not
      who asked for it;
  (b) every relative Markdown link (and image) in ``README.md`` and ``docs/**/*.md`` names a file that exists;
  (c) every link with an anchor (``page.md#heading``), every ``(docs/<page>.md, "Heading")`` pointer and every
      ``README "Heading"`` pointer names a heading of that file; any ``docs/<file>`` named anywhere exists;
  (d) every repository path quoted in backticks in ``README.md`` and ``docs/`` exists (paths under the
      project's folders; placeholders with ``<``, ``*``, ``{`` or ``$`` are skipped).
Each check is a function of a root folder: the self-tests build a small tree in ``tmp_path`` and see each
check fail on a dangling reference and pass once it is fixed. This file, whose self-tests must name dangling
references, is the one file the checks skip.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

THIS_FILE = Path(__file__).resolve()
ROOT = THIS_FILE.parents[1]
SKIP_DIRS = {".git", ".venv", "logs", "__pycache__", ".pytest_cache", "build", "dist", "node_modules"}
SUFFIXES = {".py", ".yaml", ".yml", ".md", ".xml", ".ini", ".txt", ".toml", ".cfg", ".sh"}
PATH_PREFIXES = ("cfg/", "envs/", "docs/", "scripts/", "deploy/", "robots/", "multicritic_ppo/", "benchmarks/",
                 "tests/", "checkpoints/")

# written in pieces so that this file does not match itself
EXTERNAL_DESIGN_DOC = re.compile(r"\b" + "SP" + r"EC\b")
TRACKER_NUMBER = re.compile(r"\b" + "iss" + r"ues?\s*#?\s*\d", re.IGNORECASE)
MD_LINK = re.compile(r"!?\[[^\]]*\]\(\s*([^)\s]+)(?:\s+\"[^\"]*\")?\s*\)")
DOCS_POINTER = re.compile(r"\((docs/[\w./-]+\.md),\s*\"([^\"]+)\"\)")
README_POINTER = re.compile(r"\bREADME(?:\.md)?(?:'s)? \"([^\"]+)\"")
DOCS_MENTION = re.compile(r"(?<![\w./-])docs/[\w./-]*\w\.(?:md|png|svg|jpg)\b")
INLINE_CODE = re.compile(r"(?<!`)`([^`\n]+)`(?!`)")
FENCE = re.compile(r"^\s*(```|~~~)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def text_files(root: Path) -> list[Path]:
    """The files the checks read, sorted: by suffix, and every file of ``.ci/``."""
    found = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.endswith(".egg-info"))
        in_ci = Path(folder).name == ".ci"
        found += [Path(folder) / f for f in files if in_ci or Path(f).suffix in SUFFIXES]
    return sorted(f for f in found if f.resolve() != THIS_FILE)


def markdown_files(root: Path) -> list[Path]:
    readme = [root / "README.md"] if (root / "README.md").is_file() else []
    return readme + sorted((root / "docs").rglob("*.md"))


def prose_lines(path: Path) -> list[tuple[int, str]]:
    """(line number, line) of a Markdown file outside fenced code blocks."""
    out, fenced = [], False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced:
            out.append((number, line))
    return out


def text_lines(root: Path):
    """(path, line number, line) of every text file the checks read."""
    for path in text_files(root):
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            yield path, number, line


def markdown_lines(root: Path):
    """(path, line number, line) of README.md and docs/**/*.md outside fenced code blocks."""
    for path in markdown_files(root):
        for number, line in prose_lines(path):
            yield path, number, line


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def headings(path: Path) -> tuple[set[str], set[str]]:
    """(heading texts, anchors) of a Markdown file; a repeated heading's anchors get -1, -2, ..."""
    texts, anchors = set(), set()
    for _, line in prose_lines(path):
        m = HEADING.match(line)
        if m:
            text = m.group(2)
            texts.add(text)
            anchor, n = slug(text), 1
            while anchor in anchors:
                anchor, n = f"{slug(text)}-{n}", n + 1
            anchors.add(anchor)
    return texts, anchors


def rel(root: Path, path: Path, number: int) -> str:
    return f"{path.relative_to(root)}:{number}"


def forbidden_citations(root: Path) -> list[str]:
    """(a): external design-document citations and tracker numbers in code, configs and docs."""
    bad = []
    for path, number, line in text_lines(root):
        for pattern, what in ((EXTERNAL_DESIGN_DOC, "a citation of a design document not in the repository"),
                              (TRACKER_NUMBER, "a tracker number")):
            if pattern.search(line):
                bad.append(f"{rel(root, path, number)}: {what}: '{line.strip()[:100]}'")
    return bad


def dangling_links(root: Path) -> list[str]:
    """(b) and (c) for Markdown links: the file exists, and the anchor is one of its headings."""
    bad = []
    for path, number, line in markdown_lines(root):
        for target in MD_LINK.findall(line):
            if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                continue
            file_part, _, anchor = target.partition("#")
            linked = (path.parent / file_part).resolve() if file_part else path
            if not linked.exists():
                bad.append(f"{rel(root, path, number)}: link to a missing file '{target}'")
            elif anchor and linked.suffix == ".md" and anchor not in headings(linked)[1]:
                bad.append(f"{rel(root, path, number)}: link to a missing heading '{target}'")
    return bad


def dangling_pointers(root: Path) -> list[str]:
    """(c) for pointers in any file: ``(docs/X.md, "Heading")``, ``README "Heading"`` and ``docs/<file>``."""
    bad = []
    readme = root / "README.md"
    readme_headings = headings(readme)[0] if readme.is_file() else set()
    for path, number, line in text_lines(root):
        where = rel(root, path, number)
        for page, heading in DOCS_POINTER.findall(line):
            if not (root / page).is_file():
                bad.append(f"{where}: pointer to a missing page '{page}'")
            elif heading not in headings(root / page)[0]:
                bad.append(f"{where}: pointer to a missing heading '{page}, {heading}'")
        bad += [f"{where}: pointer to a missing README heading '{h}'"
                for h in README_POINTER.findall(line) if h not in readme_headings]
        bad += [f"{where}: names a missing file '{m}'" for m in DOCS_MENTION.findall(line) if not (root / m).exists()]
    return bad


def quoted_paths(span: str) -> list[str]:
    """The repository paths of an inline code span: the span itself, or the words of a command in it."""
    paths = []
    for word in span.split():
        word = word.strip("'\",;()")
        if not word.startswith(PATH_PREFIXES) or any(c in word for c in "<*{$"):
            continue
        paths.append(re.sub(r"(\.py)(::|:)\w.*$", r"\1", word))  # tests/x.py::test_y, envs/x.py:Class
    return paths


def dangling_paths(root: Path) -> list[str]:
    """(d): repository paths quoted in backticks in README.md and docs/ exist."""
    return [f"{rel(root, path, number)}: quotes a missing path '{quoted}'"
            for path, number, line in markdown_lines(root)
            for span in INLINE_CODE.findall(line) for quoted in quoted_paths(span)
            if not (root / quoted.rstrip("/")).exists()]


CHECKS = (forbidden_citations, dangling_links, dangling_pointers, dangling_paths)


def _report(findings: list[str]) -> str:
    return f"{len(findings)} dangling reference(s):\n  " + "\n  ".join(findings)


# ------------------------------------------------------------------------------------------ the repository
@pytest.mark.parametrize("check", CHECKS, ids=[c.__name__ for c in CHECKS])
def test_the_repository_has_no_dangling_reference(check):
    """No forbidden citation, no link to a missing file or heading, no pointer to a missing page, heading or
    file, no quoted path that does not exist."""
    findings = check(ROOT)
    assert not findings, _report(findings)


# ------------------------------------------------------------------------------------------ self-tests
def _tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text, encoding="utf-8")
    return root


DESIGN = "# Design\n\n## Reward groups\n\ntext\n\n## Reward groups\n\nagain\n\n```\n## not a heading\n```\n"


def test_the_citation_check_finds_each_kind_and_nothing_else(tmp_path):
    design_doc = "SP" + "EC"
    root = _tree(tmp_path, {
        "envs/a.py": f'"""Rewards ({design_doc} 4.6)."""\nx = 1  # fine: MjSpec, spec.compile(), a specification\n',
        "cfg/t.yaml": "# the CPU recipe (" + "Iss" + "ue 21)\nkey: 1\n",
        "docs/n.md": "T" + "iss" + "ue 5 and issues of style are fine; " + "iss" + "ues 20 and 21 are not.\n",
        ".ci/run": "# see " + "iss" + "ue #7\n",
        "data/x.csv": design_doc + " 1, " + "iss" + "ue 1\n",  # not a scanned suffix
    })
    found = forbidden_citations(root)
    assert [f.split(":")[0:2] for f in found] == [[".ci/run", "1"], ["cfg/t.yaml", "1"], ["docs/n.md", "1"],
                                                  ["envs/a.py", "1"]]
    assert "design document" in found[3] and "tracker number" in found[0]
    _tree(root, {"envs/a.py": '"""Rewards (docs/design.md, "Reward groups")."""\n', "cfg/t.yaml": "key: 1\n",
                 "docs/n.md": "fine\n", ".ci/run": "# fine\n"})
    assert forbidden_citations(root) == []


def test_the_link_check_finds_missing_files_and_headings(tmp_path):
    root = _tree(tmp_path, {
        "README.md": ("[design](docs/design.md#reward-groups) [second](docs/design.md#reward-groups-1) "
                      "[web](https://example.org/x.md#y) [here](#usage)\n\n## Usage\n\n"
                      "![plot](docs/results/plot.png) [gone](docs/gone.md) [bad](docs/design.md#rewards)\n"
                      "```\n[in a code block](nowhere.md)\n```\n[fenced heading](docs/design.md#not-a-heading)\n"),
        "docs/design.md": DESIGN,
        "docs/results/page.md": "[up](../design.md#design) [img](plot.png)\n",
    })
    found = dangling_links(root)
    assert found == ["README.md:5: link to a missing file 'docs/results/plot.png'",
                     "README.md:5: link to a missing file 'docs/gone.md'",
                     "README.md:5: link to a missing heading 'docs/design.md#rewards'",
                     "README.md:9: link to a missing heading 'docs/design.md#not-a-heading'",
                     "docs/results/page.md:1: link to a missing file 'plot.png'"]
    (root / "docs/results/plot.png").write_bytes(b"\x89PNG")
    _tree(root, {"README.md": "[design](docs/design.md#reward-groups) ![p](docs/results/plot.png)\n"})
    assert dangling_links(root) == []


def test_the_pointer_check_finds_missing_pages_headings_and_files(tmp_path):
    root = _tree(tmp_path, {
        "README.md": "# Title\n\n## Install\n",
        "docs/design.md": DESIGN,
        "envs/a.py": ('# the kernels (docs/design.md, "Reward groups"); (docs/design.md, "Rewards")\n'
                      '# (docs/other.md, "X"); README "Install"; README "Test"\n'
                      "# plotted in docs/results/curve.png\n"),
    })
    found = dangling_pointers(root)
    assert found == ["envs/a.py:1: pointer to a missing heading 'docs/design.md, Rewards'",
                     "envs/a.py:2: pointer to a missing page 'docs/other.md'",
                     "envs/a.py:2: pointer to a missing README heading 'Test'",
                     "envs/a.py:2: names a missing file 'docs/other.md'",
                     "envs/a.py:3: names a missing file 'docs/results/curve.png'"]
    _tree(root, {"envs/a.py": '# (docs/design.md, "Reward groups"); README "Install"; docs/design.md\n'})
    assert dangling_pointers(root) == []


def test_the_path_check_finds_missing_quoted_paths_and_skips_placeholders(tmp_path):
    root = _tree(tmp_path, {
        "README.md": ("Train `cfg/task.yaml` with `python train.py --task t --out checkpoints/gone/model.pt`;\n"
                      "`tests/test_x.py::test_y` and `envs/x.py:Env`, `checkpoints/run/` but not `logs/a` or\n"
                      "`checkpoints/<task>/model.pt`, `cfg/*.yaml`, `exports/policy.{onnx,pt}`, `docs/$X`.\n"
                      "```\npython play.py --checkpoint checkpoints/missing.pt\n```\n"),
        "docs/page.md": "`robots/gone.xml` and `deploy/`\n",
        "cfg/task.yaml": "", "tests/test_x.py": "", "envs/x.py": "", "deploy/__init__.py": "",
    })
    (root / "checkpoints/run").mkdir(parents=True)
    found = dangling_paths(root)
    assert found == ["README.md:1: quotes a missing path 'checkpoints/gone/model.pt'",
                     "docs/page.md:1: quotes a missing path 'robots/gone.xml'"]
    _tree(root, {"checkpoints/gone/model.pt": "", "robots/gone.xml": ""})
    assert dangling_paths(root) == []
