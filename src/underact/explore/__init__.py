"""``underact explore``: an interactive grasp explorer in the browser.

Needs the ``explore`` extra (``pip install "underact[explore]"``, Bokeh).
:mod:`underact.explore.model` computes (grasp, outcome in words, force map)
without any web framework; :mod:`underact.explore.app` is the page and
:mod:`underact.explore.server` serves it. Nothing else in underact imports
this package.
"""
