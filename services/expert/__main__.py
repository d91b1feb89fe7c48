import sys

from services.expert.service import main

sys.exit(main())
