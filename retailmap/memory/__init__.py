"""The store's memory: a database of its runs, labels kept with confidence across runs, changes, search.

``db``            the SQLite file: :func:`open_db` (WAL, busy timeout, migrations), :func:`write_transaction`
``migrations/``   one module per schema version (add a table = add a module; see its docstring)
``run_docs``      what a processed ``RUN_DIR`` contributes, its content hash and the store's identity
``history``       ``history add`` / ``history list``: one transaction per run, idempotent by content hash
``confidence``    Algorithm 2 counters per department stretch and product slot (``matching``: which run object is
                  which slot); ``state`` stores / replays them
``diff``          department changes between two labellings (moved, grown, shrunk, added, removed)
``changes``       the rules: a run against a confirmed state (``gaps``: out of stock, ``moves``); ``change_report``:
                  a recorded store's report; ``change_files`` /
                  ``change_metrics`` its outputs
``find``          fuzzy product search and the free-space drive to the product

The upload service adds its own tables (tokens, jobs) as a new module in ``migrations/``, and opens the file
with :func:`open_db`; every write goes through :func:`write_transaction`.
"""

from .db import connect as connect
from .db import open_db as open_db
from .db import schema_version as schema_version
from .db import write_transaction as write_transaction
from .migrations import Migration as Migration
from .migrations import all_migrations as all_migrations
