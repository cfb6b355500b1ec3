# The paper's Figure 3: a targeting movement of the 2-dof planar arm, target field only.
robot: ../robots/planar2.yaml
map: ../maps/planar2.npz
start: home
target: {position: [0.2, 1.6, 0.0]}
duration: 2.0
dt: 0.01
