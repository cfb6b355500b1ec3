# navigation suite: xarm7, family 'overhang', seed 2000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 33 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 209 mm; OMPL RRTConnect + IK goal: clear, 2.71 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.03237, -0.16225, -0.19174, 1.12764, -0.16392, 0.93227, 0.08335]
target: {position: [0.5409, -0.1255, 0.1603]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3506, 0.6256, 0.0199], position: [0.5495, -0.2018, 0.2862], rpy: [0.0, 0.0, 0.0751]}
  - {type: cylinder, radius: 0.0219, length: 0.3885, position: [0.7196, -0.4763, 0.082], rpy: [0.0, 0.0, 0.0751]}
  - {type: cylinder, radius: 0.0219, length: 0.3885, position: [0.6766, 0.0951, 0.082], rpy: [0.0, 0.0, 0.0751]}
