"""Task functions that fail on purpose (imported by the pool's workers in the tests)."""

import os
import time

from hybridverify.check.run_task import run_task

#: names a file; while it does not exist, :func:`hold_all_but_index_0` holds the runs
GATE_ENV = "HYBRIDVERIFY_TEST_GATE"
GATE_WAIT_S = 60.0


def die_on_index_1(task):
    """Kill the worker process (as a segfault would) on the run of index 1."""
    if task.index == 1:
        os._exit(17)
    return run_task(task)


def raise_on_index_0(task):
    """An exception outside the run's own error handling."""
    if task.index == 0:
        raise RuntimeError("injected failure")
    return run_task(task)


def hold_all_but_index_0(task):
    """Run index 0 at once; hold every other run until the file named by $HYBRIDVERIFY_TEST_GATE
    exists, so a campaign is still running when its first row is written.  A run released by
    the file returns at once without running (nobody records it any more: the file is the
    interrupted campaign's summary); one held GATE_WAIT_S without it runs normally."""
    gate = os.environ.get(GATE_ENV)
    if gate and task.index != 0:
        deadline = time.monotonic() + GATE_WAIT_S
        while time.monotonic() < deadline:
            if os.path.exists(gate):
                return {"outcome": "crashed", "error": "released by the test gate, not run"}
            time.sleep(0.05)
    return run_task(task)


def gated_cli(argv):
    """`hybridverify ARGV...` (the real CLI) with the campaign runs going through
    :func:`hold_all_but_index_0`."""
    from hybridverify.campaign import engine
    from hybridverify.cli.main import main
    engine.run_task = hold_all_but_index_0
    return main(argv)
