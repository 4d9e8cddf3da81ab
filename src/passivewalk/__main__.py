import sys

from passivewalk.cli import main

sys.exit(main())
