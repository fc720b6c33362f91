"""``python -m mis_theory``."""

import sys

from mis_theory.cli import main

sys.exit(main())
