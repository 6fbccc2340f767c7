"""The virtual labs: higher-fidelity simulators than the models being identified or designed for
(nonlinear dynamics, friction, quantised noisy sensors). :mod:`~coop.lab.virtual_ip02` is the
IP02 rig of chapter 3; :mod:`~coop.lab.virtual_suspension` the active-suspension rig;
:mod:`~coop.lab.experiment` the section 4.2 experiment. Their logs are synthetic and
say so."""
