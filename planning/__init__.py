"""Offline planning: scenarios, terrain, ZMP preview control and centroidal optimisation."""
