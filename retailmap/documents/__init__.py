"""The on-disk documents retailmap reads and writes, one module per document, each versioned.

:mod:`~retailmap.documents.truth` is the ground truth of a store (``truth.json``): written by the simulator, or
by whoever surveys a real store, and read by processing and evaluation without loading the simulator.
:mod:`~retailmap.documents.schema` checks the shape of the JSON documents read back (truth, a RUN_DIR's
``departments.json`` and ``virtual_map.json``, a planned ``route.json``), naming the file and the key that does
not fit. Each document module holds its typed schema, its writer and its reader.
"""
