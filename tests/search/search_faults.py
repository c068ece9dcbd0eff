"""Plain task functions for the runner tests (imported by the pool's workers by name)."""

import os
import time


def act(task):
    """``task`` is (what, value): return a row, raise, hang, or kill the worker process."""
    what, value = task
    if what == "raise":
        raise ValueError(f"bad value {value}")
    if what == "hang":
        time.sleep(60.0)
    if what == "exit":
        os._exit(17)                    # as a segfault would: no exception, no row
    return {"outcome": "done", "value": value * 2}
