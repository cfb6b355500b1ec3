# The paper's Figure 4, left: 3-dof planar arm, 900 elements, target field only.
robot: ../robots/planar3.yaml
map: ../maps/planar3.npz
start: home
target: {position: [0.2, 2.0, 0.0]}
duration: 3.0
hold: 2.0
dt: 0.01
