"""
Fig. 9: maximum unbalanced force, one actuator
==============================================

Rebuilds Dollar & Howe (2011) Fig. 9: the maximum unbalanced object force
``F_Ru l/k1`` over torque ratio and object position for five object sizes,
scenario 1 (one actuator). Black: enveloped but over the force limit;
hatched: not enveloped; the blue line is the successful range ``x_cmax``.
"""

from underact.figures.maps import force_map
from underact.paper.pipeline import grids
from underact.sweep import sweep

g = grids(quick=True)
ds = sweep(g["r"], g["x_c"], g["torque_ratio"], scenario="1", jobs=1, progress=False)
fig = force_map(ds, title="Fig. 9 - max unbalanced force, one actuator (scenario 1)")
