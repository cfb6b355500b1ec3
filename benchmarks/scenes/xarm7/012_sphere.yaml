# navigation suite: xarm7, family 'sphere', seed 6003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 38 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 44 mm; OMPL RRTConnect + IK goal: clear, 2.79 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.04466, 0.03712, 0.1724, 1.41576, -0.10833, 0.86789, 0.09653]
target: {position: [0.3924, -0.1954, 0.2687]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1011, position: [0.4327, -0.0709, 0.3971]}
