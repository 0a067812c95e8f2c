"""The user documents against the CLI and against themselves.

docs/cli.md has a section for every command of ``hexagait --help`` (and every
subcommand of a command group), and each section names every long option
that the command's ``--help`` lists. Every relative link of README.md and
docs/*.md points at a file that exists and, with an anchor, at a heading of
that file (GitHub's slugs). docs/results.md's contents list links every
``##`` section. Fast: ``--help`` only, no training.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hexagait.cli import app

ROOT = Path(__file__).resolve().parents[1]
CLI_MD = ROOT / "docs" / "cli.md"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

IGNORED = {"--help", "--install-completion", "--show-completion"}
OPTION = re.compile(r"--[a-z][a-z0-9-]*")
runner = CliRunner()


@cache
def help_text(path: tuple[str, ...]) -> str:
    result = runner.invoke(app, [*path, "--help"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, (path, result.output)
    return result.output


def _block(text: str, title: str) -> list[str]:
    """The lines of a help block ("Options:", "Commands:") up to the next blank line."""
    lines = text.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == title)
    except StopIteration:
        return []
    block = []
    for line in lines[start + 1 :]:
        if not line.strip():
            break
        block.append(line)
    return block


def subcommands(path: tuple[str, ...]) -> list[str]:
    return [
        m.group(1)
        for line in _block(help_text(path), "Commands:")
        if (m := re.match(r"^ {1,4}([a-z][a-z0-9-]*)(\s|$)", line))
    ]


def long_options(path: tuple[str, ...]) -> set[str]:
    """Long options of a command's help: the option column of each "Options:" row.

    A row starts two spaces in with a dash; its description may wrap onto more
    deeply indented lines (which can begin with an option another command owns,
    e.g. "--neighbour-optimism)." in sweep's help), so those are not rows.
    """
    found = set()
    for line in _block(help_text(path), "Options:"):
        if not re.match(r"^ {1,4}-", line):
            continue
        column = re.split(r"\s{2,}", line.strip(), maxsplit=1)[0]
        found.update(o for o in OPTION.findall(column) if not o.endswith("-"))
    return found - IGNORED


def command_paths() -> list[tuple[str, ...]]:
    paths = []

    def walk(path: tuple[str, ...]) -> None:
        for name in subcommands(path):
            paths.append((*path, name))
            walk((*path, name))

    walk(())
    return paths


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def headings(path: Path) -> list[tuple[int, str]]:
    """(level, text) of each Markdown heading outside fenced code."""
    found, fenced = [], False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"^(#{1,6}) (.+?)\s*#*\s*$", line)):
            found.append((len(m.group(1)), m.group(2)))
    return found


def anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    result = set()
    for _, text in headings(path):
        slug = _slug(text)
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        result.add(slug if n == 0 else f"{slug}-{n}")
    return result


def sections(path: Path) -> dict[str, str]:
    """Each heading's text (backticks dropped) -> its body, up to the next heading
    of the same or a higher level."""
    lines = path.read_text(encoding="utf-8").splitlines()
    marks = []
    fenced = False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"^(#{1,6}) (.+?)\s*$", line)):
            marks.append((i, len(m.group(1)), m.group(2).replace("`", "").strip()))
    result = {}
    for k, (i, level, title) in enumerate(marks):
        end = next((j for j, lv, _ in marks[k + 1 :] if lv <= level), len(lines))
        result[title] = "\n".join(lines[i + 1 : end])
    return result


COMMANDS = command_paths()


def test_the_help_lists_the_commands():
    top = [p[0] for p in COMMANDS if len(p) == 1]
    assert {"train", "evaluate", "report", "render", "export", "replay"} <= set(top)
    assert ("reward", "eval") in COMMANDS  # a command group's subcommands are walked


def test_the_help_parser_sees_every_option():
    # Guard the parser itself: train's help wraps, and sweep's descriptions wrap
    # onto lines that start with another command's option.
    assert {"--out", "--resume", "--terrain-curriculum", "--force", "--no-force"} <= long_options(
        ("train",)
    )
    assert "--neighbour-optimism" in long_options(("sweep",))
    assert "--randomize-physics" in long_options(("sweep",))
    assert not any(o.endswith("-") for p in COMMANDS for o in long_options(p))


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_every_command_has_a_section_naming_its_options(path):
    title = "hexagait " + " ".join(path)
    body = sections(CLI_MD).get(title)
    assert body is not None, f"docs/cli.md has no section '## `{title}`'"
    missing = sorted(
        o for o in long_options(path) if not re.search(re.escape(o) + r"(?![a-z0-9-])", body)
    )
    assert not missing, f"docs/cli.md's section {title!r} does not name {missing}"


LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _links(path: Path) -> list[str]:
    text = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)
    return [m.group(1) for m in LINK.finditer(text)]


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_relative_links_resolve(doc):
    broken = []
    for link in _links(doc):
        if re.match(r"^[a-z]+:", link):  # http:, https:, mailto:
            continue
        target, _, anchor = link.partition("#")
        file = (doc.parent / target).resolve() if target else doc
        exists = file.exists()
        if not exists or (anchor and file.suffix == ".md" and anchor not in anchors(file)):
            broken.append(link)
    assert not broken, f"{doc.name}: links that do not resolve: {broken}"


def test_results_contents_lists_every_section():
    results = ROOT / "docs" / "results.md"
    contents = sections(results)["Contents"]
    linked = set(re.findall(r"\]\(#([^)]+)\)", contents))
    wanted = {_slug(text) for level, text in headings(results) if level == 2 and text != "Contents"}
    assert wanted <= linked, sorted(wanted - linked)


def test_readme_opens_with_the_quickstart():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert "## Quickstart" in lines[:15]
    quickstart = sections(ROOT / "README.md")["Quickstart"]
    assert "make run" in quickstart and "make test" in quickstart
