import sys

from cara.cli import main

sys.exit(main())
