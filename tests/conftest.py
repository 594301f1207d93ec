"""Shared fixtures: a fresh operator cache per test session, the coarse mesh and its
modes, and the command line of the package under test (tests/clihelpers.py)."""
import os
import tempfile

import pytest

# never reuse a developer's cache (stale entries included): every session starts cold;
# the xdist workers of one session share the cache their controller made
if "PYTEST_XDIST_WORKER" not in os.environ or "CHIRAL_PLATES_TEST_CACHE" not in os.environ:
    os.environ["CHIRAL_PLATES_TEST_CACHE"] = tempfile.mkdtemp(prefix="chiral-plates-test-cache-")
os.environ["CHIRAL_PLATES_CACHE"] = os.environ["CHIRAL_PLATES_TEST_CACHE"]
os.environ.setdefault("MPLBACKEND", "Agg")
# one BLAS/PARDISO/numba thread per test worker: the workers are the parallelism
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")


# The longest modules first: xdist (--dist loadscope) hands modules out in collection
# order, and a long one collected last (tests/studies comes late alphabetically) runs alone
# at the end while the other worker idles. Measured per module with --durations.
LONGEST_FIRST = ("tests/studies/test_reproduce.py", "tests/fem/test_transient.py",
                 "tests/studies/test_steady_workflows.py", "tests/studies/test_steady_cli.py",
                 "tests/fitting/test_fitting.py", "tests/reduction/test_orbit_families.py",
                 "tests/studies/test_sweep.py", "tests/fem/test_modal.py")


def pytest_collection_modifyitems(session, config, items):
    """Order the modules of :data:`LONGEST_FIRST` ahead of the rest (stable otherwise)."""
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}

    def key(item):
        path = os.path.relpath(str(item.path), str(config.rootpath)).replace(os.sep, "/")
        return rank.get(path, len(rank))
    items.sort(key=key)


@pytest.fixture(scope="session")
def coarse_mesh():
    """The ``coarse`` preset."""
    from meshes import load_mesh

    return load_mesh("coarse")


@pytest.fixture(scope="session")
def coarse_modes(coarse_mesh):
    """The six lowest prestressed modes of ``coarse``."""
    from fem import eigen_study

    return eigen_study(coarse_mesh, n=6)
