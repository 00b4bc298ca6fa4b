"""Reproduction of Dollar & Howe (2011): the pipeline, the claims and the report.

:mod:`.pipeline` runs the sweeps and draws the figures, :mod:`.claims` checks
the statements of Section 3, :mod:`.report` writes ``report.md`` and
``report.html``.
"""
