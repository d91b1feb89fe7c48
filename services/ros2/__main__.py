"""ros2: a ROS 2 robot on rmw_zenoh, bridged to the stack's keys (see README.md)."""
import sys

from common.process import exit_on_stop_until_ready

exit_on_stop_until_ready()   # before the service's imports: a stop while they load is a clean exit

from services.ros2.service import main  # noqa: E402

sys.exit(main())
