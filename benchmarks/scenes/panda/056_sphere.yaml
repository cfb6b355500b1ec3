# navigation suite: panda, family 'sphere', seed 6009 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 49 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 366 mm; OMPL RRTConnect + IK goal: clear, 2.48 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.19496, -0.74137, 0.26424, -2.46529, 0.03101, 1.5315, 0.89164]
target: {position: [0.6668, -0.1316, 0.4578]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.112, position: [0.5129, 0.0123, 0.4749]}
  - {type: sphere, radius: 0.0522, position: [0.3677, -0.2129, 0.4805]}
