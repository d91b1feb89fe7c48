"""The stack's services, each a package runnable as `python -m services.<name>`."""
