"""JAX's persistent compilation cache, on request.

`import rotorjax` does not turn it on; the CLI does (unless `--no-cache`), and a library user calls
`rotorjax.enable_cache()`. The cache keeps compiled XLA programs on disk, keyed by the program, the
jax/jaxlib version, the device and the XLA flags, so a second process that builds the same
program loads it instead of compiling it. JAX does not write a program that holds a host callback
(`jax.debug.print`, `equinox.error_if`, `throw=True` inside optimistix or diffrax), which is why the
compiled analyses carry their failures out as statuses and the public functions raise on the host.
"""

from __future__ import annotations

import os
from pathlib import Path

CACHE_ENV = "ROTORJAX_CACHE_DIR"
"""The environment variable that overrides the cache directory."""

PROGRAMS_SUBDIR = "programs"
"""Where, inside the cache directory, the traced analyses are kept (`rotorjax._programs`)."""


def default_cache_dir() -> Path:
    """`$ROTORJAX_CACHE_DIR`, else `$XDG_CACHE_HOME/rotorjax/jax`, else `~/.cache/rotorjax/jax`."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base).expanduser() / "rotorjax" / "jax"


def enable_cache(path: str | os.PathLike | None = None) -> Path:
    """Turn on JAX's persistent compilation cache for this process, and return its directory.

    - `path`: the directory (created if missing). Default `default_cache_dir()`:
      `$ROTORJAX_CACHE_DIR`, else `$XDG_CACHE_HOME/rotorjax/jax`, else `~/.cache/rotorjax/jax`.

    Every compiled program is kept, however fast it compiled (JAX's minimum compile time and entry
    size are set to 0): rotorjax's programs are many and each costs seconds on a small CPU. The
    analyses' traced programs are kept too, in the subdirectory `programs` (`rotorjax._programs`):
    a later process runs them without tracing Python again. This
    sets process-wide jax config (`jax_compilation_cache_dir`, and the two minimums), which is why
    the library never calls it at import. Programs compiled before the call are not written back.
    """
    import jax
    from jax.experimental.compilation_cache import compilation_cache

    directory = Path(path).expanduser() if path is not None else default_cache_dir()
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"path={str(directory)!r} is not a writable directory: {e}") from None
    jax.config.update("jax_compilation_cache_dir", str(directory))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    # The cache is looked up once per process, at the first compile; reset so this call takes
    # effect even after earlier compiles.
    compilation_cache.reset_cache()
    from . import _programs

    _programs.set_store(directory / PROGRAMS_SUBDIR)
    return directory
