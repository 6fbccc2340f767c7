"""The exported controller's source: C99 (``coop_controller.h``, ``coop_controller.c``) or Python
(``coop_controller.py``), rendered from Jinja2 templates (``coop/export/templates``).

Every number is written with ``repr`` (the shortest decimal that reads back as the same double),
so the generated tables equal the library's bit for bit. Names from the spec reach the code only
inside comments and docstrings, and are cleaned first (no comment terminators, quotes or control
characters).

:func:`operations` counts, from the loops of the templates, the worst-case floating-point
operations of one ``coop_step``; :func:`stack` bounds its stack: the locals of ``coop_step`` (it
calls nothing and keeps every array in ``coop_state``) plus an allowance for saved registers and
alignment, which the software-in-the-loop test checks against the compiler's own
``-fstack-usage`` report.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from coop.errors import InputError
from coop.export.controller import ExportData

__all__ = ["TARGETS", "FILES", "operations", "stack", "render", "write"]

#: The targets and the files each writes.
TARGETS = ("c", "python")
FILES = {"c": ("coop_controller.h", "coop_controller.c"), "python": ("coop_controller.py",)}
#: ``coop_step``'s locals in the C template: 11 ``int``, 6 ``double`` and 3 pointers (64-bit), and
#: the allowance for the registers a compiler saves and the frame's alignment.
_LOCALS = 11 * 4 + 6 * 8 + 3 * 8
_ALLOWANCE = 128


def _num(x) -> str:
    return repr(float(x))


def _nums(values) -> str:
    values = list(np.ravel(np.asarray(values, dtype=float)))
    return ", ".join(_num(v) for v in values) if values else "0.0"


def _clean(text) -> str:
    """A name safe inside a C comment or a Python docstring."""
    text = re.sub(r"[^\x20-\x7e]", "?", str(text))
    return text.replace("*/", "* /").replace("/*", "/ *").replace('"""', "'''").replace("\\", "/")


def operations(data: ExportData) -> dict:
    """Worst-case counts of one ``coop_step`` of the C template (the Python target does the same
    arithmetic): ``flops`` (additions, multiplications and divisions), ``multiplies``,
    ``divisions`` and ``comparisons``.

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
    >>> from coop.export import render
    >>> sorted(render.operations(export))
    ['comparisons', 'divisions', 'flops', 'multiplies']
    """
    plants = data.network.plants
    ny = sum(r.measurement.p for r in data.rigs)
    mult = div = add = cmp = 0
    # 1. filtered derivative: a v + b ((y - prev) / h)
    mult += 2 * ny
    div += ny
    add += 2 * ny
    # 2. x = MP y + MV v
    for sp, r in zip(plants, data.rigs):
        p = r.measurement.p
        mult += 2 * sp.n * p
        add += 2 * sp.n * p + sp.n
    # 3. the coordinator's scores: two quadratic forms per plant, then the sums and the argmin
    if data.scheduler == "coordinator":
        for sp in plants:
            d = sp.n + sp.m
            mult += 2 * (d * d + d)
            add += 2 * (d * d + d)
        add += data.network.N**2
        cmp += data.network.N - 1
    # 4. the served plant's input (worst plant) and its limits
    mult += max(sp.m * (sp.n + sp.m) for sp in plants)
    add += max(sp.m * (sp.n + sp.m + 1) for sp in plants)
    cmp += 2 * max(sp.m for sp in plants)
    return {"flops": mult + div + add, "multiplies": mult, "divisions": div, "comparisons": cmp}


def stack(data: ExportData) -> dict:
    """``coop_step``'s stack: ``locals`` [bytes] and the ``bound`` the header states.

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
    >>> from coop.export import render
    >>> s = render.stack(export)
    >>> s["locals"] <= s["bound"]
    True
    """
    return {"locals": _LOCALS, "bound": _LOCALS + _ALLOWANCE}


def _context(data: ExportData) -> dict:
    net, rigs = data.network, data.rigs
    plants, y_offs, x_offs, u_offs, e_offs, m_offs, l_offs, k_offs = (
        [],
        [0],
        [0],
        [0],
        [0],
        [0],
        [0],
        [0],
    )
    mp, mv, gl, gk, umax, has, sr_offs = [], [], [], [], [], [], []
    for sp, rig, (L, K), (S, R) in zip(net.plants, rigs, data.gains, data.tables):
        m = rig.measurement
        limits = rig.u_max or (None,) * sp.m
        text = ", ".join("none" if v is None else f"+-{v:g}" for v in limits)
        plants.append(
            {
                "name": _clean(sp.name),
                "signals": [_clean(s) for s in m.signals],
                "p": m.p,
                "m": sp.m,
                "n": sp.n,
                "y_off": y_offs[-1],
                "u_off": u_offs[-1],
                "umax_any": any(v is not None for v in limits),
                "umax_text": text,
                "umax_py": repr(None if rig.u_max is None else list(limits)),
                "mp": repr(m.position.tolist()),
                "mv": repr(m.velocity.tolist()),
                "L": repr(np.asarray(L).tolist()),
                "K": repr(np.asarray(K).tolist()),
                "S": repr([x.tolist() for x in S]),
                "R": repr([x.tolist() for x in R]),
            }
        )
        y_offs.append(y_offs[-1] + m.p)
        x_offs.append(x_offs[-1] + sp.n)
        u_offs.append(u_offs[-1] + sp.m)
        e_offs.append(e_offs[-1] + sp.n + sp.m)
        m_offs.append(m_offs[-1] + sp.n * m.p)
        l_offs.append(l_offs[-1] + sp.m * sp.n)
        k_offs.append(k_offs[-1] + sp.m * sp.m)
        mp.append(m.position.ravel())
        mv.append(m.velocity.ravel())
        gl.append(np.ravel(L))
        gk.append(np.ravel(K))
        umax += [0.0 if v is None else v for v in limits]
        has += [0 if v is None else 1 for v in limits]
    s_table, r_table, off = [], [], 0
    for k in range(data.kappa):
        for S, R in data.tables:
            sr_offs.append(off)
            s_table.append(S[k].ravel())
            r_table.append(R[k].ravel())
            off += S[k].size
    prov = data.provenance
    lines = [
        f"Generated by coop {prov.get('coop', '?')} (python -m coop export); do not edit.",
        f"Spec: {_clean(prov.get('spec', '(in memory)'))}, "
        f"SHA-256 {prov.get('spec_sha256', '-')}.",
        f"Design: {_clean(prov.get('design', '(in memory)'))}, SHA-256 "
        f"{prov.get('design_sha256', '-')}.",
        f"Scheduler: {data.scheduler} "
        f"({'rule (4.21)' if data.scheduler == 'coordinator' else 'eq. (4.4)'}), "
        f"kappa = {data.kappa}, sequence {' '.join(str(j + 1) for j in data.sequence)} (1-based).",
        "Phase k(n) = n mod kappa, n = 0 at the first coop_step after coop_init.",
        "Velocities: v = a v + (1 - a) (y - y_prev) / h, a = exp(-2 pi f_c h) "
        "(coop.lab.estimator).",
    ]
    cat = np.concatenate
    return {
        "header": {
            "title": "Networked H2 controller for "
            f"{net.N} plants sharing one channel (thesis chapter 4)",
            "lines": lines,
        },
        "plants": plants,
        "N": net.N,
        "kappa": data.kappa,
        "h": net.h,
        "ny": y_offs[-1],
        "nx": x_offs[-1],
        "nu": u_offs[-1],
        "neta": e_offs[-1],
        "scheduler": data.scheduler,
        "a": data.filter_pole,
        "cutoff_text": "none: plain differences"
        if data.cutoff_hz is None
        else f"{data.cutoff_hz:g} Hz",
        "y_offs": y_offs,
        "x_offs": x_offs,
        "u_offs": u_offs,
        "e_offs": e_offs,
        "m_offs": m_offs,
        "l_offs": l_offs,
        "k_offs": k_offs,
        "mp": cat(mp),
        "mv": cat(mv),
        "gains_l": cat(gl),
        "gains_k": cat(gk),
        "umax": umax,
        "has_umax": has,
        "sequence": list(data.sequence),
        "sr_offs": sr_offs,
        "s_table": cat(s_table),
        "r_table": cat(r_table),
        "ops": operations(data),
        "stack": stack(data),
    }


def render(data: ExportData, target: str) -> dict:
    """``{file name: source}`` of the ``target`` (one of :data:`TARGETS`).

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
    >>> from coop.export import render
    >>> sorted(render.render(export, "c")), sorted(render.render(export, "python"))
    (['coop_controller.c', 'coop_controller.h'], ['coop_controller.py'])
    """
    if target not in TARGETS:
        raise InputError("target", " or ".join(TARGETS), repr(target))
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("coop.export", "templates"),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
        autoescape=False,
    )
    env.filters["num"] = _num
    env.filters["nums"] = _nums
    ctx = _context(data)
    return {name: env.get_template(name + ".j2").render(**ctx) for name in FILES[target]}


def write(data: ExportData, target: str, out_dir) -> list[Path]:
    """Render ``target`` into ``out_dir`` (created if needed); the paths written.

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
    >>> from coop.export import render
    >>> [p.name for p in render.write(export, "python", tempfile.mkdtemp())]
    ['coop_controller.py']
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out_dir", "a directory", f"{out} is a file")
    sources = render(data, target)
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, text in sources.items():
            (out / name).write_text(text)
    except OSError as exc:  # a read-only place, a full disk, a path through a file
        raise InputError("out_dir", "a directory that can be written", f"{exc}") from None
    return [out / name for name in sources]
