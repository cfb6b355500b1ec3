# navigation suite: panda, family 'sphere', seed 6014 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 59 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 215 mm; OMPL RRTConnect + IK goal: clear, 1.50 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.02828, -0.41665, 0.06019, -2.90386, 0.01696, 1.83342, 0.8892]
target: {position: [0.6596, 0.2663, 0.6034]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1376, position: [0.4571, 0.1639, 0.4854]}
  - {type: sphere, radius: 0.0706, position: [0.3146, 0.4028, 0.4417]}
