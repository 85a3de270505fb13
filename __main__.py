"""``python -m arms_animation``."""

import sys

from .cli import main

sys.exit(main())
