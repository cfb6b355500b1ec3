# navigation suite: panda, family 'pillars', seed 1009 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 65 cm from the target; the straight joint motion to an IK goal collides (panda_link7 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 626 mm; OMPL RRTConnect + IK goal: clear, 2.54 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.09618, -0.06325, 0.04844, -2.01854, -0.00873, 2.09587, 0.93155]
target: {position: [0.2817, -0.5127, 0.4327]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0318, length: 1.0864, position: [0.4902, -0.0846, 0.4932], rpy: [0.0, 0.0, -0.4435]}
  - {type: cylinder, radius: 0.044, length: 1.0864, position: [0.4635, -0.1161, 0.4932], rpy: [0.0, 0.0, -0.4435]}
