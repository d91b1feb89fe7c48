"""The recorder service (the stack's black box): see __main__.py and README.md."""
