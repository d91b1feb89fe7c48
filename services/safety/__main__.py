import sys

from services.safety.service import main

sys.exit(main())
