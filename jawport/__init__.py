"""jawport: the ArtiSynth Hannam et al. 2008 jaw model ported to OpenSim, DART and FMI."""

from jawport.version import __version__

__all__ = ["__version__"]
