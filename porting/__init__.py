"""Everything between ArtiSynth's files and the target engines.

- :mod:`~jawport.porting.artisynth`: readers of ArtiSynth's dynjaw files into the neutral model;
- :mod:`~jawport.porting.methods`: the porting methods (thesis workflow, force-length fit, the
  passive opening that gives their lengths) and the table of methods;
- :mod:`~jawport.porting.ported`: the ported model below the formats and the engines: its TMJ,
  built from the model's markers, its SI description (as DART and the FMU read it) and the
  columns of ``forces.sto``;
- :mod:`~jawport.porting.formats`: one module per file format written or read back
  (``.osim``, ``.skel``, ``.sto``/``.mot``, the muscle table, the manifest);
- :mod:`~jawport.porting.engines`: the engines that run models (OpenSim, the DART port and
  saloon door, the ArtiSynth-faithful DART replica);
- :mod:`~jawport.porting.conversion` and :mod:`~jawport.porting.simulation`: one conversion
  and one forward simulation, as the command line and the Python API run them.

Imports models, joints and muscles; imported by fmu, inverse, validation, the report, the
commands and the API.
"""
