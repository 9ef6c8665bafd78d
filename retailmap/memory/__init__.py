"""The store's memory: a database of its runs, labels kept with confidence across runs, changes, search.

``db``            the SQLite file: :func:`open_db` (WAL, busy timeout, migrations), :func:`write_transaction`
``migrations/``   one module per schema version (add a table = add a module; see its docstring)
``run_docs``      what a processed ``RUN_DIR`` contributes, its content hash and the store's identity
"""

from .db import connect as connect
from .db import open_db as open_db
from .db import schema_version as schema_version
from .db import write_transaction as write_transaction
from .migrations import Migration as Migration
from .migrations import all_migrations as all_migrations
