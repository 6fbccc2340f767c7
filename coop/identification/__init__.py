"""Chapter 3 of the thesis: identification from logged data.

:mod:`~coop.identification.logs` reads and writes the logs (CSV with an optional JSON sidecar);
:mod:`~coop.identification.thesis_ip02` identifies the IP02 as the thesis does (eqs. 3.13-3.29),
and :mod:`~coop.identification.cart_pendulum` the whole IP02 from runs of any kind;
:mod:`~coop.identification.suspension_fit` is the grey-box fit of the active suspension (beyond
the thesis, which takes it from the sheet)."""
