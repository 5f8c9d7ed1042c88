"""`python -m dcsim.cli ...`, as the `dcsim` script."""
import sys

from dcsim.cli import main

sys.exit(main())
