# navigation suite: panda, family 'table', seed 8 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 53 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_hand - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 2.46 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.57578, 0.63857, -0.57643, -1.86412, -0.03584, 2.28904, 0.833]
target: {position: [0.5926, -0.1423, 0.2221]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.5183, 0.9175, 0.03], position: [0.609, -0.1064, 0.0828], rpy: [0.0, 0.0, -0.173]}
  - {type: box, size: [0.04, 0.04, 0.3678], position: [0.3095, -0.4893, -0.1161], rpy: [0.0, 0.0, -0.173]}
  - {type: box, size: [0.04, 0.04, 0.3678], position: [0.4571, 0.3553, -0.1161], rpy: [0.0, 0.0, -0.173]}
  - {type: box, size: [0.04, 0.04, 0.3678], position: [0.7609, -0.5682, -0.1161], rpy: [0.0, 0.0, -0.173]}
  - {type: box, size: [0.04, 0.04, 0.3678], position: [0.9085, 0.2764, -0.1161], rpy: [0.0, 0.0, -0.173]}
  - {type: box, size: [0.0755, 0.0739, 0.1808], position: [0.558, -0.2669, 0.1882], rpy: [0.0, 0.0, 0.0153]}
  - {type: cylinder, radius: 0.0356, length: 0.1824, position: [0.6145, -0.0169, 0.189], rpy: [0.0, 0.0, -0.173]}
  - {type: box, size: [0.0627, 0.0776, 0.1427], position: [0.4195, -0.3707, 0.1692], rpy: [0.0, 0.0, -0.2797]}
