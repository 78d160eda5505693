import sys

from brickfit.cli import main

sys.exit(main())
