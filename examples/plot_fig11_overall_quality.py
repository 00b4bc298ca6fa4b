"""
Fig. 11: overall grasp quality
==============================

Rebuilds Dollar & Howe (2011) Fig. 11: the overall quality ``Q`` over torque
ratio and target position, for three object sizes (rows) and three sensing
uncertainties (columns), scenario 1.
"""

from underact.figures.quality import figure11
from underact.paper.pipeline import FIG11_RADII, grids
from underact.parameters import dollar_howe_2011 as paper
from underact.quality import quality
from underact.sweep import sweep

g = grids(quick=True)
ds = sweep(list(FIG11_RADII), g["x_c"], g["torque_ratio"], scenario="1", jobs=1, progress=False)
fig = figure11(quality(ds), radii=FIG11_RADII, sigmas=paper.SIGMAS)
