"""coop: a reproducible companion to A. M. Flores Alvarez (2019), *H2 Cooperative Control of
Dynamical Systems Based on a Time-Varying Lyapunov Function*.

The public API, for your own plants (every name below is documented with the thesis's equation
numbers)::

    import control, coop
    p1 = coop.Plant.from_statespace(control.ss(A, B, C, D), H=H, name="p1")
    net = coop.network([p1, p2], h=0.2)            # cost-preserving sampling, eqs. (4.8)-(4.12)
    d = coop.design(net, kappa=range(2, 7))        # Theorem 4.2, eq. (4.28), certified
    d.sequence, d.gains, d.guaranteed_cost, d.certificate.verified
    d.to_dict(), d.to_frame()
    c = coop.compare(net, kappa=4)                 # six schedulers side by side (chapter 7)
    loss = coop.loss_study(c, p=0.1, trials=1000)  # packet loss: exact where periodic, Monte Carlo

Beyond the thesis: ``coop.design(..., cost="average")`` (the mean over the phases),
``robust=True`` (one gain for every vertex of ``Plant.vertices``), and discrete-time plants
(``coop.plant(..., discrete=True)`` or a discrete ``control.StateSpace``).

Chapter 2 (switched systems): :func:`switched_system`, :func:`corollary_2_1_search`,
:func:`theorem_2_2_grid`; H2 norms: :func:`h2_norm` (a ``control.StateSpace`` or matrices).
Sequences are 0-based in Python and 1-based in the thesis, the CLI and the book
(:func:`one_based`). Errors: :class:`InputError` names the bad field; :class:`Infeasible` and
:class:`SolverFailure` are never silent; a design whose certificate fails raises
:class:`UnverifiedDesign` (holding it) instead of being returned.
"""

import os as _os
import signal as _signal
import sys as _sys

_argv = list(getattr(_sys, "orig_argv", _sys.argv))
if ("-m" in _argv[:-1] and _argv[_argv.index("-m") + 1] == "coop") or (
    _sys.argv and _os.path.basename(_sys.argv[0]) == "coop"
):
    # Started as the command line (``python -m coop`` or ``coop``): an interrupt while the
    # libraries load ends it in one line; coop.cli.main restores Python's own handler.
    def _interrupted_while_loading(signum, frame):
        print("coop: interrupted before any result was found", file=_sys.stderr)
        _os._exit(130)

    _signal.signal(_signal.SIGINT, _interrupted_while_loading)

from coop.errors import (  # noqa: E402  (after the load-time interrupt handler)
    CoopError,
    Infeasible,
    InputError,
    NotStableError,
    SolverFailure,
    UnverifiedDesign,
)

# The rest of the API loads on first use (PEP 562), so that ``import coop``, ``coop --help`` and
# spec validation do not import the solver stack (cvxpy takes most of a second and a half).
_LAZY = {
    "exercises": ("coop.exercises", None),
    "Network": ("coop.cooperative.model", "Network"),
    "Plant": ("coop.cooperative.model", "Plant"),
    "network": ("coop.cooperative.model", "network"),
    "plant": ("coop.cooperative.model", "plant"),
    "loss_study": ("coop.cooperative.packet_loss", "loss_study"),
    "compare": ("coop.cooperative.schedulers", "compare"),
    "Certification": ("coop.cooperative.search", "Certification"),
    "Design": ("coop.cooperative.search", "Design"),
    "certify": ("coop.cooperative.search", "certify"),
    "design": ("coop.cooperative.search", "design"),
    "h2_norm": ("coop.h2", "h2_norm"),
    "h2_squared_gramian": ("coop.h2", "h2_squared_gramian"),
    "one_based": ("coop.sequences", "one_based"),
    "theorem_2_2_grid": ("coop.switched.metzler", "theorem_2_2_grid"),
    "corollary_2_1_search": ("coop.switched.best_sequence", "corollary_2_1_search"),
    "switched_system": ("coop.switched.system", "switched_system"),
    # the types a user receives, and the readers of the command line's spec files
    "Comparison": ("coop.cooperative.schedulers", "Comparison"),
    "LossStudy": ("coop.cooperative.packet_loss", "LossStudy"),
    "NetworkAnalysis": ("coop.cooperative.analysis", "NetworkAnalysis"),
    "SampledPlant": ("coop.cooperative.model", "SampledPlant"),
    "SwitchedSearchResult": ("coop.switched.best_sequence", "SwitchedSearchResult"),
    "SwitchedSystem": ("coop.switched.system", "SwitchedSystem"),
    "corollary_4_1": ("coop.cooperative.analysis", "corollary_4_1"),
    "load_network": ("coop.spec", "load_network"),
    "load_switched": ("coop.spec", "load_switched"),
}


def __getattr__(name):
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'coop' has no attribute {name!r}") from None
    import importlib

    value = importlib.import_module(module)
    if attr is not None:
        value = getattr(value, attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"

__all__ = [
    "Certification",
    "CoopError",
    "Design",
    "Infeasible",
    "InputError",
    "Network",
    "NotStableError",
    "Plant",
    "SolverFailure",
    "certify",
    "compare",
    "corollary_2_1_search",
    "design",
    "h2_norm",
    "h2_squared_gramian",
    "loss_study",
    "network",
    "one_based",
    "plant",
    "switched_system",
    "theorem_2_2_grid",
    "UnverifiedDesign",
    "Comparison",
    "LossStudy",
    "NetworkAnalysis",
    "SampledPlant",
    "SwitchedSearchResult",
    "SwitchedSystem",
    "corollary_4_1",
    "load_network",
    "load_switched",
]
