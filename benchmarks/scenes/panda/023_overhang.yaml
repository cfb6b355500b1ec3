# navigation suite: panda, family 'overhang', seed 2005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 6.47 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.15947, -0.05033, 0.2162, -1.67153, 0.19926, 2.15923, 0.68127]
target: {position: [0.5374, 0.2439, 0.2815]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3994, 0.5014, 0.0259], position: [0.5819, 0.224, 0.3953], rpy: [0.0, 0.0, 0.2177]}
  - {type: cylinder, radius: 0.025, length: 0.4823, position: [0.7952, 0.0452, 0.1412], rpy: [0.0, 0.0, 0.2177]}
  - {type: cylinder, radius: 0.025, length: 0.4823, position: [0.6999, 0.4761, 0.1412], rpy: [0.0, 0.0, 0.2177]}
