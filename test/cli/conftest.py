"""Fixtures of the CLI tests: run a tool in-process and hold its ending to the contract
of :mod:`epc_ros.cli.common` (exit 0, or one ``PROG: error: ...`` line and exit 2)."""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from pathlib import Path

import pytest

from epc_ros.cli import sim
from epc_ros.io.trace_bag import write_trace_bag
from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule, simulate
from epc_ros.trace import Trace

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"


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


@pytest.fixture(scope="session")
def small_trace(tmp_path_factory) -> tuple[Path, Path, Trace]:
    """The first 0.3 s of the reference cycle (M2, 5 ms samples): as epc-sim's trace CSV, as a
    bag, and the trace itself."""
    root = tmp_path_factory.mktemp("traces")
    tr = simulate(make_model("M2"), DutySchedule.from_csv(DUTY), 0.3, dt_out=5e-3)
    csv_path = root / "ref.csv"
    assert sim.run(["--model", "M2", "--duty", str(DUTY), "--t-end", "0.3", "--dt-out", "5e-3",
                    "--out", str(csv_path)]) == 0
    return csv_path, write_trace_bag(root / "bag", tr), tr
