import sys

from services.arbiter.service import main

sys.exit(main())
