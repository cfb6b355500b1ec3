# navigation suite: panda, family 'pillars', seed 1015 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 72 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_rightfinger - obstacles[0] (cylinder)); OMPL RRTConnect + IK goal: clear, 2.77 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.47028, 0.39571, -0.41205, -2.00577, -0.23552, 2.08891, 0.72835]
target: {position: [0.5622, 0.2378, 0.294]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0425, length: 0.9256, position: [0.4228, -0.2011, 0.4128], rpy: [0.0, 0.0, -0.1401]}
  - {type: cylinder, radius: 0.0286, length: 0.9256, position: [0.4307, -0.1484, 0.4128], rpy: [0.0, 0.0, -0.1401]}
  - {type: cylinder, radius: 0.0406, length: 0.9256, position: [0.4557, -0.1804, 0.4128], rpy: [0.0, 0.0, -0.1401]}
