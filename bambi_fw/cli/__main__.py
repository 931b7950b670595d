import sys

from bambi_fw.cli import main

sys.exit(main())
