"""`rotorjax <verb> ...`: the argument parser and the dispatch to one module per verb.

To add a verb, write `rotorjax/cli/_<verb>_cmd.py` with
- `HELP`: one line for `rotorjax --help`, and optionally `DESCRIPTION` for `rotorjax <verb> --help`;
- `configure(parser)`: add the verb's arguments to its `argparse` sub-parser;
- `run(args) -> int`: do the work and return the exit status,
and append `(name, module)` to `VERBS`. Nothing else changes.

Errors: bad input raises `rotorjax.model.ModelError` (or a `ValueError` from the library's
validation); `main` prints it as one line and returns 2. Argument-syntax errors from argparse also
give one line and status 2. Float64 is switched on here, before any verb runs, and so is JAX's
persistent compilation cache (`rotorjax._cache`; `--no-cache` on any verb leaves it off). Nothing
here imports JAX before the arguments are parsed, so `--help` answers in a fraction of a second.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys

VERBS: list[tuple[str, str]] = [
    ("bearing", "rotorjax.cli._bearing_cmd"),
    ("demo", "rotorjax.cli._demo_cmd"),
    ("optimise", "rotorjax.cli._optimise_cmd"),
    ("response", "rotorjax.cli._response_cmd"),
    ("simulate", "rotorjax.cli._simulate_cmd"),
    ("stability", "rotorjax.cli._stability_cmd"),
    ("sweep", "rotorjax.cli._sweep_cmd"),
]
"""(verb, module) pairs, in the order `rotorjax --help` lists them."""

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (no usage block) with status 2."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _version() -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version("rotorjax")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The full parser: one sub-parser per entry of `VERBS`."""
    parser = _Parser(
        prog="rotorjax",
        description="Differentiable nonlinear rotordynamics in JAX: fluid-film bearings, threshold "
        "speed, Hopf bifurcation type. All quantities SI unless a flag says otherwise.",
    )
    parser.add_argument("--version", action="version", version=f"rotorjax {_version()}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=_Parser)
    for name, module_name in VERBS:
        module = importlib.import_module(module_name)
        p = sub.add_parser(
            name,
            help=module.HELP,
            description=getattr(module, "DESCRIPTION", module.HELP),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.configure(p)
        p.add_argument(
            "--no-cache",
            action="store_true",
            help="do not use the persistent compilation cache (default: on, in "
            "$ROTORJAX_CACHE_DIR, else $XDG_CACHE_HOME/rotorjax/jax or ~/.cache/rotorjax/jax)",
        )
        p.set_defaults(_run=module.run)
    return parser


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def attach_negative_values(argv: list[str]) -> list[str]:
    """`--flag -75e-6` as `--flag=-75e-6`: argparse reads a token like -75e-6 (a negative number in
    exponent form) as an option, so a negative value after a long flag would be refused with
    "expected one argument". A value so attached reaches the flag's own range check."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if (
            a.startswith("--")
            and "=" not in a
            and i + 1 < len(argv)
            and _NEGATIVE_NUMBER.match(argv[i + 1])
        ):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
        else:
            out.append(a)
            i += 1
    return out


RUNTIME_CHECKS = {"EQX_ON_ERROR": "nan"}
"""equinox's mode for the runtime checks left inside compiled programs, set by the CLI for its own
process (a user's own `EQX_ON_ERROR` is kept). The CLI's inputs are checked on the host before any
program runs, and its analyses return a status instead of raising inside a program; the checks
that remain belong to the libraries, e.g. diffrax's test that the save times increase, in every
simulation. In the default mode each is a host callback, and a program holding one can be neither
kept by the program store nor written to JAX's compilation cache, so every run of `simulate` or
the demo would trace and compile its integrator again. In NaN mode a check compiles to a `where`
(a failed one makes its value NaN instead of raising). It takes effect only where equinox is not
yet imported (a process that runs `main` after importing rotorjax keeps its mode)."""


def quiet_runtime_checks() -> None:
    """Apply `RUNTIME_CHECKS` (before equinox is imported; it reads them at import)."""
    for k, v in RUNTIME_CHECKS.items():
        os.environ.setdefault(k, v)


def main(argv: list[str] | None = None) -> int:
    """Run `rotorjax` with `argv` (default `sys.argv[1:]`); returns the exit status."""
    parser = build_parser()
    argv = attach_negative_values(list(sys.argv[1:] if argv is None else argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help, --version, or a syntax error already printed
        return e.code if isinstance(e.code, int) else EXIT_USAGE
    if args.verb is None:
        parser.print_help()
        return EXIT_USAGE

    from .._xla import apply_fast_compile_flags, apply_safe_cpu_flags

    # XLA's default intra-op pool: the CLI never calls jaxlib's gtsv (see rotorjax/_xla.py)
    apply_safe_cpu_flags(one_thread_pool=False)
    apply_fast_compile_flags()
    quiet_runtime_checks()
    import jax

    # The library never flips this; the CLI wants float64 for every solve (the Hopf coefficients
    # need third derivatives of the film forces).
    jax.config.update("jax_enable_x64", True)
    if args.no_cache:  # also a cache that the user's own JAX_COMPILATION_CACHE_DIR would turn on
        jax.config.update("jax_enable_compilation_cache", False)
    else:
        from .._cache import enable_cache
        from ._progress import announce_compiles

        try:
            enable_cache()
            announce_compiles(args.verb)
        except ValueError as e:  # an unwritable cache directory costs speed, not the answer
            print(f"rotorjax {args.verb}: warning: no compilation cache ({e})", file=sys.stderr)

    from .._results import SolveError
    from ..model._bearing import ModelError
    from ._report import EXIT_FAILED

    prog = f"rotorjax {args.verb}"
    try:
        return int(args._run(args))
    except ModelError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except SolveError as e:  # a solve that failed on valid input: its message, with the numbers
        print(f"{prog}: error: {str(e).splitlines()[0]}", file=sys.stderr)
        return EXIT_FAILED
    except ValueError as e:
        # The library's own validation: it names the argument, the value and the valid range.
        print(f"{prog}: error: {str(e).splitlines()[0]}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
