"""The model store simulator: generated stores, catalogs, packaging and ground truth."""
