# navigation suite: panda, family 'bin', seed 4000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 48 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[4] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_hand - obstacles[4] (box)); OMPL RRTConnect + IK goal: clear, 4.46 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.46493, 0.83834, -0.55837, -1.44685, 0.01044, 2.50039, 0.73483]
target: {position: [0.6391, -0.1488, 0.1548]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6904, 0.6537, 0.04], position: [0.5806, -0.1371, 0.0044], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.4117, 0.375, 0.0107], position: [0.5806, -0.1371, 0.0297], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.0107, 0.375, 0.2429], position: [0.3803, -0.128, 0.1558], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.0107, 0.375, 0.2429], position: [0.7809, -0.1462, 0.1558], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.3904, 0.0107, 0.2429], position: [0.5723, -0.3191, 0.1558], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.3904, 0.0107, 0.2429], position: [0.5888, 0.0449, 0.1558], rpy: [0.0, 0.0, -0.0454]}
