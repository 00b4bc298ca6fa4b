"""The paper's closed-form event chain (Section 2.2): ``mechanics="paper"``.

:mod:`.chain` computes each scenario's contact events in closed form and the
forces at them; :mod:`.skin` holds the fingerpad skin of a single proximal
contact and the two-link contact balance of Section 2.1.2.
"""
