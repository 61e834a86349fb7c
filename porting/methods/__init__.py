"""The porting methods: how the Peck muscles of the neutral model become Millard muscles.

:mod:`~.thesis` (the thesis workflow, ch. 6), :mod:`~.fit` (a least-squares fit to the Peck
force-length curves), :mod:`~.passive_opening` (the passive opening of the original model that
gives both their muscle lengths) and :mod:`~.catalogue` (the methods by name and
:func:`~.catalogue.port`). Imports models, joints, muscles and the replica engine.
"""
