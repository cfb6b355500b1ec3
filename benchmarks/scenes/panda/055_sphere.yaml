# navigation suite: panda, family 'sphere', seed 6005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 350 mm; OMPL RRTConnect + IK goal: clear, 2.70 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.07437, -0.55788, 0.20716, -2.29173, 0.08736, 1.68455, 0.86317]
target: {position: [0.7123, 0.1169, 0.3607]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.0854, position: [0.5284, 0.092, 0.4681]}
