"""Batch runs: many instances, one command, on a local process pool or a Dask cluster.

>>> from rearrange.batch import Task, run_batch
>>> recs = run_batch([Task("p2", file="instances/push/p2_linear.json", time_limit=30)],
...                  jobs=1)                                         # doctest: +SKIP
>>> recs[0]["status"], recs[0]["check"]                              # doctest: +SKIP
('solved', 'valid')

:func:`run_batch` takes :class:`Task` values (:func:`tasks_for` makes them from files,
directories and ``.xsb`` collections) and returns one record per task; ``rearrange
batch`` is the command line of the same (``docs/batch.md``).
"""
from __future__ import annotations

from rearrange.batch.records import read_records, summary_csv, summary_rows, summary_text
from rearrange.batch.runner import run_batch
from rearrange.batch.tasks import Task, expand_inputs, tasks_for

__all__ = ["Task", "tasks_for", "expand_inputs", "run_batch", "read_records",
           "summary_rows", "summary_text", "summary_csv"]
