from common.process import exit_without_teardown
from services.trainer.service import main

# torch's teardown would take a second of the contract's two from SIGTERM to exit.
exit_without_teardown(main())
