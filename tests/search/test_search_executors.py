"""Executors: a bad choice and a missing Dask are one-line input errors."""

import pytest

from hybridverify.errors import InputError
from hybridverify.search.executors import check_executor, open_executor


def test_dask_missing_is_an_input_error(monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "distributed", None)     # as if not installed
    with pytest.raises(InputError, match=r"pip install"):
        open_executor("dask", 1)


def test_unknown_executor_and_a_scheduler_without_dask():
    with pytest.raises(InputError, match=r"did you mean `dask`"):
        check_executor("dsk")
    with pytest.raises(InputError, match="--scheduler needs --executor dask"):
        check_executor("local", "tcp://x:8786")
