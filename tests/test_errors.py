"""Every coop error crosses a process pool intact (the design's and the Monte Carlo's workers
raise them): an identity of pickling, checked for each class in ``coop.errors.__all__``.

Before the fix, SolverFailure, Infeasible, InputError and ImplausibleModel unpickled by calling
their ``__init__`` with the message alone, a TypeError in the parent process."""

import concurrent.futures
import inspect
import pickle

import pytest

from coop import errors

NAMES = [n for n in errors.__all__ if n != "UnverifiedDesign"]  # that one holds a design


def _example(name):
    cls = getattr(errors, name)
    params = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    return cls(*[f"field {i}" for i in range(len(params))]) if params else cls("message")


def _raise(name):
    raise _example(name)


@pytest.mark.parametrize("name", NAMES)
def test_an_error_unpickles_with_its_message_and_fields(name):
    e = _example(name)
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is type(e) and str(back) == str(e) and back.__dict__ == e.__dict__


def test_an_error_raised_in_a_worker_process_arrives_as_itself():
    with concurrent.futures.ProcessPoolExecutor(1) as pool:
        for name in ("SolverFailure", "Infeasible", "InputError"):
            with pytest.raises(getattr(errors, name), match="field 0"):
                pool.submit(_raise, name).result()
