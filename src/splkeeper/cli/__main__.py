"""`python -m splkeeper.cli`, as the `splkeeper` script."""

import sys

from splkeeper.cli import main

sys.exit(main())
