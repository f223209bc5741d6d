"""The control laws: the NTSTC, the paper's law, and the baselines, with their factories.

Each law is a :class:`~supertwist.control.computed_torque.ComputedTorqueController` subclass
in its own module; :mod:`.factories` and :mod:`.baselines` register the named controllers
(``controller_type``, ``--controllers``) that build them from scenario tables.
"""
