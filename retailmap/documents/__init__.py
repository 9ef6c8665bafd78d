"""The on-disk documents retailmap reads and writes, one module per document, each versioned.

:mod:`~retailmap.documents.truth` is the ground truth of a store (``truth.json``): written by the simulator, or
by whoever surveys a real store, and read by processing and evaluation without loading the simulator.
"""
