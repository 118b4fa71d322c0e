"""Everything that simulates the NAO (MuJoCo) and the worker that runs trials for the server."""

import os

# Nothing here renders with MuJoCo (playback is viser's, in the browser): without an OpenGL
# context, importing mujoco skips loading GLFW (0.3 to 1 s of every process's start).
os.environ.setdefault("MUJOCO_GL", "disable")
