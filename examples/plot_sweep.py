"""
A sweep
=======

Simulate every grasp of a grid of object sizes, positions and torque ratios
(Section 2.3) as an ``xarray.Dataset``, as ``underact sweep``.
"""

import matplotlib.pyplot as plt
import numpy as np

from underact.sweep import sweep

ds = sweep(r=[0.3, 0.5], x_c=np.round(np.arange(0, 41) * 0.025, 10),
           torque_ratio=[0.5, 1.0, 2.0], scenario=["1", "2"], jobs=1, progress=False)
print(ds)

# %%
# The successful range ``x_cmax`` of each design: the largest object offset
# up to which every grasp envelops the object.
ax = plt.figure(figsize=(5, 3.5)).subplots()
for scenario in ds["scenario"].values:
    for r in ds["r"].values:
        ds["x_cmax"].sel(scenario=scenario, r=r).plot(ax=ax, marker="o",
                                                      label=f"scenario {scenario}, r/l = {r:g}")
ax.set_ylabel("successful range x_cmax / l")
ax.set_title("")
ax.legend(fontsize=8)
