from common.process import exit_on_stop_until_ready, exit_without_teardown

exit_on_stop_until_ready()   # before the service's imports: a stop while torch loads is a clean exit

from services.policy.service import main  # noqa: E402

# torch's teardown would take a second of the contract's two from SIGTERM to exit.
exit_without_teardown(main())
