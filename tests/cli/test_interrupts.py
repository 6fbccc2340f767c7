"""Ctrl-C inside the import machinery reaches the command as one ``KeyboardInterrupt``
(``coop.interrupts``; CI once printed a traceback from an import lock's callback, 0.3 s into
a design, and a stress run of 60 interrupts ended once in ``ImportError: initialization failed``).

Evidence: each case is run twice in a fresh interpreter, once with Python's own handler (the
control, which must show the failure, so the test can fail) and once with ``install()``. The
expected outcomes were written before the first run."""

import signal
import subprocess
import sys
import time
import textwrap

import pytest

# Load matplotlib's Agg extension straight from its file, with a finder that sends SIGINT when
# the extension's initialisation imports numpy: the interrupt lands inside pybind11's init.
EXTENSION = """
import importlib.machinery, importlib.util, os, signal, sys, time
{install}
# located without importing matplotlib, which would import numpy first
top = importlib.util.find_spec("matplotlib").submodule_search_locations[0]
folder = os.path.join(top, "backends")
path = next(os.path.join(folder, "_backend_agg" + suffix)
            for suffix in importlib.machinery.EXTENSION_SUFFIXES
            if os.path.exists(os.path.join(folder, "_backend_agg" + suffix)))
class Trap:
    fired = False
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "numpy" and not Trap.fired:
            Trap.fired = True
            signal.raise_signal(signal.SIGINT)
        return None
sys.meta_path.insert(0, Trap())
spec = importlib.util.spec_from_file_location("_backend_agg", path)
# The deferred interrupt may arrive at any bytecode after the init (10 ms later, or more on a
# loaded host: once it landed inside a print here), so nothing is printed until it has.
loaded = dict()
try:
    loaded["module"] = importlib.util.module_from_spec(spec)  # the extension's init runs here
    spec.loader.exec_module(loaded["module"])
    time.sleep(2)
    print("not interrupted")
except KeyboardInterrupt:
    print("KeyboardInterrupt", Trap.fired, "module" in loaded)
except BaseException as exc:
    print(type(exc).__name__, exc, type(exc.__cause__).__name__)
"""

# An interrupt raised inside __del__ is "ignored" by Python: printed and dropped.
DESTRUCTOR = """
import time
{install}
class Dropped:
    def __del__(self):
        raise KeyboardInterrupt
try:
    Dropped()
    time.sleep(2)
    print("not interrupted")
except KeyboardInterrupt:
    print("KeyboardInterrupt")
"""

INSTALL = "from coop import interrupts; interrupts.install()"


def _default_ctrl_c() -> None:
    """In the child before it starts: SIGINT at its default and not blocked, whatever the test
    process's own state (a child inherits an ignored or blocked SIGINT, and Python then installs
    no handler of its own)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _run(script: str, install: bool) -> subprocess.CompletedProcess:
    code = textwrap.dedent(script).format(install=INSTALL if install else "")
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=60,
        preexec_fn=_default_ctrl_c,
    )


def test_an_interrupt_inside_an_extension_init_waits_for_it_and_then_arrives():
    control = _run(EXTENSION, install=False)
    # pybind11 turns the interrupt into its own error (the failure seen in the stress run)
    assert control.stdout.strip() == "ImportError initialization failed KeyboardInterrupt", (
        control.stdout + control.stderr
    )
    fixed = _run(EXTENSION, install=True)
    # the trap fired, the extension was initialised, and then the interrupt arrived
    assert fixed.stdout.strip() == "KeyboardInterrupt True True", fixed.stdout + fixed.stderr
    assert "Traceback" not in fixed.stderr


def test_an_interrupt_swallowed_by_a_destructor_is_delivered_again():
    control = _run(DESTRUCTOR, install=False)
    assert "not interrupted" in control.stdout and "Exception ignored" in control.stderr
    fixed = _run(DESTRUCTOR, install=True)
    assert fixed.stdout.strip() == "KeyboardInterrupt", fixed.stdout + fixed.stderr
    assert fixed.stderr == ""


@pytest.mark.parametrize("wrapped", [True, False])
def test_main_reports_a_wrapped_interrupt_in_one_line(monkeypatch, capsys, wrapped):
    """A command whose error was raised because of a Ctrl-C exits 130 with the interrupt's line;
    the same error without one is still an internal error (exit 1)."""
    from coop import cli

    def broken(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise ImportError("initialization failed") from (ki if wrapped else None)

    monkeypatch.setattr(cli, "cmd_reproduce", broken)
    import signal

    before = signal.getsignal(signal.SIGINT), sys.unraisablehook
    try:
        code = cli.main(["reproduce", "table-3.1"])
    finally:
        signal.signal(signal.SIGINT, before[0])
        sys.unraisablehook = before[1]
    err = capsys.readouterr().err.strip()
    if wrapped:
        assert (code, err) == (130, "coop: interrupted before any result was found")
    else:
        assert code == 1 and err.startswith("coop: internal error (ImportError"), err


@pytest.mark.parametrize("outcome", ["finished", "bad input", "interrupted"])
def test_main_puts_back_the_callers_ctrl_c_handler(monkeypatch, capsys, outcome):
    """``coop.cli.main`` run inside another program (a test, a notebook) leaves that program's
    SIGINT handler and unraisable hook as it found them. Expected: the same objects after a
    command that finished, one refused as bad input and one interrupted. Before, a finished
    command left SIGINT ignored in its caller, and every process the caller started afterwards
    inherited that: in CI the extension case's control run, started later by the same pytest
    worker, was never interrupted."""
    import signal

    from coop import cli
    from coop.errors import InputError

    def command(args):
        if outcome == "bad input":
            raise InputError("SPEC", "a spec", "none")
        if outcome == "interrupted":
            raise KeyboardInterrupt
        return 0

    monkeypatch.setattr(cli, "cmd_reproduce", command)

    def mine(signum, frame):
        return None

    before = signal.signal(signal.SIGINT, mine), sys.unraisablehook
    try:
        code = cli.main(["reproduce", "table-3.2"])
        after = signal.getsignal(signal.SIGINT), sys.unraisablehook
    finally:
        signal.signal(signal.SIGINT, before[0])
        sys.unraisablehook = before[1]
    assert code == {"finished": 0, "bad input": 2, "interrupted": 130}[outcome]
    assert after[0] is mine and after[1] is before[1]


# A Ctrl-C right after a worker is forked, before the pool has recorded it: the stress run's
# hang (the command had exited, the unrecorded worker kept its output pipes open).
FORK_WINDOW = """
import multiprocessing.process, os, signal, time
from coop import cli
forked = []
start = multiprocessing.process.BaseProcess.start
def start_then_interrupt(self):
    start(self)
    forked.append(self)
    signal.raise_signal(signal.SIGINT)
multiprocessing.process.BaseProcess.start = start_then_interrupt
signal.signal(signal.SIGINT, signal.default_int_handler)
try:
    with cli._pool(2) as pool:
        time.sleep(2)
    print("not interrupted")
except KeyboardInterrupt:
    # ended: gone from /proc, or a zombie (the executor's own thread may reap it first, so the
    # Process object's exitcode is no witness)
    def ended(pid):
        for _ in range(300):
            try:
                with open("/proc/%d/stat" % pid) as f:
                    if f.read().rsplit(")", 1)[1].split()[0] in ("Z", "X"):
                        return True
            except (FileNotFoundError, ProcessLookupError):  # gone, or going while read
                return True
            time.sleep(0.1)
        return False
    print("KeyboardInterrupt", len(forked), [ended(p.pid) for p in forked])
"""

# The command's process ends without any cleanup (os._exit, or killed): its workers follow.
ABANDONED = """
import os
from coop import cli
pool = cli._pool(2)
executor = pool.__enter__()
print(executor.submit(os.getpid).result() != os.getpid(), flush=True)
os._exit(0)
"""


def test_a_ctrl_c_while_the_workers_fork_waits_until_all_are_recorded_and_ends_them():
    done = _run(FORK_WINDOW, install=False)
    # both workers were forked, then ended by the pool, none left behind
    assert done.stdout.strip() == "KeyboardInterrupt 2 [True, True]", done.stdout + done.stderr
    assert "Traceback" not in done.stderr, done.stderr


def test_workers_leave_when_the_command_is_gone():
    # communicate() returns only once every process holding the output pipes has exited
    done = _run(ABANDONED, install=False)
    assert done.stdout.strip() == "True", done.stdout + done.stderr


# A worker ended while it sends a result: the executor's own thread is left reading the rest of
# that message (CI, ``design --workers 2`` interrupted as its last SDPs came back: the JSON was
# out, and the process hung at exit joining that thread).
KILLED_MID_RESULT = """
import sys, time
from coop import cli
with cli._pool(2) as pool:
    pool.submit(bytes, 400_000_000)  # 400 MB of result: long enough in the pipe to be caught
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if any(f.f_code.co_name == "_recv" for f in sys._current_frames().values()):
            break  # the executor's thread is inside a message
        time.sleep(0.0002)
    else:
        sys.exit("the executor's thread was never caught reading a result")
print("left the pool", flush=True)
"""


def test_a_worker_ended_while_it_sends_a_result_does_not_hang_the_exit():
    """Expected: the script leaves the pool while the executor's thread is part way through a
    result, prints, and exits at once (well within the 60 s). Before the fix it printed and then
    hung at interpreter exit: CPython 3.11 joins that thread, which waits for the rest of a
    message that no process will write (the parent held the result pipe's write end)."""
    start = time.monotonic()
    try:
        done = _run(KILLED_MID_RESULT, install=False)
    except subprocess.TimeoutExpired as exc:
        raise AssertionError(f"hung at exit after leaving the pool: {exc.stdout!r}") from None
    assert done.returncode == 0 and done.stdout.strip() == "left the pool", (
        done.stdout + done.stderr
    )
    assert time.monotonic() - start < 30, time.monotonic() - start
