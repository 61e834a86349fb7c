"""Sensitivity and Monte-Carlo sweeps of the port on dask.distributed (``jawport sweep``).

A TOML spec (:mod:`~jawport.sweep.spec`) names the porting parameters to vary
(:mod:`~jawport.sweep.parameters`, applied by :mod:`~jawport.sweep.variation`), their
distributions, the sampling design (Sobol' and Morris through SALib, or Monte Carlo;
:mod:`~jawport.sweep.design`), the engine (:mod:`~jawport.sweep.engines`: FMU, DART port,
OpenSim, replica, inverse), the scenarios and the outputs. The work no sample changes is done
once (:mod:`~jawport.sweep.base`); each sample (:mod:`~jawport.sweep.sample`) is stored under
the hash of its inputs as soon as it finishes (:mod:`~jawport.sweep.store`), so a sweep resumes;
:mod:`~jawport.sweep.runner` runs the samples serially or on dask (a LocalCluster, or a
scheduler by address); :mod:`~jawport.sweep.table`, :mod:`~jawport.sweep.analysis` and
:mod:`~jawport.sweep.plots` write the Parquet table, the indices and the PNGs;
:mod:`~jawport.sweep.pipeline` ties them together.
"""
