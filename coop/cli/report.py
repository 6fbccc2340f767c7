"""Text renderings of the command line's results: what ``python -m coop ...`` prints without
``--json``.

Each function takes the JSON object of its command (``to_dict()`` of a result object) and prints it
for a reader; the JSON stays the contract, the text may change.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "fmt",
    "table_2_1",
    "pairs",
    "matrices",
    "design",
    "table_3_2",
    "table_3_3",
    "table_3_4",
    "table_4_1",
    "example_4",
    "switched",
    "suspension",
    "car",
    "pendulum",
    "compare",
    "analyze",
    "measured",
    "export",
    "step_test",
    "start",
]


def fmt(x: float) -> str:
    """A number to six significant figures."""
    return f"{x:.6g}"


def table_2_1(result) -> None:
    """``reproduce table-2.1``: Corollary 2.1, the periodic and the state-dependent costs per
    kappa, beside the printed ones."""
    print("Table 2.1 (thesis section 2.4.3): computed [published]")
    print(
        f"{'kappa':>5}  {'J2s Cor. 2.1':>22}  {'periodic':>22}  {'state-dependent':>22}  sequence"
    )
    for r in result["rows"]:
        p = r["published"]
        print(
            f"{r['kappa']:>5}  {fmt(r['guaranteed_cost']):>10} [{fmt(p['guaranteed_cost']):>9}]  "
            f"{fmt(r['periodic_cost']):>10} [{fmt(p['periodic_cost']):>9}]  "
            f"{fmt(r['state_dependent_cost']):>10} [{fmt(p['state_dependent_cost']):>9}]  "
            f"({' '.join(map(str, r['sequence']))})"
        )
    m = result["metzler"]
    print(
        f"Theorem 2.2: {fmt(m['guaranteed_cost'])} [{m['published']['guaranteed_cost']}] "
        f"with Pi = {m['Pi']}"
    )
    print(
        "The state-dependent column depends on which of the many optimal P[n] the solver "
        "returns; see the book, chapter 2."
    )


def _one_line(matrix) -> str:
    """A gain on one line, rows as in Python (``[[1.2, -3.4], [0.5, 6]]``), each entry as
    :func:`fmt` writes it: numpy's own form broke a matrix of two rows or more over lines."""
    rows = np.atleast_2d(np.array(matrix, dtype=float))
    return "[" + ", ".join("[" + ", ".join(fmt(v) for v in row) + "]" for row in rows) + "]"


def pairs(title, rows) -> None:
    """``name = computed [published]`` lines under a title."""
    print(title + ": computed [published]")
    for key, (computed, published) in rows.items():
        print(f"  {key:>8} = {fmt(computed):>10}  [{published}]")


def matrices(title, result) -> None:
    """The computed ``A, B, H`` of a linear model, each followed by the printed one."""
    print(title + " (computed; published below)")
    for key in [k for k in ("A", "B", "H") if k in result]:
        print(
            f"{key} =\n{np.array2string(np.array(result[key]), precision=4, suppress_small=True)}"
        )
        print(f"{key} published =\n{np.array(result['published'][key])}")


def design(out) -> None:
    """``design``: the sequence, the costs, the gains and the certificate, with a warning for every
    claim that does not hold."""
    print(
        f"Theorem 4.2: kappa = {out['kappa']}, sequence ({' '.join(map(str, out['sequence']))}), "
        f"{out['sequences_feasible']} of {out['sequences_solved']} sequences feasible"
    )
    search = out.get("search", {})
    if search.get("engine") == "fast":
        print(
            f"  search: {search['sequences_pruned']} sequences pruned, "
            f"{search['sequences_bounded_out']} "
            f"bounded out, {search['sequences_evaluated']} evaluated, "
            f"{search['sequences_failed']} failed "
            f"({search['sdps_solved']} SDPs, {search['periodic_lqrs']} periodic LQRs)"
        )
    if "workers_note" in search:
        print(f"  {search['workers_note']}")
    print(
        f"  guaranteed cost (Cor. 4.1, designed gains) {fmt(out['guaranteed_cost'])}; "
        f"SDP value {fmt(out['sdp_cost'])}; periodic LQR for this sequence "
        f"{fmt(out['periodic_lqr_cost'])}"
    )
    print(
        f"  simulated: periodic {fmt(out['periodic_cost'])}, coordinator (4.21) "
        f"{fmt(out['coordinator_cost'])}"
        + (" (cost averaged over the phases)" if out.get("cost") == "average" else "")
    )
    if "robust" in out:
        rb = out["robust"]
        print(
            f"  robust: vertices {rb['vertices']}, worst-vertex exact cost "
            f"{fmt(rb['worst_cost'])}; "
            f"per plant and vertex {[[fmt(c) for c in row] for row in rb['vertex_costs']]}"
        )
    for p in out["plants"]:
        print(f"  {p['name']}: L = {_one_line(p['L'])}, K = {_one_line(p['K'])}")
    cert = out["certificate"]
    print(
        f"  certificate: {'verified' if cert['verified'] else 'NOT verified'} "
        f"(min relative margin {cert['min_margin']:.2e}; worst item {cert.get('worst', '?')})"
    )
    for period in out.get("unsolved_periods", []):
        print(f"  kappa = {period['kappa']}: no design ({period['reason']})")
    if out["unresolved_sequences"]:
        print(
            f"  WARNING: solver failed on {out['unresolved_sequences']} whose lower bounds do not "
            f"exclude them; the optimum is not certified over those"
        )
    if search.get("partial"):
        print(
            "  WARNING: partial result (the search was interrupted): this is the best design "
            "found "
            "so far, not necessarily the optimum"
        )
    if search.get("certified_optimum") is False:
        print("  WARNING: the optimum is NOT certified: some sequences could not be ruled out")
    if not cert["verified"]:
        print("  WARNING: the certificate did NOT verify: do not use these gains without checking")


def table_3_2(result) -> None:
    """``reproduce table-3.2``: ``Aeq, Meq, Beq`` beside the printed ones."""
    p = result["published"]
    pairs(
        "Table 3.2 (virtual-lab logs)",
        {
            "Aeq": (result["Aeq"], p["Aeq_N_per_V"]),
            "Meq": (result["Meq"], p["Meq_kg"]),
            "Beq": (result["Beq"], p["Beq_kg_per_s"]),
        },
    )


def table_3_3(result) -> None:
    """``reproduce table-3.3``: ``xi, omega_n, Bp, Jp`` beside the printed ones."""
    p = result["published"]
    pairs(
        "Table 3.3 (virtual-lab log)",
        {
            "xi": (result["xi"], p["xi"]),
            "omega_n": (result["omega_n"], p["omega_n_rad_per_s"]),
            "Bp": (result["Bp"], p["Bp"]),
            "Jp": (result["Jp"], p["Jp_kg_m2"]),
        },
    )


def table_3_4(result) -> None:
    """``reproduce table-3.4``: Quanser's and the identified parameters, and their variation beside
    the printed one."""
    print("Table 3.4: quanser, identified, variation % [published variation %]")
    for key, r in result.items():
        print(
            f"  {key:>4}: {fmt(r['quanser']):>9} {fmt(r['identified']):>10} "
            f"{r['variation_percent']:+7.1f} % [{r['published']['variation_percent']:+d} %]"
        )


def table_4_1(result) -> None:
    """``reproduce table-4.1``: the best cost and sequence per kappa (recovered weights) beside the
    printed ones."""
    print("Table 4.1 (recovered weights): computed [published]")
    for r in result["rows"]:
        p = r.get("published", {})
        print(
            f"  kappa = {r['kappa']}: {fmt(r['guaranteed_cost']):>8} [{p.get('guaranteed_cost')}] "
            " "
            f"({' '.join(map(str, r['sequence']))}) [{' '.join(map(str, p.get('sequence', [])))}]"
        )
    print(
        "  kappa = 6: the published sequence repeats [1 2 2] and cannot cost 4.1164; see the book."
    )


def example_4(result) -> None:
    """``reproduce example-4``: the section 4.1.3 design, the printed one, and the gains' relative
    difference."""
    design(result)
    p = result["published"]
    print(
        f"  published: kappa = {p['kappa']}, cost < {p['guaranteed_cost']}, sequence "
        f"{p['sequence']}, "
        f"L1 = {p['L1']}, L2 = {p['L2']}"
    )
    print(
        f"  gains' relative difference to the published ones: "
        f"{[f'{d:.2%}' for d in result['gain_relative_difference']]}"
    )


def switched(out, metzler_step=None) -> None:
    """``switched``: Corollary 2.1 per kappa, and Theorem 2.2 on a Metzler grid if asked."""
    print(f"{'kappa':>5}  {'guaranteed':>12}  {'periodic':>12}  {'state-dep.':>12}  sequence")
    unsolved = out.get("unsolved", [])
    rows = out["results"] + out.get("infeasible", []) + unsolved
    for r in sorted(rows, key=lambda r: r["kappa"]):
        if "reason" in r:  # a period without a design
            kind = "not solved" if r in unsolved else "infeasible"
            print(f"{r['kappa']:>5}  {kind}: {r['reason']}")
            continue
        seq = " ".join(map(str, r["sequence"]))
        print(
            f"{r['kappa']:>5}  {fmt(r['guaranteed_cost']):>12}  {fmt(r['periodic_cost']):>12}  "
            f"{fmt(r['state_dependent_cost']):>12}  ({seq})"
        )
    for r in out["results"]:
        if not r["certificate"]["verified"]:  # the claim's LMIs, rebuilt, fail their margins
            print(
                f"  WARNING: kappa = {r['kappa']}: the certificate is NOT verified (min margin "
                f"{fmt(r['certificate']['min_margin'])}), so the cost above is not guaranteed"
            )
        if r.get("unresolved_sequences"):
            print(
                f"  WARNING: kappa = {r['kappa']}: the solver failed on "
                f"{r['unresolved_sequences']}, so the best shown is not certified optimal"
            )
    if "metzler" in out:
        mm = out["metzler"]
        print(
            f"Theorem 2.2 (grid step {metzler_step}): guaranteed cost "
            f"{fmt(mm['guaranteed_cost'])} "
            f"with Pi = {mm['Pi']}; min-type rule cost {fmt(mm['min_type_cost'])}"
        )
        if not mm["certificate"]["verified"]:
            print(
                "  WARNING: its certificate is NOT verified (min margin "
                f"{fmt(mm['certificate']['min_margin'])}), so the cost is not guaranteed"
            )
        if mm.get("grid_unsolved"):
            print(
                f"  WARNING: the solver failed on {mm['grid_unsolved']} of the "
                f"{mm['grid_points']} grid points, so this Pi is not certified the grid's best"
            )
    if out.get("partial"):
        print(
            "  WARNING: partial result (interrupted): the periods above are those finished"
            + ("" if "metzler" in out or metzler_step is None else "; the Metzler grid was not")
        )


def suspension(out) -> None:
    """``identify suspension``: the parameters with their 95 % intervals, the model chosen and why,
    the modes and the fits."""
    p, c = out["parameters"], out["confidence95"]
    print(
        f"Active suspension, eqs. (3.31)-(3.32), Ms = {p['Ms']} kg held (the data fix only ratios "
        "to it):"
    )
    for key in ("Mus", "Ks", "Kus", "Bs", "Bus", "force_gain"):
        print(f"  {key:>14} = {fmt(p[key]):>10}  (95 % interval +- {fmt(c[key])})")
    if "actuator_tau_s" in c:
        print(
            f"  {'actuator_tau_s':>14} = {fmt(out['actuator_tau_s']):>10}  (95 % interval +- "
            f"{fmt(c['actuator_tau_s'])}; the actuator's lag, not part of the design's model)"
        )
    if "friction_N" in c:
        print(
            f"  {'friction_N':>14} = {fmt(out['friction_N']):>10}  (95 % interval +- "
            f"{fmt(c['friction_N'])};"
            " Coulomb friction between the plates, not part of the design's model)"
        )
    if out.get("partial"):
        print("  WARNING: partial result (interrupted): not every stage of the fit ran")
    sel = out.get("selection", {})
    held = sel.get("held_out_percent")
    print(
        f"  model: {out.get('model', 'friction')} ({sel.get('by', '')}"
        + (": " + ", ".join(f"{k} {v:.1f} %" for k, v in held.items()) if held else "")
        + ")"
    )
    print(
        "  modes: "
        + ", ".join(
            f"{m['frequency_hz']:.3f} Hz (damping {m['damping']:.3f})" for m in out["modes"]
        )
    )
    peak = out.get("response_peak_hz") or {}
    if peak:
        print(
            f"  force-to-deflection peak: measured {peak['measured']:.3f} Hz, model "
            f"{peak['model']:.3f} Hz"
        )
    how = (
        "initial state, offsets and drifts estimated per log"
        if out.get("offsets_estimated", True)
        else "from rest"
    )
    print(f"  fit % (deflection, tyre; {how}), of the model and of its linear part:")
    for r in out["fit"]:
        print(
            f"  {r['role']:>8} {r['log']}: {r['deflection_percent']:.1f} %, "
            f"{r['tyre_percent']:.1f} %"
            f"  (linear part: {r['linear_deflection_percent']:.1f} %, "
            f"{r['linear_tyre_percent']:.1f} %)"
            + (f"; fitted on {r['fitted_s']:.0f} s of it" if r.get("fitted_s") else "")
        )


def _percent(value) -> str:
    return "  n/a" if value is None else f"{value:5.1f}"


def ip02_run(out) -> None:
    """``identify ip02``: the parameters, the held ones, and every log's fits beside the
    baselines'."""
    p, held = out["parameters"], out["held"]
    print(
        "IP02, eqs. (3.1)-(3.2) with a Coulomb force on the cart, from the logged runs "
        f"(held: {', '.join(f'{k} = {fmt(v)}' for k, v in held.items())}; baseline sheet: "
        f"{out['sheet']['name']}):"
    )
    units = {
        "Mp": "kg",
        "lp": "m",
        "Jp": "kg m^2",
        "Bp": "N m s/rad",
        "Meq": "kg",
        "Beq": "kg/s",
        "Aeq": "N/V",
        "coulomb_N": "N",
    }
    for key, unit in units.items():
        sheet = out["sheet"].get(key)
        beside = f"  (sheet {fmt(sheet)})" if sheet is not None else ""
        print(f"  {key:>9} = {fmt(p[key]):>10} {unit:<10}{beside}")
    c = out["combinations"]
    print(
        f"  identified combinations: Mp + Meq = {fmt(c['M'])} kg, Mp lp = {fmt(c['Mp_lp'])} kg m, "
        f"Mp lp^2 + Jp = {fmt(c['J'])} kg m^2"
    )
    print(
        f"  natural frequency about hanging: {out['natural_frequency_rad_s']:.3f} rad/s "
        f"(sheet {out['sheet']['natural_frequency_rad_s']:.3f})"
    )
    print(
        f"  fit %: {out['settings']['simulation_s']:g} s free simulation (x, theta) | "
        f"change predicted {out['settings']['ahead_s']:g} s ahead (x, theta)"
    )
    rows = [("model", r) for r in out["fit"]] + [
        (name, r) for name, rs in out["baselines"].items() for r in rs
    ]
    for who, r in rows:
        print(
            f"  {who:>13} {r['role']:>8} {r['log']}: {_percent(r['x_sim_percent'])} "
            f"{_percent(r['theta_sim_percent'])}"
            f" | {_percent(r['x_ahead_percent'])} {_percent(r['theta_ahead_percent'])}"
        )
    if any(r[k] is None for _, r in rows for k in r if k.endswith("_percent")):
        print("  n/a: no fit (the model diverged, or the logged signal is constant there)")
    if out.get("partial"):
        print("  WARNING: partial result (interrupted): the best point of an unfinished fit")


def car(out) -> None:
    """``identify car``: ``Aeq, Meq, Beq`` of eq. (3.18)."""
    print(
        f"Aeq = {fmt(out['Aeq'])} N/V, Meq = {fmt(out['Meq'])} kg, Beq = {fmt(out['Beq'])} kg/s "
        f"(fit: {out['fit']}, combination: {out['method']})"
    )
    for run in out["runs"]:
        _rows_left_out(run["file"], run.get("rows_left_out"))


def _rows_left_out(log: str, n: int | None) -> None:
    """The line of a log whose rows with a missing value a fit left out, if any."""
    if n:
        print(f"  {log}: {n} row{'s' if n > 1 else ''} with a missing value left out")


def pendulum(out) -> None:
    """``identify pendulum``: ``xi, omega_n`` and ``Jp, Bp`` of eq. (3.29)."""
    print(
        f"xi = {fmt(out['xi'])}, omega_n = {fmt(out['omega_n'])} rad/s, Jp = {fmt(out['Jp'])} kg "
        "m^2, "
        f"Bp = {fmt(out['Bp'])} N m s/rad ({out['n_extrema']} extrema, method: {out['method']})"
    )
    _rows_left_out(out["file"], out["rows_left_out"])


def compare(out) -> None:
    """``compare``: the schedulers side by side and, with ``--loss``, under packet loss."""
    print(
        f"Schedulers for kappa = {out['kappa']} ({out['cost']} cost, {out['steps']} steps "
        "simulated):"
    )
    print(f"  {'scheduler':<14}{'cost':>12}{'guaranteed':>12}  sequence  note")
    for r in out["schedulers"]:
        seq = "" if r["sequence"] is None else " ".join(map(str, r["sequence"]))
        cost = fmt(r["cost"]) if r["cost"] is not None else r["status"]
        g = "-" if r["guaranteed_cost"] is None else fmt(r["guaranteed_cost"])
        print(f"  {r['name']:<14}{cost:>12}{g:>12}  {seq:<8}  {r['note']}")
    if out.get("loss_interrupted"):
        print("Packet loss: interrupted (Ctrl-C) before any trial finished")
    if out.get("loss"):
        ls = out["loss"]
        print(
            f"Packet loss p = {ls['probability']:g}, {ls['trials']} trials, {ls['steps']} steps:"
        )
        if ls.get("partial"):
            print(
                "  WARNING: partial (interrupted): the Monte Carlo of the interrupted scheduler "
                "covers the trials finished; the schedulers after it were not run"
            )
        print(
            f"  {'scheduler':<14}{'exact':>12}{'Monte Carlo':>12}  95 % CI                  "
            f"unstable  MS limit"
        )
        for r in ls["schedulers"]:
            # a periodic schedule above its mean-square limit: its expected cost is infinite
            ex = (
                fmt(r["expected_cost"])
                if r["expected_cost"] is not None
                else ("infinite" if r["ms_stability_limit"] is not None else "-")
            )
            if r["mean_cost"] is None and r.get("diverged"):
                print(
                    f"  {r['name']:<14}{ex:>12}  diverged in {r['diverged_trials']} of "
                    f"{ls['trials']} trials "
                    f"(no finite mean); unstable {r['unstable_fraction']:.1%}"
                )
                continue
            if r["mean_cost"] is None:
                print(f"  {r['name']:<14}  {r['note']}")
                continue
            lim = "-" if r["ms_stability_limit"] is None else f"{r['ms_stability_limit']:.4g}"
            ci = f"[{fmt(r['ci95'][0])}, {fmt(r['ci95'][1])}]"
            if r.get("partial"):
                ci += f" ({r['trials_done']} trials)"
            warn = (
                "" if r["variance_finite"] is not False else "  (infinite variance: CI not valid)"
            )
            if r["variance_finite"] is None and r["unstable_fraction"] > 0:  # no exact answer
                warn += "  (trials that grow: a mean over the horizon, not a finite cost)"
            print(
                f"  {r['name']:<14}{ex:>12}{fmt(r['mean_cost']):>12}  {ci:<24} "
                f"{r['unstable_fraction']:>7.1%}  {lim}{warn}"
            )


def analyze(out) -> None:
    """``analyze``: Corollary 4.1's guaranteed cost of given gains and sequence."""
    print(
        f"Corollary 4.1: guaranteed cost {fmt(out['guaranteed_cost'])} for sequence "
        f"({' '.join(map(str, out['sequence']))}); per plant "
        f"{[fmt(c) for c in out['plant_costs']]}"
    )


def measured(result) -> None:
    """``analyze SPEC --log LOG``: the measured cost of a Lab 2 log, and the design's bound."""
    print(
        f"Measured cost (sum of z'z at the sampling instants, eq. 4.12), {result['steps']} steps "
        "of "
        f"h = {fmt(result['h'])} s: {fmt(result['measured_cost'])}"
    )
    for i, (c, r, f) in enumerate(
        zip(result["plant_costs"], result["riemann_costs"], result["served_fraction"]), start=1
    ):
        extra = "" if r is None else f" (Riemann sum of the continuous z'z: {fmt(r)})"
        print(f"  plant {i}: {fmt(c)}{extra}; served {100 * f:.1f} % of the steps")
    if "bound_from_start" in result:
        print(
            "Bound for the log's start (no disturbance, linear model): "
            f"{fmt(result['bound_from_start'])}; "
            f"the design's guaranteed cost (impulse H): {fmt(result['guaranteed_cost'])}"
        )


def export(result) -> None:
    """``export``: the files written and what one step costs."""
    ops, st = result["operations"], result["stack_bytes"]
    print(f"Wrote {', '.join(result['files'])}")
    print(
        f"Scheduler {result['scheduler']}, kappa = {result['kappa']}, sequence "
        f"{' '.join(map(str, result['sequence']))}, h = {fmt(result['h'])} s"
    )
    print(
        f"One step: {ops['flops']} floating-point operations, {ops['comparisons']} comparisons; "
        f"stack at most {st['bound']} bytes"
    )
    if result.get("build"):
        print(f"Build: {result['build']}")


def step_test(result) -> None:
    """``lab step-test``: the safe duration of each car step."""
    print(
        f"Car steps ({result['sheet']} parameters), cart starting at the {result['start']}; no "
        "step "
        f"may take it past +-{result['travel_limit_m']} m (margin {result['margin']}):"
    )
    print(f"{'V [V]':>6}  {'T_max [s]':>9}  {'safe [s]':>8}  {'travel [m]':>10}")
    for r in result["steps"]:
        print(
            f"{r['voltage_V']:>6g}  {r['max_s']:>9.3f}  {r['duration_s']:>8.2f}  "
            f"{r['travel_m']:>10.3f}"
        )
    tc = result["steps"][0]["time_constants_s"] if result["steps"] else {}
    if tc:
        print(
            f"Time constant M/Beq: {tc['without_mass']:.3f} s without, {tc['with_mass']:.3f} s "
            "with "
            "the added mass; a step should last at least three of them"
        )


def start(result) -> None:
    """``lab start``: the largest start of each plant within its limits."""
    print(f"Largest start within the limits ({result['scheduler']}), x_i[0] = scale * H_i:")
    for r in result["start"]:
        s = "unlimited" if r["scale_max"] is None else fmt(r["scale_max"])
        print(
            f"  {r['plant']}: scale {s} (peak |u| per unit scale: "
            f"{', '.join(fmt(v) for v in r['peaks'])})"
        )
        if r["safe_start"] is not None:
            print(
                f"    enable within {r['margin']:g} of it: x[0] = "
                f"{', '.join(fmt(v) for v in r['safe_start'])}"
            )


#: Most stretches a log left out that the text names one by one (a log with a hole every few
#: rows leaves out thousands; ``--json`` lists every one).
GAP_LINES = 10


def logs_read(out) -> None:
    """After an identification's text: how its logs were read, the stretches a log with gaps
    was split into (at most :data:`GAP_LINES` of those left out named) and the columns read in
    another unit."""
    for log, split in (out.get("gaps") or {}).items():
        used = ", ".join(f"{a}-{b}" for a, b in split["used"])
        again = ", ".join(map(str, split["restarts"]))
        print(
            f"{log}: split at its gaps (dropped samples, missing values"
            + (f"; time restarts at row {again}" if again else "")
            + f"): rows {used} used, {split['rows_left_out']} of {split['rows']} rows left out"
        )
        for part in split["left_out"][:GAP_LINES]:
            print(f"  rows {part['rows'][0]}-{part['rows'][1]} left out: {part['reason']}")
        if len(split["left_out"]) > GAP_LINES:
            print(
                f"  and {len(split['left_out']) - GAP_LINES} more stretches left out "
                "(--json lists them all)"
            )
    if out.get("units_converted"):
        print("units converted:")
        for log, columns in out["units_converted"].items():
            print(
                f"  {log}: "
                + ", ".join(
                    f"{col} from '{c['header']}' "
                    + "("
                    + "; ".join(
                        ([f"x {c['factor']:g}"] if c["factor"] != 1.0 or "from" not in c else [])
                        + ([c["from"]] if "from" in c else [])
                    )
                    + ")"
                    for col, c in columns.items()
                )
            )
