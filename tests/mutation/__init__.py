"""Mutation testing: mutants of the C core and the Python packages, run on a copy of the tree.

``scratch`` copies the tree and rebuilds it, ``c_mutants`` is the C operator set, ``smoke``
the fixed smoke set that ``make test`` runs (``test_smoke_mutants.py``), ``python_pass`` drives
mutmut, ``run`` is ``make mutate`` (``python -m tests.mutation.run``) and ``report`` writes the
per-module report.
"""
