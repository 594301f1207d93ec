"""``python -m studies`` is the ``chiral-plates`` command."""
import sys

from .cli import main

sys.exit(main())
