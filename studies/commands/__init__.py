"""The command groups of ``chiral-plates``: one module each, with ``register(sub)``
adding its parser(s) and a run function per command. To add a command: a module here
and its name in ``GROUPS``."""
from importlib import import_module

GROUPS = ("mesh", "modes", "simulate", "trimer", "steady", "fitting", "figures", "reproduce", "sweep",
          "response", "map")


def register_all(sub) -> None:
    """Register every command group's parsers on the subparsers ``sub``."""
    for name in GROUPS:
        import_module(f"{__name__}.{name}").register(sub)
