"""The executor interface: serial, process pool and Ray give the same results for the same seeded jobs."""

from __future__ import annotations

import math
import os
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest

from planlearn.parallel import (
    ExecutorSpec,
    ProcessExecutor,
    RayExecutor,
    SerialExecutor,
    make_executor,
    ray_available,
    start_method,
    use_executor,
)


def test_make_executor_keeps_its_old_signature_and_takes_a_kind() -> None:
    assert isinstance(make_executor(1), SerialExecutor)
    assert isinstance(make_executor(2), ProcessExecutor) and make_executor(2).workers == 2
    assert isinstance(make_executor(4, kind="serial"), SerialExecutor)
    ray_ex = make_executor(3, kind="ray", address="auto")
    assert isinstance(ray_ex, RayExecutor) and (ray_ex.address, ray_ex.workers) == ("auto", 3)  # nothing started
    with pytest.raises(ValueError, match="unknown executor"):
        make_executor(2, kind="dask")
    with pytest.raises(ValueError, match="needs --executor ray"):
        make_executor(2, kind="process", address="auto")


def test_use_executor_sets_the_default_for_a_block() -> None:
    with use_executor(ExecutorSpec("ray", "ray://head:10001")):
        ex = make_executor(2)
        assert isinstance(ex, RayExecutor) and ex.address == "ray://head:10001"
        assert isinstance(make_executor(2, kind="process"), ProcessExecutor)  # an explicit kind wins
    assert isinstance(make_executor(2), ProcessExecutor)


def test_serial_and_process_pool_agree() -> None:
    args = [1.0, 4.0, 9.0, 16.0]
    serial = dict(SerialExecutor().map_unordered(math.sqrt, args))
    pooled = dict(ProcessExecutor(2).map_unordered(math.sqrt, args))
    assert serial == pooled == {a: math.sqrt(a) for a in args}


def test_the_pool_does_not_fork_a_process_running_ray(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delitem(sys.modules, "ray", raising=False)
    assert start_method() == "fork"
    monkeypatch.setitem(sys.modules, "ray", SimpleNamespace(is_initialized=lambda: False))
    assert start_method() == "fork", "Ray imported but not started: forking is safe"
    monkeypatch.setitem(sys.modules, "ray", SimpleNamespace(is_initialized=lambda: True))
    assert start_method() == "forkserver"
    args = [1.0, 4.0, 9.0]
    assert dict(ProcessExecutor(2).map_unordered(math.sqrt, args)) == {a: math.sqrt(a) for a in args}


@pytest.mark.slow
@pytest.mark.skipif(not ray_available(), reason="ray is not installed (pip install 'planlearn[ray]')")
def test_gait_experiment_and_dataset_on_local_ray_equal_the_process_pool(tmp_path) -> None:
    """One test, so that one local Ray instance serves every check (starting one costs a few seconds)."""
    import ray

    from planlearn.gait.learning.config import GaitConfig
    from planlearn.gait.learning.experiment import Experiment, run_experiment
    from planlearn.gait.learning.hillclimb import HillClimbConfig
    from planlearn.gait.learning.problem import problem

    config = GaitConfig(time_limit_s=6.0, hill=HillClimbConfig(max_trials=2))
    solved = problem(config)  # planned once: every attempt, in the pool or on Ray, is given it

    def records(out: Experiment) -> list[dict]:
        return [{k: v for k, v in a.to_record().items() if k != "wall_time_s"} for a in out.attempts]

    pooled = run_experiment(2, seed=4, config=config, workers=2, progress=False, gait_problem=solved)
    # The process pool's runs come before Ray starts: a fork of a process running Ray's threads can crash the child
    # (a segfault in a forked worker, seen once in a fresh-clone run).
    from planlearn.terrain.cloning.instruct import instruct
    from planlearn.terrain.control.instructor import InstructorConfig
    from planlearn.terrain.world.sources import sources_from_seeds

    fields, search = sources_from_seeds(2, seed=0), InstructorConfig(budget=30)
    instruct(fields, tmp_path / "pool.csv", search, workers=2, progress=False)
    # One Ray CPU, the same attempts as the pool's: each is given the problem solved above, so no Ray worker plans.
    with RayExecutor(None, workers=1) as rex:  # held open: the experiment below joins this session
        assert ray.is_initialized()
        with use_executor(ExecutorSpec("ray")):
            on_ray = run_experiment(2, seed=4, config=config, workers=2, progress=False, gait_problem=solved)
        assert ray.is_initialized(), "an executor that joined a running session must not shut it down"
        assert records(on_ray) == records(pooled)
        assert any(d > 0 for r in records(pooled) for d in r["distances_m"])  # not trivially equal zeros
        # dataset generation: the same example rows (appended in finishing order, so compared as sets of lines)
        with use_executor(ExecutorSpec("ray")):
            instruct(fields, tmp_path / "ray.csv", search, workers=2, progress=False)
        pool_rows, ray_rows = ((tmp_path / f).read_text().splitlines() for f in ("pool.csv", "ray.csv"))
        assert len(pool_rows) > 3 and sorted(pool_rows) == sorted(ray_rows)
        # results come back as they finish, each with its argument; a failing job raises its own error
        assert dict(rex.map_unordered(math.sqrt, [4.0, 9.0])) == {4.0: 2.0, 9.0: 3.0}
        with pytest.raises(ValueError, match="math domain error"):
            list(rex.map_unordered(math.sqrt, [1.0, -1.0]))
    assert not ray.is_initialized(), "the executor shuts down the instance it started"


# ---- an existing cluster (`ray start --head`), joined with --address ---------------------------------------------
RAY_BIN = Path(sys.executable).with_name("ray")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def ray_head() -> Iterator[tuple[str, dict[str, str], Path]]:
    """A one-node cluster started as a user would (`ray start --head`): its address, the client environment and
    the head's temp dir.

    Stopped by its own process id, not `ray stop`: that kills every Ray process of the machine, including the local
    instance another test worker may be running at the same time. `--block` keeps `ray start` in the foreground,
    and on SIGTERM it stops exactly the processes it started (their reaper catches the rest if it is killed).
    """
    if not ray_available() or not RAY_BIN.exists():
        pytest.skip(f"needs ray and its `ray` executable beside {sys.executable} (pip install 'planlearn[ray]')")
    port = _free_port()
    # Own temp dir: nothing is left in /tmp/ray for `--address auto` to find. Short: Ray's socket paths inside it
    # must stay under the 107-character limit of Unix sockets, which pytest's tmp_path can exceed.
    temp = tempfile.mkdtemp(prefix="plray")
    # Its own token, so nothing depends on ~/.ray/auth_token; a client joining a cluster needs RAY_AUTH_MODE=token
    # explicitly (Ray 2.60 turns it on by default only for the processes that start a cluster).
    env = {**os.environ, "RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": secrets.token_hex(32)}
    log_path = Path(temp) / "head.log"
    with log_path.open("w") as log:
        head = subprocess.Popen(
            [str(RAY_BIN), "start", "--head", "--port", str(port), "--num-cpus", "2", "--block",
             "--include-dashboard=false", "--disable-usage-stats", "--temp-dir", temp],
            env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while "block forever" not in log_path.read_text():
            assert head.poll() is None, f"ray start --head exited with {head.returncode}:\n{log_path.read_text()}"
            assert time.monotonic() < deadline, f"the head did not come up in 60 s:\n{log_path.read_text()}"
            time.sleep(0.2)
        yield f"127.0.0.1:{port}", env, Path(temp)
    finally:
        head.terminate()
        try:
            head.wait(timeout=45)  # it drains for up to 30 s
        except subprocess.TimeoutExpired:
            head.kill()
            head.wait(timeout=15)
        shutil.rmtree(temp, ignore_errors=True)


@pytest.mark.slow
def test_instruct_on_an_existing_cluster_equals_the_process_pool(ray_head, tmp_path) -> None:
    from planlearn.cli.main import main

    address, env, head_dir = ray_head
    argv = ["terrain", "instruct", "--count", "2", "--seed", "0", "--budget", "30", "--quiet"]
    on_ray = subprocess.run(  # another process, as a user submits: the test's own Ray state stays untouched
        [sys.executable, "-m", "planlearn", *argv, "--out", str(tmp_path / "ray.csv"), "--executor", "ray",
         "--address", address],
        env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert on_ray.returncode == 0, on_ray.stderr[-3000:]
    assert "2 fields searched" in on_ray.stdout
    assert main([*argv, "--out", str(tmp_path / "pool.csv"), "--workers", "2"]) == 0
    pool_rows, ray_rows = ((tmp_path / f).read_text().splitlines() for f in ("pool.csv", "ray.csv"))
    assert len(pool_rows) > 3 and sorted(pool_rows) == sorted(ray_rows)  # rows arrive in finishing order
    # the command joined this head (a private local instance would have logged its driver elsewhere)
    assert list(head_dir.glob("session_*/logs/python-core-driver-*.log")), "no driver joined the head"
