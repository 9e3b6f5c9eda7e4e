import sys

from mjsoft.cli import main

sys.exit(main())
