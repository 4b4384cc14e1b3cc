"""Ctrl-C always ends a command: an interrupt that a destructor swallows is raised again, and one that ctypes turns
into another error still counts as an interrupt."""

from __future__ import annotations

import gc
import os
import signal
import subprocess
import sys
import time

import pytest

from planlearn.interrupts import Interrupts

pytestmark = pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="POSIX signals and interval timers")


class _InterruptedWhileFreed:
    """Sends SIGINT to this process from its destructor, as a Ctrl-C landing in z3's ``__del__`` would."""

    def __del__(self) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # bytecodes run here, so the handler's KeyboardInterrupt is raised (and lost) here
            pass


def test_an_interrupt_lost_in_a_destructor_is_raised_again(monkeypatch: pytest.MonkeyPatch) -> None:
    lost: list[object] = []
    monkeypatch.setattr(sys, "unraisablehook", lost.append)  # where Python reports what a destructor raised
    # the handler before: Python's default in a fresh process, but an earlier test in the same worker may have left
    # another (SIG_IGN was seen under pytest-xdist), and restoring *that* is what Interrupts promises
    before = signal.getsignal(signal.SIGINT)
    with Interrupts() as interrupts, pytest.raises(KeyboardInterrupt):
        obj = _InterruptedWhileFreed()
        del obj  # the interrupt is "ignored" inside __del__ ...
        gc.collect()
        assert interrupts.pending and lost, "the first KeyboardInterrupt was lost in the destructor"
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:  # ... and raised again by the repeat within 0.1 s
            pass
    assert signal.getsignal(signal.SIGINT) == before, "the previous handler is back"


def test_the_repeat_stops_once_the_command_has_seen_the_interrupt() -> None:
    with Interrupts() as interrupts:
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1)
        except KeyboardInterrupt:
            interrupts.seen()
        time.sleep(0.3)  # no second KeyboardInterrupt arrives


@pytest.mark.slow
def test_ctrl_c_during_planning_exits_130() -> None:
    for delay_s in (1.5, 2.5):  # during imports (C extensions), the loop search or the solving (z3)
        proc = subprocess.Popen([sys.executable, "-m", "planlearn", "gait", "plan"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)  # fmt: skip
        time.sleep(delay_s)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        # 0: it had finished. -SIGINT: Python ends a process with SIGINT itself (a shell shows 130 for both) when the
        # interrupt landed in code a C extension ran through PyRun_* (MuJoCo's import), after our message and cleanup
        assert proc.returncode in (130, -signal.SIGINT, 0), err
        if proc.returncode != 0:
            assert "planlearn: interrupted" in err and "this is a bug" not in err, err


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT])
def test_the_other_ending_signals_interrupt_naming_themselves(sig: int) -> None:
    from planlearn.errors import Interrupted, exit_code, interruption

    before = signal.getsignal(sig)
    with Interrupts() as interrupts:
        with pytest.raises(Interrupted) as info:
            os.kill(os.getpid(), sig)
            time.sleep(1)
        interrupts.seen()
    assert info.value.signum == sig == interrupts.signum and isinstance(info.value, KeyboardInterrupt)
    assert exit_code(info.value) == 128 + sig and interruption(info.value) == signal.Signals(sig).name
    assert signal.getsignal(sig) == before


def test_a_plain_keyboard_interrupt_is_ctrl_c() -> None:
    from planlearn.errors import exit_code, interruption

    assert interruption(KeyboardInterrupt()) == "Ctrl-C" and exit_code(KeyboardInterrupt()) == 130


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_during_planning_exit_128_plus_the_signal(sig: int) -> None:
    proc = subprocess.Popen([sys.executable, "-m", "planlearn", "gait", "plan"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    time.sleep(2.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    # 0: it had finished; -sig: it landed in code a C extension ran through PyRun_* (see the Ctrl-C test)
    assert proc.returncode in (128 + sig, -sig, 0), err
    if proc.returncode == 128 + sig:
        assert f"planlearn: interrupted ({signal.Signals(sig).name})" in err and "this is a bug" not in err, err
