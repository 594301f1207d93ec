import os
import tempfile

import pytest

# keep the operator cache of the test run apart from a user's
os.environ.setdefault("CHIRAL_PLATES_CACHE", tempfile.mkdtemp(prefix="chiral-plates-test-cache-"))


@pytest.fixture(scope="session")
def coarse_mesh():
    from meshes import load_mesh

    return load_mesh("coarse")


@pytest.fixture(scope="session")
def coarse_modes(coarse_mesh):
    from fem import eigen_study

    return eigen_study(coarse_mesh, n=6)
