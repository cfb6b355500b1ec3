# navigation suite: xarm7, family 'window', seed 5009 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 41 cm from the target; the straight joint motion to an IK goal collides (link6 - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 154 mm; OMPL RRTConnect + IK goal: clear, 10.28 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.20843, -0.47631, -0.27792, 1.15471, -0.00773, 1.07623, 0.14347]
target: {position: [0.5811, -0.2081, 0.2828]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.023, 0.3553, 0.9636], position: [0.3475, -0.5413, 0.3695], rpy: [0.0, 0.0, -0.2563]}
  - {type: box, size: [0.023, 0.5147, 0.9636], position: [0.5481, 0.2242, 0.3695], rpy: [0.0, 0.0, -0.2563]}
  - {type: box, size: [0.023, 0.3564, 0.2548], position: [0.4377, -0.1971, 0.0151], rpy: [0.0, 0.0, -0.2563]}
  - {type: box, size: [0.023, 0.3564, 0.4296], position: [0.4377, -0.1971, 0.6365], rpy: [0.0, 0.0, -0.2563]}
