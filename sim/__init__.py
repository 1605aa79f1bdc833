"""Simulation: TALOS as an Exudyn multibody model in frictional contact with the terrain."""
