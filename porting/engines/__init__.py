"""The engines that run jaw models: OpenSim (forward simulation of an ``.osim``, OpenSim's own
evaluation of written functions), the DART port (two-DOF TMJ) and the DART saloon door
(reduced coordinates), and the ArtiSynth-faithful DART replica (Peck muscles, ArtiSynth's
unilateral TMJ surfaces).

Engines import their engine (opensim, dartpy) inside the functions that need it, so that the
rest of jawport imports without them. Imports models, joints, muscles and formats.
"""
