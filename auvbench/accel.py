"""Optional numba acceleration of the dynamics hot path (extra ``auvbench[fast]``; SPEC §2's RK4 kernels).

The scalar kernels of :mod:`auvbench.dynamics` are plain ``math`` over floats and tuples, so ``numba.njit``
compiles them unchanged. This module compiles copies of them (the originals stay pure Python), the batched
env's loops of :mod:`auvbench.vector_kernels`, and hands them to the single env (:func:`accelerate`) and to
the batched env (:func:`batch_stepper`, :func:`vector_kernel_functions`). Nothing here runs at
``import auvbench``: numba is imported on the first call.

* Same numbers: the compiled scalar kernels use the same libm calls in the same order, so they return exactly
  the pure-Python floats and the single env's numbers do not depend on numba. :func:`_compiled` and
  :func:`bound_kernel` check that on reference inputs before a compiled kernel is used (which also catches a
  stale on-disk cache after an edit in another file: they then compile afresh) and fall back to pure Python
  if they still differ. The batched env's vectorised ``remus100`` kernel agrees to about 1e-14
  (:func:`batch_stepper`).
* Cached: compiled code is stored by numba next to the dynamics sources (or in its user cache directory), so
  later processes load it in about 0.4 s instead of compiling.
* Switch it off with the environment variable ``AUVBENCH_NUMBA=0`` (pure Python everywhere).
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import math
import os
import sys
import types
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from typing import Any

import numpy as np

from auvbench.dynamics import VehicleModel, nomoto, remus100
from auvbench.dynamics import state as state_module
from auvbench.dynamics.state import wrap_angle_array

ENV_SWITCH = "AUVBENCH_NUMBA"  # "0" disables numba
KERNELS = ("post_step", "move_obstacles", "put_barrier_layouts", "sensor_noise")  # the loops of auvbench.vector_kernels
_THREADED = ("post_step", "move_obstacles", "sensor_noise")  # compiled with parallel=True for num_threads > 1

# The hot-path functions of each model module, callees first.
_HOT_PATHS: dict[str, tuple[types.ModuleType, tuple[str, ...]]] = {
    remus100.NAME: (remus100, ("crossflow_integrals", "derivatives", "step_kernel")),
    nomoto.NAME: (nomoto, ("step_kernel",)),
}

BatchStepper = Callable[[np.ndarray, np.ndarray, np.ndarray, float, int], np.ndarray]


def numba_available() -> bool:
    """Whether numba can be used: importable and not switched off by ``AUVBENCH_NUMBA=0``."""
    if os.environ.get(ENV_SWITCH, "1").strip() == "0":
        return False
    try:
        import numba  # noqa: F401
    except ImportError:
        _warn_numba_missing()
        return False
    return True


def thread_limit() -> int:
    """The most threads a compiled loop may use: numba's ``NUMBA_NUM_THREADS`` (the CPU count unless set), or the
    CPU count without numba (whose loops then run on one thread)."""
    if numba_available():
        import numba

        return int(numba.config.NUMBA_NUM_THREADS)
    return os.cpu_count() or 1


def check_num_threads(num_threads: Any) -> int:
    """``num_threads`` as an int from 1 to :func:`thread_limit`, or a one-line ValueError naming the limit."""
    limit = thread_limit()
    if isinstance(num_threads, bool) or not isinstance(num_threads, (int, np.integer)) or not 1 <= num_threads <= limit:
        source = "NUMBA_NUM_THREADS" if numba_available() else "the CPU count"
        raise ValueError(f"num_threads must be an int from 1 to {limit} ({source}), got {num_threads!r}")
    return int(num_threads)


@contextmanager
def kernel_threads(num_threads: int) -> Iterator[None]:
    """numba's thread count set to ``num_threads`` for the calls inside, and put back after (numba keeps it per
    calling thread). One thread changes nothing: the serial compilation runs."""
    if num_threads == 1 or not numba_available():
        yield
        return
    import numba

    previous = numba.get_num_threads()
    numba.set_num_threads(num_threads)
    try:
        yield
    finally:
        numba.set_num_threads(previous)


@cache
def _warn_numba_missing() -> None:
    """One warning per process that the pure-Python fallback runs (numba is a dependency, so it failed to
    install or import)."""
    warnings.warn(
        "numba cannot be imported: auvbench runs its pure-Python fallback (the same definitions, several times "
        "slower); install numba (pip install numba) for full speed",
        RuntimeWarning,
        stacklevel=3,
    )


def _step_all(
    states: np.ndarray,
    commands: np.ndarray,
    current: np.ndarray,
    dt: float,
    substeps: int,
    delta_max: float,
    t_delta: float,
    c: tuple,
    out: np.ndarray,
) -> None:
    """``step_kernel`` on every row of ``states`` (N, 7) with commands (N,) and currents (N, 2), into ``out``."""
    for i in range(states.shape[0]):
        x, y, psi, u, v, r, delta = step_kernel(  # noqa: F821 - bound to the model's compiled kernel by _compiled
            states[i, 0],
            states[i, 1],
            states[i, 2],
            states[i, 3],
            states[i, 4],
            states[i, 5],
            states[i, 6],
            commands[i],
            current[i, 0],
            current[i, 1],
            dt,
            substeps,
            delta_max,
            t_delta,
            c,
        )
        out[i, 0] = x
        out[i, 1] = y
        out[i, 2] = psi
        out[i, 3] = u
        out[i, 4] = v
        out[i, 5] = r
        out[i, 6] = delta


def _step_bound(x: float, y: float, psi: float, u: float, v: float, r: float, delta: float, command: float,
                current_x: float, current_y: float) -> tuple:  # fmt: skip
    """``step_kernel`` with dt, substeps, rudder limits and coefficients bound as constants (see
    :func:`bound_kernel`): numba unboxes 10 floats much faster than 14 arguments and a 17-tuple."""
    return step_kernel(  # noqa: F821 - bound by bound_kernel
        x, y, psi, u, v, r, delta, command, current_x, current_y, DT, SUBSTEPS, DELTA_MAX, T_DELTA, COEFFICIENTS  # noqa: F821
    )


def _clone(function: Any, module_globals: dict[str, Any], qualname: str) -> types.FunctionType:
    """A copy of ``function`` that resolves its globals in ``module_globals`` (where callees are compiled)."""
    clone = types.FunctionType(function.__code__, module_globals, function.__name__, function.__defaults__)
    clone.__qualname__ = qualname  # numba's cache files are named by qualname: one per model
    return clone


def _clone_globals(module: types.ModuleType, parallel: bool) -> tuple[dict[str, Any], str]:
    """A copy of ``module``'s globals for the clones numba compiles, its ``prange`` numba's where ``parallel``, and
    the suffix that names those clones apart (numba caches compiled code by name)."""
    import numba

    module_globals = dict(vars(module))
    if parallel:
        module_globals["prange"] = numba.prange
    return module_globals, "_parallel" if parallel else ""


def _reference_cases(model: VehicleModel) -> list[tuple]:
    """Inputs that visit both cross-flow branches, saturation, a current and heading wrap-around."""
    p = model.params
    c = tuple(model._coefficients)
    cases = []
    for state, command, current in (
        ((0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0), 0.1, (0.0, 0.0)),
        ((1.0, -2.0, 3.1, 1.4, -0.1, 0.05, 0.1), 1.0, (0.2, -0.1)),
        ((5.0, 7.0, -3.0, 0.9, 0.4, -0.3, -0.3), -0.2, (-0.3, 0.25)),
        ((-3.0, 2.0, 0.7, 1.2, 0.001, 0.2, 0.2), -1.0, (0.0, 0.3)),
    ):
        cases.append((*state, command, *current, 0.5, 5, p.delta_max, p.t_delta, c))
    return cases


def _build(model_name: str, use_cache: bool) -> tuple[Callable[..., tuple], Callable[..., None]]:
    """Compile the (step_kernel, _step_all) of a model module, loading numba's on-disk cache if ``use_cache``."""
    import numba

    jit = numba.njit(cache=use_cache)
    module, names = _HOT_PATHS[model_name]
    wrap = jit(_clone(state_module.wrap_angle, dict(vars(state_module)), "wrap_angle"))
    module_globals = dict(vars(module), wrap_angle=wrap)
    for name in names:
        module_globals[name] = jit(_clone(getattr(module, name), module_globals, name))
    kernel = module_globals["step_kernel"]
    loop_globals = dict(globals(), step_kernel=kernel)
    return kernel, jit(_clone(_step_all, loop_globals, f"_step_all_{model_name}"))


def _agrees(model_name: str, kernel: Callable[..., tuple], step_all: Callable[..., None]) -> bool:
    """Whether the compiled kernel and loop return exactly the pure-Python floats on the reference inputs."""
    from auvbench.dynamics import get_model

    module = _HOT_PATHS[model_name][0]
    model = get_model(model_name)
    cases = _reference_cases(model)
    states = np.array([case[:7] for case in cases])
    commands = np.array([case[7] for case in cases])
    currents = np.array([case[8:10] for case in cases])
    out = np.empty_like(states)
    step_all(states, commands, currents, 0.5, 5, model.params.delta_max, model.params.t_delta, cases[0][-1], out)
    expected = [module.step_kernel(*case) for case in cases]
    return [kernel(*case) for case in cases] == expected and out.tolist() == [list(e) for e in expected]


@cache
def _compiled(model_name: str) -> tuple[Callable[..., tuple], Callable[..., None]] | None:
    """The compiled (step_kernel, _step_all) of a model, or None if numba is off or disagrees with Python.

    numba's cache does not notice an edit in another file (``_step_all`` inlines the model's kernel), so a
    disagreement first triggers a fresh compilation without the cache.
    """
    if not numba_available():
        return None
    for use_cache in (True, False):
        kernel, step_all = _build(model_name, use_cache)
        if _agrees(model_name, kernel, step_all):
            return kernel, step_all
    warnings.warn(
        f"numba-compiled {model_name} dynamics differ from pure Python on reference inputs; using pure Python",
        RuntimeWarning,
        stacklevel=2,
    )
    return None


@cache
def vector_kernel_functions(exact: bool = False, parallel: bool = False) -> dict[str, Callable[..., None]]:
    """The loops of :mod:`auvbench.vector_kernels` (``post_step``, ``move_obstacles``) compiled by numba, or the
    same functions run as plain Python without numba (one definition either way; plain Python is far slower).

    ``exact``: distances with CPython's ``hypot`` (:mod:`auvbench.exact_hypot`), so the compiled loops return the
    plain-Python floats bit for bit (the single env); otherwise with the C library's, about 10 ns a call faster
    and different in the last bit of about 0.6% of distances (the batched env, whose vectorised dynamics differ
    from the scalar kernel by about 1e-14 anyway).

    ``parallel``: ``post_step`` and ``move_obstacles`` compiled with ``parallel=True``, their loops over sub-envs
    on numba's threads (``AUVVectorEnv(num_threads=...)``); each sub-env is computed alone, so the floats are the
    serial compilation's. Without numba both options return the plain-Python loops."""
    from auvbench import exact_hypot, perception, reward, vector_kernels
    from auvbench.dynamics import models

    if not numba_available():
        return {name: getattr(vector_kernels, name) for name in KERNELS}
    import numba

    names = (*vector_kernels.EQUATIONS, "clip", *KERNELS)
    # numba validates a cached function by its own source file only; the loops call equations and read constants
    # of other modules and are compiled by this one's recipe (which hypot, what is inlined), so every clone is named
    # by a digest of those modules' sources: an edit to any of them compiles afresh.
    modules = (vector_kernels, perception, reward, exact_hypot, models, sys.modules[__name__])  # this one: the recipe
    sources = "".join(inspect.getsource(module) for module in modules)
    digest = hashlib.sha1(sources.encode()).hexdigest()[:12] + ("_exact" if exact else "")
    module_globals, suffix = _clone_globals(vector_kernels, parallel)
    if exact:
        module_globals["hypot"] = _compiled_hypot(digest)
    module_globals["generator_at"] = numba.njit(inline="always")(_unchecked_item)
    for name in names:
        clone = _clone(getattr(vector_kernels, name), module_globals, f"{name}_{digest}{suffix}")
        module_globals[name] = numba.njit(cache=True, parallel=parallel and name in _THREADED)(clone)
    return {name: module_globals[name] for name in KERNELS}


def _unchecked_item(items: Any, index: int) -> Any:
    return items.getitem_unchecked(index)


def generator_list(generators: list[np.random.Generator]) -> Sequence[np.random.Generator]:
    """The generators as the compiled ``sensor_noise`` takes them: a numba typed ``List`` holding the same objects
    (a draw in the loop advances the generator's own state), or the list itself without numba. Building the typed
    list costs 0.7-1 s in a process, once (numba compiles the list's code for the generator type)."""
    if not numba_available():
        return generators
    from numba.typed import List

    return List(generators)


def _compiled_hypot(digest: str) -> Callable[[float, float], float]:
    """:func:`auvbench.exact_hypot.cpython_hypot` for numba, inlined where it is called (its helpers too):
    CPython's floats."""
    import numba

    from auvbench import exact_hypot

    module_globals = dict(vars(exact_hypot))
    for name in ("split", "exact_product"):
        function = getattr(exact_hypot, name)
        module_globals[name] = numba.njit(inline="always")(_clone(function, module_globals, name))
    compiled = numba.njit(cache=True)(_clone(exact_hypot.cpython_hypot, module_globals, f"cpython_hypot_{digest}"))
    module_globals["cpython_hypot"] = compiled  # its subnormal branch calls itself
    # What the step kernel calls: the same function inlined into it (1-4% of the single env's step; its subnormal
    # branch still calls the compiled one above).
    return numba.njit(inline="always")(_clone(exact_hypot.cpython_hypot, module_globals, f"cpython_hypot_in_{digest}"))


_ENTRIES: dict[tuple, Callable[..., Any]] = {}


def direct_entry(function: Callable[..., Any], arguments: tuple) -> Callable[..., Any]:
    """``function`` compiled for the types of ``arguments`` and called without numba's per-call type dispatch
    (its compiled entry point: about 1 µs less a call for the 30 arguments of ``post_step``), or ``function``
    itself if it is not compiled. Only for arguments of exactly these types (dtype, dimensions, C order): the
    caller keeps the arrays it passes and writes into them. Cached by those types (numba's typeof costs about
    25 µs for 30 arguments)."""
    if not hasattr(function, "overloads"):
        return function
    key = (id(function), *((a.dtype.str, a.ndim, a.flags.c_contiguous) if isinstance(a, np.ndarray) else type(a)
                            for a in arguments))  # fmt: skip
    entry = _ENTRIES.get(key)
    if entry is None:
        import numba

        signature = tuple(numba.typeof(argument) for argument in arguments)
        function.compile(signature)
        try:
            entry = function.overloads[signature].entry_point
        except (AttributeError, KeyError):  # another numba's internals: the dispatcher, which checks types itself
            entry = function
        _ENTRIES[key] = entry
    return entry


@cache
def compiled_layout_batch(parallel: bool = False) -> Callable[..., None]:
    """:func:`auvbench.scenarios.barrier_layouts.layout_batch` compiled by numba (the kernel and its helper
    inlined), or the pure-Python function without numba; both give the same floats (tested). ``parallel``: its
    loop over seeds on numba's threads (``prange``; the same floats)."""
    from auvbench.scenarios import barrier_layouts

    if not numba_available():

        def python_layout_batch(*arguments: np.ndarray) -> None:
            with np.errstate(over="ignore"):  # SplitMix64 wraps around on purpose; numpy's scalars warn
                barrier_layouts.layout_batch(*arguments)

        return python_layout_batch
    import numba

    from auvbench import perception

    # Named by a digest of the sources they come from (numba checks a cached function against its own file only,
    # and the straight path calls perception.wrap_angle): an edit to either module compiles afresh.
    modules = (barrier_layouts, perception, sys.modules[__name__])
    digest = hashlib.sha1("".join(inspect.getsource(module) for module in modules).encode()).hexdigest()[:12]
    module_globals, parallel_suffix = _clone_globals(barrier_layouts, parallel)
    suffix = f"_{digest}{parallel_suffix}"
    wrap = _clone(perception.wrap_angle, dict(vars(perception)), "wrap_angle" + suffix)
    module_globals["wrap_angle"] = numba.njit(cache=True)(wrap)
    for name in ("_draw", "splitmix_uniform", "straight_path_y", "layout_kernel"):
        function = getattr(barrier_layouts, name)
        module_globals[name] = numba.njit(cache=True)(_clone(function, module_globals, name + suffix))
    batch = _clone(barrier_layouts.layout_batch, module_globals, "layout_batch" + suffix)
    return numba.njit(cache=True, parallel=parallel)(batch)


@cache
def bound_kernel(model: VehicleModel, dt: float, substeps: int) -> Callable[..., tuple]:
    """``kernel(x, y, psi, u, v, r, delta, command_rad, current_x, current_y) -> state tuple``: the model's step
    kernel for ``dt`` and ``substeps``; with numba compiled with those constants bound (the same floats, checked
    like the kernel itself; about 0.4 µs less per call than the general kernel)."""
    params = model.params
    constants = (float(dt), int(substeps), params.delta_max, params.t_delta, tuple(model._coefficients))
    compiled = _compiled(model.name)
    if compiled is None:

        def python_kernel(*state_command_current: float) -> tuple:
            return model._kernel(*state_command_current, *constants)

        return python_kernel
    import numba

    digest = hashlib.sha1(repr(constants).encode()).hexdigest()[:16]
    bound_globals = dict(globals(), step_kernel=compiled[0])
    bound_globals.update(zip(("DT", "SUBSTEPS", "DELTA_MAX", "T_DELTA", "COEFFICIENTS"), constants))
    reference = _HOT_PATHS[model.name][0].step_kernel
    cases = [case[:10] for case in _reference_cases(model)]
    for use_cache in (True, False):
        kernel = numba.njit(cache=use_cache)(_clone(_step_bound, bound_globals, f"_step_bound_{model.name}_{digest}"))
        if all(kernel(*case) == reference(*case, *constants) for case in cases):
            return kernel
    general = compiled[0]

    def general_kernel(*state_command_current: float) -> tuple:
        return general(*state_command_current, *constants)

    return general_kernel


def accelerate(model: VehicleModel) -> VehicleModel:
    """``model`` with its scalar step kernel compiled by numba (the same numbers), or ``model`` itself."""
    compiled = _compiled(model.name)
    if compiled is None:
        return model
    # A plain tuple: numba unboxes it several times faster than the NamedTuple of coefficients.
    return dataclasses.replace(model, _kernel=compiled[0], _coefficients=tuple(model._coefficients))


@cache
def _compiled_substep(parallel: bool = False) -> Callable[..., None] | None:
    """:func:`auvbench.vector_kernels.remus100_substep` compiled by numba (its helpers inlined), or None;
    ``parallel``: its loop over the batch on numba's threads (``prange``; each column is stepped alone)."""
    if not numba_available():
        return None
    import numba

    from auvbench import vector_kernels

    module_globals, suffix = _clone_globals(vector_kernels, parallel)
    for name in ("exp_neg", "rotate", "remus100_derivatives"):
        function = getattr(vector_kernels, name)
        module_globals[name] = numba.njit(inline="always", error_model="numpy")(_clone(function, module_globals, name))
    substep = _clone(vector_kernels.remus100_substep, module_globals, "remus100_substep" + suffix)
    return numba.njit(cache=True, error_model="numpy", parallel=parallel)(substep)


def batch_stepper(model: VehicleModel, parallel: bool = False) -> BatchStepper:
    """``step(states (N, 7), commands (N,) rad, currents (N, 2), dt, substeps) -> (N, 7)``.

    With numba, ``remus100`` runs :func:`auvbench.vector_kernels.remus100_substep` (vectorised over the batch,
    equal to the scalar kernel to about 1e-14; rows outside its polynomials' ranges are stepped again with the
    compiled scalar kernel) and ``nomoto`` the compiled scalar kernel in a loop (the same floats). Without
    numba: the model's ``step_batch``, the scalar kernel row by row in plain Python (the same floats).
    """
    compiled = _compiled(model.name)
    params = model.params
    if compiled is None:

        def numpy_step(states: np.ndarray, commands: np.ndarray, currents: np.ndarray, dt: float, substeps: int):
            return model.step_batch(states, commands, currents, dt, substeps)

        return numpy_step
    step_all = compiled[1]
    coefficients = tuple(model._coefficients)
    delta_max, t_delta = params.delta_max, params.t_delta

    def scalar_step(states: np.ndarray, commands: np.ndarray, currents: np.ndarray, dt: float, substeps: int):
        out = np.empty_like(states)
        step_all(states, commands, currents, float(dt), int(substeps), delta_max, t_delta, coefficients, out)
        return out

    substep = _compiled_substep(parallel) if model.name == remus100.NAME else None
    if substep is None:
        return scalar_step
    from auvbench.vector_kernels import STATE_ROWS

    def simd_step(states: np.ndarray, commands: np.ndarray, currents: np.ndarray, dt: float, substeps: int):
        if np.isnan(commands).any():
            raise ValueError("rudder commands contain NaN")
        n = len(states)
        state = np.empty((STATE_ROWS, n))
        state[:7] = states.T
        state[7] = np.cos(states[:, 2])
        state[8] = np.sin(states[:, 2])
        state[9] = np.clip(commands, -delta_max, delta_max)
        state[10:12] = currents.T
        state[12] = 0.0
        h = dt / substeps
        lag_half = math.exp(-0.5 * h / t_delta)
        for _ in range(substeps):
            substep(state, n, h, lag_half, lag_half * lag_half, coefficients)
        out = np.ascontiguousarray(state[:7].T)
        out[:, 2] = wrap_angle_array(out[:, 2])
        flagged = np.flatnonzero(state[12] > 0.0)
        if len(flagged):
            out[flagged] = scalar_step(states[flagged], commands[flagged], currents[flagged], dt, substeps)
        return out

    return simd_step


__all__ = [
    "ENV_SWITCH",
    "accelerate",
    "batch_stepper",
    "check_num_threads",
    "kernel_threads",
    "numba_available",
    "thread_limit",
    "vector_kernel_functions",
]
