"""The compiled tick's cost: the tasks' own kernels, composed into one compiled function.

:func:`evaluator` returns a compiled ``evaluate_tasks`` that calls, for every task of a
table, the kernel its class names (:data:`armswing.wbc.tasks.base.KERNELS`), and turns the
rows into the cost's terms: a row task's ``sqrt(w) J`` and ``sqrt(w) (Jdot v - a_c)`` are
stacked, a diagonal task (J a selection) adds ``w J'J`` to the diagonal and
``w J'(Jdot v - a_c)`` to the gradient. Numba cannot loop over a list of different
functions at the speed of a tick, so the call of each kernel is written out, once per set
of kernels, as a chain of ``if`` on the kernel's index; a task class made later (a test's
toy task) makes a new set, and a new function is compiled for it.

numba's on-disk cache holds only functions with a source file, so the written-out function
is a module file of its own (:func:`composed_module`), named by a hash of what its code
depends on (:func:`composition_key`): the template, each kernel's module and name and its
module's source, and every source :mod:`armswing.numba_cache` hashes. A new process finds
the same file and numba loads the compiled function from beside it; a change in any of
these makes a new name, so stale code is never loaded. The files live where numba would
put its own cache (:func:`composed_dir`). A kernel without a source file (one typed at a
prompt) makes a set that is compiled in every process, as before.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import sys
import tempfile
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numba
import numpy as np
from numba.core import config as numba_config

from armswing import numba_cache
from armswing.numba_struct import struct_mirror
from armswing.wbc.solvers.reduced_qp import CostTerms
from armswing.wbc.tasks import base
from armswing.wbc.tasks.base import WEIGHT, TaskKinematics, TaskRows, fill_centroidal_rates


class TaskArrays(NamedTuple):
    """A table of tasks as the composed function reads it, one entry per task.

    Attributes:
        kernel_index: (n,) position of the task's kernel in the composed set.
        frame_slot: (n,) the slot of the task's frame in :class:`TaskKinematics` (-1: none).
        dim: (n,) rows of the task.
        diagonal_form: (n,) whether the task's cost goes on the diagonal (J a selection).
        parameters: (n, width) the tasks' parameter rows (bound: the tasks write there).
        scratch_rows, scratch_drift, scratch_command: work rows of the largest task.
    """

    kernel_index: np.ndarray
    frame_slot: np.ndarray
    dim: np.ndarray
    diagonal_form: np.ndarray
    parameters: np.ndarray
    scratch_rows: np.ndarray
    scratch_drift: np.ndarray
    scratch_command: np.ndarray


class TaskTableArrays(NamedTuple):
    """What ``evaluate_tasks`` reads of a task table besides the tick's state.

    Attributes:
        tasks: The tasks (:class:`TaskArrays`).
        cost: The cost's terms, written (:class:`~armswing.wbc.solvers.reduced_qp.CostTerms`).
        kinematics: The tick's :class:`~armswing.wbc.tasks.base.TaskKinematics`, in the
            table's own buffers: ``evaluate_tasks`` copies the state's q, v, CoM, A_g and
            Adot_g into it and fills its centroidal rates; its frames are the table's.
    """

    tasks: TaskArrays
    cost: CostTerms
    kinematics: TaskKinematics


TaskArraysStruct = struct_mirror(TaskArrays, globals())
TaskTableArraysStruct = struct_mirror(TaskTableArrays, globals())
_jit = numba.njit(cache=True, nogil=True)


# The mirrors' cached maker (see armswing.numba_struct): the nested StructRefs in one call.
@_jit
def _make_task_table_arrays(tasks, cost, kinematics):
    return TaskTableArraysStruct(TaskArraysStruct(*tasks), cost, kinematics)


def task_table_struct(table: TaskTableArrays) -> object:
    """The StructRef of ``table`` for ``evaluate_tasks`` (its arrays shared, not copied);
    its ``cost`` may already be a StructRef."""
    return _make_task_table_arrays(tuple(table.tasks), table.cost, table.kinematics)


_SOURCE = """
def evaluate_tasks(
    q,
    v,
    com_position_in_world_m,
    centroidal_momentum_matrix,
    centroidal_momentum_matrix_derivative,
    table,
    acceleration_regularisation,
    force_regularisation,
):
    kin = table.kinematics
    kin.q[:] = q
    kin.v[:] = v
    kin.com_position_in_world_m[:] = com_position_in_world_m
    kin.centroidal_momentum_matrix[:, :] = centroidal_momentum_matrix
    kin.centroidal_momentum_matrix_derivative[:, :] = centroidal_momentum_matrix_derivative
    tasks = table.tasks
    cost = table.cost
    kernel_index, frame_slot, dim, diagonal_form = (
        tasks.kernel_index, tasks.frame_slot, tasks.dim, tasks.diagonal_form
    )
    parameters = tasks.parameters
    scratch_rows, scratch_drift, scratch_command = (
        tasks.scratch_rows, tasks.scratch_drift, tasks.scratch_command
    )
    rows, residual, sqrt_weight = cost.rows, cost.residual, cost.sqrt_weight
    diagonal, gradient = cost.diagonal, cost.gradient
    fill_centroidal_rates(kin)
    nv = kin.v.shape[0]
    for j in range(nv):
        diagonal[j] = acceleration_regularisation
    for j in range(nv, diagonal.shape[0]):
        diagonal[j] = force_regularisation
    for j in range(gradient.shape[0]):
        gradient[j] = 0.0
    row = 0
    for i in range(kernel_index.shape[0]):
        p = parameters[i]
        w = p[WEIGHT]
        if w == 0.0:
            continue
        d = dim[i]
        if diagonal_form[i]:
            J = scratch_rows[:d]
        else:
            J = rows[row : row + d]
        drift = scratch_drift[:d]
        command = scratch_command[:d]
        k = kernel_index[i]
        f = frame_slot[i]
{calls}
        if diagonal_form[i]:
            for a in range(d):
                for j in range(nv):
                    if J[a, j] != 0.0:
                        diagonal[j] += w * J[a, j] * J[a, j]
                        gradient[j] += w * J[a, j] * (drift[a] - command[a])
        else:
            s = np.sqrt(w)
            for a in range(d):
                residual[row + a] = drift[a] - command[a]
                sqrt_weight[row + a] = s
            row += d
    return row

"""


COMPOSED_DIR_NAME = "armswing-composed"
"""The folder of the composed modules, in whichever cache folder :func:`composed_dir` picks."""
COMPOSED_PREFIX = "evaluate_tasks_"
"""The composed modules' file names: this, the key (:func:`composition_key`), ``.py``."""


def _calls(n_kernels: int) -> str:
    """The chain of ``if`` on the kernel's index, one call of each kernel."""
    return "\n".join(
        f"        {'if' if i == 0 else 'elif'} k == {i}:\n"
        f"            kernel_{i}(kin, p, f, TaskRows(J, drift, command))"
        for i in range(n_kernels)
    )


def composed_source(kernels: tuple[Callable[..., None], ...]) -> str:
    """The source of ``evaluate_tasks`` for this set of kernels (``kernel_<i>`` globals)."""
    return _SOURCE.format(calls=_calls(len(kernels)))


def _kernel_file(kernel: Callable[..., None]) -> Path | None:
    """The source file of a kernel's Python function; None if it has none (a prompt's)."""
    function = getattr(kernel, "py_func", kernel)
    try:
        name = inspect.getsourcefile(function)
    except TypeError:
        return None
    return Path(name) if name is not None and os.path.isfile(name) else None


def composition_key(kernels: tuple[Callable[..., None], ...], source: str) -> str | None:
    """A hash of everything the composed function's compiled code depends on; None when a
    kernel has no source file (then nothing may be cached for the set).

    The composed source (the template and its calls), armswing's hashed sources (the
    layout constants and :func:`fill_centroidal_rates` the template reads, the package's
    kernels and what they call) and, for each kernel in order, its module, qualified name
    and its module file's contents (a kernel's module constants, a test's toy kernel).
    """
    digest = hashlib.sha256(source.encode())
    digest.update(numba_cache.sources_hash().encode())
    for kernel in kernels:
        path = _kernel_file(kernel)
        if path is None:
            return None
        function = getattr(kernel, "py_func", kernel)
        digest.update(f"{function.__module__}:{function.__qualname__}".encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:24]


def _writable_dir(path: Path) -> bool:
    """Whether ``path`` exists (made if need be) and can be written."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK | os.X_OK)


def _user_cache_dir() -> Path:
    """The user's cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "armswing"


def composed_dir() -> Path | None:
    """Where the composed modules are written; None if nowhere can be.

    numba's own order: ``NUMBA_CACHE_DIR`` when set, else beside armswing's own numba cache
    in the package (``wbc/__pycache__``, cleared by
    :func:`armswing.numba_cache.clear_if_sources_changed`), else, for a package installed
    read-only, the user's cache folder. numba caches the compiled function in a
    ``__pycache__`` beside the module (or under ``NUMBA_CACHE_DIR``).
    """
    candidates = [numba_cache.COMPOSED_DIR, _user_cache_dir() / COMPOSED_DIR_NAME]
    numba_dir = getattr(numba_config, "CACHE_DIR", "")  # set from the environment at import
    if numba_dir:
        candidates.insert(0, Path(numba_dir) / COMPOSED_DIR_NAME)
    return next((path for path in candidates if _writable_dir(path)), None)


def _write_once(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` unless it is there already, atomically: processes that
    compose the same set at once (pytest-xdist, Dask workers) each replace the file whole
    with the same bytes, and none reads a half-written one."""
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        return
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(temporary, 0o644)  # mkstemp's 0o600 would hide it from the other users
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def composed_text(key: str, source: str, what: str = "task kernels") -> str:
    """The composed module's text: a line naming it, then the source."""
    return f'"""armswing\'s composed {what} ({key}): generated, do not edit."""\n{source}'


def composed_module(key: str, text: str, prefix: str = COMPOSED_PREFIX) -> tuple[str, Path] | None:
    """Write ``text`` as the module file of ``key``; (module name, path), or None where no
    folder can be written."""
    folder = composed_dir()
    if folder is None:
        return None
    name = f"{prefix}{key}"
    path = folder / f"{name}.py"
    try:
        _write_once(path, text)
    except OSError:
        return None
    return name, path


def _namespace(kernels: tuple[Callable[..., None], ...]) -> dict[str, Any]:
    """The globals the composed source reads."""
    return {
        "np": np,
        "WEIGHT": WEIGHT,
        "fill_centroidal_rates": fill_centroidal_rates,
        "TaskRows": TaskRows,
        **{f"kernel_{i}": kernel for i, kernel in enumerate(kernels)},
    }


def compose_function(
    kernels: tuple[Callable[..., None], ...],
    source: str,
    namespace: dict[str, Any],
    function: str,
    prefix: str,
    what: str,
) -> Any:
    """The compiled ``function`` of ``source`` (which calls ``kernels``), from its module
    file with numba's on-disk cache (:func:`_cached_function`), or, when it cannot be
    cached (a kernel without a source file, no folder to write), compiled in this process.
    The tasks' ``evaluate_tasks`` and the constraints' ``evaluate_constraints``
    (:mod:`armswing.wbc.constraint_table`) are made so."""
    cached = _cached_function(kernels, source, namespace, function, prefix, what)
    if cached is not None:
        return cached
    exec(compile(source, f"<armswing {function}>", "exec"), namespace)
    return numba.njit(nogil=True)(namespace[function])


def _cached_function(
    kernels: tuple[Callable[..., None], ...],
    source: str,
    namespace: dict[str, Any],
    function: str,
    prefix: str,
    what: str,
) -> Any | None:
    """The composed function from its module file, with numba's on-disk cache; None when
    it cannot be cached.

    The module is made by hand rather than imported, with the kernels as its globals, and
    registered in ``sys.modules``: numba's cached code names its module, which a process
    loading it imports.
    """
    key = composition_key(kernels, source)
    if key is None:
        return None
    text = composed_text(key, source, what)
    written = composed_module(key, text, prefix)
    if written is None:
        return None
    name, path = written
    module = sys.modules.get(name)
    if module is None:
        module = types.ModuleType(name)
        module.__file__ = str(path)
        module.__dict__.update(namespace)
        exec(compile(text, str(path), "exec"), module.__dict__)
        sys.modules[name] = module
    return numba.njit(cache=True, nogil=True)(getattr(module, function))


_compiled: dict[tuple[Callable[..., None], ...], Any] = {}


def evaluator(kernels: tuple[Callable[..., None], ...] | None = None) -> Any:
    """The compiled ``evaluate_tasks`` calling these kernels (default: every task class's).

    ``evaluate_tasks(q, v, com_position_in_world_m, centroidal_momentum_matrix,
    centroidal_momentum_matrix_derivative, table, acceleration_regularisation,
    force_regularisation) -> k`` (the tick's state, then the table's
    :class:`TaskTableArrays` as one StructRef, :func:`task_table_struct`) fills the
    table's centroidal rates and ``cost``
    (:class:`~armswing.wbc.solvers.reduced_qp.CostTerms`): the diagonal (the
    regularisations of qdd and F, then the diagonal tasks), the gradient, and the first
    ``k`` stacked rows (J unweighted, ``Jdot v - a_c``, ``sqrt(w)``) of the tasks of
    ``table.tasks`` (:class:`TaskArrays`) with a non-zero weight. (Composing
    :func:`~armswing.wbc.solvers.reduced_qp.tick_core` into the same compiled call saves
    about 1 us a tick and costs 6 s more compilation whenever the composed function is
    compiled: it is called apart.)
    """
    kernels = tuple(base.KERNELS) if kernels is None else kernels
    compiled = _compiled.get(kernels)
    if compiled is None:
        source = composed_source(kernels)
        compiled = compose_function(
            kernels, source, _namespace(kernels), "evaluate_tasks", COMPOSED_PREFIX, "task kernels"
        )
        _compiled[kernels] = compiled
    return compiled
