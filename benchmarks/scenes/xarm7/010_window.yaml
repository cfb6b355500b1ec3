# navigation suite: xarm7, family 'window', seed 5000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 219 mm; OMPL RRTConnect + IK goal: clear, 13.22 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [0.02191, -0.64531, -0.0767, 1.25901, -0.15544, 1.20006, 0.04517]
target: {position: [0.4781, -0.2395, 0.42]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0246, 0.4589, 0.9636], position: [0.2379, -0.5384, 0.3695], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.0246, 0.4574, 0.9636], position: [0.5684, 0.1551, 0.3695], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.0246, 0.3101, 0.3883], position: [0.4033, -0.1913, 0.0818], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.0246, 0.3101, 0.3145], position: [0.4033, -0.1913, 0.694], rpy: [0.0, 0.0, -0.4447]}
