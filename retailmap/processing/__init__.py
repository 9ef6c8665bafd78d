"""Processing an uploaded run into a department map: one stage, four modules.

:mod:`~retailmap.processing.job` wires the stages (:func:`process_run`), :mod:`~retailmap.processing.frames`
recognizes the admitted frames in parallel worker processes, :mod:`~retailmap.processing.run_files` writes the
``RUN_DIR`` documents and :mod:`~retailmap.processing.evaluate` scores a run against ground truth.
"""

from .evaluate import evaluate_run as evaluate_run
from .job import RunResult as RunResult
from .job import process_run as process_run
from .params import ProcessParams as ProcessParams
from .params import StageParams as StageParams
