import sys

from squidgets3d.cli import main

sys.exit(main())
