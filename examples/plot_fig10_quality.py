"""
Fig. 10: force and range quality of the largest object
======================================================

Rebuilds Dollar & Howe (2011) Fig. 10: the force quality ``Q_FRu`` and the
range quality ``Q_xcmax`` over torque ratio and target position, for the
largest object (r/l = 0.9) under the poorest sensing (sigma/l = 1.5).
"""

from underact.figures.quality import figure10
from underact.paper.pipeline import FIG10_RADIUS, FIG10_SIGMA, grids
from underact.quality import quality
from underact.sweep import sweep

g = grids(quick=True)
ds = sweep([FIG10_RADIUS], g["x_c"], g["torque_ratio"], scenario="1", jobs=1, progress=False)
fig = figure10(quality(ds), r=FIG10_RADIUS, sigma=FIG10_SIGMA)
