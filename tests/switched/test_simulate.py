"""The sampled-data simulation (coop.switched.simulate.sampled_data) on what a real closed loop
can do: diverge."""

import numpy as np
import pytest

from coop.errors import NumericalError
from coop.switched import simulate


def test_a_sampled_data_run_that_overflows_stops_naming_the_plant_not_in_the_controller():
    """x' = 50 x under u = 0, h = 1 s: RK4 in 10 substeps grows it by 65.4^10 = 1.4e18 a period
    (not e^50), past 1e308 in the 17th (first guessed from e^50: the 15th). Expected: a
    NumericalError naming plant 2 and the time, raised before the controller is handed a
    non-finite state (chapter 5 at -p h 0.1 died in the virtual encoder's round(NaN) with
    'cannot convert float NaN to integer')."""
    handed = []

    def decide(n, t, xs):
        handed.append(all(np.all(np.isfinite(x)) for x in xs))
        return 0, [[0.0], [0.0]]

    stable = lambda t, x, u: -x  # noqa: E731
    unstable = lambda t, x, u: 50 * x  # noqa: E731
    with np.errstate(over="ignore", invalid="ignore"):
        with pytest.raises(
            NumericalError, match=r"^simulation: plant 2's state diverged .* by t = 17 s"
        ):
            simulate.sampled_data([stable, unstable], [[1.0], [1.0]], decide, 1.0, 100)
    assert len(handed) == 17 and all(handed)
