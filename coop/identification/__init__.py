"""Chapter 3 of the thesis: identification from logged data. :mod:`~coop.identification.logs`
reads and writes the logs (CSV with an optional JSON sidecar); :mod:`~coop.identification.ip02`
holds the IP02 fits (eqs. 3.13-3.29); :mod:`~coop.identification.suspension` the grey-box fit of
the active suspension (beyond the thesis, which takes it from the sheet)."""
