"""The z3 wrapper every query goes through: a Ctrl-C that z3 takes while it solves is the user's interrupt."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time

import pytest

# Pigeonhole (13 pigeons, 12 holes): unsatisfiable, and minutes of work for a SAT solver, so the check is still
# running when the interrupt arrives.
HARD_CHECK = textwrap.dedent(
    """
    import sys
    import z3
    from planlearn.gait.planning.solvers import check

    n = 12
    p = [[z3.Bool(f"p{i}_{j}") for j in range(n)] for i in range(n + 1)]
    s = z3.Solver()
    for i in range(n + 1):
        s.add(z3.Or(p[i]))
    for j in range(n):
        for a in range(n + 1):
            for b in range(a + 1, n + 1):
                s.add(z3.Or(z3.Not(p[a][j]), z3.Not(p[b][j])))
    print("solving", flush=True)
    try:
        print(check(s))
    except KeyboardInterrupt:
        sys.exit(3)
    """
)


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="POSIX signals")
def test_a_ctrl_c_during_a_check_is_a_keyboard_interrupt() -> None:
    proc = subprocess.Popen([sys.executable, "-c", HARD_CHECK], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "solving"
    time.sleep(1.0)  # well inside check(): a signal before it would be an ordinary KeyboardInterrupt
    proc.send_signal(signal.SIGINT)  # z3 answers "unknown" (interrupted): was a PlanlearnError, a traceback
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 3, out
