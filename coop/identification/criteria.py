"""How well a model explains a log: the fit criteria every identification reports.

``fit_percent`` is MATLAB's ``compare`` convention, the normalised RMSE fit
``100 (1 - |y - y_hat| / |y - mean(y)|)`` [%]: 100 for a perfect model, 0 for one that only knows
the mean, negative for a worse one.

For a k-step-ahead prediction re-initialised from the measured state, the raw fit of the predicted
signal is near 100 % for any model (the prediction starts at the measurement), so the
identifications score the predicted *change* ``y[n+k] - y[n]`` with the same formula instead: a
model that predicts no motion scores about 0 there.
"""

from __future__ import annotations

import numpy as np

from coop.errors import ImplausibleModel, InputError

__all__ = ["fit_percent", "near_sheet"]


def fit_percent(y, y_hat) -> float:
    """The normalised RMSE fit, ``100 (1 - |y - y_hat| / |y - mean(y)|)`` [%].

    Raises
    ------
    InputError
        If ``y`` does not vary (the fit is undefined then), or the two differ in shape.

    Examples
    --------
    >>> from coop.identification.criteria import fit_percent
    >>> y = [0.0, 1.0, 2.0]
    >>> fit_percent(y, y), fit_percent(y, [1.0, 1.0, 1.0])  # perfect; no better than the mean
    (100.0, 0.0)
    """
    y, y_hat = np.asarray(y, float), np.asarray(y_hat, float)
    if y.shape != y_hat.shape:
        raise InputError("y_hat", f"the shape of y, {y.shape}", f"{y_hat.shape}")
    spread = np.linalg.norm(y - y.mean())
    if spread == 0:
        raise InputError("y", "a signal that varies (its fit is undefined otherwise)")
    return float(100.0 * (1.0 - np.linalg.norm(y - y_hat) / spread))


def near_sheet(
    name: str, value: float, sheet: float, factor: float, cause: str, unit: str = ""
) -> None:
    """Refuse an identified ``value`` outside ``[sheet / factor, sheet * factor]``: no rig of that
    kind has it, and the likely ``cause`` (a unit, a sign, a column) is named with it.

    Raises
    ------
    ImplausibleModel
        Naming the parameter, its value and its ratio to the manufacturer's sheet.

    Examples
    --------
    >>> from coop.identification.criteria import near_sheet
    >>> near_sheet("Meq", 1.2, 1.0, 3.0, "check the units", "kg")  # within a factor 3: accepted
    >>> near_sheet("Meq", 10.0, 1.0, 3.0, "check the units", "kg")
    Traceback (most recent call last):
        ...
    coop.errors.ImplausibleModel: Meq came out 10 kg, 10 times the sheet's 1: check the units
    """
    if not sheet / factor <= value <= sheet * factor:
        raise ImplausibleModel(
            name,
            f"{value:.4g}{' ' + unit if unit else ''}, {value / sheet:.3g} times the "
            f"sheet's {sheet:.4g}",
            cause,
        )
