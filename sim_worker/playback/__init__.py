"""A recorded walk replayed in viser: the scene, its file format and the link meshes.

Uses sim_worker.simulation (the model's joints, the recording); never the worker.
"""
