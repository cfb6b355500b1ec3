# navigation suite: panda, family 'sphere', seed 6011 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 53 cm from the target; the straight joint motion to an IK goal collides (panda_rightfinger - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 389 mm; OMPL RRTConnect + IK goal: clear, 1.74 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.14994, -0.75654, -0.10564, -2.56819, -0.1552, 1.59692, 0.79581]
target: {position: [0.6985, 0.175, 0.2941]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1142, position: [0.5132, 0.031, 0.3827]}
  - {type: sphere, radius: 0.0599, position: [0.37, 0.2498, 0.3844]}
