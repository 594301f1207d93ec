"""End-to-end workflows and the ``chiral-plates`` command line."""
