import sys

from sam_cli.cli import main

sys.exit(main())
