"""The ported model as every writer, engine and the FMU read it, below all of them.

- :mod:`~jawport.porting.ported.tmj`: the TMJ a ported model carries, built from the model's markers;
- :mod:`~jawport.porting.ported.port_spec`: the ported jaw in SI, as DART, MuJoCo and the FMU read it;
- :mod:`~jawport.porting.ported.forces`: what ``forces.sto`` holds, its columns and the rules the
  engines share.

Imports models, joints, muscles and the ground only: the formats, the engines, the methods, the
conversion and the FMU stand on it.
"""
