import sys

from smaclite_dsr.cli import main

sys.exit(main())
