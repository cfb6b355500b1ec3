# navigation suite: xarm7, family 'sphere', seed 6005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 34 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 367 mm; OMPL RRTConnect + IK goal: clear, 7.80 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.06461, -0.47533, 0.19199, 0.89274, 0.08316, 1.42785, 0.07777]
target: {position: [0.624, 0.1024, 0.2913]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.0748, position: [0.4629, 0.0806, 0.3853]}
