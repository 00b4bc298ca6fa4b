"""Pure NumPy kernels of the Dollar & Howe (2011) grasp model.

Everything here works in the paper's non-dimensional units: lengths in link
lengths ``l``, torques in ``k1`` (so a torque is also a spring deflection in
radians), forces in ``k1/l``, skin stiffness in ``k1/l**2``, angles in radians.
Nothing in this package imports plotting, I/O, CLI or parallel engines.
"""
