"""Position uncertainty of a survey under ISCWSA-style tool error models (SPE 67616).

``model`` reads tool-model files (formulas in ``expr``), ``propagate`` turns them into
per-station NEV covariance, ``ellipse`` into HLA axes and the horizontal ellipse,
``table`` writes the covariance CSV. Built-in models live in ``models/``; see
docs/uncertainty.md.
"""
