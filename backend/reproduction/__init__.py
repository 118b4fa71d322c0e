"""`stridelab reproduce`: the paper's experiments run through the lab, and their report.

A study on top of the services; nothing that serves requests imports it.
"""
