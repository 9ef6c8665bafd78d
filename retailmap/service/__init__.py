"""The upload service: robots upload runs at the dock, jobs process them, people look at their store.

``retailmap serve`` runs it (:mod:`.serve`). The pieces, in the order a run goes through them:

- :mod:`.auth`, :mod:`.tokens` - access tokens (stored hashed) and what each role may do;
- :mod:`.uploads` - the upload body streamed to disk, size-limited, checksummed; bundle tars unpacked safely;
- :mod:`.jobs` - jobs as rows of the store database (queued, running, done, failed; recovered after a crash);
- :mod:`.dispatcher`, :mod:`.runner` - jobs handed to a local process pool or a Dask cluster, results recorded
  in the store memory through :mod:`.bridge`;
- :mod:`.api`, :mod:`.web`, :mod:`.svg` - the JSON API, the server-rendered pages, the department map as SVG;
- :mod:`.app`, :mod:`.state`, :mod:`.settings` - the FastAPI application and what it holds.
"""
