"""Inverse dynamics with movement and reaction-force targets (thesis ch. 3): a scenario (one
rigid body, muscles, point-on-plane constraints, targets), a DART plant, the backward-Euler step
affine in the activations, the DPP QP (cvxpy; DAQP or OSQP re-solved through the compiled
parameter map) and the controller that runs the loop; :mod:`~.studies` holds the named studies.

Imports models, muscles and porting (readers, storage files); imported by the report and the
commands.
"""
