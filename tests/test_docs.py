"""The documentation in docs/ is the repository's own: docs/interface.md is what
modelDescription/generate.py --docs writes from the variable tables, its used_by
column does not reach the FMUs, the links between the pages resolve, and no tracked
file points at design notes or sources kept outside the repository."""

import importlib.util
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
INTERFACE_PAGE = DOCS / "".join(["interface", ".md"])  # spelled so that the check below does not find this file


def load_generate():
    spec = importlib.util.spec_from_file_location("generate", REPO / "modelDescription" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


generate = load_generate()
sys.path.insert(0, str(REPO / "modelDescription"))
import interface_doc  # noqa: E402  (beside generate.py)


def test_interface_page_is_what_the_generator_writes():
    expected = generate.docs_page()
    actual = INTERFACE_PAGE.read_text()
    assert actual == expected, (
        "docs/interface.md is stale: run `python3 modelDescription/generate.py --docs docs/interface.md` (make docs)"
    )


def test_interface_page_lists_every_variable_of_both_fmus():
    text = INTERFACE_PAGE.read_text()
    for name, (folder, _) in generate.FMUS.items():
        for row in generate.read_table(folder):
            assert f"| `{row['name']}` | {row['vr']} |" in text, (name, row["name"])


def copy_tables(folder, tmp_path, rewrite):
    """the FMU's tables in tmp_path, each line of variables/*.csv through rewrite(line, is_header)"""
    copy = tmp_path / folder.name
    shutil.copytree(folder, copy)
    for path in (copy / "variables").glob("*.csv"):
        lines = path.read_text().splitlines(keepends=True)
        path.write_text("".join(rewrite(line, i == 0) for i, line in enumerate(lines)))
    return copy


def drop_last_field(line):
    return line.rstrip("\n").rsplit(",", 1)[0] + "\n"


@pytest.mark.parametrize("name", sorted(generate.FMUS))
def test_used_by_column_does_not_reach_the_fmu(name, tmp_path):
    """Other used_by values, or no used_by column at all: the same XML, C table and GUID."""
    folder = generate.FMUS[name][0]
    reference = generate.generated(name)
    other = copy_tables(
        folder,
        tmp_path / "other",
        lambda line, header: line if header else drop_last_field(line).rstrip("\n") + ",all\n",
    )
    without = copy_tables(folder, tmp_path / "without", lambda line, header: drop_last_field(line))
    assert generate.generated(name, other) == reference
    assert generate.generated(name, without) == reference


@pytest.mark.parametrize(
    "bad, message",
    [
        ("", "empty"),
        ("dlpm when bit_rock_law=rgdx", "rgdx is not one of"),
        ("dlmp", "'all' or models"),
        ("fe when no_such_variable=1", "no variable no_such_variable"),
        ("fe when pipe_length=long", "enumeration or Boolean"),
    ],
)
def test_used_by_is_checked_against_the_tables(bad, message, tmp_path):
    folder = generate.FMUS["Drillstring"][0]
    first = {"done": False}

    def rewrite(line, header):
        if header or first["done"]:
            return line
        first["done"] = True
        return drop_last_field(line).rstrip("\n") + f",{bad}\n"

    copy = copy_tables(folder, tmp_path, rewrite)
    with pytest.raises(SystemExit, match=message):
        interface_doc.page([("Drillstring", copy, generate.read_table(copy), generate.read_types(copy))])


def test_links_between_the_pages_resolve():
    broken = []
    for page in DOCS.rglob("*.md"):
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if "://" in target:
                continue
            if not (page.parent / target).exists():
                broken.append(f"{page.relative_to(REPO)}: {target}")
    assert not broken, broken


# Written so that this file does not match itself.
OUTSIDE = [
    (re.compile(r"physics\.md"), "the design notes' physics page (now docs/theory/)"),
    (re.compile(r"seeds[/]"), "the seed sources (cite them by author, year and title: docs/theory/)"),
    (re.compile(r"\.\.[/]shared|/work[/]shared|shared[/](design|seeds)"), "the shared folder"),
]
INTERFACE = re.compile(r"(?<!docs/)\binterface\.md")  # the design notes' interface page; docs/interface.md is ours


def outside_references(paths):
    found = []
    for rel in paths:
        path = REPO / rel
        if not path.is_file():
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), start=1):
            hits = [what for pattern, what in OUTSIDE if pattern.search(line)]
            # inside docs/, the interface page is the one beside it
            if not rel.startswith("docs/") and INTERFACE.search(line):
                hits.append("the design notes' interface page (now docs/interface.md)")
            found += [f"{rel}:{number}: {what}: {line.strip()[:120]}" for what in hits]
    return found


def tracked_files():
    out = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return out.stdout.splitlines()


def test_no_tracked_file_points_outside_the_repository():
    found = outside_references(f for f in tracked_files() if not f.startswith("fmu-src/"))
    assert not found, "\n".join(found)


def test_no_c_source_points_outside_the_repository():
    found = outside_references(f for f in tracked_files() if f.startswith("fmu-src/"))
    assert not found, "\n".join(found)
