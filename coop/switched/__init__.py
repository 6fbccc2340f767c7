"""Chapter 2 of the thesis: discrete-time switched linear systems (section 2.4).

:mod:`~coop.switched.system` the system (2.24); :mod:`~coop.switched.rules` the switching rules
(2.28, 2.36, periodic); :mod:`~coop.switched.metzler` Theorem 2.2;
:mod:`~coop.switched.time_varying`
Corollary 2.1; :mod:`~coop.switched.best_sequence` its minimum over ``C(kappa)``;
:mod:`~coop.switched.study` the columns of Table 2.1."""
