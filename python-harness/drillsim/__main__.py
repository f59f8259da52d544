"""``python -m drillsim`` = the ``drillsim`` command."""

import sys

from .cli import main

sys.exit(main())
