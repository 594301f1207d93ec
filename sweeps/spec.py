"""SPEC.toml: which cases a sweep runs.

    kind = "trimer"                 # what one case is (the caller's runner registry)
    batch = 20                      # cases per Dask task (cheap cases: ~1 ms overhead each)
    [fixed]                         # fields every case shares
    epsilon = 0.01
    [grid]                          # the outer product of these values …
    delta = [0.05, 0.1, 0.2]
    k = {linspace = [0.5, 1.5, 5]}  # … written out, or as linspace/logspace [lo, hi, n]
    [[cases]]                       # … or an explicit list of cases (merged with the grid)
    delta = 0.3
    [random]                        # … or a seeded random sample
    n = 50
    seed = 0
    delta = [0.05, 0.3]             # uniform in [lo, hi]
    initial_amplitude_nm = {log = [0.005, 5]}   # log-uniform
    [plot]                          # what `chiral-plates sweep-plot` draws (the caller's)

A case is ``fixed`` updated by one grid point (or list entry, or random draw). The order
of cases is deterministic: grid (last axis fastest), then list, then random.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from runfiles.config import read_toml
from runfiles.errors import RunFileError

MAX_CASES = 100_000


class SpecError(ValueError):
    """A sweep spec that cannot be run (one-line message naming the file and the key)."""


@dataclass(frozen=True)
class SweepSpec:
    """A parsed SPEC.toml (see the module docstring)."""

    kind: str
    fixed: dict = field(default_factory=dict)
    grid: dict = field(default_factory=dict)
    cases: list = field(default_factory=list)
    random: dict = field(default_factory=dict)
    batch: int = 1
    plot: dict = field(default_factory=dict)
    source: str = ""

    def expand(self) -> list[dict]:
        """Every case, in the deterministic order of the module docstring."""
        out = []
        if self.grid:
            names = list(self.grid)
            for values in itertools.product(*(self.grid[n] for n in names)):
                out.append({**self.fixed, **dict(zip(names, values))})
        out += [{**self.fixed, **c} for c in self.cases]
        if self.random:
            out += self._random_cases()
        if not out:
            out = [dict(self.fixed)] if self.fixed else []
        return out

    def _random_cases(self) -> list[dict]:
        spec = dict(self.random)
        n, seed = int(spec.pop("n")), int(spec.pop("seed", 0))
        rng = np.random.default_rng(seed)
        draws = {}
        for name, rule in spec.items():
            if isinstance(rule, dict) and "log" in rule:
                lo, hi = rule["log"]
                draws[name] = np.exp(rng.uniform(np.log(lo), np.log(hi), n))
            elif isinstance(rule, dict) and "choice" in rule:
                draws[name] = [rule["choice"][i] for i in rng.integers(0, len(rule["choice"]), n)]
            else:
                lo, hi = rule
                draws[name] = rng.uniform(lo, hi, n)
        return [{**self.fixed, **{k: _plain(v[i]) for k, v in draws.items()}} for i in range(n)]


def _plain(v):
    """numpy scalars as Python numbers (JSON, TOML and the case key)."""
    return v.item() if hasattr(v, "item") else v


def _values(where: str, name: str, rule) -> list:
    if isinstance(rule, list):
        if not rule:
            raise SpecError(f"{where}: grid axis '{name}' is empty")
        return rule
    if isinstance(rule, dict) and len(rule) == 1 and next(iter(rule)) in ("linspace", "logspace"):
        how, args = next(iter(rule.items()))
        if not (isinstance(args, list) and len(args) == 3 and float(args[2]).is_integer()
                and args[2] >= 1):
            raise SpecError(f"{where}: grid axis '{name}': {how} takes [lo, hi, n]")
        lo, hi, n = float(args[0]), float(args[1]), int(args[2])
        if how == "logspace" and not (lo > 0 and hi > 0):
            raise SpecError(f"{where}: grid axis '{name}': logspace needs positive bounds")
        v = np.linspace(lo, hi, n) if how == "linspace" else np.geomspace(lo, hi, n)
        return [round(float(x), 12) for x in v]
    raise SpecError(f"{where}: grid axis '{name}' must be a list or {{linspace|logspace = "
                    "[lo, hi, n]}")


def _check_random(where: str, rnd: dict) -> None:
    if "n" not in rnd or not isinstance(rnd["n"], int) or rnd["n"] < 1:
        raise SpecError(f"{where}: [random] needs n, a positive integer")
    for name, rule in rnd.items():
        if name in ("n", "seed"):
            continue
        bounds = rule.get("log") if isinstance(rule, dict) else rule
        if isinstance(rule, dict) and "choice" in rule:
            if not rule["choice"]:
                raise SpecError(f"{where}: [random] {name}: choice is empty")
            continue
        if not (isinstance(bounds, list) and len(bounds) == 2
                and all(isinstance(b, (int, float)) for b in bounds) and bounds[0] <= bounds[1]):
            raise SpecError(f"{where}: [random] {name} must be [lo, hi], {{log = [lo, hi]}} "
                            "or {choice = [...]}")
        if isinstance(rule, dict) and not bounds[0] > 0:
            raise SpecError(f"{where}: [random] {name}: log bounds must be positive")


def load_spec(path, kinds=None) -> SweepSpec:
    """Read and check SPEC.toml; ``kinds`` (if given) are the known case kinds."""
    where = str(path)
    try:
        raw = read_toml(path, "sweep spec")
    except RunFileError as exc:
        raise SpecError(str(exc)) from None
    unknown = set(raw) - {"kind", "fixed", "grid", "cases", "random", "batch", "plot"}
    if unknown:
        raise SpecError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    kind = raw.get("kind")
    if not isinstance(kind, str) or (kinds is not None and kind not in kinds):
        raise SpecError(f"{where}: kind must be one of {', '.join(kinds or [])}, got {kind!r}")
    for section in ("fixed", "grid", "random", "plot"):
        if not isinstance(raw.get(section, {}), dict):
            raise SpecError(f"{where}: {section} must be a table ([{section}] with its keys "
                            f"below), got {type(raw[section]).__name__} {raw[section]!r}")
    batch = raw.get("batch", 1)
    if not isinstance(batch, int) or not 1 <= batch <= 10_000:
        raise SpecError(f"{where}: batch must be an integer in [1, 10000]")
    grid = {n: _values(where, n, r) for n, r in raw.get("grid", {}).items()}
    cases = raw.get("cases", [])
    if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
        raise SpecError(f"{where}: [[cases]] must be a list of tables")
    rnd = raw.get("random", {})
    if rnd:
        _check_random(where, rnd)
    spec = SweepSpec(kind, raw.get("fixed", {}), grid, cases, rnd, batch, raw.get("plot", {}),
                     where)
    count = int(np.prod([len(v) for v in grid.values()])) if grid else 0
    count += len(cases) + int(rnd.get("n", 0))
    if count > MAX_CASES:
        raise SpecError(f"{where}: {count} cases exceed {MAX_CASES}")
    if count == 0 and not spec.fixed:
        raise SpecError(f"{where}: no cases (give [grid], [[cases]], [random] or [fixed])")
    return spec
