# navigation suite: panda, family 'overhang', seed 2001 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 33 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 3.20 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.0014, -0.07142, -0.13241, -1.78177, 0.06923, 2.14852, 0.80248]
target: {position: [0.5303, -0.0505, 0.2932]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4517, 0.588, 0.0234], position: [0.5577, -0.0328, 0.4265], rpy: [0.0, 0.0, -0.0763]}
  - {type: cylinder, radius: 0.025, length: 0.5148, position: [0.7328, -0.311, 0.1574], rpy: [0.0, 0.0, -0.0763]}
  - {type: cylinder, radius: 0.025, length: 0.5148, position: [0.7731, 0.2155, 0.1574], rpy: [0.0, 0.0, -0.0763]}
