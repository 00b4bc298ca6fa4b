"""
Fig. 13: forward travel after contact
=====================================

Rebuilds Dollar & Howe (2011) Fig. 13: the overall quality of the largest
object when the hand keeps moving forward by y/l = 0.09 after first contact
(scenario 1a), beside the quality without travel (scenario 1).
"""

from underact.figures.quality import figure13
from underact.paper.pipeline import FIG10_RADIUS, FIG10_SIGMA, grids
from underact.parameters import dollar_howe_2011 as paper
from underact.quality import quality
from underact.sweep import sweep

g = grids(quick=True)
common = {"r": [FIG10_RADIUS], "x_c": g["x_c"], "torque_ratio": g["torque_ratio"], "jobs": 1,
          "progress": False}
travel = quality(sweep(scenario="1a", travel=paper.TRAVEL_FIG13, **common))
still = quality(sweep(scenario="1", **common))
fig = figure13({f"scenario 1a, travel y/l = {paper.TRAVEL_FIG13:g}": travel,
                "scenario 1, no travel": still}, r=FIG10_RADIUS, sigma=FIG10_SIGMA)
