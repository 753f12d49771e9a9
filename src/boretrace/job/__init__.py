"""Job processing: a job folder (set-up, raw download, depth log, calibration) → survey,
trajectory, uncertainty, in/out comparison, report and exports, each run kept apart.

See docs/job.md. The entry points are :func:`init_job`, :func:`add_depth`,
:func:`process_job` and :func:`write_records`.
"""

from .depth import add_depth
from .folder import add_clock_check, init_job, read_job, update_job
from .process import JobResult, process_job
from .records import read_download, read_records, write_records

__all__ = [
    "JobResult",
    "add_clock_check",
    "add_depth",
    "init_job",
    "process_job",
    "read_download",
    "read_job",
    "read_records",
    "update_job",
    "write_records",
]
