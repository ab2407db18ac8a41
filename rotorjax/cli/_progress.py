"""What the CLI says while it compiles: on a terminal, the first time a step of a run has to
compile (a miss in the persistent compilation cache), one line on stderr names the step and says
that the next run loads it instead. Silent when stderr is not a terminal (pipes, tests, CI) and
with `--no-cache`.

A verb marks its steps with `with step("the threshold solve"): ...`; compiles outside any step
are announced under the verb's own name.
"""

from __future__ import annotations

import contextlib
import sys

_MISS_EVENT = "/jax/compilation_cache/cache_misses"
_state = {"verb": None, "step": None, "said": set()}


def announce_compiles(verb: str) -> None:
    """Listen for cache misses (jax.monitoring) for the rest of this process, if stderr is a
    terminal."""
    if not sys.stderr.isatty():
        return
    import jax.monitoring

    _state["verb"] = verb
    jax.monitoring.register_event_listener(_on_event)


def _on_event(name: str, **_) -> None:
    if name != _MISS_EVENT:
        return
    what = _state["step"] or f"the {_state['verb']} programs"
    if what in _state["said"]:
        return
    _state["said"].add(what)
    print(
        f"rotorjax {_state['verb']}: compiling {what}: first run only, cached for next time",
        file=sys.stderr,
        flush=True,
    )


@contextlib.contextmanager
def step(what: str):
    """Name the step that the compiles inside this block belong to."""
    outer, _state["step"] = _state["step"], what
    try:
        yield
    finally:
        _state["step"] = outer
