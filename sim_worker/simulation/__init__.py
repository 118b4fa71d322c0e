"""The simulated NAO: model, servo, gait, tasks, one trial in MuJoCo and its metrics.

The lowest layer of sim_worker: it imports neither the playback nor the worker.
"""
