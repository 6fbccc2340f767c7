"""Chapter 4 of the thesis: H2 cooperative control over a shared channel.

:mod:`~coop.cooperative.model` the networked model (eqs. 4.13-4.16) and its sampling;
:mod:`~coop.cooperative.codesign` Theorem 4.2 per plant and pattern;
:mod:`~coop.cooperative.literal` the LMIs (4.29)-(4.31) as printed (test oracle, benchmark
baseline);
:mod:`~coop.cooperative.periodic_lqr` the exact periodic optimum (beyond the thesis);
:mod:`~coop.cooperative.analysis` Corollary 4.1 and the coordinator (4.21);
:mod:`~coop.cooperative.search` the one design entry point, :func:`coop.design`, and the
certificate;
:mod:`~coop.cooperative.dp` the exact dynamic programme over service patterns;
:mod:`~coop.cooperative.weights` the recovery of unpublished output weights."""
