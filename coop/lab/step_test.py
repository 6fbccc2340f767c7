"""How long each voltage step of Lab 1's car test may last before the cart reaches the end of its
track (beyond the thesis: the lab handout's step-test durations).

With the pendulum removed the car is eq. (3.13) with ``Mp = 0``: ``M x'' + Beq x' = Aeq V``,
``M = Meq + Mk`` (the added mass). A step of ``V`` held for ``T`` seconds from rest, then
``V = 0`` until the cart stops, moves it by ``x(T) + x'(T) M / Beq = Aeq V T / Beq``: the viscous
term brakes the coasting cart by exactly the distance its lag cost while accelerating, so the
stopping distance does not depend on the mass. Coulomb friction only shortens it. So a step of
``V`` may last at most ``T_max = travel Beq / (Aeq |V|)``, whatever mass is added.

:func:`step_durations` gives, for each voltage, ``T_max`` and a safe duration: ``T_max`` times a
margin (0.8 by default, for a ``Beq`` or ``Aeq`` off by 20 %), rounded down to 10 ms, together
with the time constant ``M / Beq`` that the step must exceed for the identification to see the
steady velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from coop import validation
from coop.errors import InputError
from coop.plants.ip02 import VOLTAGE_LIMIT_V, IP02Parameters

__all__ = ["TRAVEL_LIMIT_M", "MARGIN", "MAX_ADDED_MASS_FACTOR", "StepDuration", "step_durations"]

#: The handout's limit: no step may take the cart past +-0.35 m from the centre of the track.
TRAVEL_LIMIT_M = 0.35
#: The fraction of ``T_max`` the handout allows.
MARGIN = 0.8
#: Heaviest added mass, in multiples of the cart's ``Meq``: the IP02's weight (0.37 kg) is a
#: third of it; a mass ten times the cart's is no load the cart carries on its track.
MAX_ADDED_MASS_FACTOR = 10.0


@dataclass(frozen=True)
class StepDuration:
    """One step of the car test.

    Attributes
    ----------
    voltage_V : float
    max_s : float
        ``T_max``: the cart stops exactly at the limit.
    duration_s : float
        The safe duration (``MARGIN * T_max``, rounded down to 10 ms).
    travel_m : float
        Where the cart stops after the safe step (the model's), from its start.
    time_constants : dict
        ``M / Beq`` [s] without and with the added mass.

    Examples
    --------
    >>> from coop.lab.step_test import step_durations
    >>> from coop.plants.ip02 import parameter_set
    >>> s = step_durations(parameter_set("identified"), [2.5])[0]
    >>> s.voltage_V, s.duration_s <= s.max_s
    (2.5, True)
    """

    voltage_V: float
    max_s: float
    duration_s: float
    travel_m: float
    time_constants: dict

    def to_dict(self) -> dict:
        """One row of ``python -m coop lab step-test --json``."""
        return {
            "voltage_V": self.voltage_V,
            "max_s": self.max_s,
            "duration_s": self.duration_s,
            "travel_m": self.travel_m,
            "time_constants_s": dict(self.time_constants),
        }


def step_durations(
    p: IP02Parameters,
    voltages: Sequence[float],
    *,
    start: str = "centre",
    travel_limit_m: float = TRAVEL_LIMIT_M,
    margin: float = MARGIN,
    added_mass_kg: float = 0.369,
) -> list[StepDuration]:
    """Safe durations of car steps of ``voltages`` for the rig ``p`` (module docstring).

    ``start="centre"``: the cart starts at the centre and may travel ``travel_limit_m``;
    ``start="end"``: it starts at ``-travel_limit_m`` (against the steps' direction) and may
    travel twice that.

    Examples
    --------
    Higher voltages need shorter steps to stay on the track:

    >>> from coop.lab.step_test import step_durations
    >>> from coop.plants.ip02 import parameter_set
    >>> low, high = step_durations(parameter_set("identified"), [2.5, 4.0])
    >>> low.duration_s > high.duration_s
    True
    """
    travel_limit_m = validation.positive("travel_limit_m", travel_limit_m)
    if not 0 < margin <= 1:
        raise InputError("margin", "a number in (0, 1]", repr(margin))
    if start not in ("centre", "end"):
        raise InputError("start", "'centre' or 'end'", repr(start))
    added_mass_kg = float(added_mass_kg)
    if not math.isfinite(added_mass_kg) or added_mass_kg < 0:
        raise InputError("added_mass_kg", "a mass >= 0 [kg]", repr(added_mass_kg))
    if added_mass_kg > MAX_ADDED_MASS_FACTOR * p.Meq:
        raise InputError(
            "added_mass_kg",
            f"at most {MAX_ADDED_MASS_FACTOR:g} times the cart's Meq = {p.Meq:.3g} kg (the IP02's "
            "weight is 0.37 kg)",
            repr(added_mass_kg),
        )
    travel = travel_limit_m * (2 if start == "end" else 1)
    taus = {"without_mass": p.Meq / p.Beq, "with_mass": (p.Meq + added_mass_kg) / p.Beq}
    out = []
    for V in voltages:
        V = float(V)
        if not math.isfinite(V) or V == 0:
            raise InputError("voltages", "non-zero finite voltages", repr(V))
        if abs(V) > VOLTAGE_LIMIT_V:  # the power module would clip the step
            raise InputError(
                "voltages",
                f"steps of at most {VOLTAGE_LIMIT_V:g} V (the IP02 power module's limit)",
                repr(V),
            )
        t_max = travel * p.Beq / (p.Aeq * abs(V))
        duration = math.floor(margin * t_max * 100 + 1e-9) / 100
        out.append(StepDuration(V, t_max, duration, p.Aeq * abs(V) * duration / p.Beq, taus))
    return out
