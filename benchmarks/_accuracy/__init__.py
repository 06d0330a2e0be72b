"""The parts of ``benchmarks/accuracy_cost.py``, one topic each.

``measure``: one setting and how a run of it is capped, timed and measured;
``throats`` and ``pack``: the runs of the three problems; ``sweeps``: one
knob at a time around each problem's default; ``scaling``: the cost
exponents; ``tables`` and ``figure``: the printed and written results.
"""
