"""Linters as tests, as ROS 2 packages run theirs: ruff (ruff.toml) and mypy (setup.cfg [mypy],
on epc_ros/) report nothing, and each configuration does catch a planted fault."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, input=stdin, capture_output=True,
                          text=True, timeout=600)


def test_ruff_reports_nothing():
    """`ruff check .` over the package, the tests and the benchmarks is clean."""
    res = _run("ruff", "check", "--no-cache", ".")
    assert res.returncode == 0, res.stdout + res.stderr


def test_ruff_configuration_catches_a_fault():
    """The project's rule set flags an unused import and a line over 120 characters."""
    source = "import os\n\nx = '" + "a" * 120 + "'\n"
    res = _run("ruff", "check", "--no-cache", "--stdin-filename", "epc_ros/planted.py", "-", stdin=source)
    assert res.returncode == 1 and "F401" in res.stdout and "E501" in res.stdout, res.stdout + res.stderr


def test_mypy_reports_nothing():
    """`mypy` (files and strictness from setup.cfg) finds no type error in epc_ros/."""
    res = _run("mypy")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "no issues found" in res.stdout


def test_mypy_configuration_catches_a_fault(tmp_path):
    """With the project's settings, a wrong argument type in an unannotated function is an error
    (check_untyped_defs)."""
    planted = tmp_path / "planted.py"
    planted.write_text("import math\n\n\ndef f():\n    return math.sqrt('4')\n")
    res = _run("mypy", "--no-incremental", str(planted))
    assert res.returncode == 1 and "arg-type" in res.stdout, res.stdout + res.stderr


def _anchors(markdown: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation but '-' and '_' dropped, spaces as '-'."""
    import re
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-")
            for h in re.findall(r"^#+ (.*)$", re.sub(r"```.*?```", "", markdown, flags=re.S), flags=re.M)}


def test_markdown_links_resolve():
    """Every relative link in README.md and docs/*.md names a file that exists and, with
    '#anchor', a heading of that file."""
    import re
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken = []
    for page in pages:
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if not dest.exists():
                broken.append(f"{page.name}: {target} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest.read_text()):
                broken.append(f"{page.name}: {target} (no such heading)")
    assert not broken, "\n".join(broken)
