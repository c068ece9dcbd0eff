"""Task functions that fail on purpose (imported by the pool's workers in the tests)."""

import os

from hybridverify.campaign.worker import execute_task


def die_on_index_1(task):
    """Kill the worker process (as a segfault would) on the run of index 1."""
    if task.index == 1:
        os._exit(17)
    return execute_task(task)


def raise_on_index_0(task):
    """An exception outside the run's own error handling."""
    if task.index == 0:
        raise RuntimeError("injected failure")
    return execute_task(task)
