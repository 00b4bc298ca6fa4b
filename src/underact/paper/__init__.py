"""Reproduction of Dollar & Howe (2011): the pipeline, the claims and the report.

:mod:`.pipeline` runs the sweeps and draws the figures, :mod:`.claims` checks
the statements of Section 3, :mod:`.report` writes ``report.md`` and
``report.html``.
"""

from pathlib import Path

#: Default output folder of ``underact reproduce`` (here, so the command line reads it
#: without importing the pipeline).
DEFAULT_OUT = Path("underact-results")
