"""Script text for the sharded-sweep tests (each case runs a fresh interpreter): after it,
`spread` lists the number of devices each chunk's outputs lie on (a spy on
`rotorjax.analysis._sweep._chunk`)."""

CHUNK_SPY = r"""
import equinox as eqx
import jax
import rotorjax.analysis._sweep as _sweep

chunk, spread = _sweep._chunk, []

def spy(*args, **kw):
    out = chunk(*args, **kw)
    spread.append(len(jax.tree_util.tree_leaves(eqx.filter(out, eqx.is_array))[0].sharding.device_set))
    return out

_sweep._chunk = spy
"""
