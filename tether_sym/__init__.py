"""tether_sym — symbolic layer of the tether-mediated slingshot injection toolkit (sympy only).

It derives the ε-expansions of the orbits after each cut (:mod:`tether_sym.injection`, built on the
truncated power series of :mod:`tether_sym.series`) and writes the numeric code that tether_num runs
(:mod:`tether_sym.codegen`, the ``tether derive`` command). tether_num never imports this package.
"""
