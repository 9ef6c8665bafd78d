"""The model store simulator: generated stores, their catalogs and packaging art, and complete ground truth.

:func:`generate_store` builds a :class:`Store` from :class:`StoreParams` (presets ``model`` and ``large`` via
:func:`preset`) and a seed; :func:`write_store` writes its map, ``planogram_db`` catalog and ``truth.json``
(schema in :mod:`retailmap.documents.truth`). The robot run (laser, controller, camera renderer, upload writers) builds
on the :class:`Store`: each :class:`Face` places product images with :meth:`Face.texture_quad`, and
:func:`render_packaging` draws any product's pack at any resolution. :class:`FrameRenderer` draws the side
camera's frames at any robot pose (:class:`RenderParams`, :class:`PhotometricParams`) and :func:`render_run`
streams a whole run's frames.
"""

from ..documents.truth import read_truth as read_truth
from ..documents.truth import write_truth as write_truth
from .catalog_gen import SimCatalog as SimCatalog
from .catalog_gen import generate_catalog as generate_catalog
from .catalog_gen import write_catalog as write_catalog
from .designs import PackagingDesign as PackagingDesign
from .packaging import render_packaging as render_packaging
from .params import PRESETS as PRESETS
from .params import StoreParams as StoreParams
from .params import preset as preset
from .photometric import PhotometricParams as PhotometricParams
from .photometric import apply_photometric as apply_photometric
from .photometric import exposure_walk as exposure_walk
from .records import DepartmentSpan as DepartmentSpan
from .records import Face as Face
from .records import Gap as Gap
from .records import GlassPane as GlassPane
from .records import Obstacle as Obstacle
from .records import Placement as Placement
from .records import ShelfUnit as ShelfUnit
from .records import Store as Store
from .render import FrameRenderer as FrameRenderer
from .render import Rendered as Rendered
from .render import render_run as render_run
from .render_params import RenderParams as RenderParams
from .store import generate_store as generate_store
from .truth import truth_document as truth_document
from .write import StorePaths as StorePaths
from .write import write_store as write_store
