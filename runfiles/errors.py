"""The two ways a file can be wrong: one cannot be read as what it claims, or an output
cannot be written where asked. Both are user errors (one line, exit code 2)."""


class RunFileError(ValueError):
    """A file that is missing, truncated, foreign or of another version."""


class OutputLocationError(ValueError):
    """An output location that cannot be written (checked before any computing)."""
