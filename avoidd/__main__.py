"""python -m avoidd: the same as the `avoidd` command."""

import sys

from avoidd.cli import main

sys.exit(main())
