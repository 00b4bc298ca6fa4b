"""
A hand in SI units
==================

The model works in link lengths ``l``, stiffness ``k1`` and forces ``k1/l``.
:class:`underact.units.HandHardware` converts a hand built in metres and
N m/rad: the force limit for an object of given mass and friction, the
design, and the tendon pulley radii that set the torque ratio.
"""

from underact.simulate import simulate
from underact.units import HandHardware, force_limit_for

hw = HandHardware(link_length=0.075, proximal_stiffness=0.1, distal_stiffness=0.1)
print(f"one force unit k1/l = {hw.force_unit:.4g} N")
limit = force_limit_for(mass=0.4, friction=0.35, hardware=hw)
print(f"force limit for a 0.4 kg object at mu = 0.35: {limit:.3g} k1/l")

design = hw.design(torque_ratio=1.0, force_limit_newtons=1.37)
obj = hw.object(radius=0.03, offset=0.01)  # metres
result = simulate(design, obj)
print(f"r = {hw.to_metres(obj.radius) * 1e3:.3g} mm, outcome {result.outcome.name.lower()}, "
      f"max F_Ru = {hw.to_newtons(result.max_force):.3g} N")
print("pulley radii [m]:", hw.pulley_radii(torque_ratio=1.0, distal_pulley_radius=0.006))
