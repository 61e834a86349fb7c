"""The ported jaw as an FMI 2.0 / 3.0 co-simulation FMU generated as C99 source.

:mod:`jawport.fmu.constants` takes the numbers from a ported model, :mod:`jawport.fmu.c_source`
writes the C files (with the fixed model and FMI layers of ``c/``),
:mod:`jawport.fmu.model_description` the XML, :mod:`jawport.fmu.build` compiles and zips, and
:mod:`jawport.commands.fmu` is ``jawport fmu build``.
"""
