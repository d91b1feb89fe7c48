"""The held-out judge: hand-built worlds in styles the generator does not make (worlds/README.md,
"Held-out judge"). Never used for training, tuning, calibration or any design choice; only for
reporting. `python -m worlds.judge.build` rewrites the MJCF files from worlds/judge/build.py.
"""
