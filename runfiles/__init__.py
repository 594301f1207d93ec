"""The run-file contract, in one place: how a run, a checkpoint, a field series and a fit
are named, written (atomically, as a set) and read back.

A run written to the prefix ``runs/d01`` is ``runs/d01.npz`` (traces and end state),
``runs/d01.csv`` (``time_us,w0_nm,w1_nm,w2_nm``) and ``runs/d01.json`` (every input and
read-out), with ``runs/d01.ckpt.npz`` while it runs and ``runs/d01_fields.xdmf`` (+ .h5)
when field snapshots are asked for. Every reader takes the same prefix (or any of the
three files). This package imports numpy (and meshio/h5py for field series) only.
"""
from .atomic import atomic_write
from .cache import cache_dir
from .config import config_from_dict
from .errors import OutputLocationError, RunFileError
from .lock import FolderLock, RunLock
from .paths import RunPaths, check_output_dir, check_output_file
from .run import EndState, RunRecord, read_end_state, read_run, write_run

__all__ = ["atomic_write", "cache_dir", "config_from_dict", "RunFileError", "OutputLocationError",
           "FolderLock", "RunLock", "RunPaths", "check_output_dir", "check_output_file",
           "EndState", "RunRecord", "read_end_state", "read_run", "write_run"]
