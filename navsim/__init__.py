"""The simulated robot as a library: a TurtleBot3 Burger in a MuJoCo world (`core`) and the
worlds it drives in (`world`). No Zenoh: the sim service is the shell that puts it on the
bus, and offline tools (the expert's evaluation, `wary collect`'s spawns, the viewers'
outlines) use it directly.
"""
import os

# No rendering here (physics and ray casts need no GL): without this, `import mujoco` imports
# glfw, which looks for its library by starting `python -c` helpers on pipes (0.18 s a process),
# and a helper whose parent is killed mid-import prints a BrokenPipeError traceback into the
# terminal after the command's last line (seen under `wary stress`'s Ctrl-C). A user who
# renders sets MUJOCO_GL themself.
os.environ.setdefault("MUJOCO_GL", "disable")
