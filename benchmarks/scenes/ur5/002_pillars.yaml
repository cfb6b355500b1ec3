# navigation suite: ur5, family 'pillars', seed 1000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 63 cm from the target; the straight joint motion to an IK goal collides (forearm_link - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 426 mm; OMPL RRTConnect + IK goal: clear, 2.31 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [0.5052, -1.45557, 1.8201, -1.63917, -1.5315, -0.03563]
target: {position: [0.4966, -0.2783, 0.1775]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0365, length: 0.83, position: [0.4517, -0.0136, 0.2803], rpy: [0.0, 0.0, 0.0214]}
  - {type: cylinder, radius: 0.0355, length: 0.83, position: [0.4368, -0.0797, 0.2803], rpy: [0.0, 0.0, 0.0214]}
  - {type: cylinder, radius: 0.0431, length: 0.83, position: [0.4476, -0.0899, 0.2803], rpy: [0.0, 0.0, 0.0214]}
