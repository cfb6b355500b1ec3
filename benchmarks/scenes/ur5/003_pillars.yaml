# navigation suite: ur5, family 'pillars', seed 1003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 68 cm from the target; the straight joint motion to an IK goal collides (forearm_link - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 395 mm; OMPL RRTConnect + IK goal: clear, 3.49 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [0.16074, -1.45046, 1.64128, -1.36377, -1.4924, -0.1245]
target: {position: [0.3272, -0.4722, 0.3171]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0407, length: 0.8245, position: [0.372, -0.2257, 0.2775], rpy: [0.0, 0.0, -0.3122]}
  - {type: cylinder, radius: 0.0336, length: 0.8245, position: [0.3577, -0.3332, 0.2775], rpy: [0.0, 0.0, -0.3122]}
