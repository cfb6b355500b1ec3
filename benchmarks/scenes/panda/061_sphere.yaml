# navigation suite: panda, family 'sphere', seed 6023 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 59 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 520 mm; OMPL RRTConnect + IK goal: clear, 2.20 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.19717, -0.79335, -0.41797, -2.72695, -0.08952, 1.47286, 0.80616]
target: {position: [0.6605, 0.1822, 0.6003]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.133, position: [0.4147, 0.0023, 0.5129]}
