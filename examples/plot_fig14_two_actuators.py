"""
Fig. 14: maximum unbalanced force, two actuators
================================================

Rebuilds Dollar & Howe (2011) Fig. 14: Fig. 9's map for scenario 2, one
actuator per finger (finger 2 closes onto the object before finger 1 pushes).
"""

from underact.figures.maps import force_map
from underact.paper.pipeline import grids
from underact.sweep import sweep

g = grids(quick=True)
ds = sweep(g["r"], g["x_c"], g["torque_ratio"], scenario="2", jobs=1, progress=False)
fig = force_map(ds, title="Fig. 14 - max unbalanced force, two actuators (scenario 2)")
