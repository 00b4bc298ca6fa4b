"""
One grasp
=========

Simulate one quasi-static grasp of the paper's hand (Section 2) and draw it at
its final state beside its force history, as ``underact grasp --plot``.
"""

from underact.design import GraspObject, HandDesign
from underact.explore.model import describe
from underact.simulate import simulate

result = simulate(HandDesign(torque_ratio=1.0), GraspObject(radius=0.3, offset=0.1), scenario="1")
print(result.outcome.name, result.max_force)
for event in result.events:
    print(f"{event.progress:.4f}  {event.name}")

# %%
# The outcome in words, as the browser explorer (``underact explore``) writes it:
print(describe(result))

# %%
# The hand, the object, the contact forces (red) and the unbalanced force
# (black), and the forces against the actuator torque with the events marked.
fig = result.plot()
