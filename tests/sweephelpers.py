"""Case runners for the sweep tests, importable by Dask workers (tests/ on their path)."""
import os
import signal


def square_case(case, folder):
    """y = x²; x = 3 raises on purpose; ``kill`` kills its worker the first time."""
    if case["x"] == 3:
        raise ValueError("case 3 fails on purpose")
    marker = folder / "killed-once"
    if case.get("kill") and not marker.exists():
        marker.write_text("the first attempt killed its worker")
        os.kill(os.getpid(), signal.SIGKILL)
    return {"y": case["x"] ** 2, "pid": os.getpid(), "attempts": 2 if marker.exists() else 1}


def sleep_case(case, folder):
    """Sleeps ``case["s"]`` seconds: a case still running when a sweep is stopped."""
    import time

    time.sleep(case["s"])
    return {"slept_s": case["s"]}
