"""Rigid contacts of the soles with the terrain."""
