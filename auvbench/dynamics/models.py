"""Vehicle models chosen by name: ``get_model("remus100")``, ``get_model("nomoto")``."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from auvbench.dynamics import nomoto, remus100
from auvbench.dynamics.nomoto import NomotoParams
from auvbench.dynamics.remus100 import Remus100Params
from auvbench.dynamics.state import VehicleState

ModelParams = Remus100Params | NomotoParams


def cruise_state(
    x: float, y: float, psi: float, current_x: float, current_y: float, cruise_speed: float
) -> tuple[float, float, float, float, float, float, float]:
    """``(x, y, psi, u, v, r, delta)`` of a vehicle cruising straight ahead at (x, y, psi) through a world-frame
    current (m/s) it moves with: surge ``cruise_speed`` plus the current's body-frame parts, r = delta = 0
    (:meth:`VehicleModel.initial_state`; plain floats, so the batched env's compiled reset calls it too)."""
    cos_psi = math.cos(psi)
    sin_psi = math.sin(psi)
    u_c = current_x * cos_psi + current_y * sin_psi
    v_c = -current_x * sin_psi + current_y * cos_psi
    return (x, y, psi, cruise_speed + u_c, v_c, 0.0, 0.0)


@dataclass(frozen=True)
class VehicleModel:
    """A dynamics model with its parameters bound; every model has this interface."""

    name: str
    params: ModelParams
    _kernel: Callable[..., tuple[float, ...]]
    _coefficients: tuple

    @property
    def cruise_speed(self) -> float:
        """Speed through the water with zero rudder, m/s."""
        return self.params.cruise_speed

    @property
    def delta_max(self) -> float:
        """Rudder saturation, rad."""
        return self.params.delta_max

    def initial_state(
        self, x: float = 0.0, y: float = 0.0, psi: float = 0.0, current_xy: tuple[float, float] = (0.0, 0.0)
    ) -> VehicleState:
        """Straight-ahead cruise at (x, y, psi): surge at cruise speed through the water, r = delta = 0.

        With a current the vehicle starts moving with the water (v_r = 0), so no transient is
        started by the start itself; pass ``current_xy=(0, 0)`` to start at rest over ground in sway.
        """
        return VehicleState._make(
            cruise_state(float(x), float(y), float(psi), current_xy[0], current_xy[1], self.params.cruise_speed)
        )

    def step(
        self,
        state: VehicleState,
        rudder_command_rad: float,
        current_xy: tuple[float, float] = (0.0, 0.0),
        dt: float = 0.5,
        substeps: int = 5,
    ) -> VehicleState:
        """Advance by ``dt`` s (RK4, ``substeps`` substeps) holding the rudder command (rad).

        The command is saturated to +-delta_max; ``current_xy`` is the world-frame current, m/s.
        """
        p = self.params
        return VehicleState._make(
            self._kernel(
                *state,
                rudder_command_rad,
                current_xy[0],
                current_xy[1],
                dt,
                substeps,
                p.delta_max,
                p.t_delta,
                self._coefficients,
            )
        )

    def step_batch(
        self,
        states: np.ndarray,
        commands: np.ndarray,
        current_xy: np.ndarray | tuple[float, float] = (0.0, 0.0),
        dt: float = 0.5,
        substeps: int = 5,
    ) -> np.ndarray:
        """:meth:`step` row by row, with the same kernel and the same floats: states (N, 7) in
        :class:`VehicleState` field order, commands (N,) rad, current (N, 2) or (2,) m/s; returns a new (N, 7)
        float64 array (the input is not modified).

        A loop over the scalar kernel, so there is one definition of the dynamics: as fast per vehicle as
        :meth:`step` (compiled by numba for a model from ``auvbench.accel.accelerate``); the batched env steps
        its vehicles with ``auvbench.accel.batch_stepper`` instead.
        """
        states = np.asarray(states, dtype=np.float64)
        if states.ndim != 2 or states.shape[1] != 7:
            raise ValueError(f"states must have shape (N, 7), got {states.shape}")
        commands = np.broadcast_to(np.asarray(commands, dtype=np.float64), states.shape[:1])
        if np.isnan(commands).any():
            raise ValueError("rudder commands contain NaN")
        current = np.broadcast_to(np.asarray(current_xy, dtype=np.float64), (states.shape[0], 2))
        p = self.params
        kernel, coefficients = self._kernel, self._coefficients
        out = np.empty_like(states)
        for i, (state, command, (current_x, current_y)) in enumerate(
            zip(states.tolist(), commands.tolist(), current.tolist())
        ):
            out[i] = kernel(*state, command, current_x, current_y, dt, substeps, p.delta_max, p.t_delta, coefficients)
        return out


_MODULES = {remus100.NAME: (remus100, Remus100Params), nomoto.NAME: (nomoto, NomotoParams)}

MODEL_NAMES: tuple[str, ...] = tuple(_MODULES)


def get_model(name: str, params: ModelParams | None = None) -> VehicleModel:
    """The model called ``name`` with default parameters, or with ``params`` of its own type."""
    if name not in _MODULES:
        raise ValueError(f"unknown dynamics model {name!r}; valid names: {', '.join(MODEL_NAMES)}")
    module, params_type = _MODULES[name]
    if params is None:
        params = module.DEFAULT_PARAMS
    elif not isinstance(params, params_type):
        raise ValueError(f"dynamics model {name!r} takes {params_type.__name__}, got {type(params).__name__}")
    return VehicleModel(name, params, module.step_kernel, params.coefficients())
