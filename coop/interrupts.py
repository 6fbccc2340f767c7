"""Ctrl-C as one ``KeyboardInterrupt`` that reaches the command, wherever it lands.

Python's own handler raises ``KeyboardInterrupt`` at whatever bytecode runs when SIGINT arrives,
and two places in the import machinery turn that into something else:

- inside an extension module's initialisation, pybind11 catches it and raises
  ``ImportError('initialization failed')`` instead (seen with matplotlib's ``_backend_agg``,
  whose initialisation imports numpy), and a ``try: import ... except ImportError`` above it
  then loses the interrupt;
- inside a weak-reference callback of the import locks it is "ignored": printed as a traceback
  on stderr and dropped (seen in CI, 0.3 s into a design with ``--workers 2``).

:func:`install` sets a handler that raises at once everywhere else, but waits until an extension
module has finished initialising or the import machinery's own code has returned, and then
raises at the next bytecode of the command's code (``_thread.interrupt_main``, retried every
``RETRY`` seconds). An interrupt that is still swallowed in some ``__del__`` or callback is sent
again the same way instead of being printed.

Worker processes (``--workers``) are the command's, not the user's: :func:`held` keeps Ctrl-C
waiting while they are forked, so that none is started without being recorded for termination,
and :func:`worker_start` makes each ignore Ctrl-C (the command ends them) and leave when the
command's process is gone, however it ended (an orphan would hold its memory and the command's
output pipes for ever).
"""

import _imp
import _thread
import contextlib
import os
import signal
import sys
import threading
import time

__all__ = [
    "NOTHING_FOUND",
    "caused_by_interrupt",
    "finish",
    "held",
    "install",
    "restore",
    "worker_start",
]

#: The one line of a command interrupted before it found anything (exit status 130).
NOTHING_FOUND = "coop: interrupted before any result was found"
RETRY = 0.01  # s between attempts to deliver a deferred interrupt
ORPHAN_CHECK = 0.2  # s between a worker's checks that the command's process is still there
_IMPORT_CODE = ("<frozen importlib._bootstrap>", "<frozen importlib._bootstrap_external>")
_EXTENSION_INIT = (_imp.create_dynamic, _imp.exec_dynamic)
_finished = [False]  # set by :func:`finish`: the result is out, and Ctrl-C changes nothing


def _unsafe(frame) -> bool:
    """True when raising in ``frame`` would not reach the caller as ``KeyboardInterrupt``: it is
    the import machinery's own code, or some frame above it initialises an extension module."""
    if frame is not None and frame.f_code.co_filename in _IMPORT_CODE:
        return True
    while frame is not None:
        code = frame.f_code
        if (
            code.co_name == "_call_with_frames_removed"
            and code.co_filename in _IMPORT_CODE
            and frame.f_locals.get("f") in _EXTENSION_INIT
        ):
            return True
        frame = frame.f_back
    return False


def _later() -> None:
    """Deliver the interrupt again in ``RETRY`` seconds (a no-op once SIGINT is ignored)."""
    timer = threading.Timer(RETRY, _thread.interrupt_main)
    timer.daemon = True
    timer.start()


def _handler(signum, frame):
    if _finished[0]:
        return
    if _unsafe(frame):
        _later()
        return
    raise KeyboardInterrupt


def _unraisable(previous):
    def hook(unraisable):
        if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
            _later()  # swallowed by a callback or __del__: raise it where the command runs
            return
        previous(unraisable)

    return hook


def install() -> tuple:
    """Make Ctrl-C a ``KeyboardInterrupt`` of the command's own code (see the module's text).

    Returns what it replaced (the SIGINT handler and ``sys.unraisablehook``), for
    :func:`restore`: a command run inside another program (a test, a notebook calling
    :func:`coop.cli.main`) leaves that program's Ctrl-C as it found it.

    Examples
    --------
    >>> import signal
    >>> from coop import interrupts
    >>> before = interrupts.install()
    >>> signal.getsignal(signal.SIGINT) is interrupts._handler
    True
    >>> interrupts.restore(before)
    >>> signal.getsignal(signal.SIGINT) is before[0]
    True
    """
    previous = signal.getsignal(signal.SIGINT), sys.unraisablehook
    _finished[0] = False
    signal.signal(signal.SIGINT, _handler)
    if getattr(sys.unraisablehook, "__qualname__", "") != "_unraisable.<locals>.hook":
        sys.unraisablehook = _unraisable(sys.unraisablehook)
    return previous


def finish() -> None:
    """The command's result is out: from now on the handler of :func:`install` ignores Ctrl-C,
    which must not turn a finished run into an interrupted one (until :func:`install` again).

    Examples
    --------
    >>> import os, signal
    >>> from coop import interrupts
    >>> before = interrupts.install()
    >>> interrupts.finish()
    >>> os.kill(os.getpid(), signal.SIGINT)  # ignored: no KeyboardInterrupt
    >>> interrupts.restore(before)
    """
    _finished[0] = True


def restore(previous: tuple) -> None:
    """Put back the SIGINT handler and ``sys.unraisablehook`` that :func:`install` returned.

    Examples
    --------
    >>> import sys
    >>> from coop import interrupts
    >>> hook = sys.unraisablehook
    >>> interrupts.restore(interrupts.install())
    >>> sys.unraisablehook is hook
    True
    """
    handler, hook = previous
    if handler is not None:  # None: a handler not set from Python, which cannot be set back
        signal.signal(signal.SIGINT, handler)
    sys.unraisablehook = hook


def caused_by_interrupt(exc: BaseException) -> bool:
    """True when ``exc`` is a ``KeyboardInterrupt`` or was raised while one was handled or because
    of one (its ``__cause__`` / ``__context__`` chain holds one): a library that wraps Ctrl-C in
    its own error has still been interrupted.

    Examples
    --------
    >>> try:
    ...     try:
    ...         raise KeyboardInterrupt
    ...     except KeyboardInterrupt as ki:
    ...         raise ImportError("initialization failed") from ki
    ... except ImportError as exc:
    ...     caused_by_interrupt(exc)
    True
    >>> caused_by_interrupt(ValueError("x"))
    False
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        # ``raise ... from None`` says the error is not because of what was being handled
        suppressed = exc.__cause__ is None and exc.__suppress_context__
        exc = None if suppressed else (exc.__cause__ or exc.__context__)
    return False


@contextlib.contextmanager
def held():
    """Hold Ctrl-C (block SIGINT) inside the block; one that came meanwhile arrives on leaving it.
    Processes forked inside inherit the block and never see Ctrl-C.

    Examples
    --------
    >>> import signal
    >>> from coop import interrupts
    >>> with interrupts.held():
    ...     signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    True
    >>> signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    False
    """
    if not hasattr(signal, "pthread_sigmask"):  # not POSIX: nothing to hold with
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


def _leave_with(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(ORPHAN_CHECK)
    os._exit(1)


def worker_start(parent: int) -> None:
    """A worker process's initializer: ignore Ctrl-C, and exit once ``parent`` (the command's
    process id) is gone.

    Examples
    --------
    >>> import concurrent.futures, os
    >>> from coop import interrupts
    >>> with concurrent.futures.ProcessPoolExecutor(
    ...     1, initializer=interrupts.worker_start, initargs=(os.getpid(),)
    ... ) as pool:
    ...     pool.submit(signal.getsignal, signal.SIGINT).result() == signal.SIG_IGN
    True
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_leave_with, args=(parent,), daemon=True).start()
