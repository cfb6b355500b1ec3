# navigation suite: xarm7, family 'table', seed 14 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 41 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[6] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 109 mm; OMPL RRTConnect + IK goal: clear, 19.65 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [0.69504, 0.28076, 0.60327, 1.10526, 0.13415, 0.94831, 0.0493]
target: {position: [0.4558, 0.2167, 0.2329]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4634, 0.7536, 0.0263], position: [0.4395, 0.151, 0.0983], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.035, 0.035, 0.3727], position: [0.3592, -0.2472, -0.1012], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.035, 0.035, 0.3727], position: [0.1313, 0.4158, -0.1012], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.035, 0.035, 0.3727], position: [0.7477, -0.1137, -0.1012], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.035, 0.035, 0.3727], position: [0.5199, 0.5493, -0.1012], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.1041, 0.0689, 0.2197], position: [0.4993, 0.1059, 0.2213], rpy: [0.0, 0.0, 0.2702]}
  - {type: cylinder, radius: 0.033, length: 0.1698, position: [0.4176, 0.3279, 0.1963], rpy: [0.0, 0.0, 0.331]}
  - {type: cylinder, radius: 0.0226, length: 0.143, position: [0.303, 0.3444, 0.1829], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.1006, 0.09, 0.1084], position: [0.244, 0.3385, 0.1656], rpy: [0.0, 0.0, 0.8084]}
  - {type: cylinder, radius: 0.0255, length: 0.1329, position: [0.4384, 0.4406, 0.1779], rpy: [0.0, 0.0, 0.331]}
