"""
The quality measures
====================

Weigh a sweep's forces and ranges by a Gaussian object-position uncertainty
(Section 3.1.1): ``Q_FRu``, ``Q_xcmax`` and their product ``Q``, then the
recommended torque ratio and target for each object size, as ``underact
quality`` and ``underact best``.
"""

import numpy as np

from underact.parameters import dollar_howe_2011 as paper
from underact.quality import best, quality
from underact.sweep import sweep

ds = sweep(r=[0.1, 0.5, 0.9], x_c=paper.offsets(0.01), torque_ratio=paper.TORQUE_RATIOS[::2],
           jobs=1, progress=False)
q = quality(ds, sigma=[1.5, 0.1], x_t=np.round(np.arange(0, 0.85, 0.05), 10))
print(q)

# %%
# The best designs under poor sensing (sigma/l = 1.5):
print(best(q, sigma=1.5))

# %%
# ``Q`` over torque ratio and target for the middle size.
fig = q["Q"].sel(r=0.5, sigma=1.5).plot(x="torque_ratio", y="x_t").figure
