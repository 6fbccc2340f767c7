"""Memory of one Theorem 4.2 SDP against ``coop.sdp.memory``'s estimate (the refusal of an SDP
too large for the free memory rests on it).

    .venv/bin/python benchmarks/sdp_memory.py [--states 10 15 20 30]

For each state count ``n``: two seeded random stable plants of ``n`` states, one input, ``z = [x;
u]``, h = 0.1 s, designed at kappa = 3 (the fast engine), each in a process of its own. The first
SDP the search solves is measured: the dense coefficients of its LMIs and the process's resident
memory just before Clarabel runs, and the process's peak after, whose difference is Clarabel's
(and the same of the virtual size, which is what ``ulimit -v`` limits).
Prints them beside the estimate ``coop.sdp.memory.solver_bytes``, on which ``SDP.solve``
refuses (its constant is fitted to these measurements), and stops after that SDP.
Not a test: the figures depend on the allocator and the machine.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = r"""
import json, resource, sys
import numpy as np
import coop
from coop.cooperative.model import network
from coop.examples import random_plant
from coop.sdp import conic, memory

n = int(sys.argv[1])
rng = np.random.default_rng(0)
plants = [random_plant(rng, n, f"p{i}", scale=1 / np.sqrt(n), shift=-0.5) for i in range(2)]
net = network(plants, h=0.1)
solve = conic.SDP.solve


def measured(self):
    sizes = [M.shape[0] for M in self.lmis]
    page = resource.getpagesize()
    statm = open("/proc/self/statm").read().split()
    before, virtual = int(statm[1]) * page, int(statm[0]) * page
    solve(self)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    status = dict(line.split(":", 1) for line in open("/proc/self/status"))
    virtual_peak = int(status["VmPeak"].split()[0]) * 1024
    print(json.dumps({
        "n": n, "sizes": sizes, "variables": self.nv,
        "coefficients": sum(M.coeff.nbytes for M in self.lmis),
        "resident_before_solver": before, "solver_measured": peak - before,
        "solver_virtual": virtual_peak - virtual,
        "solver_estimate": memory.solver_bytes(sizes),
    }))
    raise SystemExit(0)


conic.SDP.solve = measured
coop.design(net, 3)
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--states", type=int, nargs="+", default=[10, 15, 20, 30])
    args = ap.parse_args(argv)
    print(
        f"{'n':>3} {'LMI sizes':>14} {'coeff MB':>9} {'Clarabel MB':>12} {'virtual MB':>11} "
        f"{'estimate MB':>12} {'est/meas':>9}"
    )
    for n in args.states:
        res = subprocess.run([sys.executable, "-c", CHILD, str(n)], capture_output=True, text=True)
        if res.returncode != 0:
            print(f"{n:>3} failed: {res.stderr.strip().splitlines()[-1:]}")
            continue
        r = json.loads(res.stdout.strip().splitlines()[-1])
        print(
            f"{n:>3} {','.join(map(str, r['sizes'])):>14} {r['coefficients'] / 1e6:>9.0f} "
            f"{r['solver_measured'] / 1e6:>12.0f} {r['solver_virtual'] / 1e6:>11.0f} "
            f"{r['solver_estimate'] / 1e6:>12.0f} "
            f"{r['solver_estimate'] / max(r['solver_measured'], 1):>9.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
