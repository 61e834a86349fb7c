import sys

from jawport.cli import main

sys.exit(main())
