# navigation suite: panda, family 'table', seed 1 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 62 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[7] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link7 - obstacles[6] (box)); OMPL RRTConnect + IK goal: clear, 4.53 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.4413, 0.60213, 0.5521, -1.93184, 0.27165, 2.16255, 0.82244]
target: {position: [0.6658, -0.0194, 0.2136]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.5423, 0.778, 0.03], position: [0.613, 0.0072, 0.0566], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.04, 0.04, 0.3416], position: [0.3761, -0.3546, -0.1292], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.04, 0.04, 0.3416], position: [0.3676, 0.3634, -0.1292], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.04, 0.04, 0.3416], position: [0.8584, -0.3489, -0.1292], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.04, 0.04, 0.3416], position: [0.8499, 0.3691, -0.1292], rpy: [0.0, 0.0, 0.0118]}
  - {type: cylinder, radius: 0.0257, length: 0.2549, position: [0.6672, -0.1378, 0.1991], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.0707, 0.0665, 0.2587], position: [0.6624, 0.1065, 0.201], rpy: [0.0, 0.0, -0.0463]}
  - {type: cylinder, radius: 0.0431, length: 0.2471, position: [0.4915, 0.242, 0.1952], rpy: [0.0, 0.0, 0.0118]}
