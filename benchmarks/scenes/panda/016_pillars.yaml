# navigation suite: panda, family 'pillars', seed 1016 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 74 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 592 mm; OMPL RRTConnect + IK goal: clear, 2.47 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.13085, 0.31621, 0.18312, -1.82995, 0.17932, 2.25168, 0.80315]
target: {position: [0.3723, -0.5056, 0.3952]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0471, length: 0.9024, position: [0.5304, -0.0971, 0.4012], rpy: [0.0, 0.0, -0.272]}
  - {type: cylinder, radius: 0.0435, length: 0.9024, position: [0.4748, -0.215, 0.4012], rpy: [0.0, 0.0, -0.272]}
  - {type: cylinder, radius: 0.0444, length: 0.9024, position: [0.4606, -0.2106, 0.4012], rpy: [0.0, 0.0, -0.272]}
