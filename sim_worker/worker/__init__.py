"""The worker: claims trials from the server's queue, runs them and reports the results.

`contract` types every message between the server and a worker; `runner` is the claim loop.
"""
