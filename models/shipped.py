"""Where the models shipped with jawport live."""

from __future__ import annotations

from pathlib import Path


def hannam2008_folder() -> Path:
    """The embedded ArtiSynth dynjaw data of Hannam et al. 2008 (with its LICENSE)."""
    return Path(__file__).resolve().parent / "hannam2008"


def arm26_folder() -> Path:
    """OpenSim's Arm26 and the CMC tutorial's inputs (CC BY 3.0, credits in its LICENSE)."""
    return Path(__file__).resolve().parent / "arm26"


def artisynth_recordings_folder() -> Path:
    """ArtiSynth's own recorded runs of the dynjaw model (ArtiSynth Models licence)."""
    return Path(__file__).resolve().parent / "artisynth_recordings"
