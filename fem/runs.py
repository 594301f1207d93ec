"""One entry point for a plate run on either model: the full von Kármán plate
(:func:`fem.transient.simulate`) or its modal model (:func:`fem.modal.simulate_modal`);
same run files, same JSON read-outs."""
from __future__ import annotations

from runfiles import RunPaths

from .config import SimulationConfig

MODELS = ("fem", "modal")


def run_plate(cfg: SimulationConfig, output=None, model: str = "fem", n_modes: int | None = None,
              resume: bool | None = False, progress: bool = True, sim=None):
    """Run ``cfg`` on ``model`` (``fem`` or ``modal``) and write its run files under the
    prefix ``output`` (if given).

    Parameters
    ----------
    n_modes
        The modal model's number of modes (default :data:`fem.modal.DEFAULT_MODES`).
    resume
        Continue from the checkpoint (True; the full plate only), start afresh (False), or
        continue where the prefix has a checkpoint (None: a modal run has none).
    sim
        A prepared :class:`fem.simulation.Simulation` to reuse (its operators and modes).
    """
    if model not in MODELS:
        raise ValueError(f"model must be {' or '.join(MODELS)}, not '{model}'")
    if model == "modal":
        if resume:
            raise ValueError("resume is for the full plate (a modal run keeps no checkpoint)")
        from .modal import simulate_modal
        return simulate_modal(cfg, output, n_modes=n_modes, progress=progress, sim=sim)
    if n_modes is not None:
        raise ValueError("n_modes is for the modal model")
    if resume is None:
        resume = output is not None and RunPaths.from_prefix(output).checkpoint.exists()
    from .transient import simulate
    return simulate(cfg, output, resume=resume, progress=progress, sim=sim)
