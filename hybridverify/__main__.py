import sys

from hybridverify.cli.main import main

sys.exit(main())
