"""Everything an exported controller holds, read from a spec and a design's JSON and checked
against each other (``python -m coop export``; beyond the thesis).

The design's JSON (``python -m coop design --json``) gives the sequence, the gains and the
coordinator's tables ``S_i[k]``, ``R_i[k]`` (its ``controller`` key); the spec gives the plants,
their rigs' measurements and actuator limits (:func:`coop.spec.rig`). Before anything is
written, the tables are rebuilt from the spec and the gains (Corollary 4.1 and
:func:`coop.cooperative.analysis.coordinator_tables`) and must agree with the JSON's: a design
of another spec, or a hand-edited one, is refused. So is a design whose certificate is not
verified.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coop import spec as spec_io
from coop.cooperative import analysis as cooperative_analysis
from coop.cooperative.model import Network
from coop.errors import InputError
from coop.lab.estimator import FilteredDerivative, pole
from coop.lab.rig_controller import RigController
from coop.switched import rules

__all__ = [
    "SCHEDULERS",
    "DEFAULT_CUTOFF_HZ",
    "TABLE_TOLERANCE",
    "ExportData",
    "load",
    "from_design",
]

#: The schedulers an exported controller can run.
SCHEDULERS = ("coordinator", "periodic")
#: Corner of the velocity estimator's low-pass [Hz] unless ``--velocity-filter-hz`` says otherwise.
DEFAULT_CUTOFF_HZ = 3.0
#: How far the design's tables may be from those rebuilt from the spec (relative, max-norm).
TABLE_TOLERANCE = 1e-8


@dataclass(frozen=True)
class ExportData:
    """The controller's contents (what the templates render).

    Attributes
    ----------
    network : Network
    rigs : tuple of RigPlant
    sequence : tuple of int
        0-based, phase 0 first.
    gains : tuple of (L, K)
    tables : tuple of (S list, R list)
        Per plant, over the phases (:func:`~coop.cooperative.analysis.coordinator_tables`).
    scheduler : str
        ``"coordinator"`` (rule 4.21) or ``"periodic"`` (eq. 4.4).
    cutoff_hz : float or None
        The velocity estimator's corner (``None``: plain backward differences).
    provenance : dict
        ``spec``, ``spec_sha256``, ``design_sha256`` and ``coop`` version.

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
    >>> export.sequence, export.scheduler
    ((1, 0), 'coordinator')
    """

    network: Network
    rigs: tuple
    sequence: tuple
    gains: tuple
    tables: tuple
    scheduler: str
    cutoff_hz: float | None
    provenance: dict

    @property
    def kappa(self) -> int:
        """The period of the schedule."""
        return len(self.sequence)

    @property
    def filter_pole(self) -> float:
        """``a`` of the filtered derivative (:func:`coop.lab.estimator.pole`)."""
        return pole(self.cutoff_hz, self.network.h)

    def library_law(self) -> RigController:
        """The same law as the library computes it (:class:`~coop.lab.rig_controller.RigController`
        with the rule objects of :mod:`coop.switched.rules`, Corollary 4.1 solved afresh), not
        from this export's tables: the reference the exported code is held to."""
        net = self.network
        if self.scheduler == "coordinator":
            system = cooperative_analysis.closed_loop_system(net, self.gains)
            an = cooperative_analysis.corollary_4_1(net, self.gains, self.sequence)
            rule = cooperative_analysis.coordinator(system, an)
        else:
            rule = rules.periodic(self.sequence, net.N)
        estimators = [FilteredDerivative(r.measurement, net.h, self.cutoff_hz) for r in self.rigs]
        return RigController(self.gains, rule, estimators, [r.limit for r in self.rigs])


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def from_design(
    net: Network,
    rigs,
    sequence,
    gains,
    *,
    scheduler: str = "coordinator",
    cutoff_hz: float | None = DEFAULT_CUTOFF_HZ,
    provenance: dict | None = None,
) -> ExportData:
    """The controller of a design given in memory (the tables computed here).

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
    >>> len(export.tables), len(export.gains)  # the coordinator's tables and gains per plant
    (2, 2)
    """
    if scheduler not in SCHEDULERS:
        raise InputError("scheduler", " or ".join(SCHEDULERS), repr(scheduler))
    if len(rigs) != net.N:
        raise InputError("rigs", f"one per plant ({net.N})", f"{len(rigs)}")
    pole(cutoff_hz, net.h)  # validates the cutoff
    g = cooperative_analysis.as_gains(net, gains)
    analysis = cooperative_analysis.corollary_4_1(net, g, sequence)
    tables = cooperative_analysis.coordinator_tables(net, g, analysis)
    from coop import __version__

    return ExportData(
        net,
        tuple(rigs),
        tuple(analysis.sequence),
        tuple((x.L, x.K) for x in g),
        tables,
        scheduler,
        cutoff_hz,
        {"coop": __version__, **(provenance or {})},
    )


def _table(value, where: str, d: int) -> np.ndarray:
    try:
        m = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(where, f"a {d} x {d} matrix of numbers", type(value).__name__) from None
    if m.shape != (d, d) or not np.all(np.isfinite(m)):
        raise InputError(where, f"a finite {d} x {d} matrix", f"shape {m.shape}")
    return m


def load(
    spec_path,
    design_path,
    *,
    scheduler: str = "coordinator",
    cutoff_hz: float | None = DEFAULT_CUTOFF_HZ,
) -> ExportData:
    """The controller of ``design_path`` (a ``design --json`` file) for ``spec_path``.

    Raises
    ------
    InputError
        A spec or design that is malformed, a design of another spec (plants, sizes, period or
        tables that differ), a design without the ``controller`` data, or one whose certificate
        is not verified, naming the field.

    Examples
    --------
    From files, as ``python -m coop export`` reads them:

    >>> import json, tempfile
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.examples import two_integrators_spec
    >>> from coop.export import controller
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = (folder / "spec.json").write_text(json.dumps(two_integrators_spec()))
    >>> d = coop.design(coop.load_network(folder / "spec.json"), 2)
    >>> _ = (folder / "design.json").write_text(json.dumps(d.to_dict()))
    >>> controller.load(folder / "spec.json", folder / "design.json").sequence
    (1, 0)
    """
    spec_path, design_path = Path(spec_path), Path(design_path)
    data = spec_io.load(spec_path)
    net = spec_io.network_spec(data)
    rigs = spec_io.rig(data, net)
    d = spec_io.load_design(design_path, "design file")
    for key in ("sequence", "plants", "certificate", "controller", "h"):
        if key not in d:
            raise InputError(
                f"design file: {key}",
                "the key that `python -m coop design --json` writes",
                "missing (re-run the design with this version of coop)",
            )
    if not (isinstance(d["certificate"], dict) and d["certificate"].get("verified") is True):
        raise InputError(
            "design file: certificate.verified",
            "true (a certified design)",
            repr(
                d["certificate"].get("verified")
                if isinstance(d["certificate"], dict)
                else d["certificate"]
            ),
        )
    sequence, gains = spec_io.design_law(d, net, "design file")
    out = from_design(
        net,
        rigs,
        sequence,
        gains,
        scheduler=scheduler,
        cutoff_hz=cutoff_hz,
        provenance={
            "spec": spec_path.name,
            "spec_sha256": _sha256(spec_path),
            "design": design_path.name,
            "design_sha256": _sha256(design_path),
        },
    )
    ctrl = d["controller"]
    plants = ctrl.get("plants") if isinstance(ctrl, dict) else None
    if not isinstance(plants, list) or len(plants) != net.N:
        raise InputError(
            "design file: controller.plants", f"one entry per plant ({net.N})", "something else"
        )
    for i, (item, sp, (S, R)) in enumerate(zip(plants, net.plants, out.tables)):
        dim = sp.n + sp.m
        for name, ours in (("S", S), ("R", R)):
            given = item.get(name) if isinstance(item, dict) else None
            if not isinstance(given, list) or len(given) != out.kappa:
                raise InputError(
                    f"design file: controller.plants[{i}].{name}",
                    f"{out.kappa} matrices (one per phase)",
                    f"{len(given) if isinstance(given, list) else type(given).__name__}",
                )
            for k, (g, o) in enumerate(zip(given, ours)):
                m = _table(g, f"design file: controller.plants[{i}].{name}[{k}]", dim)
                scale = max(1.0, float(np.max(np.abs(o))))
                if np.max(np.abs(m - o)) > TABLE_TOLERANCE * scale:
                    raise InputError(
                        f"design file: controller.plants[{i}].{name}[{k}]",
                        "the table rebuilt from the spec and the gains (Corollary 4.1)",
                        f"a difference of {np.max(np.abs(m - o)):.3g}: a design of another spec, "
                        "or edited",
                    )
    return out
