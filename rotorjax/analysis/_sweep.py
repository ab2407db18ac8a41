"""Batch sweeps: the threshold speed, the bifurcation type and the whirl ratio over many designs.

`sweep(make_system, params, omega_range)` maps a batch of parameter points (Γ, K̄, preload, L/D,
clearance, pedestal ratios: any field a `make_system` function reads) to a table. Every point runs
the same analysis as `hopf(system, omega_range, throw=False)`:

1. the threshold scan and the extended Hopf-point Newton solve (`threshold_speed`);
2. the normal-form coefficients at the Hopf point (`hopf`).

The points go through one `jax.vmap`, compiled once for the chunk size and reused for every chunk
(the last chunk is padded by repeating its final point, so no second program is built). Chunks are
shown by a progress bar. The sweep runs on one device (see "Sharding" below).

**Warm starts.** Each point brackets its own Hopf crossing with its own scan (`n_scan` speeds over
`omega_range`), so no point depends on another: a failed point cannot spoil its neighbours, and the
chunks can run in any order. A point-wise `omega_range` (an array of shape `(N, 2)`, or a function
of the parameter point) is the warm start that helps: it lets the scan of a design whose Ω_th scales with a
group (Ω̄_th = Ω_th √(c_b/g)) sit where its crossing is.

**Sharding.** With several JAX devices (`jax.devices()`, or the `devices` argument) each chunk
is laid over them with `jax.shard_map` on a one-axis `jax.sharding.Mesh`: every device runs the
vmapped analysis on its own slice of the chunk, with no communication (the points are
independent), in one program compiled once (the chunk size is rounded up to a multiple of the
device count); the results come back to the host shard by shard, so no collective runs at all.
`check_vma=False`, because lineax compares the pytree structure of its operands including
`ShapeDtypeStruct.sharding`, and inside `shard_map` one side carries the manual mesh and the
other none (lineax issue #185, open); while the sharded chunk is traced, lineax's structure
comparison sees shape and dtype only (`_lineax_ignores_sharding`). On CPU host devices jaxlib's
batched LAPACK kernels can deadlock when several host devices run them at once: there each device
takes one point per chunk (see `sweep`). Models with finite-difference (Reynolds) bearings shard
like any other: their tridiagonal solves are pure JAX (`bearing/_tridiagonal.py`). Automatic
SPMD partitioning (`NamedSharding` inputs to the jitted `vmap`) is not used: it would turn every
batched Newton loop's stopping test into a cross-device reduction, and on forced host devices
such a program deadlocks. Multi-host: with `jax.distributed.initialize()` in each process (one per host),
process `k = jax.process_index()` of `n = jax.process_count()` sweeps the slice `params[k::n]`
over its local devices (`devices=jax.local_devices()`) and writes its own table (each row carries
its parameters); concatenate the tables afterwards. The README shows the snippet.

**Status.** Every point carries a status: `FOUND` (0), `NO_CROSSING` (1), `UNSTABLE_AT_START` (2),
`NOT_CONVERGED` (3) or `NO_EQUILIBRIUM` (5: no crossing, and some scan speeds had no equilibrium
inside the clearance) from the threshold solve, or `NORMAL_FORM_FAILED` (4) when the Hopf point was
found but its normal-form coefficients were not (no simple critical pair). Points that are not
`FOUND` carry NaN in every derived column and say why in `messages`.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, PartitionSpec

from .. import _programs
from .._compat import lineax_ignores_sharding as _lineax_ignores_sharding
from .._constants import MAX_WHIRL_RATIO
from .._results import Status, ThresholdError, message
from .._validation import collected_checks, first_failure
from ..system._base import AbstractSystem
from ._hopf import hopf
from ._threshold import FOUND, STATUS_MESSAGES, SUCCESS_MESSAGE

NORMAL_FORM_FAILED = Status.NORMAL_FORM_FAILED
SWEEP_STATUS_MESSAGES = {
    **STATUS_MESSAGES,
    NORMAL_FORM_FAILED: message(NORMAL_FORM_FAILED),
}


class SweepPoint(eqx.Module):
    """One point of a sweep (every field batched in a `SweepResult`)."""

    omega_th: Any
    omega0: Any
    alpha_prime: Any
    re_c1: Any
    l1: Any
    mu2: Any
    beta2: Any
    omega_bar_th: Any  # (n_bearings,)
    gamma: Any  # (n_bearings,)
    sommerfeld_o: Any  # (n_bearings,)
    status: Any


def _point(system: AbstractSystem, omega_range, n_scan, max_whirl_ratio, route):
    h = hopf(
        system,
        omega_range,
        route=route,
        n_scan=n_scan,
        throw=False,
        max_whirl_ratio=max_whirl_ratio,
    )
    th_status = h.threshold.status
    nf_ok = h.coefficients.status == 0
    status = jnp.where(
        th_status == FOUND, jnp.where(nf_ok, FOUND, NORMAL_FORM_FAILED), th_status
    ).astype(jnp.int32)
    ok = status == FOUND
    nan = jnp.nan

    def mask(x):
        return jnp.where(ok, x, nan)

    om = h.omega_th
    nb = len(system.bearings)
    om_bar = jnp.stack([system.speed_bar(om, k) for k in range(nb)])
    gam = jnp.stack([system.gamma(k) for k in range(nb)])
    so = jnp.stack([system.sommerfeld_o(om, k) for k in range(nb)])
    return h, SweepPoint(
        omega_th=mask(om),
        omega0=mask(h.omega0),
        alpha_prime=mask(h.alpha_prime),
        re_c1=mask(jnp.real(h.c1)),
        l1=mask(h.l1),
        mu2=mask(h.mu2),
        beta2=mask(h.beta2),
        omega_bar_th=jnp.where(ok, om_bar, nan),
        gamma=gam,
        sommerfeld_o=jnp.where(ok, so, nan),
        status=status,
    )


_AXIS = "points"


@_programs.jit
def _chunk(make_system, params, ranges, n_scan, max_whirl_ratio, route, mesh=None):
    """One chunk, vmapped (and, with a `mesh`, laid over its devices by `shard_map`); compiled
    once per (make_system, chunk size, settings, mesh). The non-array parts of the output (the
    systems' static fields, the checks' messages) come back as they are.

    The input checks of each point's model and ranges are collected (`collected_checks`) into a
    per-point code, with their messages beside, instead of host callbacks: the program holds
    none, so the persistent compilation cache can keep it, and `sweep` raises on the host."""

    def one(p, r):
        with collected_checks() as checks:
            out = _point(make_system(p), (r[0], r[1]), n_scan, max_whirl_ratio, route)
        return (*out, first_failure(checks), tuple(m for _, m in checks))

    batched = eqx.filter_vmap(one)
    if mesh is None:
        return batched(params, ranges)
    static = []

    def local(p, r):  # one device's slice of the chunk
        arrays, st = eqx.partition(batched(p, r), eqx.is_array)
        static.append(st)
        return arrays

    spec = PartitionSpec(_AXIS)
    arrays = jax.shard_map(
        local, mesh=mesh, in_specs=(spec, spec), out_specs=spec, check_vma=False
    )(params, ranges)
    return eqx.combine(arrays, static[0])


class SweepVerdict(eqx.Module):
    """The nonlinear verdict of every sweep point (`sweep(..., verdict=True)`; see
    `rotorjax.analysis.nonlinear_verdict`), NumPy arrays with leading axis N.

    - `outcome` (N,) str: "benign", "hard", "subcritical", "undetermined", or "none" where the
      point has no Hopf point, "failed" where the branch could not be started (see `messages`).
    - `omega_fold`, `omega_jump`, `omega_limit` [rad/s] (NaN where they do not apply), and
      `omega_bar_fold`, `omega_bar_jump` (N, n_bearings): the same as Ω̄ = Ω √(c_b,k/g).
    - `messages`: the verdict's sentence per point.
    """

    outcome: np.ndarray
    omega_fold: np.ndarray
    omega_jump: np.ndarray
    omega_limit: np.ndarray
    omega_bar_fold: np.ndarray
    omega_bar_jump: np.ndarray
    messages: list


VERDICT_CHUNK = 16
"""Points per compiled call of the batched verdict (the last chunk is padded)."""
VERDICT_METHODS = ("auto", "batched", "sequential")


def _verdict_method(method: str) -> str:
    """ "auto": "sequential" on CPU, "batched" on an accelerator. On CPU a batch does no better
    than one point after another (`benchmarks/README.md`, section 4 of `bench_periodic.py`), and
    the batch runs every point until the last one stops."""
    if method not in VERDICT_METHODS:
        raise ValueError(
            f"method = {method!r} is invalid: must be one of "
            + ", ".join(repr(m) for m in VERDICT_METHODS)
        )
    if method == "auto":
        return "sequential" if jax.default_backend() == "cpu" else "batched"
    return method


def sweep_verdict(result, progress: bool = True, method: str = "auto", **options) -> SweepVerdict:
    """The nonlinear verdict at every point of a `SweepResult` with a Hopf point.

    `method="batched"`: one compiled program over the points
    (`rotorjax.analysis.periodic.batched_verdict`: every branch of cycles by harmonic balance under
    `vmap`), `VERDICT_CHUNK` points per call. `method="sequential"`: `nonlinear_verdict` point by
    point (one compiled program too, reused; its folds are corrected onto the turn). `"auto"`
    (default) takes the sequential one on CPU and the batched one on an accelerator
    (`_verdict_method`). `options` as in `nonlinear_verdict`. A point whose branch cannot be
    started is marked "failed" with the reason, never raised."""
    from .periodic import PeriodicOrbitError, batched_verdict, nonlinear_verdict

    method = _verdict_method(method)
    n = len(result)
    nb = result.gamma.shape[1]
    outcome = np.full(n, "none", dtype=object)
    w = {k: np.full(n, np.nan) for k in ("omega_fold", "omega_jump", "omega_limit")}
    bars = {k: np.full((n, nb), np.nan) for k in ("omega_fold", "omega_jump")}
    messages = list(result.messages)
    idx = np.nonzero(result.found)[0]

    def sequential(sel):
        out = []
        for i in sel:
            h = result.hopf_result(i)
            try:
                v = nonlinear_verdict(h.system, h, **options)
            except (ValueError, PeriodicOrbitError) as e:
                out.append(
                    dict(
                        outcome="failed",
                        message=f"no branch of cycles: {e}",
                        **{k: math.nan for k in w},
                    )
                )
            else:
                out.append(
                    dict(outcome=v.outcome, message=v.message, **{k: getattr(v, k) for k in w})
                )
        return out

    def batched(sel):
        chunk = min(len(idx), VERDICT_CHUNK)
        pad = np.concatenate([sel, np.full(chunk - len(sel), sel[-1])])
        h = jax.tree_util.tree_map(lambda x: x[pad] if eqx.is_array(x) else x, result.hopf_results)
        return batched_verdict(h, **options)[0][: len(sel)]

    step = VERDICT_CHUNK if method == "batched" else 1
    bar = None
    if progress and len(idx) > 1:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(idx), unit="pt", desc="verdict", leave=False)
    try:
        for c in range(0, len(idx), step):
            sel = idx[c : c + step]
            verdicts = batched(sel) if method == "batched" else sequential(sel)
            for i, v in zip(sel, verdicts, strict=True):
                outcome[i], messages[i] = v["outcome"], v["message"]
                for k in w:
                    w[k][i] = v[k]
                system = result.hopf_result(i).system
                for k in bars:
                    if np.isfinite(v[k]):
                        bars[k][i] = [float(system.speed_bar(v[k], j)) for j in range(nb)]
            if bar is not None:
                bar.update(len(sel))
    finally:
        if bar is not None:
            bar.close()
    return SweepVerdict(
        outcome=outcome,
        omega_bar_fold=bars["omega_fold"],
        omega_bar_jump=bars["omega_jump"],
        messages=messages,
        **w,
    )


class SweepResult(eqx.Module):
    """The table of a sweep: one row per parameter point (NumPy arrays, leading axis N).

    - `params`: the parameter points as given (dict name → array (N,) or any pytree).
    - `omega_th` Ω_th [rad/s]; `omega0` ω0 [rad/s]; `whirl_ratio` ω0/Ω_th.
    - `omega_bar_th` (N, n_bearings): Ω̄_th,k = Ω_th √(c_b,k/g), per bearing ("line k").
    - `gamma` (N, n_bearings): Γ_k of each bearing; `sommerfeld_o` (N, n_bearings): S_o,k at Ω_th.
    - `re_c1`, `l1` (= Re c1/ω0), `mu2`, `beta2`, `alpha_prime` (`hopf`'s normalisation).
    - `supercritical` (bool; False where not found), `bifurcation_type` ("supercritical",
      "subcritical" or "none").
    - `status` (int) and `messages` (one line per point).
    - `hopf_results`: the batched `HopfResult` of every point; `hopf_result(i)` gives point i's
      (its predicted limit cycle, its system), valid where `found[i]`.
    """

    params: Any
    omega_th: np.ndarray
    omega0: np.ndarray
    alpha_prime: np.ndarray
    re_c1: np.ndarray
    l1: np.ndarray
    mu2: np.ndarray
    beta2: np.ndarray
    omega_bar_th: np.ndarray
    gamma: np.ndarray
    sommerfeld_o: np.ndarray
    status: np.ndarray
    hopf_results: Any
    verdict: SweepVerdict | None = None

    def hopf_result(self, i: int):
        """The `HopfResult` of point `i` (raises when that point has no Hopf point)."""
        i = int(i)
        if not 0 <= i < len(self):
            raise ValueError(f"i = {i} is invalid: the sweep has points 0..{len(self) - 1}")
        if not self.found[i]:
            raise ThresholdError(f"sweep point {i}: {self.messages[i]}", self.status[i])
        return jax.tree_util.tree_map(lambda x: x[i] if eqx.is_array(x) else x, self.hopf_results)

    def __len__(self) -> int:
        return int(self.status.shape[0])

    @property
    def found(self) -> np.ndarray:
        return self.status == FOUND

    @property
    def whirl_ratio(self) -> np.ndarray:
        return self.omega0 / self.omega_th

    @property
    def supercritical(self) -> np.ndarray:
        return self.found & (self.re_c1 < 0)

    @property
    def subcritical(self) -> np.ndarray:
        return self.found & (self.re_c1 > 0)

    @property
    def bifurcation_type(self) -> list[str]:
        return [
            "supercritical" if sup else ("subcritical" if sub else "none")
            for sup, sub in zip(self.supercritical, self.subcritical)
        ]

    @property
    def messages(self) -> list[str]:
        return [message(s, success=SUCCESS_MESSAGE) for s in self.status]

    def _param_columns(self) -> dict[str, np.ndarray]:
        if isinstance(self.params, dict):
            items = self.params.items()
        else:
            leaves = jax.tree_util.tree_leaves_with_path(self.params)
            items = [(jax.tree_util.keystr(k), x) for k, x in leaves]
        cols = {}
        for name, x in items:
            x = np.asarray(x)
            if x.ndim == 1:
                cols[str(name)] = x
            else:
                for j in range(int(np.prod(x.shape[1:]))):
                    cols[f"{name}[{j}]"] = x.reshape(len(x), -1)[:, j]
        return cols

    def rows(self) -> list[dict[str, Any]]:
        """The table as a list of dicts (JSON-ready: NaN becomes None)."""

        def num(x):
            x = float(x)
            return None if not math.isfinite(x) else x

        cols = self._param_columns()
        nb = self.gamma.shape[1]
        out = []
        types = self.bifurcation_type
        msgs = self.messages
        wr = self.whirl_ratio
        for i in range(len(self)):
            row: dict[str, Any] = {k: num(v[i]) for k, v in cols.items()}
            for k in range(nb):
                row[f"gamma_{k + 1}"] = num(self.gamma[i, k])
            row["omega_th"] = num(self.omega_th[i])
            for k in range(nb):
                row[f"omega_bar_th_{k + 1}"] = num(self.omega_bar_th[i, k])
            row["whirl_ratio"] = num(wr[i])
            row["re_c1"] = num(self.re_c1[i])
            row["l1"] = num(self.l1[i])
            row["mu2"] = num(self.mu2[i])
            for k in range(nb):
                row[f"sommerfeld_o_{k + 1}"] = num(self.sommerfeld_o[i, k])
            row["type"] = types[i]
            row["status"] = int(self.status[i])
            row["message"] = msgs[i]
            if self.verdict is not None:
                v = self.verdict
                row["outcome"] = str(v.outcome[i])
                for key in ("omega_fold", "omega_jump", "omega_limit"):
                    row[key] = num(getattr(v, key)[i])
                for k in range(nb):
                    row[f"omega_bar_fold_{k + 1}"] = num(v.omega_bar_fold[i, k])
                    row[f"omega_bar_jump_{k + 1}"] = num(v.omega_bar_jump[i, k])
                row["verdict"] = v.messages[i]
            out.append(row)
        return out

    def to_csv(self, path) -> Path:
        """Write the table as CSV (empty cells where a point failed)."""
        rows = self.rows()
        path = Path(path)
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        return path

    def to_json(self, path=None) -> str:
        """The table as JSON (a list of rows); written to `path` when given."""
        text = json.dumps(self.rows(), indent=1)
        if path is not None:
            Path(path).write_text(text)
        return text


def _batch_size(params) -> int:
    leaves = jax.tree_util.tree_leaves(params)
    if not leaves:
        raise ValueError("params is empty: give a dict of arrays with a leading batch axis")
    sizes = {int(np.shape(x)[0]) if np.ndim(x) > 0 else -1 for x in leaves}
    if -1 in sizes:
        raise ValueError(
            "params: every entry needs a leading batch axis (got a scalar); "
            "use e.g. {'gamma': jnp.array([...])}"
        )
    if len(sizes) != 1:
        raise ValueError(
            f"params: entries have different batch sizes {sorted(sizes)}; they must agree"
        )
    n = sizes.pop()
    if n < 1:
        raise ValueError("params: the batch is empty (N = 0)")
    return n


def _ranges(omega_range, n) -> np.ndarray:
    r = np.asarray(omega_range, dtype=float)
    if r.shape == (2,):
        r = np.broadcast_to(r, (n, 2))
    if r.shape != (n, 2):
        raise ValueError(
            f"omega_range has shape {r.shape}: give (lo, hi) [rad/s] or an array of shape ({n}, 2)"
        )
    bad = ~(np.isfinite(r).all(axis=1) & (r[:, 0] > 0) & (r[:, 1] > r[:, 0]))
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(
            f"omega_range[{i}] = ({r[i, 0]:.6g}, {r[i, 1]:.6g}) rad/s is invalid: "
            "need 0 < lo < hi, finite"
        )
    return np.ascontiguousarray(r)


def _sweep_devices(devices):
    """The devices a sweep shards over, and the most points per device and chunk (None: no
    limit); see `sweep`'s `devices`."""
    devices = list(jax.devices() if devices is None else devices)
    if not devices:
        raise ValueError("devices = [] is invalid: give at least one JAX device (or None: all)")
    on_host = len(devices) > 1 and any(d.platform == "cpu" for d in devices)
    # One point per device: every LAPACK batch (eig) has one member, never split over the
    # shared pool. The Reynolds films need no such care: their tridiagonal solves are pure JAX.
    return devices, (1 if on_host else None)


def sweep(
    make_system: Callable[[Any], AbstractSystem],
    params,
    omega_range,
    *,
    chunk_size: int | None = None,
    n_scan: int = 24,
    max_whirl_ratio: float = MAX_WHIRL_RATIO,
    route: str = "kuznetsov",
    progress: bool = True,
    devices=None,
    verdict: bool = False,
    verdict_options: dict | None = None,
) -> SweepResult:
    """Ω_th, the bifurcation type and the whirl ratio at every point of a parameter batch.

    **Arguments:**
    - `make_system(point) -> system`: builds the system of one point; `point` has the structure
      of `params` with scalar leaves (traced: use `jnp`, not Python control flow, on them).
    - `params`: a dict (or any pytree) of arrays with a common leading axis N, e.g.
      `{"gamma": jnp.geomspace(0.05, 5, 40)}`.
    - `omega_range`: `(lo, hi)` [rad/s] for every point, an array `(N, 2)` (one range per point),
      or a function `point -> (lo, hi)` evaluated with NumPy before the sweep.
    - `chunk_size`: points per compiled call (default: all N, at most 64), rounded up to a
      multiple of the device count (one point per device on several CPU devices, see below).
      The last chunk is padded, so one program serves all.
    - `n_scan`, `max_whirl_ratio`: as in `threshold_speed`; `route`: as in `hopf`.
    - `progress`: show a progress bar over the chunks (tqdm, on stderr).
    - `devices`: the JAX devices each chunk is sharded over (default `jax.devices()`: all of
      them); a single device runs the chunk as one `vmap`. The results do not depend on it
      (to rounding: each device vectorises its own slice). On several CPU host devices
      (`--xla_force_host_platform_device_count`) jaxlib's batched LAPACK kernels (eig)
      split a batch over the CPU runtime's shared intra-op thread pool, and with two host devices
      inside them at once both pool threads were seen blocked, each waiting on work queued behind
      the other (a deadlock, 2 cores). So there each device takes one point per chunk (every
      LAPACK batch then has one member, and the threshold scan's eigenvalues are taken one speed
      at a time). Models with finite-difference (Reynolds) bearings are sharded too: their
      tridiagonal solves are the pure-JAX kernel of `bearing/_tridiagonal.py`, not LAPACK (a
      test runs such a sweep on 2 and 4 host devices under a multi-thread pool).

    - `verdict`: also the nonlinear verdict of every point with a Hopf point (benign, hard or
      subcritical, with Ω_fold, Ω_jump, Ω_limit: `rotorjax.analysis.nonlinear_verdict`, options
      from `verdict_options`, and `verdict_options["method"]`: "auto", "batched" or
      "sequential", see `sweep_verdict`), in `SweepResult.verdict`. It continues every point's
      branch of cycles by harmonic balance: on an accelerator in one compiled program under
      `vmap` (`batched_verdict`), on CPU one point after another.

    **Returns:** `SweepResult`. Failed points are marked by `status`, never raised.
    """
    n = _batch_size(params)
    params_np = jax.tree_util.tree_map(np.asarray, params)
    if callable(omega_range):
        pts = [jax.tree_util.tree_map(lambda x, i=i: x[i], params_np) for i in range(n)]
        omega_range = [tuple(map(float, omega_range(p))) for p in pts]
    ranges = _ranges(omega_range, n)
    if route not in ("kuznetsov", "hassard"):
        raise ValueError(f"route = {route!r} is invalid: must be 'kuznetsov' or 'hassard'")
    if int(n_scan) < 2:
        raise ValueError(f"n_scan = {n_scan!r} is invalid: must be >= 2")
    if chunk_size is None:
        chunk_size = min(n, 64)
    if int(chunk_size) < 1:
        raise ValueError(f"chunk_size = {chunk_size!r} is invalid: must be >= 1")
    devices, max_per_device = _sweep_devices(devices)
    n_dev = len(devices)
    mesh = Mesh(np.asarray(devices), (_AXIS,)) if n_dev > 1 else None
    per_device = int(math.ceil(int(chunk_size) / n_dev))
    cs = min(per_device, max_per_device or per_device) * n_dev
    n_chunks = int(math.ceil(n / cs))
    total = n_chunks * cs
    pad = np.concatenate([np.arange(n), np.full(total - n, n - 1)]).astype(int)
    params_pad = jax.tree_util.tree_map(lambda x: x[pad], params_np)
    ranges_pad = ranges[pad]

    chunks = range(n_chunks)
    bar = None
    if progress and n_chunks > 1:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, unit="pt", desc="sweep", leave=False)
    outs = []
    try:
        for c in chunks:
            sl = slice(c * cs, (c + 1) * cs)
            p = jax.tree_util.tree_map(lambda x, sl=sl: jnp.asarray(x[sl]), params_pad)
            r = jnp.asarray(ranges_pad[sl])
            if mesh is None:
                p, r = jax.device_put((p, r), devices[0])
            with _lineax_ignores_sharding() if mesh is not None else contextlib.nullcontext():
                outs.append(
                    _chunk(make_system, p, r, int(n_scan), float(max_whirl_ratio), route, mesh)
                )
            if bar is not None:
                bar.update(min(cs, n - c * cs))
    finally:
        if bar is not None:
            bar.close()
    # Each chunk's outputs come to the host shard by shard and are joined in NumPy: joining
    # sharded arrays with jnp would compile a program with collectives (all-gather, all-to-all),
    # and on CPU host devices a collective waits for every device's thread at a rendezvous that
    # XLA abandons after a fixed timeout, killing the process, when the machine is loaded.
    _, static = eqx.partition(outs[0], eqx.is_array)
    arrays = jax.tree_util.tree_map(
        lambda *xs: np.concatenate([np.asarray(x) for x in xs])[:n],
        *[eqx.filter(o, eqx.is_array) for o in outs],
    )
    hopf_results, point, invalid, messages = eqx.combine(arrays, static)
    invalid = np.asarray(invalid)
    if np.any(invalid > 0):
        i = int(np.argmax(invalid > 0))
        values = jax.tree_util.tree_map(lambda x: x[i].tolist(), params_np)
        raise ValueError(f"sweep: point {i} ({values}): {messages[int(invalid[i]) - 1]}")
    table = jax.tree_util.tree_map(np.asarray, point)
    result = SweepResult(
        params=params_np,
        omega_th=table.omega_th,
        omega0=table.omega0,
        alpha_prime=table.alpha_prime,
        re_c1=table.re_c1,
        l1=table.l1,
        mu2=table.mu2,
        beta2=table.beta2,
        omega_bar_th=table.omega_bar_th,
        gamma=table.gamma,
        sommerfeld_o=table.sommerfeld_o,
        status=table.status,
        hopf_results=hopf_results,
    )
    if verdict:
        v = sweep_verdict(result, progress=progress, **(verdict_options or {}))
        result = eqx.tree_at(lambda r: r.verdict, result, v, is_leaf=lambda x: x is None)
    return result
