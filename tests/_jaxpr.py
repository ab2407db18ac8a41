"""Inspecting traced programs, for the tests that check what a compiled program holds."""


def callbacks(jaxpr):
    """The host-callback primitives anywhere in a jaxpr, nested programs included."""
    from jax.extend import core as jcore

    found = []
    for eqn in jaxpr.eqns:
        if "callback" in eqn.primitive.name:
            found.append(eqn.primitive.name)
        for param in eqn.params.values():
            for sub in param if isinstance(param, (tuple, list)) else (param,):
                if isinstance(sub, jcore.ClosedJaxpr):
                    found += callbacks(sub.jaxpr)
                elif isinstance(sub, jcore.Jaxpr):
                    found += callbacks(sub)
    return found
