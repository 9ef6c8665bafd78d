"""The model store simulator: store, catalog, robot run and upload with full ground truth."""
