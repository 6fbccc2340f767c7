"""The command line: ``python -m coop <command> ...``.

Commands
--------
``switched SPEC --kappa 2-6 [--metzler-step 0.1] [--json]``
    Chapter-2 study of a switched system (Corollary 2.1, Theorem 2.2).
``reproduce table-2.1 [--json]``
    A thesis artefact beside its published values.

Exit status: 0 on success; 2 for bad input (a bad spec, option or file),
with one line naming the field; 1 when a solver fails or a problem is
infeasible, with one line saying so.
"""
from __future__ import annotations

import argparse
import json
import sys

from . import spec as spec_io
from . import study
from .errors import CoopError, InputError


def parse_kappa(text: str) -> list[int]:
    """``"4"`` -> [4]; ``"2-6"`` -> [2, 3, 4, 5, 6]."""
    try:
        if "-" in text:
            lo, hi = (int(p) for p in text.split("-", 1))
        else:
            lo = hi = int(text)
    except ValueError:
        raise InputError("--kappa", "an integer or a range like 2-6", repr(text)) from None
    if lo < 1 or hi < lo:
        raise InputError("--kappa", "1 <= first <= last (kappa >= 1)", repr(text))
    return list(range(lo, hi + 1))


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def cmd_switched(args) -> int:
    system = spec_io.switched(spec_io.load(args.spec))
    kappas = parse_kappa(args.kappa)
    m = args.m - 1
    rows, met = study.run(system, kappas, args.metzler_step, args.steps, m=m,
                          solver=args.solver, progress=not (args.json or args.quiet))
    out = {"results": [r.as_dict(system.N) for r in rows]}
    if met is not None:
        out["metzler"] = met.as_dict()
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"{'kappa':>5}  {'guaranteed':>12}  {'periodic':>12}  {'state-dep.':>12}  sequence")
    for r in out["results"]:
        seq = " ".join(map(str, r["sequence"]))
        print(f"{r['kappa']:>5}  {_fmt(r['guaranteed_cost']):>12}  {_fmt(r['periodic_cost']):>12}  "
              f"{_fmt(r['state_dependent_cost']):>12}  ({seq})")
    if met is not None:
        mm = out["metzler"]
        print(f"Theorem 2.2 (grid step {args.metzler_step}): guaranteed cost {_fmt(mm['guaranteed_cost'])} "
              f"with Pi = {mm['Pi']}; min-type rule cost {_fmt(mm['min_type_cost'])}")
    return 0


def cmd_reproduce(args) -> int:
    from .reproduce.chapter2 import table_2_1
    if args.artefact != "table-2.1":
        raise InputError("artefact", "one of: table-2.1", repr(args.artefact))
    result = table_2_1(progress=not (args.json or args.quiet))
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    print("Table 2.1 (thesis section 2.4.3): computed [published]")
    print(f"{'kappa':>5}  {'J2s Cor. 2.1':>22}  {'periodic':>22}  {'state-dependent':>22}  sequence")
    for r in result["rows"]:
        p = r["published"]
        print(f"{r['kappa']:>5}  {_fmt(r['guaranteed_cost']):>10} [{_fmt(p['guaranteed_cost']):>9}]  "
              f"{_fmt(r['periodic_cost']):>10} [{_fmt(p['periodic_cost']):>9}]  "
              f"{_fmt(r['state_dependent_cost']):>10} [{_fmt(p['state_dependent_cost']):>9}]  "
              f"({' '.join(map(str, r['sequence']))})")
    m = result["metzler"]
    print(f"Theorem 2.2: {_fmt(m['guaranteed_cost'])} [{m['published']['guaranteed_cost']}] "
          f"with Pi = {m['Pi']}")
    print("The state-dependent column depends on which of the many optimal P[n] the solver "
          "returns; see the book, chapter 2.")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m coop", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("switched", help="Corollary 2.1 / Theorem 2.2 study of a switched system")
    p.add_argument("spec", help="YAML or JSON spec (see coop.spec)")
    p.add_argument("--kappa", default="2-6", help="kappa or a range, e.g. 4 or 2-6 (default 2-6)")
    p.add_argument("--metzler-step", type=float, default=None,
                   help="also solve Theorem 2.2 on a Metzler grid of this step (e.g. 0.1)")
    p.add_argument("--steps", type=int, default=None,
                   help="simulation steps (default: 10 s / h, or 100 without h)")
    p.add_argument("--m", type=int, default=1, help="sigma[-1], 1-based: x[0] = H_m (default 1)")
    p.add_argument("--solver", default=None, help="cvxpy solver (default CLARABEL)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_switched)

    p = sub.add_parser("reproduce", help="a thesis artefact beside its published values")
    p.add_argument("artefact", help="table-2.1")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_reproduce)
    return parser




def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        print(f"coop: error: {exc}", file=sys.stderr)
        return 2
    except CoopError as exc:
        print(f"coop: error: {exc}", file=sys.stderr)
        return 1
