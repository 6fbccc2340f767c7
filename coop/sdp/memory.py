"""Whether this machine can hold an SDP before it is built or solved.

An interior-point solver keeps, for every LMI of size ``s``, a dense block of ``t^2`` entries,
``t = s(s + 1)/2``, in its Newton (KKT) system and again in that system's factor, so its memory
grows as the fourth power of the LMIs' size: the first Theorem 4.2 SDP of two plants of 30
states at kappa = 3 took Clarabel 0.88 GB beside the 0.37 GB of its dense coefficients, and a
design of two plants of 60 states held 13 GB when it was stopped (``benchmarks/sdp_memory.py``
measures it). Past the free memory, numpy raises ``MemoryError``, but Clarabel (Rust) aborts
the process (``memory allocation of 153266560 bytes failed``, signal 6), or the kernel kills
it, without a word. So an SDP whose estimate does not fit is refused before it is solved, with
:class:`~coop.errors.OutOfMemory` naming the problem, the estimate and what is free.

The estimate is of the order, not to the byte: :func:`solver_bytes` is ``12 * sum t^2``
bytes, a constant fitted to what Clarabel took on the first SDP of plants of 10 to 30 states
(its peak over the resident memory before it ran, the conic data's assembly included): 0.85 to
1.05 times the measured, the lower ratios at the smaller sizes, where the fixed overheads
weigh and the :data:`FLOOR` keeps the check away. (The KKT matrix and its factor hold each
block's triangle, ``t^2/2`` entries of 8 bytes each, and the solver a workspace besides.)
"""

from __future__ import annotations

import os
from collections.abc import Sequence

try:
    import resource
except ImportError:  # not on Windows: no address-space limit to read there
    resource = None

from coop.errors import OutOfMemory

__all__ = [
    "ADDRESS_RESERVE",
    "FLOOR",
    "free_bytes",
    "share",
    "solver_bytes",
    "require",
    "require_solve",
]

#: Address space a solve reserves beyond the memory it uses (malloc arenas, threads' stacks):
#: Clarabel's virtual size grew 140 to 200 MB more than its resident memory on the SDPs of
#: ``benchmarks/sdp_memory.py``, which counts only under ``ulimit -v`` (256 MiB).
ADDRESS_RESERVE = 2**28

#: Estimates below this many bytes are not checked: the free memory is not read for the
#: hundreds of small SDPs of a search (64 MiB, far below any machine that runs the rest).
FLOOR = 2**26


#: How many processes solve SDPs at once on the machine's memory (``--workers``; see
#: :func:`share`).
_processes = 1


def share(processes: int) -> None:
    """Hold this process to its share of the machine's available memory: one of ``processes``
    that solve at once (the command line's ``--workers``). Each checks the free memory before
    any of them allocates, so each alone would see all of it, pass, and the ``processes``
    together would take ``processes`` times what is free. The address space ``ulimit -v``
    leaves is each process's own and is not shared.

    Examples
    --------
    >>> from coop.sdp import memory
    >>> memory.share(4)  # in each of 4 workers: a quarter of MemAvailable each
    >>> memory.share(1)  # alone again
    """
    global _processes
    _processes = max(1, int(processes))


def _meminfo_available() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _address_space_left() -> int | None:
    """What ``ulimit -v`` (``RLIMIT_AS``) leaves this process, if it is set, less
    :data:`ADDRESS_RESERVE`."""
    if resource is None:
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return None
    try:
        with open("/proc/self/statm") as f:
            used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return soft
    return max(0, soft - used - ADDRESS_RESERVE)


def free_bytes() -> int | None:
    """Memory this process can still take: its :func:`share` of the system's available memory,
    or less if a limit on the address space (``ulimit -v``, less :data:`ADDRESS_RESERVE`)
    leaves less; ``None`` where neither is known.

    Examples
    --------
    >>> from coop.sdp.memory import free_bytes
    >>> free = free_bytes()
    >>> free is None or free >= 0
    True
    """
    available = _meminfo_available()
    shared = None if available is None else available // _processes
    known = [b for b in (shared, _address_space_left()) if b is not None]
    return min(known) if known else None


def solver_bytes(sizes: Sequence[int]) -> int:
    """Estimated memory [bytes] of an interior-point step on LMIs of these sizes: ``12 * sum
    t^2``, ``t = s(s + 1)/2`` (module docstring: a fitted constant).

    Examples
    --------
    >>> from coop.sdp.memory import solver_bytes
    >>> round(solver_bytes([243]) / 1e9, 1)  # an LMI of size 243: about 11 GB
    10.5
    """
    return sum(12 * (s * (s + 1) // 2) ** 2 for s in sizes)


def _gb(nbytes: int) -> str:
    """``nbytes`` to two significant figures, in MB or GB."""
    if nbytes < 1e8:
        return f"{nbytes / 1e6:.2g} MB"
    return f"{nbytes / 1e9:.2g} GB" if nbytes < 1e10 else f"{nbytes / 1e9:,.0f} GB"


def require(problem: str, nbytes: int, what: str) -> None:
    """Raise :class:`~coop.errors.OutOfMemory` if ``nbytes`` exceed :func:`free_bytes`.

    Parameters
    ----------
    problem : str
        The problem's name, as in its other errors (``"Theorem 4.2, plant 1, pattern Sh"``).
    nbytes : int
        The estimate.
    what : str
        What needs it, in words, with the sizes it grows with.

    Raises
    ------
    OutOfMemory
        The estimate exceeds the free memory. An estimate below :data:`FLOOR`, or one where the
        free memory is not known, is never refused.

    Examples
    --------
    >>> from coop.sdp.memory import require
    >>> require("an example", 10**6, "a small LMI")  # below FLOOR: not checked
    >>> require("an example", 10**15, "an LMI of size 4,000")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.OutOfMemory: an example: needs about 1,000,000 GB of memory for an LMI ... free
    """
    if nbytes < FLOOR:
        return
    free = free_bytes()
    if free is not None and nbytes > free:
        raise OutOfMemory(problem, _gb(nbytes), _gb(free), what)


def require_solve(problem: str, sizes: Sequence[int], solver: str = "the solver") -> None:
    """:func:`require` for an interior-point solve on LMIs of ``sizes`` (:func:`solver_bytes`),
    the one check before :mod:`coop.sdp.lmi` and :mod:`coop.sdp.conic` hand an SDP over.

    Examples
    --------
    >>> from coop.sdp.memory import require_solve
    >>> require_solve("an example", [10, 20])  # a few hundred kB: fits
    """
    require(
        problem,
        solver_bytes(sizes),
        f"{solver}'s Newton system on LMIs of sizes {', '.join(map(str, sizes))} (it grows as "
        "the fourth power of an LMI's size, and an LMI's size with the plants' states)",
    )
