"""The inverse-dynamics QP on any OpenSim model: OpenSim's own dynamics as the plant."""
