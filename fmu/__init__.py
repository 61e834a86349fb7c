"""The ported jaw as an FMI 2.0 / 3.0 co-simulation FMU generated as C99 source, and its runs.

:mod:`jawport.fmu.constants` takes the numbers from a ported model's SI description (fixed data
and the parameters' defaults), :mod:`jawport.fmu.variables` lays out the variables (inputs:
muscle excitations and an external force; parameters: muscle, joint, damping and integrator
constants; outputs), :mod:`jawport.fmu.c_source` writes the C files (with the fixed model and
FMI layers of ``c/``, which hold the FMI state machines), :mod:`jawport.fmu.model_description`
the XML, :mod:`jawport.fmu.build` compiles (a library per platform of
:mod:`jawport.fmu.platforms`: Linux, and Windows with mingw-w64) and zips;
:mod:`jawport.fmu.simulation` runs a built FMU with FMPy; :mod:`jawport.fmu.crosscheck` writes the
FMI cross-check package (:mod:`jawport.fmu.compliance` runs the FMI Compliance Checker on it) and
:mod:`jawport.fmu.ssp` the SSP package of parameter sets.
``jawport fmu build``, ``crosscheck`` and ``ssp`` are :mod:`jawport.commands.fmu`. The FMU holds the ported
model's TMJ: the two-DOF joint (model ``c/jaw_model.c``) or the saloon door, variants ``saloon``
and ``saloon-path`` (``c/jaw_saloon.c``, with the lateral coordinate ``tmj_lateral``), each kind's
C files and words in :mod:`jawport.fmu.tmj_models`; the integrator (``c/jaw_integrator.h``), the
muscles and the FMI layers are shared. Imports porting (the SI description), muscles, joints and
models.
"""
