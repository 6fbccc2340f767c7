"""coop: a reproducible companion to F. Alvarez (2019), *H2 Cooperative Control of
Dynamical Systems Based on a Time-Varying Lyapunov Function*.

Modules, bottom layer first (each imports only layers below it):

* :mod:`coop.validation`, :mod:`coop.errors` - input checks that name the bad argument;
* :mod:`coop.lmi`, :mod:`coop.sampling`, :mod:`coop.periodic`, :mod:`coop.simulate`,
  :mod:`coop.plants`, :mod:`coop.spec` - building blocks;
* :mod:`coop.lti` (section 2.2-2.3), :mod:`coop.switched`, :mod:`coop.switching`,
  :mod:`coop.time_varying` (Cor. 2.1), :mod:`coop.metzler` (Thm 2.2) - chapter algorithms;
* :mod:`coop.search` - the minimum over sequences;
* :mod:`coop.study`, :mod:`coop.reproduce` - the thesis's artefacts;
* :mod:`coop.cli` - ``python -m coop``.
"""
__version__ = "0.1.0"
