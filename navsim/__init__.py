"""The simulated robot as a library: a TurtleBot3 Burger in a MuJoCo world (`core`) and the
worlds it drives in (`world`). No Zenoh: the sim service is the shell that puts it on the
bus, and offline tools (the expert's evaluation, `wary collect`'s spawns, the viewers'
outlines) use it directly.
"""
