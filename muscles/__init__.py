"""Muscle force laws and muscle geometry: ArtiSynth's Peck muscle (:mod:`~.peck`), OpenSim's
rigid-tendon Millard2012 muscle with its Bezier curves (:mod:`~.millard`), the Millard curves
tabulated for fast evaluation (:mod:`~.tabulated`) and muscle lengths and moment arms over the
two-DOF TMJ (:mod:`~.geometry`).

Imports models, joints and errors; used by porting, the FMU generator and inverse.
"""
