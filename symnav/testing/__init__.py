"""Test tools that ship with the package but not with its runtime: the fuzz harness (:mod:`symnav.testing.fuzz`),
on hypothesis, which the ``dev`` extra installs (``pip install 'symnav[dev]'``). Nothing outside this package
imports it, so a plain install imports every other module.
"""
