"""wary: the user-facing commands of the stack (`wary --help`)."""
