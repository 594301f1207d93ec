"""``chiral-plates simulate`` and ``modal-parameters``: plate runs and a-priori parameters.

Every :class:`fem.config.SimulationConfig` field can come from ``--config RUN.toml`` (by
its name, or by its flag's name); flags override the file; unset flags stay None so
the dataclass owns every default.
"""
from __future__ import annotations


from .common import UsageError, add_device, add_json, add_modes, emit, number

# fields a run states itself: no default stands in for them
REQUIRED = ("delta_prime", "duration_us")
# flag → config field, where the flag is not the field's own name
ALIASES = {"prestress": "prestress_model"}
FLAGS = {  # config field → help (the default is quoted from the dataclass)
    "mesh": "coarse, paper, fine, or a mesh file",
    "delta_prime": "modulation strength δ′",
    "duration_us": "simulated time (µs)",
    "q_factor": "Q at ω1 (α_dM = ω1/Q)",
    "rho_inf": "generalized-α ρ∞",
    "steps_per_period": "steps per period 2π/ω1",
    "prewarp_modes": "lowest modes rung at their exact frequency (0: off)",
    "gamma_rad_per_us": "pump frequency Γ (overrides 2ω1)",
    "detuning": "pump frequency as Γ/2ω1 (instead of --gamma-rad-per-us)",
    "initial": "mode0 … mode5, ccw, cw, or randomSEED (a random combination of the modes)",
    "initial_run": "continue a previous RUN from its end state, time and pump phase "
                   "(the run spans [t_end, t_end + duration])",
    "initial_amplitude_nm": "peak of the initial shape (nm)",
    "initial_rotation_deg": "rotate the start within the degenerate pair",
    "output_interval_us": "trace sampling (µs)",
    "snapshot_interval_us": "also write w at the vertices every this many µs to "
                            "RUN_fields.xdmf (+ .h5, a ParaView time series; 0: none)",
    "checkpoint_interval_us": "checkpoint spacing (µs)",
    "newton_tol": "relative Newton tolerance per step",
    "sigma0_pa": "base prestress σ0 (Pa)",
    "temperature_k": "thermal force noise at this temperature (K; modal model)",
    "seed": "seed of the thermal noise",
}


def register(sub) -> None:
    """Add the ``simulate`` and ``modal-parameters`` parsers."""
    from dynamics.integrators import INTEGRATORS
    from fem.config import PRESTRESS_MODELS, SimulationConfig

    from .common import add_dataclass_flags

    sm = sub.add_parser("simulate", help="nonlinear transient of the modulated plate",
                        description="Von Kármán plate pumped by the travelling-wave prestress "
                                    "modulation; centroid traces to RUN.npz/.csv/.json.")
    sm.add_argument("--config", help="TOML file with any configuration field (or flag name)")
    add_device(sm)
    add_dataclass_flags(sm, SimulationConfig, FLAGS, FLAGS, required=REQUIRED)
    sm.add_argument("--prestress", choices=PRESTRESS_MODELS, help="prestress model "
                    f"(default {SimulationConfig.prestress_model})")
    sm.add_argument("--method", choices=list(INTEGRATORS),
                    help=f"time integrator (default {SimulationConfig.method})")
    sm.add_argument("--no-frequency-correction", action="store_true",
                    help="pump at 2ω1 instead of twice the integrator's discrete ω1")
    sm.add_argument("--linear", action="store_true", help="drop the geometric nonlinearity")
    sm.add_argument("--model", choices=["fem", "modal"], default="fem",
                    help="full finite elements or the modal reduced-order model")
    add_modes(sm)
    sm.add_argument("--drive", action="append", default=None, metavar="REGION:FORCE_nN:OMEGA",
                    help="a harmonic point force at a region's centroid, F cos(ωt) with ω in "
                         "rad/µs (several allowed; modal model)")
    sm.add_argument("--resume", action="store_true", help="continue from RUN's checkpoint")
    sm.add_argument("--quiet", action="store_true", help="no progress bar (on stderr)")
    sm.add_argument("-o", "--output", required=True, help="output prefix RUN")
    add_json(sm)
    sm.set_defaults(func=run_simulate)

    mp = sub.add_parser("modal-parameters",
                        help="a-priori discrete-trimer parameters from the FEM operators",
                        description="ω, k, δ per unit δ′, ε and α of the discrete trimer, from "
                                    "localised coordinates of the three lowest modes.")
    mp.add_argument("--mesh", default=None, help="coarse, paper (default), fine, or a mesh file")
    add_device(mp)
    mp.add_argument("--q-factor", type=number(lo=0, lo_open=True), default=None,
                    help=f"Q at ω1 (default {SimulationConfig.q_factor})")
    mp.add_argument("--prestress", choices=PRESTRESS_MODELS, default=None,
                    help=f"prestress model (default {SimulationConfig.prestress_model})")
    add_json(mp)
    mp.set_defaults(func=run_modal_parameters)


def _read_toml(path: str) -> dict:
    from fem.config import SimulationConfig

    from runfiles.config import read_toml

    raw = read_toml(path, "config file")
    fields = set(SimulationConfig.__dataclass_fields__)
    values = {}
    for k, v in raw.items():
        key = ALIASES.get(k.replace("-", "_"), k.replace("-", "_"))
        if key not in fields:
            raise UsageError(f"{path}: unknown key '{k}'")
        values[key] = v
    return values


def simulation_config(args):
    """A SimulationConfig from --config TOML (every field) overridden by flags."""
    from fem.config import PUMP_FORMS, SimulationConfig, over_pump

    values = {**args.device_fields, **args.plate,
              **(_read_toml(args.config) if args.config else {})}
    for flag in list(FLAGS) + ["method", "prestress"]:
        v = getattr(args, flag, None)
        if v is not None and flag not in args.device_set:
            values[ALIASES.get(flag, flag)] = v
    # a pump flag overrides the device's or the file's pump in either form
    values = over_pump(values, {f: getattr(args, f, None) for f in PUMP_FORMS
                                if f not in args.device_set})
    if args.drive is not None and "drive" not in args.device_set:
        values["drives"] = list(args.drive)
    if args.no_frequency_correction:
        values["frequency_correction"] = False
    if args.linear:
        values["nonlinear"] = False
    for required in REQUIRED:
        if required not in values:
            raise UsageError(f"--{required.replace('_', '-')} is required (or set it in --config)")
    return SimulationConfig.from_dict(values, args.config or "configuration")


def run_simulate(args) -> int:
    """Run a plate transient (full or modal) and report it."""
    from fem.runs import run_plate

    if not args.output.strip():
        raise UsageError("-o: the run prefix is empty")
    cfg = simulation_config(args)
    if args.model == "modal" and args.resume:
        raise UsageError("--resume is for the full plate (a modal run keeps no checkpoint)")
    if args.model != "modal" and args.modes is not None:
        if "modes" not in args.device_set:
            raise UsageError("--modes is for --model modal")
        args.modes = None                        # a device's modal count, not this run's
    if args.model != "modal" and (cfg.drives or cfg.temperature_k > 0):
        raise UsageError("--drive and --temperature-k are for --model modal (the full plate "
                         "has no driven or Langevin run)")
    result = run_plate(cfg, args.output, args.model, args.modes, args.resume,
                       progress=not args.quiet)
    meta = result.meta
    out = dict(meta["results"])
    out.update(status=meta["status"], message=meta["message"],
               omega0_rad_per_us=meta["omega0_rad_per_us"],
               omega1_rad_per_us=meta["omega1_rad_per_us"],
               gamma_rad_per_us=meta["gamma_rad_per_us"], steps=meta["steps"],
               wall_s=meta["wall_s"], files=meta.get("files", []), model=args.model,
               effective_modulation=meta["effective_modulation"])
    human = (f"{meta['status']}: steady amplitude {out['steady_amplitude_nm']} nm, phase steps "
             f"{out['phase_steps_rad']} rad ({meta['steps']} steps, {meta['wall_s']:.1f} s)"
             + (f"\n{meta['message']}" if meta["message"] else ""))
    emit(out, args.json, human)
    return 0 if meta["status"] == "completed" else 1


def run_modal_parameters(args) -> int:
    """A-priori discrete parameters from the three lowest modes (no prewarping, 6 modes)."""
    from fem.config import SimulationConfig
    from reduction.parameters import discrete_parameters
    from fem.simulation import Simulation

    values = {**args.plate, "mesh": args.mesh, "frequency_correction": False,
              "prewarp_modes": 0}
    if args.q_factor is not None:
        values["q_factor"] = args.q_factor
    if args.prestress is not None:
        values["prestress_model"] = args.prestress
    out = discrete_parameters(Simulation(SimulationConfig.from_dict(values)),
                              with_internal_resonance=True)
    out["mesh"] = args.mesh
    emit(out, args.json, "\n".join(f"{k:32s} {v}" for k, v in out.items()))
    return 0
