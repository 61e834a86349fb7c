"""jawport: the ArtiSynth Hannam et al. 2008 jaw model ported to OpenSim, DART and FMI.

Subpackages: ``jawport.models`` (the neutral model and the shipped models), ``jawport.porting``
(readers, writers, muscle porting), ``jawport.joints`` (TMJ specifications),
``jawport.inverse`` (the inverse QP) and ``jawport.fmu`` (the FMU generator).
"""

__version__ = "0.1.0"
