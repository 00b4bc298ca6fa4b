"""
Fig. 12: normalised quality against torque ratio
================================================

Rebuilds Dollar & Howe (2011) Fig. 12: the quality of each size, normalised
by its maximum, at its best target, against the torque ratio, with the
average over sizes, under the best sensing (sigma/l = 0.1).
"""

from underact.figures.quality import figure12
from underact.paper.pipeline import FIG12_RADII, FIG12_SIGMA, grids
from underact.quality import figure12_curves, quality
from underact.sweep import sweep

g = grids(quick=True)
ds = sweep(g["r"], g["x_c"], g["torque_ratio"], scenario="1", jobs=1, progress=False)
ax = figure12(figure12_curves(quality(ds), FIG12_SIGMA), radii=FIG12_RADII)
