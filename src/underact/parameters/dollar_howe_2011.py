"""Dollar & Howe (2011), *Joint coupling design of underactuated hands for
unstructured environments*, Int. J. Robotics Research 30(9):1157-1169.

The hand, the object grids and the quality-measure settings of the paper, in
its non-dimensional units (lengths in l, torques in k1, forces in k1/l).
Section numbers refer to the paper. Grid choices the paper leaves open are
marked (OQ 11) and justified in ``docs/model.md``.
"""

from __future__ import annotations

import numpy as np

CITATION = (
    "Dollar, A. M. and Howe, R. D. (2011). Joint coupling design of underactuated hands "
    "for unstructured environments. Int. J. Robotics Research 30(9), 1157-1169."
)

#: Rest angles phi1, phi2 [deg] (Section 2.3).
REST_ANGLES_DEG = (25.0, 45.0)
#: Fingerpad skin stiffness k_s [k1/l^2] (Section 2.3).
SKIN_STIFFNESS = 1000.0
#: Coefficient of friction, static = kinetic (Section 2.3).
FRICTION = 2.0
#: Limit on the unbalanced object force F_Ru l/k1 (Section 2.1).
FORCE_LIMIT = 1.0
#: Stiffness ratio k_r = k2/k1: never given in the paper (docs/model.md, OQ 8).
#: Only scenario 2 (two-link contact) depends on it; 1 is the neutral choice.
STIFFNESS_RATIO = 1.0
#: Forward travel of scenario 1a, Figure 13 [l].
TRAVEL_FIG13 = 0.09

#: Object radii r/l of Section 2.3 and of Figures 9, 11 (d), 14.
RADII = np.round(np.arange(1, 10) * 0.1, 10)
FIGURE_RADII = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
#: Object offsets x_c/l: step 0.0025 from the centre (Section 2.3) to past
#: the largest proximal-link reach (docs/model.md, OQ 11).
XC_STEP = 0.0025
XC_STOP = 1.0
#: Torque ratios tau_r/k_r: range and step are not given (docs/model.md, OQ 11);
#: Figures 9-14 span about 0-3.
TORQUE_RATIOS = np.round(np.arange(0.1, 3.0 + 1e-9, 0.05), 10)
#: The largest torque ratio of the paper's figures: claims about trends over the
#: figures (force and range falling with torque ratio, Fig. 12's average, the two
#: scenarios compared) are judged up to it under every grid.
PAPER_TORQUE_RATIO_MAX = float(TORQUE_RATIOS[-1])
#: Torque ratios of the contact engine's sweeps: the paper's, continued with its step
#: to 5. Under the engine the quality of the larger objects still rises at the paper's
#: 3, so its optima sat on that bound; past it most of them stay on the new bound
#: (docs/model.md, Grids), which the figures and the report say.
ENGINE_TORQUE_RATIOS = np.round(np.arange(0.1, 5.0 + 1e-9, 0.05), 10)

#: Standard deviations sigma/l of object position (Section 3.1.1).
SIGMAS = (1.5, 0.5, 0.1)
#: Target positions x_t/l (Section 3.1.1).
TARGETS = np.round(np.arange(0.0, 0.85 + 1e-9, 0.05), 10)

#: Figs. 10 and 13: the largest object under the poorest sensing [l].
FIG10_RADIUS = float(FIGURE_RADII[-1])
FIG10_SIGMA = max(SIGMAS)
#: Fig. 11 rows and Fig. 12 curves: the smallest, middle and largest object [l].
FIG11_RADII = tuple(float(r) for r in FIGURE_RADII[::2])
FIG12_RADII = FIG11_RADII
#: Fig. 12: the best sensing (Section 3.1) [l].
FIG12_SIGMA = min(SIGMAS)


def offsets(step: float = XC_STEP, stop: float = XC_STOP) -> np.ndarray:
    """Grid of object offsets ``x_c/l`` from 0 to ``stop`` inclusive [l]."""
    n = int(round(stop / step))
    return np.round(np.arange(n + 1) * step, 10)
