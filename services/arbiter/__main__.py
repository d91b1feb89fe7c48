import sys

from common.process import exit_on_stop_until_ready

exit_on_stop_until_ready()   # before the service's imports: a stop while they load is a clean exit

from services.arbiter.service import main  # noqa: E402

sys.exit(main())
