"""The CLI's persistent compilation cache, `rotorjax.enable_cache`, and a `--help` that imports
neither JAX nor matplotlib."""

import json
import os
import re
import subprocess
import sys

import pytest

import rotorjax
from rotorjax._cache import CACHE_ENV, default_cache_dir
from rotorjax.cli._main import VERBS

# Runs the CLI in a fresh interpreter and prints, as the last line, JAX's persistent-cache events
# (jax.monitoring) and whether the compiled programs held any host callback (JAX refuses to write
# those: jax._src.compiler logs "Not writing persistent cache entry ... host callbacks").
CLI_WITH_EVENTS = """
import collections, io, json, logging, sys
import jax.monitoring
events = collections.Counter()
jax.monitoring.register_event_listener(lambda name, **kw: events.update([name]))
log = io.StringIO()
handler = logging.StreamHandler(log)
logger = logging.getLogger("jax._src.compiler")
logger.setLevel(logging.DEBUG)
logger.addHandler(handler)
from rotorjax.cli import main
status = main(sys.argv[1:])
refused = [l for l in log.getvalue().splitlines() if "because it uses host callbacks" in l]
from rotorjax import _programs
solvers = sorted(m for m in ("optimistix", "lineax", "diffrax") if m in sys.modules)
print(json.dumps(dict(status=status, events=events, refused=refused, programs=_programs.STATS,
                      solvers=solvers)))
"""


def _clean_env():
    """The test process's environment without the suite's own shared cache (conftest.py)."""
    return {k: v for k, v in os.environ.items() if not k.startswith("JAX_") and k != CACHE_ENV}


def _cli(argv, cache_dir):
    env = _clean_env()
    env[CACHE_ENV] = str(cache_dir)
    out = subprocess.run(
        [sys.executable, "-c", CLI_WITH_EVENTS, *argv],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


HITS = "/jax/compilation_cache/cache_hits"
MISSES = "/jax/compilation_cache/cache_misses"


def test_second_process_compiles_nothing(tmp_path):
    """`rotorjax bearing` twice: the first process fills the cache, the second loads every
    program from it (no cache miss, so no XLA compilation; the static solve's traced program from
    the store, so no tracing either) and prints the same answer. The second imports no solver
    library: a stored program runs without optimistix or lineax (about 0.2 s of imports)."""
    cache = tmp_path / "cache"
    argv = ["bearing", "--json"]
    first = _cli(argv, cache)
    assert first["status"] == 0
    assert first["events"].get(MISSES, 0) > 0
    assert first["refused"] == []  # no program holds a host callback
    entries = sorted(p.name for p in cache.iterdir())
    assert any(name.startswith("jit_call") for name in entries)  # a stored program, compiled
    stored = sorted(p.name for p in (cache / "programs").iterdir())
    assert first["programs"]["exported"] >= 1 and len(stored) == first["programs"]["exported"]
    second = _cli(argv, cache)
    assert second["status"] == 0
    assert second["events"].get(MISSES, 0) == 0
    assert second["programs"]["loaded"] == first["programs"]["exported"]
    assert second["programs"]["exported"] == 0
    assert "optimistix" in first["solvers"]  # the traced solve needs it; the loaded one not
    assert second["solvers"] == []
    # The second loads what it runs; it runs no more programs than the first (fewer: the first
    # also ran the small programs that tracing the static solve evaluates).
    assert 0 < second["events"][HITS] <= first["events"].get(HITS, 0) + first["events"][MISSES]
    assert sorted(p.name for p in cache.iterdir()) == entries
    assert sorted(p.name for p in (cache / "programs").iterdir()) == stored


@pytest.mark.slow  # two CLI simulations in fresh processes (~30 s on 2 cores)
def test_simulation_is_kept_for_the_next_process(tmp_path):
    """`rotorjax simulate` twice: the integrator's program holds no host callback (diffrax checks
    its save times by one unless equinox's checks are in the CLI's NaN mode), so the first
    process stores it and writes it to the cache, and the second loads it and compiles nothing."""
    cache = tmp_path / "cache"
    model = os.path.join(os.path.dirname(__file__), "..", "examples", "jeffcott.toml")
    argv = ["simulate", model, "--speed", "3000", "--revolutions", "5", "--json", "--no-progress"]
    argv += ["--out", str(tmp_path / "out")]
    first = _cli(argv, cache)
    assert first["status"] == 0
    assert first["refused"] == []
    assert first["programs"]["plain"] == 0 and first["programs"]["exported"] >= 1
    assert not list((cache / "programs").glob("*.plain"))
    second = _cli(argv, cache)
    assert second["status"] == 0
    assert second["events"].get(MISSES, 0) == 0
    assert second["programs"]["loaded"] >= 1 and second["programs"]["exported"] == 0


def test_no_cache_writes_nothing(tmp_path):
    cache = tmp_path / "cache"
    out = _cli(["bearing", "--json", "--no-cache"], cache)
    assert out["status"] == 0
    assert out["events"].get(HITS, 0) == out["events"].get(MISSES, 0) == 0
    assert not cache.exists() or not any(cache.iterdir())


def test_enable_cache_sets_the_directory(tmp_path):
    """The library's switch: the directory is made, and jax's config points at it."""
    script = f"""
import jax, rotorjax
assert jax.config.jax_compilation_cache_dir is None  # import turns nothing on
path = rotorjax.enable_cache({str(tmp_path / "c")!r})
print(path, jax.config.jax_compilation_cache_dir, jax.config.jax_persistent_cache_min_compile_time_secs)
"""
    out = subprocess.run(
        [sys.executable, "-c", script], env=_clean_env(), capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == [str(tmp_path / "c")] * 2 + ["0.0"]
    assert (tmp_path / "c").is_dir()


def test_enable_cache_names_a_bad_path(tmp_path):
    import rotorjax

    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ValueError, match="path=.*file/sub.*is not a writable directory"):
        rotorjax.enable_cache(blocker / "sub")


def test_default_cache_dir(monkeypatch, tmp_path):
    monkeypatch.delenv(CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert default_cache_dir() == tmp_path / "rotorjax" / "jax"
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "mine"))
    assert default_cache_dir() == tmp_path / "mine"


# `--help` for the command and every verb, in one fresh interpreter: what it imported.
HELP_IMPORTS = """
import contextlib, io, json, sys
from rotorjax.cli import main
codes = {}
for argv in json.loads(sys.argv[1]):
    with contextlib.redirect_stdout(io.StringIO()) as out:
        codes[" ".join(argv)] = (main(argv), out.getvalue())
heavy = sorted(m for m in ("jax", "jaxlib", "matplotlib", "equinox") if m in sys.modules)
print(json.dumps(dict(codes=codes, heavy=heavy)))
"""


def test_help_imports_neither_jax_nor_matplotlib():
    """`--help`, every verb's `--help` and `--version` answer without importing JAX; and each
    help's examples print as typed, one command per line or continued by a trailing backslash (a
    lone `\\` at a line's end inside the help string joins the lines instead)."""
    argvs = [["--help"], ["--version"]] + [[verb, "--help"] for verb, _ in VERBS]
    out = subprocess.run(
        [sys.executable, "-c", HELP_IMPORTS, json.dumps(argvs)],
        capture_output=True,
        text=True,
        check=True,
    )
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    assert doc["heavy"] == []
    version = doc["codes"].pop("--version")
    assert version == [0, f"rotorjax {rotorjax.__version__}\n"]
    for argv, (code, text) in doc["codes"].items():
        assert code == 0, argv
        assert len(text) > 200, argv  # the help text itself was printed
        if "examples:" in text:
            block = text.split("examples:\n", 1)[1].split("\n\n", 1)[0]
            for line in block.splitlines():
                assert not re.search(r"\S {2,}\S", line.strip()), (argv, line)


def test_importing_the_analyses_leaves_diffrax_unloaded():
    """The analyses, the model layer and the bearing and stability commands import no diffrax:
    it loads with the first transient or shooting flow, so a command that runs neither does not
    pay its import."""
    code = (
        "import sys, rotorjax, rotorjax.analysis, rotorjax.model, rotorjax.cli._bearing_cmd, "
        "rotorjax.cli._stability_cmd; print('diffrax' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False"


def test_first_run_on_a_terminal_says_what_it_compiles(tmp_path):
    """stderr on a terminal (a pty): the cold run names its compiling step once, the warm run
    says nothing; stdout (the table) is untouched."""
    import pty

    def run():
        master, slave = pty.openpty()
        env = _clean_env()
        env[CACHE_ENV] = str(tmp_path / "cache")
        proc = subprocess.run(
            [sys.executable, "-m", "rotorjax.cli", "bearing"],
            env=env,
            stdout=subprocess.PIPE,
            stderr=slave,
            text=True,
            check=True,
        )
        os.close(slave)
        err = b""
        try:
            while chunk := os.read(master, 4096):
                err += chunk
        except OSError:  # the pty's end once everything is read
            pass
        os.close(master)
        return proc.stdout, err.decode().splitlines()

    out_cold, err_cold = run()
    assert err_cold == [
        "rotorjax bearing: compiling the bearing solve: first run only, cached for next time"
    ]
    out_warm, err_warm = run()
    assert err_warm == [] and out_warm == out_cold and "Sommerfeld" in out_cold


def test_compile_message_once_per_step(capsys, monkeypatch):
    from rotorjax.cli import _progress as P

    monkeypatch.setitem(P._state, "verb", "stability")
    monkeypatch.setitem(P._state, "said", set())
    P._on_event(P._MISS_EVENT)
    P._on_event(P._MISS_EVENT)
    with P.step("the threshold solve"):
        for name in (P._MISS_EVENT, P._MISS_EVENT, "/jax/compilation_cache/cache_hits"):
            P._on_event(name)
    assert capsys.readouterr().err.splitlines() == [
        "rotorjax stability: compiling the stability programs: first run only, cached for next "
        "time",
        "rotorjax stability: compiling the threshold solve: first run only, cached for next time",
    ]
