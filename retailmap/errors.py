"""Every exception the library raises.

All derive from :class:`RetailmapError`, so a caller can catch one type. :class:`InputError` and its
subclasses mean the user's input is wrong (a file, a parameter); the CLI maps them to exit code 2 and everything
else to exit code 1. Messages are one line and name the file and the problem.
"""

from __future__ import annotations


class RetailmapError(Exception):
    """Base class of all retailmap errors."""


class InputError(RetailmapError):
    """The user's input (a file, an argument, a parameter) cannot be used."""


class ConfigError(InputError, ValueError):
    """A parameter or a TOML configuration value is invalid."""


class MapFormatError(InputError):
    """A map_server YAML or its image is missing, malformed or inconsistent."""


class InstanceFormatError(InputError):
    """A TSPLIB or Campos DRPP instance file is malformed."""


class CatalogError(InputError):
    """A planogram catalog folder is malformed (missing images, unknown departments, duplicate ids...)."""


class UploadError(InputError):
    """An uploaded run (bundle folder or bag) is missing data or is inconsistent."""


class NothingUsableError(RetailmapError):
    """A job ran but produced nothing usable (no frame placed on a shelf, no product found); nothing written."""


class WorkerError(RetailmapError):
    """A worker process died (killed, or out of memory) before returning its result."""


class NoShelvesError(RetailmapError):
    """No shelf could be extracted from a map."""


class StartPoseError(InputError):
    """The robot's start pose is outside the map or inside an obstacle."""


class RoutingError(RetailmapError):
    """A route could not be planned."""


class TourError(RoutingError):
    """A solver's tour is not a valid tour of the instance (decode or verification failed)."""


class SolverError(RoutingError):
    """A solver failed or was given an instance it cannot handle."""


class TruthError(InputError):
    """A ground-truth file (``truth.json``) is missing, malformed or of an unknown version."""


class CostMatrixError(InputError):
    """A cost matrix is not square, not integer, or has negative off-diagonal costs."""


class DatabaseError(InputError):
    """A store database file cannot be used: corrupt, not a database, or of a newer schema than this retailmap."""


class StoreMismatchError(InputError):
    """A run does not belong to the store it is added to (another map or shelf layer)."""


class PlanogramError(InputError):
    """A planogram file (``planogram.csv``) is missing or malformed."""
