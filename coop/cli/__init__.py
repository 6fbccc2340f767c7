"""The command line: ``python -m coop <command> ...``.

Commands
--------
``switched SPEC --kappa 2-6 [--metzler-step 0.1] [--json]``
    Chapter-2 study of a switched system (Corollary 2.1, Theorem 2.2).
``identify car --without-mass A.csv ... --with-mass C.csv ... --added-mass 0.369 [--json]``
    Car/motor identification from step logs (eqs. 3.13-3.18).
``identify pendulum LOG.csv --Mp 0.230 --lp 0.3302 [--json]``
    Pendulum identification from a free-oscillation log (eqs. 3.19-3.29).
``identify ip02 LOG [LOG ...] [--validate LOG ...] [--sheet NAME] [--hold lp|Mp] [--json]``
    Identify the whole IP02 (eqs. 3.1-3.2 with Coulomb friction) from runs of any kind, open- or
    closed-loop, by short-window output error; fits beside the sheet's and extrapolation's.
``identify suspension LOG [LOG ...] [--validate LOG ...] [--Ms M] [--[no-]friction] [--json]``
    Identify the active suspension (Mus, Ks, Kus, Bs, Bus, actuator gain, plate friction if
    held-out data prefer it; Ms held) from logs, with each log's initial state and sensor offsets.
``design SPEC --kappa 4 [--cost impulse|average] [--robust] [--json]``
    Theorem 4.2 co-design for N plants (chapter 4), certified.
``compare SPEC --kappa K [--cost C] [--loss P] [--trials T] [--seed S] [--workers W] [--json]``
    Six schedulers side by side, optionally under packet loss (chapter 7, beyond the thesis);
    ``--cost impulse|average``, and ``--robust`` for a polytope of plants.
``analyze SPEC --sequence 1,2,1,2 --gains GAINS.json [--json]``
    Corollary 4.1: the guaranteed cost of given gains and sequence.
``analyze SPEC --log LAB2.csv [--design DESIGN.json] [--json]``
    The measured cost of a Lab 2 log (sum of z'z at the sampling instants, eq. 4.12's weights)
    beside the bound the design guarantees for the log's start.
``export SPEC --design DESIGN.json --target c|python --out DIR [--scheduler S] [--json]``
    The design as a self-contained real-time controller (C99 or Python with numpy);
    ``--scheduler coordinator|periodic``, ``--velocity-filter-hz F`` for the estimator.
``lab step-test [--sheet NAME] [--voltages 2.5,3,3.5,4] [--start centre|end] [--json]``
    Safe durations of Lab 1's car steps (the cart stops before +-0.35 m).
``lab start SPEC --design DESIGN.json [--scheduler coordinator|periodic] [--json]``
    How far from rest each plant may start without asking for more than its limits.
``reproduce table-2.1|table-3.2|table-3.3|table-3.4|eq-3.30|eq-3.33|example-4 [--json]``
    A thesis artefact beside its published values.

Exit status: 0 on success; 2 for bad input (a bad spec, option or file),
with one line naming the field; 1 when a solver fails or a problem is
infeasible, with one line saying so.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import json
import math
import os
import re
import sys
import warnings

from coop import validation
from coop import interrupts
from coop.cli import report
from coop.errors import CoopError, InputError, UnverifiedDesign
from coop.sequences import one_based, require_serves_all, zero_based

__all__ = ["parse_kappa", "build_parser", "main"]


def parse_kappa(text: str) -> list[int]:
    """``"4"`` -> [4]; ``"2-6"`` -> [2, 3, 4, 5, 6]."""
    # a range's dash may be the en or em dash, or the minus sign, of a copied page
    match = re.fullmatch(r"\s*(-?\d+)\s*(?:[-\u2013\u2014\u2212]\s*(-?\d+)\s*)?", text)
    if not match:
        raise InputError("--kappa", "an integer or a range like 2-6", repr(text))
    lo = int(match[1])
    hi = lo if match[2] is None else int(match[2])
    if lo < 1 or hi < lo:  # -4 and -2-4 are integers, below 1
        raise InputError("--kappa", "1 <= first <= last (kappa >= 1)", repr(text))
    if hi - lo >= MAX_KAPPA_RANGE:
        raise InputError("--kappa", f"a range of at most {MAX_KAPPA_RANGE} periods", repr(text))
    return list(range(lo, hi + 1))


def _given(**options) -> dict:
    """The options the user gave: the rest take the library's defaults (one place for each)."""
    return {k: v for k, v in options.items() if v is not None}


@contextlib.contextmanager
def _options(**options: str):
    """Errors about a library parameter name the option the user gave it as: ``added_mass_kg``
    is ``--added-mass`` on the command line. Only around the call that receives the options
    (``options`` maps its parameters to theirs), so a spec file's own fields keep their names."""
    try:
        yield
    except InputError as exc:
        if exc.field not in options:
            raise
        raise InputError(options[exc.field], exc.expected, exc.got) from None


#: Longest ``--kappa`` range; each period is a search of its own.
MAX_KAPPA_RANGE = 100
#: Most ``--workers`` per CPU: more processes than that only compete for the same cores.
WORKERS_PER_CPU = 4
#: Longest wait (s) for a terminated worker to be gone before its pipes are closed.
WORKER_END = 2.0


def _worker_start(parent: int, workers: int) -> None:
    """A ``--workers`` process: :func:`coop.interrupts.worker_start`, and its share of the
    machine's memory for the SDPs it solves (:func:`coop.sdp.memory.share`)."""
    from coop.sdp import memory

    interrupts.worker_start(parent)
    memory.share(workers)


@contextlib.contextmanager
def _pool(workers: int):
    """``--workers`` processes for the library's ``executor``, or none for one worker."""
    limit = WORKERS_PER_CPU * (os.cpu_count() or 1)
    if workers > limit:
        raise InputError(
            "--workers", f"at most {limit} ({WORKERS_PER_CPU} per CPU)", repr(workers)
        )
    if workers <= 1:
        yield None
        return
    executor = None
    try:
        with interrupts.held():  # a Ctrl-C now would orphan a forked but unrecorded worker
            executor = concurrent.futures.ProcessPoolExecutor(
                workers, initializer=_worker_start, initargs=(os.getpid(), workers)
            )
            executor.submit(int).result()  # every worker is forked (and recorded) here
        yield executor
    finally:
        if executor is not None:  # an interrupt reaches the workers too: end them, not wait
            # taken before shutdown(), which drops the executor's record of its processes and
            # of its result pipe
            processes = list((getattr(executor, "_processes", None) or {}).values())
            results = getattr(executor, "_result_queue", None)
            manager = getattr(executor, "_executor_manager_thread", None)
            executor.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.terminate()
            for process in processes:
                process.join(WORKER_END)
            # A worker ended while it sent a result leaves the executor's thread reading the
            # rest of that message, and CPython 3.11 joins that thread at exit: the command
            # would print and then hang. With the workers gone, this process holds the pipe's
            # last write end; closing it turns the wait into end-of-file, and the thread ends.
            writer = getattr(results, "_writer", None)
            if writer is not None:
                writer.close()
            # ... and is waited for here: ending at the interpreter's exit, it raced CPython
            # 3.11's exit hook, which then wrote to the pipe it was closing and printed
            # "Exception ignored ... Bad file descriptor" after the command's one line
            if manager is not None:
                manager.join(WORKER_END)


def _strict(value, path: str = ""):
    """``value`` with every non-finite float replaced by ``None`` (JSON has no NaN), and the
    paths of those it replaced. The library reports diverged quantities as ``None`` with a reason
    itself; this is the edge's guarantee that ``--json`` is JSON whatever a result holds."""
    if isinstance(value, float) and not math.isfinite(value):
        return None, [path or "(top)"]
    if isinstance(value, dict):
        out, bad = {}, []
        for k, v in value.items():
            out[k], b = _strict(v, f"{path}.{k}" if path else str(k))
            bad += b
        return out, bad
    if isinstance(value, (list, tuple)):
        items = [_strict(v, f"{path}[{i}]") for i, v in enumerate(value)]
        return [v for v, _ in items], [p for _, b in items for p in b]
    return value, []


def _emit(args, out: dict, render) -> int:
    """Print a command's JSON object (``--json``, strict: no NaN or Infinity, see :func:`_strict`)
    or its text rendering (:mod:`coop.cli.report`)."""
    if args.json:
        clean, replaced = _strict(out)
        if replaced:
            clean["non_finite"] = {
                "paths": replaced,
                "note": "values that were not finite numbers, written as null",
            }
        print(json.dumps(clean, indent=1, allow_nan=False))
    else:
        render(out)
        report.logs_read(out)
    return 0


def _units_converted(paths, kind) -> dict:
    """The logs among ``paths`` (as given) whose headers stated another unit, and how each such
    column was converted (:func:`coop.identification.logs.converted_units`); ``kind`` is a key
    of ``logs.KINDS`` or the expected columns themselves."""
    from coop.identification import logs

    expected = logs.KINDS[kind] if isinstance(kind, str) else kind
    found = {str(p): logs.converted_units(p, expected) for p in paths}
    return {p: columns for p, columns in found.items() if columns}


def cmd_switched(args) -> int:
    from coop import spec as spec_io  # models and scipy load for a command, not for --help

    system = spec_io.load_switched(args.spec)
    kappas = parse_kappa(args.kappa)
    validation.integer_at_least("--m", args.m, 1)
    if args.m > system.N:  # checked here, 1-based, as the user wrote it
        raise InputError("--m", f"a subsystem index in 1..{system.N}", repr(args.m))
    m = args.m - 1
    from coop.switched import study  # the solver stack loads only for a command that solves

    with _options(metzler_step="--metzler-step", steps="--steps", solver="--solver"):
        result = study.run(
            system,
            kappas,
            args.metzler_step,
            args.steps,
            m=m,
            solver=args.solver,
            progress=not (args.json or args.quiet),
        )
    rows, met = result
    out = {"results": [r.to_dict() for r in rows], "partial": result.partial}
    if result.infeasible:  # periods without a feasible sequence (the others are in results)
        out["infeasible"] = [{"kappa": k, "reason": why} for k, why in result.infeasible]
    if result.unsolved:  # periods at which the solver decided no sequence
        out["unsolved"] = [{"kappa": k, "reason": why} for k, why in result.unsolved]
    if met is not None:
        out["metzler"] = met.to_dict()
    return _emit(args, out, lambda o: report.switched(o, args.metzler_step))


def _identify_suspension(args) -> int:
    from coop.identification import suspension_fit

    if not args.logs:
        raise InputError(
            "LOG", "one or more suspension logs (time_s, road_m, sprung_m, unsprung_m, force_N)"
        )
    with _options(Ms="--Ms"):
        fit = suspension_fit.identify_suspension(
            args.logs,
            args.validate,
            Ms=args.Ms,
            friction=False if args.no_friction else (args.friction or None),
        )
    out = fit.to_dict()
    out["units_converted"] = _units_converted(args.logs + args.validate, "suspension")
    return _emit(args, out, report.suspension)


def _identify_ip02(args) -> int:
    from coop.identification import cart_pendulum

    if not args.logs:
        raise InputError(
            "LOG", "one or more IP02 runs (time_s, voltage_V, cart_position_m, pendulum_angle_rad)"
        )
    held = {"lp": args.lp, "Mp": args.Mp}[args.hold]
    with _options(parameter_set="--sheet", **{args.hold: f"--{args.hold}"}):
        fit = cart_pendulum.identify_cart_pendulum(
            args.logs, args.validate, sheet=args.sheet, hold=args.hold, held_value=held
        )
    out = fit.to_dict()
    out["units_converted"] = _units_converted(args.logs + args.validate, "ip02")
    return _emit(args, out, report.ip02_run)


def _folders_as_logs(paths, option: str) -> list:
    """``paths`` with each folder among them replaced by the logs it holds, sorted by name
    (:func:`coop.identification.logs.files`: CSV, MAT and LVM files)."""
    from coop.identification import logs

    out = []
    for path in paths:
        if not os.path.isdir(path):
            out.append(path)
            continue
        found = [str(f) for f in logs.files(path)]
        if not found:
            raise InputError(
                option,
                f"a log, or a folder holding logs ({', '.join(logs.LOG_FILES)})",
                f"the folder {path}, which holds none",
            )
        out += found
    return out


def cmd_identify(args) -> int:
    from coop.identification import thesis_ip02

    args.logs = _folders_as_logs(args.logs, "LOG")
    args.validate = _folders_as_logs(args.validate, "--validate")
    args.without_mass = _folders_as_logs(args.without_mass, "--without-mass")
    args.with_mass = _folders_as_logs(args.with_mass, "--with-mass")
    if args.what == "suspension":
        return _identify_suspension(args)
    if args.what == "ip02":
        return _identify_ip02(args)
    if args.what == "car":
        if not args.without_mass:
            raise InputError("--without-mass", "one or more step logs without the added mass")
        if not args.with_mass:
            raise InputError("--with-mass", "one or more step logs with the added mass")
        with _options(added_mass="--added-mass", method="--method"):
            res = thesis_ip02.identify_car(
                [thesis_ip02.fit_step_log(p, args.fit) for p in args.without_mass],
                [thesis_ip02.fit_step_log(p, args.fit) for p in args.with_mass],
                args.added_mass,
                **_given(method=args.method),
            )
        out = res.to_dict()
        out["units_converted"] = _units_converted(args.without_mass + args.with_mass, "car")
        return _emit(args, out, report.car)
    else:
        if len(args.logs) != 1:
            raise InputError(
                "LOG.csv", "exactly one free-oscillation log", f"{len(args.logs)} files"
            )
        with _options(Mp="--Mp", lp="--lp", g="--g", t_max="--t-max", method="--method"):
            res = thesis_ip02.identify_pendulum_log(
                args.logs[0],
                0.230 if args.Mp is None else args.Mp,
                0.3302 if args.lp is None else args.lp,
                args.g,
                t_max=args.t_max,
                **_given(method=args.method),
            )
        out = res.to_dict()
        out["file"] = str(args.logs[0])
        out["units_converted"] = _units_converted(args.logs, "pendulum")
        return _emit(args, out, report.pendulum)


ARTEFACTS = (
    "table-2.1",
    "table-3.2",
    "table-3.3",
    "table-3.4",
    "eq-3.30",
    "eq-3.33",
    "example-4",
    "table-4.1",
)


def cmd_design(args) -> int:
    from coop import spec as spec_io

    net = spec_io.load_network(args.spec)  # validated before the solver loads
    from coop.cooperative.search import design

    kappas = parse_kappa(args.kappa)
    workers = validation.integer_at_least("--workers", args.workers, 1)
    with (
        _pool(workers if args.engine == "fast" else 1) as executor,
        _options(kappa="--kappa", solver="--solver"),
    ):
        result = design(
            net,
            kappas,
            engine=args.engine,
            executor=executor,
            solver=args.solver,
            progress=not (args.json or args.quiet),
            cost=args.cost,
            robust=args.robust,
        )
    out = result.to_dict()
    out["search"]["workers"] = workers if args.engine == "fast" else 1
    if args.engine != "fast" and workers > 1:
        out["search"]["workers_note"] = (
            f"--workers {workers} unused: the exhaustive engine runs serially, as the thesis's "
            "appendix does; --engine fast runs on the workers"
        )
    return _emit(args, out, report.design)


def cmd_compare(args) -> int:
    from coop import spec as spec_io

    net = spec_io.load_network(args.spec)  # validated before the solver loads
    from coop.cooperative import packet_loss, schedulers

    try:
        kappa = int(args.kappa)
    except ValueError:
        raise InputError("--kappa", "one integer period", repr(args.kappa)) from None
    if kappa < 1:
        raise InputError("--kappa", "an integer >= 1", repr(args.kappa))
    if args.loss is not None:
        packet_loss.probability(args.loss, "--loss")
    packet_loss.check_trials(args.trials, "--trials")
    validation.integer_at_least("--seed", args.seed, 0)
    validation.integer_at_least("--workers", args.workers, 1)
    with _options(kappa="--kappa"):
        comparison = schedulers.compare(net, kappa, cost=args.cost, robust=args.robust)
    out = comparison.to_dict()
    if args.robust:
        out["robust"] = dict(comparison.design.certificate.robust)
    if args.loss is not None:
        try:
            with _pool(args.workers) as executor:
                study = packet_loss.loss_study(
                    comparison, args.loss, args.trials, seed=args.seed, executor=executor
                )
            out["loss"] = study.to_dict()
        except KeyboardInterrupt:  # before any trial finished: the comparison itself is done
            out["loss"] = None
            out["loss_interrupted"] = True
    return _emit(args, out, report.compare)


def cmd_analyze_log(args) -> int:
    from coop import spec as spec_io
    from coop.cooperative import analysis as cooperative_analysis
    from coop.cooperative import measured_cost
    from coop.identification import logs
    from coop.lab import closed_loop
    import numpy as np

    net = spec_io.load_network(args.spec)
    log = closed_loop.read_log(args.log, [(sp.n, sp.m) for sp in net.plants])
    logs.sample_period(log.t, str(args.log), h=net.h)  # a real-time loop's timestamps jitter
    cost = measured_cost.measured_cost(net, log.x, log.u)
    out = {
        **cost.to_dict(),
        "h": net.h,
        "served_fraction": [float(np.mean(log.sigma == i)) for i in range(net.N)],
    }
    # the Lab 2 log's only column with a unit
    out["units_converted"] = _units_converted([args.log], {"time_s": "s"})
    if args.design:
        seq, gains = spec_io.design_law(
            spec_io.load_design(args.design, "--design"), net, "--design"
        )
        an = cooperative_analysis.corollary_4_1(net, gains, seq)
        out["guaranteed_cost"] = an.cost
        out["bound_from_start"] = measured_cost.bound_from_start(an, [x[0] for x in log.x])
        out["note"] = (
            "bound_from_start holds for the linear model without disturbances from the "
            "log's first state (Theorem 4.1's Lyapunov argument)"
        )
    return _emit(args, out, report.measured)


def cmd_analyze(args) -> int:
    from coop import spec as spec_io
    from coop.cooperative import analysis as cooperative_analysis

    if args.log is not None:
        if args.sequence is not None or args.gains is not None:
            raise InputError("--log", "either --log [--design] or --sequence with --gains", "both")
        return cmd_analyze_log(args)
    if args.design is not None:
        raise InputError("--design", "given with --log", "without --log")
    if args.sequence is None or args.gains is None:
        raise InputError(
            "--sequence" if args.sequence is None else "--gains",
            "a value (or --log LOG for a Lab 2 log)",
            "missing",
        )
    net = spec_io.load_network(args.spec)
    try:
        # 1,2,1,2 or as the thesis and coop's output print it, (1 2 1 2)
        inner = args.sequence.strip().strip("()[]").strip()
        printed = [int(v) for v in re.split(r"\s*,\s*|\s+", inner)]  # '1,,2': int('') fails
    except ValueError:
        raise InputError(
            "--sequence",
            "1-based plant indices, e.g. 1,2,1,2 or (1 2 1 2)",
            repr(args.sequence),
        ) from None
    bad = [v for v in printed if not 1 <= v <= net.N]
    if bad:  # checked here, 1-based, as the user wrote it (the library checks 0-based indices)
        raise InputError("--sequence", f"plant indices in 1..{net.N}", f"{bad[0]}")
    seq = zero_based(printed)
    require_serves_all("--sequence", seq, net.N)
    gains = spec_io.gains(spec_io.load_design(args.gains, "--gains"), net, "--gains")
    res = cooperative_analysis.corollary_4_1(net, gains, seq)
    return _emit(args, res.to_dict(), report.analyze)


def cmd_export(args) -> int:
    from coop.export import controller, render

    cutoff = None if args.velocity_filter_hz == 0 else args.velocity_filter_hz
    if cutoff is not None and not (math.isfinite(cutoff) and cutoff > 0):
        raise InputError(
            "--velocity-filter-hz",
            "a corner frequency > 0 [Hz] (0: no filter)",
            repr(args.velocity_filter_hz),
        )
    data = controller.load(args.spec, args.design, scheduler=args.scheduler, cutoff_hz=cutoff)
    with _options(out_dir="--out"):
        paths = render.write(data, args.target, args.out)
    out = {
        "target": args.target,
        "files": [str(p) for p in paths],
        "scheduler": data.scheduler,
        "kappa": data.kappa,
        "sequence": one_based(data.sequence),
        "h": data.network.h,
        "velocity_filter_hz": cutoff,
        "filter_pole": data.filter_pole,
        "operations": render.operations(data),
        "stack_bytes": render.stack(data),
        "provenance": data.provenance,
        "build": ("cc -std=c99 -O2 -c coop_controller.c" if args.target == "c" else None),
    }
    return _emit(args, out, report.export)


def cmd_lab(args) -> int:
    if args.what == "step-test":
        from coop.lab import step_test
        from coop.plants import ip02

        if args.spec is not None or args.design is not None:
            raise InputError("lab step-test", "no SPEC or --design (it uses --sheet)", "given")
        with _options(parameter_set="--sheet"):
            p = ip02.parameter_set(args.sheet)
        try:
            volts = [float(v) for v in args.voltages.split(",")]
        except ValueError:
            raise InputError(
                "--voltages", "comma-separated voltages, e.g. 2.5,3,3.5,4", repr(args.voltages)
            ) from None
        with _options(voltages="--voltages", added_mass_kg="--added-mass"):
            rows = step_test.step_durations(
                p, volts, start=args.start, added_mass_kg=args.added_mass
            )
        out = {
            "sheet": p.name,
            "start": args.start,
            "travel_limit_m": step_test.TRAVEL_LIMIT_M,
            "margin": step_test.MARGIN,
            "steps": [r.to_dict() for r in rows],
        }
        return _emit(args, out, report.step_test)
    from coop import spec as spec_io
    from coop.cooperative import start_limits

    if args.spec is None or args.design is None:
        raise InputError(
            "SPEC" if args.spec is None else "--design", "a value for lab start", "missing"
        )
    data = spec_io.load(args.spec)
    net = spec_io.network_spec(data)
    rigs = spec_io.rig(data, net)
    seq, gains = spec_io.design_law(spec_io.load_design(args.design, "--design"), net, "--design")
    rows = start_limits.start_limits(
        net, gains, seq, [rig.u_max for rig in rigs], scheduler=args.scheduler
    )
    out = {
        "scheduler": args.scheduler,
        "start": [r.to_dict() for r in rows],
        "note": "x_i[0] = scale * H_i with the other plants at rest; the largest scale whose "
        "linear run stays within u_max",
    }
    return _emit(args, out, report.start)


def _table_4_1(progress: bool) -> dict:
    from coop.reproduce import chapter4

    ew = chapter4.experiment_weights()
    rows = chapter4.table_4_1(ew.network, progress=progress)
    return {
        "rows": [r.to_dict() for r in rows],
        "weights": {
            "scales": ew.scales.tolist(),
            "note": "output weights recovered from the published gains and costs; "
            "see the book, chapter 'The experiment'",
        },
    }


def _reproducers() -> dict:
    """The artefacts of ``reproduce``: name -> (function of ``progress``, text renderer)."""
    from coop.reproduce import chapter2, chapter3, chapter4

    return {
        "table-2.1": (
            lambda progress: chapter2.table_2_1(progress=progress).to_dict(),
            report.table_2_1,
        ),
        "table-3.2": (lambda progress: chapter3.table_3_2().to_dict(), report.table_3_2),
        "table-3.3": (lambda progress: chapter3.table_3_3().to_dict(), report.table_3_3),
        "table-3.4": (
            lambda progress: {k: r.to_dict() for k, r in chapter3.table_3_4().items()},
            report.table_3_4,
        ),
        "eq-3.30": (
            lambda progress: chapter3.eq_3_30().to_dict(),
            lambda r: report.matrices("Eq. (3.30)", r),
        ),
        "eq-3.33": (
            lambda progress: chapter3.eq_3_33().to_dict(),
            lambda r: report.matrices("Eq. (3.33)", r),
        ),
        "example-4": (lambda progress: chapter4.example_4().to_dict(), report.example_4),
        "table-4.1": (_table_4_1, report.table_4_1),
    }


def cmd_reproduce(args) -> int:
    if args.artefact not in ARTEFACTS:
        raise InputError("artefact", "one of: " + ", ".join(ARTEFACTS), repr(args.artefact))
    compute, render = _reproducers()[args.artefact]
    return _emit(args, compute(not (args.json or args.quiet)), render)


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors in one line, like every other error of ``coop``
    (``--help`` still prints the usage)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # a word that starts with a minus and a digit is a value, not an option: argparse alone
        # takes only -3 and -2.5 as values, so --voltages -3,3 and --kappa -2-4 read as options
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):
        self.exit(2, f"coop: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m coop``: one subcommand per command of the module's
    docstring."""
    from coop import __version__

    parser = _Parser(prog="python -m coop", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"coop {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("switched", help="Corollary 2.1 / Theorem 2.2 study of a switched system")
    p.add_argument("spec", help="YAML or JSON spec (see coop.spec)")
    p.add_argument("--kappa", default="2-6", help="kappa or a range, e.g. 4 or 2-6 (default 2-6)")
    p.add_argument(
        "--metzler-step",
        type=float,
        default=None,
        help="also solve Theorem 2.2 on a Metzler grid of this step (e.g. 0.1)",
    )
    p.add_argument(
        "--steps",
        type=int,
        default=None,
        help="simulation steps (default: 10 s / h, or 100 without h)",
    )
    p.add_argument("--m", type=int, default=1, help="sigma[-1], 1-based: x[0] = H_m (default 1)")
    p.add_argument("--solver", default=None, help="cvxpy solver (default CLARABEL)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")

    p = sub.add_parser("design", help="Theorem 4.2 co-design for N plants (chapter 4)")
    p.add_argument("spec", help="YAML or JSON network spec (see coop.spec)")
    p.add_argument("--kappa", default="4", help="kappa or a range, e.g. 4 or 2-7 (default 4)")
    p.add_argument(
        "--engine",
        default="fast",
        choices=["fast", "exhaustive"],
        help="fast: bounded DP over patterns (default); exhaustive: every sequence, as the thesis",
    )
    p.add_argument(
        "--workers", type=int, default=1, help="processes for the fast engine (default 1)"
    )
    p.add_argument("--solver", default=None, help="cvxpy solver (default CLARABEL)")
    p.add_argument(
        "--cost",
        default="impulse",
        choices=["impulse", "average"],
        help="impulse at phase 0 (the thesis's, default) or the mean over the phases",
    )
    p.add_argument(
        "--robust",
        action="store_true",
        help="one gain per plant for every vertex of its polytope ('vertices' in the spec)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("compare", help="six schedulers side by side, optionally under packet loss")
    p.add_argument("spec", help="YAML or JSON network spec (see coop.spec)")
    p.add_argument("--kappa", required=True, help="the period (one integer >= N)")
    p.add_argument(
        "--cost",
        default="impulse",
        choices=["impulse", "average"],
        help="impulse at phase 0 (the thesis's, default) or the mean over the phases",
    )
    p.add_argument(
        "--loss",
        type=float,
        default=None,
        metavar="P",
        help="probability in [0, 1) that an update is lost",
    )
    p.add_argument("--trials", type=int, default=1000, help="Monte Carlo trials (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument("--workers", type=int, default=1, help="processes for Monte Carlo (default 1)")
    p.add_argument(
        "--robust",
        action="store_true",
        help="the periodic design is robust over the spec's vertices",
    )

    p = sub.add_parser(
        "analyze",
        help="Corollary 4.1: guaranteed cost of given gains and sequence, "
        "or the measured cost of a Lab 2 log",
    )
    p.add_argument("spec", help="YAML or JSON network spec")
    p.add_argument(
        "--sequence", default=None, help="1-based, e.g. 1,2,1,2 or, as printed, '(1 2 1 2)'"
    )
    p.add_argument("--gains", default=None, help="JSON with the design output's 'plants' layout")
    p.add_argument("--log", default=None, metavar="CSV", help="a Lab 2 log (see the lab handout)")
    p.add_argument(
        "--design",
        default=None,
        metavar="JSON",
        help="with --log: the design's JSON, for the bound of the log's start",
    )

    p = sub.add_parser("export", help="the design as a real-time controller in C99 or Python")
    p.add_argument("spec", help="YAML or JSON network spec (with the rigs' u_max and measure)")
    p.add_argument("--design", required=True, metavar="JSON", help="the output of design --json")
    p.add_argument("--target", required=True, choices=["c", "python"])
    p.add_argument("--out", required=True, metavar="DIR", help="directory to write into")
    p.add_argument(
        "--scheduler",
        default="coordinator",
        choices=["coordinator", "periodic"],
        help="rule (4.21) or the periodic sequence (default coordinator)",
    )
    p.add_argument(
        "--velocity-filter-hz",
        type=float,
        default=3.0,
        metavar="F",
        help="corner of the velocity estimator's low-pass [Hz] (default 3, chosen in "
        "chapter 5; 0: none)",
    )

    p = sub.add_parser(
        "lab", help="the lab handout's procedures: step-test durations, start limits"
    )
    p.add_argument("what", choices=["step-test", "start"])
    p.add_argument("spec", nargs="?", default=None, help="lab start: the network spec")
    p.add_argument("--design", default=None, metavar="JSON", help="lab start: the design's JSON")
    p.add_argument("--scheduler", default="coordinator", choices=["coordinator", "periodic"])
    p.add_argument(
        "--sheet",
        default="identified",
        help="step-test: the IP02 parameter set (default identified, Table 3.2)",
    )
    p.add_argument("--voltages", default="2.5,3,3.5,4", help="step-test: the step voltages [V]")
    p.add_argument(
        "--start",
        default="centre",
        choices=["centre", "end"],
        help="step-test: the cart starts at the centre or at -0.35 m (default centre)",
    )
    p.add_argument(
        "--added-mass", type=float, default=0.369, help="step-test: Mk [kg] (default 0.369)"
    )

    p = sub.add_parser(
        "identify", help="identify the IP02 or the active suspension from logs (chapter 3)"
    )
    p.add_argument("what", choices=["car", "pendulum", "ip02", "suspension"])
    p.add_argument(
        "logs",
        nargs="*",
        help="pendulum: the free-oscillation log; ip02, suspension: training logs (a folder "
        "stands for the CSV, MAT and LVM files it holds)",
    )
    p.add_argument(
        "--validate",
        nargs="+",
        default=[],
        metavar="CSV",
        help="ip02, suspension: logs only to report the fit on",
    )
    p.add_argument(
        "--sheet",
        default=None,
        help="ip02: the rig's sheet parameter set (quanser-sheet, sheet-medium, ...; default: the "
        "one the first log's sidecar names, else quanser-sheet)",
    )
    p.add_argument(
        "--hold",
        default="lp",
        choices=["lp", "Mp"],
        help="ip02: the measured quantity that splits the coupling Mp lp (default lp)",
    )
    p.add_argument(
        "--Ms",
        type=float,
        default=2.45,
        help="suspension: the held sprung mass [kg] (default 2.45, the sheet's)",
    )
    friction = p.add_mutually_exclusive_group()  # one of them, or the held-out choice
    friction.add_argument(
        "--no-friction",
        action="store_true",
        help="suspension: fit the linear model alone, without the plates' Coulomb friction",
    )
    friction.add_argument(
        "--friction",
        action="store_true",
        help="suspension: fit the model with the plates' Coulomb friction (default: the "
        "friction or the linear model, whichever fits held-out blocks of the logs better)",
    )
    p.add_argument("--without-mass", nargs="+", default=[], metavar="CSV", help="car step logs")
    p.add_argument(
        "--with-mass",
        nargs="+",
        default=[],
        metavar="CSV",
        help="car step logs with the added mass",
    )
    p.add_argument("--added-mass", type=float, default=0.369, help="Mk [kg] (default 0.369)")
    p.add_argument(
        "--fit",
        default="least-squares",
        choices=["least-squares", "63%"],
        help="per-run fit (default least-squares; 63%% is the thesis's method)",
    )
    p.add_argument(
        "--method",
        default=None,
        help="car: coulomb (default) or thesis; pendulum: corrected (default) or thesis",
    )
    p.add_argument(
        "--Mp",
        type=float,
        default=None,
        help="pendulum mass [kg] (pendulum: default 0.230; ip02 with --hold Mp: default the "
        "sheet's)",
    )
    p.add_argument(
        "--lp",
        type=float,
        default=None,
        help="pivot to centre of mass [m] (pendulum: default 0.3302; ip02: default the sheet's)",
    )
    p.add_argument("--g", type=float, default=9.81, help="gravity [m/s^2]")
    p.add_argument(
        "--t-max", type=float, default=None, help="pendulum: use extrema before this time [s]"
    )

    p = sub.add_parser("reproduce", help="a thesis artefact beside its published values")
    p.add_argument("artefact", help=", ".join(ARTEFACTS))
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    for name, p in sub.choices.items():  # every command: --json, and its cmd_ function
        p.add_argument("--json", action="store_true", help="print one JSON object")
        p.set_defaults(func=globals()[f"cmd_{name}"])
    return parser


def main(argv=None) -> int:
    """Run one command. The exit status is 0; 2 for bad input (one line naming the field); 1 for
    a solver failure, an infeasible problem, a numerical failure or an implausible result (one
    line saying which); 130 when interrupted. No traceback reaches the terminal: an error that
    is none of these is a bug of ``coop``, reported in one line that asks for a report.

    Ctrl-C is handled as :mod:`coop.interrupts` says while the command runs; the caller's own
    handler is put back when it returns (``python -m coop`` ignores Ctrl-C from then on). The
    libraries' Python warnings are not printed, so that an error stays one line (``python -W
    default -m coop ...`` shows them)."""
    previous = interrupts.install()  # Ctrl-C is KeyboardInterrupt again, also in lazy imports
    try:
        with warnings.catch_warnings():
            if not sys.warnoptions:  # a library's warning is not a line of ours (-W shows them)
                warnings.simplefilter("ignore")
            return _run(argv)
    finally:
        interrupts.restore(previous)


def _run(argv) -> int:
    """:func:`main` without the installing and restoring of the interrupt handler."""
    try:  # the libraries load lazily, so an interrupt may land while the parser is built too
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        print(interrupts.NOTHING_FOUND, file=sys.stderr)
        return 130
    try:
        code = args.func(args)
        # the result is out: an interrupt from here to the exit changes nothing, and must not
        # turn a finished run into a killed one
        interrupts.finish()
        return code
    except InputError as exc:
        print(f"coop: error: {exc}", file=sys.stderr)
        return 2
    except UnverifiedDesign as exc:
        # the design is not printed as one; with --json it is there to inspect, under its own key
        if getattr(args, "json", False):
            clean, _ = _strict({"unverified_design": exc.design.to_dict(), "error": str(exc)})
            print(json.dumps(clean, indent=1, allow_nan=False))
        print(f"coop: error: {exc}", file=sys.stderr)
        return 1
    except CoopError as exc:
        print(f"coop: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(interrupts.NOTHING_FOUND, file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except MemoryError:
        print(
            "coop: error: out of memory (the problem is larger than this machine holds)",
            file=sys.stderr,
        )
        return 1
    except Exception as exc:  # noqa: BLE001 (the last guard: one line, never a traceback)
        return _last_guard(exc)


def _last_guard(exc: Exception) -> int:
    """The one line for an error that is none of ``coop``'s own, and its exit status."""
    if interrupts.caused_by_interrupt(exc):  # e.g. pybind11's ImportError around a Ctrl-C
        print(interrupts.NOTHING_FOUND, file=sys.stderr)
        return 130
    first = (str(exc).splitlines() or [""])[0]
    if isinstance(exc, (ArithmeticError, ValueError)):  # numpy's LinAlgError is a ValueError
        print(f"coop: error: numerical failure ({type(exc).__name__}: {first})", file=sys.stderr)
        return 1
    print(
        f"coop: internal error ({type(exc).__name__}: {first}); please report it with the "
        "command line that caused it",
        file=sys.stderr,
    )
    return 1
