"""Simulation: TALOS as an Exudyn multibody model in frictional contact with the terrain.

- ``multibody_model``: the Exudyn kinematic tree built from the pinocchio model;
- ``coordinate_map``: Exudyn coordinates <-> pinocchio (q, v);
- ``terrain_contact``: sole spheres and terrain triangles in one ``GeneralContact``;
- ``actuation``: position servo gains, torque saturation;
- ``plant``: the integrated plant, sensing and actuation once per control period;
- ``fall_detection``, ``closed_loop``: the runner that drives a controller and logs a ``RunLog``;
- ``standing_reference``, ``standing_stance``: standing references and test stances;
- ``measurement``, ``run_log``: the measured state and the run-log format;
- ``exudyn_module``: which compiled Exudyn module is loaded.
"""
