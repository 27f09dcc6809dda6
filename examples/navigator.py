"""A robot's closed loop with the Navigator: sense the window, ask for a move, execute it.

Run from the repository root: ``python examples/navigator.py``. The navigator never sees the
map; here a simulated robot on an ASCII map plays the sensor and the actuators.
"""

import numpy as np

from imipath import Navigator
from imipath.grid.moves import MOVE_NAMES
from imipath.planners.engine.navigator import SimulatedRobot

MAP = """
..........#.........
..........#.........
..........#.........
....#######....#....
...............#....
...............#....
..#########....#....
...............#....
...............#....
...............#....
"""
grid = np.array([[ch == "#" for ch in row] for row in MAP.split()])
start, goal = (0, 0), (9, 19)

robot = SimulatedRobot(grid, start, fov=11)  # your robot: its camera window and its motors
nav = Navigator("imipath_astar_local", grid.shape)  # only the map size, never the map
nav.reset(start, goal)
moves = []
while (move := nav.step(robot.position, robot.sense())) is not None:
    moves.append(MOVE_NAMES[move])
    robot.execute(move)
result = nav.result()
print(
    f"{result.planner}: {result.status.value} in {result.steps} moves, "
    f"length {result.length:.2f}: {' '.join(moves)}"
)
