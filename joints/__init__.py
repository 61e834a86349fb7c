"""TMJ specifications: typed, engine-neutral joints with their kinematics and force laws.

:mod:`~.two_dof` (the thesis's two-DOF joint, its articular path, coordinate laws and the jaw's
frame damping), :mod:`~.saloon` (the saloon-door TMJ in front of it) and :mod:`~.artisynth_tmj`
(ArtiSynth's own unilateral surfaces, for the replica). Positions in ArtiSynth's frame and mm.
:mod:`~.kinds` is the one place the kinds are told apart: a layer hands :func:`~.kinds.visit` a
TMJ and its visitor, one method a kind.

The bottom of the house: imports only errors (and numpy); built for a model by
:mod:`jawport.porting.ported.tmj`.
"""
