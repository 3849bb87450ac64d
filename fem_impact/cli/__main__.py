"""`python -m fem_impact.cli` runs the `fem-impact` command line."""

import sys

from fem_impact.cli.commands import main

sys.exit(main())
