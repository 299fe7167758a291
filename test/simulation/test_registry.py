"""The solver registry: one compiled solver per kernel family, none for a family not stepped."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from epc_ros.models import M0, M1, M2, Parameters
from epc_ros.models.base import Kernels
from epc_ros.models.deadtime import CommandDelay
from epc_ros.models.input_stage import input_stage
from epc_ros.models.valve_coil import ValveCoils
from epc_ros.simulation import Stepper
from epc_ros.simulation import rosenbrock as rb
from epc_ros.simulation.problems import BALL, LINEAR, Linear


def test_production_runs_hold_no_test_problem():
    """Stepping M1 compiles (or loads) M1's solver alone: the test problems are neither
    imported nor registered, and M0's solver is not built."""
    code = ("import sys, numpy as np\n"
            "from epc_ros.models import M1\n"
            "from epc_ros.simulation import Stepper, rosenbrock as rb\n"
            "Stepper(M1()).advance_to(0.01, np.full(4, 0.5))\n"
            "print(sorted(rb._SOLVERS), 'epc_ros.simulation.problems' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.split("\n")[0] == "['M1'] False"


def test_one_solver_per_family_and_a_taken_name_is_refused():
    """M1 and M2 share one family; a second family under a taken name is refused."""
    assert M1.kernels is M2.kernels and M0.kernels is not M1.kernels
    assert rb.solver_for(M1.kernels) is rb.solver_for(M2.kernels)
    Stepper(Linear(np.array([[-1.0]]), np.zeros(1), np.ones(1))).advance_to(0.1, np.zeros(4))
    assert rb.solver_for(LINEAR).kernels is LINEAR
    with pytest.raises(ValueError, match="'linear'"):
        rb.solver_for(Kernels("linear", rhs=BALL.rhs, jac=BALL.jac))


def test_span_ends_at_the_next_change_unless_it_is_due_within_t_snap_of_the_end():
    cd = CommandDelay([0.002] * 4, [0.010] * 4)
    cd.command(0.0, [1, 0, 0, 0])
    assert cd.span(0.0, 0.005) == 0.002 and cd.effective[0] == 0.0
    assert cd.span(0.002, 0.005) == 0.005 and cd.effective[0] == 1.0
    cd.command(0.003, [0, 0, 0, 0])  # closes at 13 ms
    assert cd.span(0.003, 0.013 + 0.5e-9) == 0.013 + 0.5e-9  # due within T_SNAP of the end: waits
    assert cd.effective[0] == 1.0


def test_input_stage_follows_the_model_and_keeps_pending_commands():
    """No stage without dead-times or coils; a swap keeps the stage and its pending
    changes; a new plain delay starts with the valves where they were commanded."""
    assert input_stage(M1(), None, np.zeros(4)) is None
    slow = M1(Parameters(td_on_sl=0.002))
    stage = input_stage(slow, None, np.array([0.5, 0.0, 0.0, 0.0]))
    assert type(stage) is CommandDelay and stage.effective[0] == 0.5 and stage.commanded[0] == 0.5
    stage.command(0.0, [1.0, 0.0, 0.0, 0.0])
    again = input_stage(M1(Parameters(td_on_sl=0.004)), stage, np.ones(4))
    assert again is stage and again.td_on[0] == 0.004 and again.next_change == 0.002
    coils = input_stage(M1(Parameters(valve_coils=1)), stage, np.ones(4))
    assert isinstance(coils, ValveCoils)
    assert input_stage(M1(Parameters(valve_coils=1)), coils, np.ones(4)) is coils
    assert input_stage(M1(), coils, np.ones(4)) is None
