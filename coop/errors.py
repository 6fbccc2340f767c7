"""Exceptions raised by ``coop``.

Every error names the offending argument or field, so a command-line user
or a notebook reader sees *what* was wrong and *what was expected*, never a
silent ``inf``, ``NaN`` or ``None``.
"""

from __future__ import annotations

__all__ = [
    "CoopError",
    "InputError",
    "NotStableError",
    "SolverFailure",
    "Infeasible",
    "ImplausibleModel",
    "NumericalError",
    "OutOfMemory",
    "UnverifiedDesign",
]


class CoopError(Exception):
    """Base class of every error raised deliberately by ``coop``.

    Examples
    --------
    >>> import coop
    >>> try:
    ...     coop.network([], h=0.1)
    ... except coop.CoopError as exc:
    ...     print(type(exc).__name__, exc.field)
    InputError plants

    Every one crosses a process pool intact (raised in a worker, it unpickles in the parent with
    its message and attributes):

    >>> import pickle
    >>> e = pickle.loads(pickle.dumps(coop.SolverFailure("Theorem 4.2", "AlmostSolved")))
    >>> str(e), e.status
    ("Theorem 4.2: solver returned status 'AlmostSolved'", 'AlmostSolved')
    """

    def __reduce__(self):
        # the subclasses' __init__ take their fields, not the message, so the default (calling
        # the class with self.args) fails: rebuild from the message and the fields instead
        return (_rebuilt, (type(self), self.args, self.__dict__))


def _rebuilt(cls, args, fields):
    """A :class:`CoopError` unpickled: its message (``args``) and its fields, without calling
    the subclass's ``__init__``."""
    exc = cls.__new__(cls)
    Exception.__init__(exc, *args)
    exc.__dict__.update(fields)
    return exc


class InputError(CoopError, ValueError):
    """An argument has the wrong shape, type or value.

    Parameters
    ----------
    field : str
        Name of the offending argument or spec field (for example ``"A"``,
        ``"subsystems[1].C"`` or ``"h"``).
    expected : str
        What was expected, in words.
    got : str, optional
        What was received, if it helps.

    Examples
    --------
    >>> import coop
    >>> str(coop.InputError("h", "a number > 0", "-1"))
    'h: expected a number > 0, got -1'
    """

    def __init__(self, field: str, expected: str, got: str | None = None):
        self.field = field
        self.expected = expected
        self.got = got
        msg = f"{field}: expected {expected}"
        if got is not None:
            msg += f", got {got}"
        super().__init__(msg)


class NotStableError(InputError):
    """A system that must be asymptotically stable is not.

    Examples
    --------
    >>> import coop
    >>> try:
    ...     coop.h2_norm([[1.0]], [[1.0]], [[1.0]])
    ... except coop.NotStableError as exc:
    ...     print(exc.field)
    A
    """


class SolverFailure(CoopError, RuntimeError):
    """The SDP solver did not return a trustworthy optimum.

    Raised for solver exceptions, numerical errors and *inaccurate* statuses,
    which are never accepted as results.

    Examples
    --------
    >>> import coop
    >>> str(coop.SolverFailure("Theorem 4.2, plant 1", "solved_inaccurate"))
    "Theorem 4.2, plant 1: solver returned status 'solved_inaccurate'"
    """

    def __init__(self, problem: str, status: str, detail: str = ""):
        self.problem = problem
        self.status = status
        msg = f"{problem}: solver returned status '{status}'"
        if detail:
            msg += f" ({detail})"
        super().__init__(msg)


class Infeasible(CoopError):
    """An LMI problem is infeasible (certified by the solver or by an exact
    argument, which is stated in ``reason``).

    Examples
    --------
    >>> import coop
    >>> from coop.switched.time_varying import corollary_2_1
    >>> s = coop.switched_system([[[1.2]]], [[[0.1]]], [[1.0]])   # one unstable subsystem
    >>> try:
    ...     corollary_2_1(s, [0])
    ... except coop.Infeasible as exc:
    ...     print(exc.problem)
    Corollary 2.1, sequence (1)
    """

    def __init__(self, problem: str, reason: str):
        self.problem = problem
        self.reason = reason
        super().__init__(f"{problem}: infeasible ({reason})")


class ImplausibleModel(CoopError):
    """An identification returned a physically impossible parameter, or a model that does not
    explain its logs. The message names the parameter (or the log) and the likely cause (units,
    the sign of ``g``, a wrong column), so the result is never printed as if it were a model.

    Examples
    --------
    >>> from coop.errors import ImplausibleModel
    >>> str(ImplausibleModel("Jp", "-2.1e-3 kg m^2", "check the sign of g"))
    'Jp came out -2.1e-3 kg m^2: check the sign of g'
    """

    def __init__(self, what: str, value: str, cause: str):
        self.what = what
        self.value = value
        self.cause = cause
        super().__init__(f"{what} came out {value}: {cause}")


class NumericalError(CoopError):
    """A computation overflowed, met a singular matrix or did not converge (the input was valid,
    but the numbers it leads to are not representable or not computable).

    Examples
    --------
    >>> import pickle
    >>> from coop.errors import NumericalError
    >>> e = NumericalError("periodic LQR", "the cost overflowed")
    >>> str(pickle.loads(pickle.dumps(e)))  # it crosses a process pool intact
    'periodic LQR: the cost overflowed'
    """

    def __init__(self, what: str, detail: str):
        self.what = what
        self.detail = detail
        super().__init__(f"{what}: {detail}")


class OutOfMemory(CoopError):
    """A problem needs more memory than this machine has free: refused before it is built or
    solved (:mod:`coop.sdp.memory`), so the process is not aborted or killed without a word.

    Examples
    --------
    >>> from coop.errors import OutOfMemory
    >>> e = OutOfMemory("Theorem 4.2, p0", "19 GB", "10 GB", "an LMI of size 243")
    >>> str(e)
    'Theorem 4.2, p0: needs about 19 GB of memory for an LMI of size 243, more than the 10 GB free'
    """

    def __init__(self, problem: str, needed: str, free: str, what: str):
        self.problem = problem
        self.needed = needed
        self.free = free
        self.what = what
        super().__init__(
            f"{problem}: needs about {needed} of memory for {what}, more than the {free} free"
        )


class UnverifiedDesign(CoopError):
    """A design whose certificate did not verify (:class:`coop.Certification`): it is not
    returned as a design. ``design`` holds it for inspection; the message names the failing
    checks and the worst item.

    Examples
    --------
    >>> import coop
    >>> issubclass(coop.UnverifiedDesign, coop.CoopError)   # caught like every coop error
    True
    """

    def __init__(self, design, failing: str, worst: str):
        self.design = design
        self.failing = failing
        self.worst = worst
        super().__init__(
            f"the design's certificate did not verify ({failing}; worst item {worst}): "
            "its gains are not returned as a design"
        )
