"""The worlds: shipped MJCF files of static obstacles, and a seeded generator of indoor ones
(`python -m worlds.generate`). The sim loads either with `--world NAME-or-PATH`."""
