"""The policy service: MC-dropout behaviour cloning from LiDAR (see README.md)."""
