"""rspm from Python: the 3-RCC spherical parallel manipulator's model, controllers and
simulator (the Rust runtime, through PyO3).

Conventions: SI units and radians everywhere; a pose is ``x = [phi, theta, psi]``, the
platform's intrinsic XYZ Euler angles [rad]; torques are the three actuators' [N·m].
Functions that take states accept one state of shape ``(3,)`` or ``N`` of shape ``(N, 3)``
and return arrays with the same leading shape. Errors are Python exceptions naming the
problem: :class:`ModelError` (a state the model rejects, with its row), :class:`FileError`
(a model or scenario file, with its field), :class:`RegenError`, and ``ValueError`` for a
malformed argument.

See ``docs/python.md``.
"""

from rspm._rspm import (
    CONTROLLERS,
    Controller,
    Decision,
    Faults,
    FileError,
    Model,
    ModelError,
    MomentumObserver,
    RegenError,
    Scenario,
    Sensor,
    Supervisor,
    Terms,
    export_mjcf,
    regen,
    simulate,
)

__all__ = [
    "CONTROLLERS",
    "Controller",
    "Decision",
    "Faults",
    "FileError",
    "Model",
    "ModelError",
    "MomentumObserver",
    "RegenError",
    "Scenario",
    "Sensor",
    "Supervisor",
    "Terms",
    "export_mjcf",
    "regen",
    "simulate",
]
