"""`python -m gddl_cli ...` is `gddl ...`."""
import sys

from gddl_cli.main import main

sys.exit(main())
