"""The tidy table of a sweep: one row per case, every input and output a column.

``OUT/table.csv`` always (rewritten atomically as cases finish, so it is never half
written), ``OUT/table.parquet`` too where pyarrow is installed. A list-valued output
(an amplitude per centroid) becomes one column per entry, ``name_0``, ``name_1``, ….
"""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from runfiles import atomic_write


def _scalar(x) -> bool:
    return x is None or isinstance(x, (int, float, bool, str))


def flatten(row: dict, prefix: str = "") -> dict:
    """Scalars as they are; lists of scalars as name_0, name_1, …; a table (dict) as
    name_key columns, one level deep; anything else as JSON text."""
    out = {}
    for k, v in row.items():
        name = f"{prefix}{k}"
        if isinstance(v, (list, tuple)) and all(_scalar(x) for x in v):
            out.update({f"{name}_{i}": x for i, x in enumerate(v)})
        elif isinstance(v, dict) and not prefix:
            out.update(flatten(v, f"{name}_"))
        elif _scalar(v):
            out[name] = v
        else:
            out[name] = json.dumps(v, sort_keys=True)
    return out


def columns_of(rows: list[dict]) -> list[str]:
    """Every column, in order of first appearance."""
    cols: dict = {}
    for r in rows:
        cols.update(dict.fromkeys(r))
    return list(cols)


def write_table(out_dir, rows: list[dict], parquet: bool = True) -> list[Path]:
    """table.csv (and table.parquet where pyarrow imports) from the flattened ``rows``."""
    flat = [flatten(r) for r in rows]
    cols = columns_of(flat)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in flat:
        w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in cols})
    out_dir = Path(out_dir)
    files = [atomic_write(out_dir / "table.csv", lambda tmp: Path(tmp).write_text(buf.getvalue()))]
    if parquet:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            return files
        table = pa.Table.from_pylist([{c: r.get(c) for c in cols} for r in flat])
        files.append(atomic_write(out_dir / "table.parquet",
                                  lambda tmp: pq.write_table(table, tmp)))
    return files


def read_table(path) -> list[dict]:
    """The rows of a table.csv (values as strings; empty cells as '')."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))
