# navigation suite: panda, family 'pillars', seed 1005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 75 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 568 mm; OMPL RRTConnect + IK goal: clear, 10.53 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.20755, -0.15604, 0.10982, -2.0745, -0.06389, 1.95252, 0.77898]
target: {position: [0.2728, -0.5541, 0.543]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0488, length: 1.0336, position: [0.3688, -0.1013, 0.4668], rpy: [0.0, 0.0, -0.4178]}
  - {type: cylinder, radius: 0.0448, length: 1.0336, position: [0.4306, -0.1489, 0.4668], rpy: [0.0, 0.0, -0.4178]}
  - {type: cylinder, radius: 0.0256, length: 1.0336, position: [0.3277, -0.2661, 0.4668], rpy: [0.0, 0.0, -0.4178]}
  - {type: cylinder, radius: 0.0264, length: 1.0336, position: [0.3018, -0.3325, 0.4668], rpy: [0.0, 0.0, -0.4178]}
