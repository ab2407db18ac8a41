"""The traced-program store (`rotorjax._programs`): a program exported by one process and loaded
by the next gives the same numbers, bit for bit, as the plain `filter_jit` call; calls it cannot
key safely (a user's function among the static inputs, tracer inputs) run plainly."""

import json
import os
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax import _programs
from rotorjax.analysis import _stability
from rotorjax.bearing import ShortBearing

_SCRIPT = r"""
import json, sys
import jax
jax.config.update("jax_enable_x64", True)
import numpy as np
import rotorjax as rj
from rotorjax import _programs
from rotorjax.analysis import linear_stability
from rotorjax.bearing import PlainBearing, static_solution

if sys.argv[1] != "plain":
    rj.enable_cache(sys.argv[1])
bearing = PlainBearing(radius=0.05, length=0.04, clearance=1e-4, viscosity=0.02, grid=(4, 16))
st = static_solution(bearing, 2000.0, 300.0)
system = rj.presets.jeffcott_from_groups(
    gamma=0.5, stiffness_bar=2.0, bearing_type=rj.bearing.ShortBearing, grid=None)
ls = linear_stability(system, 400.0)
values = [float(st.x), float(st.y), *np.ravel(st.coefficients.K).tolist(),
          *np.ravel(ls.modes.eigenvalues.real).tolist(), *np.ravel(ls.modes.eigenvalues.imag).tolist()]
print("RESULT " + json.dumps({"values": [x.hex() for x in values], "stats": _programs.STATS}))
"""


def _run(store):
    env = {k: v for k, v in os.environ.items() if not k.startswith("JAX_COMPILATION")}
    env.pop("ROTORJAX_CACHE_DIR", None)
    run = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(store)],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    line = next(ln for ln in run.stdout.splitlines() if ln.startswith("RESULT "))
    return json.loads(line[len("RESULT ") :])


@pytest.mark.slow
def test_stored_programs_give_the_plain_numbers(tmp_path):
    """Three fresh processes: the first exports the static solve's and the stability analysis's
    programs, the second loads them (and traces none of them), the third runs with no store. The
    positions, the stiffness and the eigenvalues agree to the last bit. Slow: three processes
    compile."""
    store = tmp_path / "cache"
    first = _run(store)
    second = _run(store)
    plain = _run("plain")
    assert first["stats"]["exported"] >= 3 and first["stats"]["loaded"] == 0
    assert second["stats"]["loaded"] == first["stats"]["exported"]
    assert second["stats"]["exported"] == 0
    assert plain["stats"] == {"loaded": 0, "exported": 0, "plain": 0}
    assert first["values"] == second["values"] == plain["values"]
    assert len(list((store / "programs").glob("*.rjprog"))) == first["stats"]["exported"]


@pytest.fixture
def store(tmp_path):
    _programs.set_store(tmp_path)
    before = dict(_programs.STATS)
    yield tmp_path, before
    _programs.set_store(None)


@pytest.fixture(scope="module")
def short_system():
    return rj.presets.jeffcott_from_groups(
        gamma=0.5, stiffness_bar=2.0, bearing_type=ShortBearing, grid=None
    )


def _counts(before):
    return {k: _programs.STATS[k] - before[k] for k in before}


def test_export_load_and_key(store, short_system):
    """In one process: the first call exports (one file), a second call with new values of the
    same structure reuses the program, and its result equals the plain call's; a call whose
    static input differs gets a program of its own."""
    path, before = store
    q = jnp.zeros(short_system.n_states)
    a = _stability._jacobian_modes(short_system, q, jnp.asarray(300.0))
    b = _stability._jacobian_modes(short_system, q, jnp.asarray(350.0))
    plain = _stability._jacobian_modes.plain(short_system, q, jnp.asarray(350.0))
    assert _counts(before) == {"loaded": 0, "exported": 2, "plain": 0}
    assert len(list(path.glob("*.rjprog"))) == 1
    np.testing.assert_array_equal(np.asarray(b[0]), np.asarray(plain[0]))
    assert not np.array_equal(np.asarray(a[0]), np.asarray(b[0]))
    _stability._jacobian_modes(short_system, q.astype(jnp.float32), jnp.asarray(300.0))
    assert len(list(path.glob("*.rjprog"))) == 2  # another dtype: another program


def test_threads_starting_one_program_export_and_compile_it_once(
    store, short_system, monkeypatch, request
):
    """Four threads call the same program for the first time at once (as the demo's transients
    do): one exports it and compiles it while the others wait on its key, then all four run it
    and get the plain numbers. XLA compiles as often as for one thread alone."""
    import threading

    path, before = store
    exports = []
    real_export = _programs._export
    compiles = []

    def count(name, *_, **__):
        if name == "/jax/core/compile/backend_compile_duration":
            compiles.append(name)

    jax.monitoring.register_event_duration_secs_listener(count)
    request.addfinalizer(lambda: jax.monitoring.unregister_event_duration_listener(count))
    monkeypatch.setattr(_programs, "_export", lambda *a: exports.append(1) or real_export(*a))
    q = jnp.zeros(short_system.n_states)
    speeds = [jnp.asarray(300.0 + 10 * i) for i in range(4)]
    gate = threading.Barrier(4)
    out = [None] * 4

    def work(i):
        gate.wait()
        out[i] = np.asarray(_stability._jacobian_modes(short_system, q, speeds[i])[0])

    n0 = len(compiles)
    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    threaded = len(compiles) - n0
    assert len(exports) == 1 and len(list(path.glob("*.rjprog"))) == 1
    assert _counts(before) == {"loaded": 0, "exported": 4, "plain": 0}
    for i in range(4):
        ref = _stability._jacobian_modes.plain(short_system, q, speeds[i])[0]
        np.testing.assert_array_equal(out[i], np.asarray(ref))
    # the same program once more, from one thread, in a fresh store (another dtype: another key)
    _programs.set_store(path / "again")
    q32, w32 = q.astype(jnp.float32), speeds[0].astype(jnp.float32)
    n0 = len(compiles)
    _stability._jacobian_modes(short_system, q32, w32)
    assert threaded == len(compiles) - n0 >= 1


def test_untrusted_static_and_tracers_run_plainly(store, short_system):
    """A static input from outside the keyed packages (a function of this test module) cannot be
    keyed, and inputs traced by jit or vmap are not concrete: both run as plain filter_jit, with
    the plain numbers."""
    path, before = store

    @_programs.jit
    def scaled(fn, x):
        return fn(x) * 2.0

    def square(x):
        return x * x

    assert float(scaled(square, jnp.asarray(3.0))) == 18.0
    q = jnp.zeros(short_system.n_states)
    jit_jac = jax.jit(lambda w: _stability._jacobian_modes(short_system, q, w)[0])(300.0)
    vm = jax.vmap(lambda w: _stability._jacobian_modes(short_system, q, w)[0])(
        jnp.asarray([300.0, 350.0])
    )
    assert _counts(before)["plain"] == 1 + 2  # the two traced calls count once each
    assert list(path.glob("*.rjprog")) == []
    ref = _stability._jacobian_modes.plain(short_system, q, jnp.asarray(350.0))[0]
    np.testing.assert_allclose(np.asarray(vm[1]), np.asarray(ref), rtol=1e-14, atol=0)
    np.testing.assert_allclose(
        np.asarray(jit_jac),
        np.asarray(_stability._jacobian_modes.plain(short_system, q, jnp.asarray(300.0))[0]),
        rtol=1e-14,
        atol=0,
    )


def test_key_holds_equinox_check_mode(monkeypatch):
    """A program traced with equinox's checks in NaN mode (the CLI's) is keyed apart from one
    traced where they raise, so neither process loads the other's."""
    keys = set()
    for mode in ("raise", "nan"):
        monkeypatch.setattr(_programs, "equinox_error_mode", lambda mode=mode: mode)
        keys.add(_programs._env_key())
    assert len(keys) == 2
