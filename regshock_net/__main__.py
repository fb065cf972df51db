"""`python -m regshock_net`: the regshock command line (cli.main), ended by cli.exit_now."""
from .cli import exit_now, main

exit_now(main())
