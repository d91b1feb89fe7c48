"""Safety: LiDAR collision risk for every scan (see README.md)."""
