"""Comparisons of the ports with each other and with the original model: the same work run on
several engines and the differences measured (incisor paths, passive stiffness).

Imports porting, fmu and inverse; imported by the report (:mod:`jawport.report`) and by tests
and benchmarks, never by the modules it compares.
"""
