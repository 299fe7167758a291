"""Fixtures of the CLI tests: run a tool in-process and hold its ending to the contract
of :mod:`epc_ros.cli.common` (exit 0, or one ``PROG: error: ...`` line and exit 2)."""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass

import pytest


@dataclass(frozen=True)
class Outcome:
    """How one run of a tool ended."""

    status: int
    out: str
    err: str


class Cli:
    """Runs ``run(argv)`` of a tool with stdout and stderr captured."""

    def call(self, prog: str, run: Callable[[list[str]], int], argv: Sequence[str],
             allowed: Sequence[int] = (0, 2)) -> Outcome:
        """The outcome of ``run(argv)``, asserted to be one of the contract's endings."""
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            status = run(list(argv))
        res = Outcome(status, out.getvalue(), err.getvalue())
        context = f"{prog} {list(argv)} -> {status}\nstderr: {res.err[-2000:]}"
        assert "Traceback" not in res.err, context
        assert "internal error" not in res.err, context
        assert status in allowed, context
        if status == 2:
            lines = res.err.splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: "), context
        return res


@pytest.fixture(scope="session")
def cli() -> Cli:
    """Run a CLI in-process and check how it ended."""
    return Cli()
