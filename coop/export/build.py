"""Compile and load an exported controller, with the interface of
:class:`coop.lab.rig_controller.RigController` (``reset``, ``step``, ``sigma``, ``x_hat``), so that
the virtual lab (:func:`coop.lab.closed_loop.run`) can run it in the loop.

The C target is compiled by the system compiler (``cc``, or ``$CC``) into a shared library and
called through ``ctypes``; the Python target is imported from its file.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from coop.errors import CoopError, InputError

__all__ = [
    "compiler",
    "compile_c",
    "stack_usage",
    "time_c_step",
    "CController",
    "PythonController",
]


def compiler() -> str:
    """The C compiler: ``$CC`` or ``cc``; an :class:`InputError` if there is none.

    Examples
    --------
    >>> from coop.export.build import compiler
    >>> bool(compiler())  # the machine's cc (the export tests need one)
    True
    """
    cc = os.environ.get("CC", "cc")
    path = shutil.which(cc)
    if path is None:
        raise InputError("CC", "a C compiler on PATH (cc, gcc or clang)", f"no {cc!r}")
    return path


def compile_c(out_dir, *, optimise: str = "-O2") -> Path:
    """Compile ``out_dir/coop_controller.c`` into ``out_dir/libcoop_controller.so`` with
    ``-std=c99 -Wall -Wextra -Werror -pedantic`` and ``-fstack-usage``; the library's path.

    Examples
    --------
    >>> import coop
    >>> from coop import spec
    >>> from coop.examples import two_integrators_spec
    >>> from coop.export import controller
    >>> data = two_integrators_spec()
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 2)
    >>> export = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains)
    >>> import tempfile
    >>> from coop.export import build, render
    >>> folder = tempfile.mkdtemp()
    >>> _ = render.write(export, "c", folder)
    >>> build.compile_c(folder).name
    'libcoop_controller.so'
    """
    out = Path(out_dir)
    src = out / "coop_controller.c"
    if not src.is_file():
        raise InputError(
            "controller", "a directory written by `coop export --target c`", f"no {src}"
        )
    lib = out / "libcoop_controller.so"
    cmd = [
        compiler(),
        "-std=c99",
        optimise,
        "-Wall",
        "-Wextra",
        "-Werror",
        "-pedantic",
        "-fstack-usage",
        "-fPIC",
        "-shared",
        "-o",
        str(lib),
        str(src),
    ]
    res = subprocess.run(cmd, cwd=out, capture_output=True, text=True)
    if res.returncode != 0:
        first = (res.stderr.strip().splitlines() or ["(no message)"])[0]
        raise CoopError(f"the C compiler failed on the exported controller: {first}")
    return lib


def stack_usage(out_dir) -> int:
    """``coop_step``'s stack in bytes, as the compiler's ``-fstack-usage`` report gives it.

    Examples
    --------
    The compiler's measure stays within the bound the header states:

    >>> import coop
    >>> from coop import spec
    >>> from coop.examples import two_integrators_spec
    >>> from coop.export import controller
    >>> data = two_integrators_spec()
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 2)
    >>> export = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains)
    >>> import tempfile
    >>> from coop.export import build, render
    >>> folder = tempfile.mkdtemp()
    >>> _ = render.write(export, "c", folder)
    >>> _ = build.compile_c(folder)
    >>> 0 < build.stack_usage(folder) <= render.stack(export)["bound"]
    True
    """
    for su in Path(out_dir).glob("*.su"):
        for line in su.read_text().splitlines():
            if re.search(r":coop_step\t", line):
                return int(line.split("\t")[1])
    raise CoopError("no -fstack-usage report for coop_step (compile with compile_c first)")


_TIMING_MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "coop_controller.h"
int main(int argc, char **argv)
{
    coop_state s;
    double y[COOP_NY], u[COOP_NU], sink = 0.0;
    long steps = 0, i;
    int r;
    struct timespec a, b;
    if (argc < 2 || sscanf(argv[1], "%ld", &steps) != 1 || steps < 1) return 2;
    coop_init(&s);
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (i = 0; i < steps; ++i) {
        for (r = 0; r < COOP_NY; ++r) y[r] = 1e-3 * (double)((i * 7 + r * 13) % 17 - 8);
        coop_step(&s, y, u);
        sink += u[0];
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%.6f %g\n", ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / 1e3 / steps,
    sink);
    return 0;
}
"""


def time_c_step(out_dir, steps: int = 200_000, *, optimise: str = "-O2") -> float:
    """Microseconds per ``coop_step`` of the exported C, compiled with ``optimise`` and timed over
    ``steps`` calls with changing measurements by a small C program (no Python in the loop).

    Examples
    --------
    >>> import coop
    >>> from coop import spec
    >>> from coop.examples import two_integrators_spec
    >>> from coop.export import controller
    >>> data = two_integrators_spec()
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 2)
    >>> export = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains)
    >>> import tempfile
    >>> from coop.export import build, render
    >>> folder = tempfile.mkdtemp()
    >>> _ = render.write(export, "c", folder)
    >>> build.time_c_step(folder, steps=2000) > 0  # microseconds per step
    True
    """
    out = Path(out_dir)
    main = out / "coop_timing_main.c"
    main.write_text(_TIMING_MAIN)
    exe = out / "coop_timing"
    cmd = [
        compiler(),
        "-std=c99",
        optimise,
        "-o",
        str(exe),
        str(main),
        str(out / "coop_controller.c"),
    ]
    res = subprocess.run(cmd, cwd=out, capture_output=True, text=True)
    if res.returncode != 0:
        first = (res.stderr.strip().splitlines() or ["(no message)"])[0]
        raise CoopError(f"the C compiler failed on the timing program: {first}")
    run = subprocess.run([str(exe), str(int(steps))], capture_output=True, text=True, timeout=600)
    if run.returncode != 0:
        raise CoopError("the timing program failed")
    return float(run.stdout.split()[0])


def _state_type(neta: int, nx: int, nu: int, ny: int, N: int):
    class State(ctypes.Structure):
        _fields_ = [
            ("n", ctypes.c_ulong),
            ("phase", ctypes.c_int),
            ("started", ctypes.c_int),
            ("sigma", ctypes.c_int),
            ("u", ctypes.c_double * nu),
            ("x", ctypes.c_double * nx),
            ("eta", ctypes.c_double * neta),
            ("y_prev", ctypes.c_double * ny),
            ("v", ctypes.c_double * ny),
            ("score", ctypes.c_double * N),
            ("u_new", ctypes.c_double * nu),
        ]

    return State


def _header_sizes(header: str) -> dict:
    sizes = {}
    for key in ("N", "NY", "NX", "NU", "NETA"):
        m = re.search(rf"#define COOP_{key} (\d+)", header)
        if m is None:
            raise InputError("controller", "a header written by `coop export`", f"no COOP_{key}")
        sizes[key] = int(m.group(1))
    return sizes


class CController:
    """An exported C controller, compiled and loaded: ``reset()`` is ``coop_init``, ``step(y)``
    is ``coop_step``. ``x_sizes`` splits the state estimates per plant.

    Examples
    --------
    The C and Python exports decide alike (software in the loop, in miniature):

    >>> import coop
    >>> from coop import spec
    >>> from coop.examples import two_integrators_spec
    >>> from coop.export import controller
    >>> data = two_integrators_spec()
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 2)
    >>> export = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains)
    >>> import tempfile
    >>> from coop.export import build, render
    >>> folder = tempfile.mkdtemp()
    >>> _ = render.write(export, "c", folder)
    >>> _ = render.write(export, "python", folder)
    >>> c, py = build.CController(folder, [1, 1]), build.PythonController(folder)
    >>> c.reset(); py.reset()
    >>> for y in ([1.0, 0.5], [0.8, 0.6], [0.5, 0.7]):
    ...     uc, up = c.step(y), py.step(y)
    >>> c.sigma == py.sigma
    True
    """

    def __init__(self, out_dir, x_sizes, *, optimise: str = "-O2"):
        out = Path(out_dir)
        self.library = compile_c(out, optimise=optimise)
        self.sizes = _header_sizes((out / "coop_controller.h").read_text())
        self.x_sizes = list(x_sizes)
        if sum(self.x_sizes) != self.sizes["NX"]:
            raise InputError(
                "x_sizes", f"states adding up to {self.sizes['NX']}", repr(self.x_sizes)
            )
        lib = ctypes.CDLL(str(self.library))
        s = self.sizes
        self._State = _state_type(s["NETA"], s["NX"], s["NU"], s["NY"], s["N"])
        vec = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
        lib.coop_init.argtypes = [ctypes.POINTER(self._State)]
        lib.coop_init.restype = None
        lib.coop_step.argtypes = [ctypes.POINTER(self._State), vec, vec]
        lib.coop_step.restype = None
        self._lib = lib
        self.state = self._State()
        self._u = np.zeros(s["NU"])
        self.reset()

    def reset(self) -> None:
        """``coop_init``."""
        self._lib.coop_init(ctypes.byref(self.state))

    def step(self, y) -> np.ndarray:
        """``coop_step``: every plant's input from every plant's measurement."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        if y.shape != (self.sizes["NY"],):
            raise InputError("y", f"{self.sizes['NY']} measurements", f"shape {y.shape}")
        self._lib.coop_step(ctypes.byref(self.state), y, self._u)
        return self._u.copy()

    @property
    def sigma(self) -> int:
        """The plant served at the last step (0-based)."""
        return int(self.state.sigma)

    @property
    def x_hat(self) -> list:
        """The last step's state estimates, one array per plant."""
        x = np.array(self.state.x[:])
        return np.split(x, np.cumsum(self.x_sizes)[:-1])


class PythonController:
    """An exported Python controller, imported from ``out_dir/coop_controller.py``.

    Examples
    --------
    >>> import coop
    >>> from coop import spec
    >>> from coop.examples import two_integrators_spec
    >>> from coop.export import controller
    >>> data = two_integrators_spec()
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 2)
    >>> export = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains)
    >>> import tempfile
    >>> from coop.export import build, render
    >>> folder = tempfile.mkdtemp()
    >>> _ = render.write(export, "python", folder)
    >>> py = build.PythonController(folder)
    >>> py.reset()
    >>> py.step([1.0, 0.5]) is not None
    True
    """

    def __init__(self, out_dir):
        path = Path(out_dir) / "coop_controller.py"
        if not path.is_file():
            raise InputError(
                "controller", "a directory written by `coop export --target python`", f"no {path}"
            )
        name = f"coop_exported_{abs(hash(str(path.resolve())))}"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        self.module = module
        self.state = module.coop_init()

    def reset(self) -> None:
        """``coop_init``."""
        self.module.coop_init(self.state)

    def step(self, y) -> np.ndarray:
        """``coop_step``."""
        return self.module.coop_step(self.state, y)

    @property
    def sigma(self) -> int:
        """The plant served at the last step (0-based)."""
        return int(self.state.sigma)

    @property
    def x_hat(self) -> list:
        """The last step's state estimates, one array per plant."""
        return [np.array(x) for x in self.state.x]
