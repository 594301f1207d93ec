"""What the reproduce stages share: a stage's keyed store under ``OUT/stages`` and one
run through the engines ``simulate`` uses (studies/reproduce.py,
studies/reproduce_damping.py)."""
from __future__ import annotations

from pathlib import Path

from runfiles.keyed import KeyedResult


def stage_store(root, name, inputs) -> KeyedResult:
    """A stage's store; a stage whose result gains a field bumps its ``schema`` input, so
    an older result is recomputed rather than read."""
    return KeyedResult(Path(root) / "stages", name, inputs)


def simulate_run(model: str, modes: int, values: dict, prefix: str) -> dict:
    """One run through the engines ``simulate`` uses; its summary (the simulate JSON's
    read-outs). The full plate resumes from its checkpoint where one exists."""
    from fem.config import SimulationConfig
    from fem.runs import run_plate

    cfg = SimulationConfig.from_dict(values)
    result = run_plate(cfg, prefix, model, modes if model == "modal" else None,
                       resume=None, progress=False)
    meta = result.meta
    if meta["status"] != "completed":
        raise RuntimeError(f"run {prefix} ended '{meta['status']}': {meta['message']}")
    out = dict(meta["results"])
    out.update(omega0_rad_per_us=meta["omega0_rad_per_us"],
               omega1_rad_per_us=meta["omega1_rad_per_us"], wall_s=meta["wall_s"],
               prefix=prefix)
    return out
