# Nakashima et al. (002): rho 1.184, m 2.7 g, r 20 mm, g 9.8, C_D = 0.505 + 0.065 cos(phi), C_M = 0.094 - 0.026 cos(phi) (eq 1-5); sliding/rolling rebound e 0.93, mu 0.25.
# Units SI (m, s, kg, rad/s). Load with --model config/models/nakashima2014.yaml or the preset name 'nakashima2014'.
# Keys: ball (mass, radius); flight (gravity; drag/magnus switches; aero constant|spin_axis_dependent;
#   k_d [1/m], k_m [-] for constant; rho, a_D, b_D, a_M, b_M for spin_axis_dependent; spin_decay [1/s];
#   wind [m/s] air velocity in the table frame; buoyancy); rebound (kind chen_friction|sliding_rolling|
#   zhang_linear|chen_linear and their parameters); table (geometry [m], surface_z, floor_z).
name: nakashima2014
ball:
  mass: 0.0027
  radius: 0.02
flight:
  gravity: 9.8
  drag: true
  magnus: true
  aero: spin_axis_dependent
  k_d: 0.1196
  k_m: 0.003
  rho: 1.184
  a_D: 0.505
  b_D: 0.065
  a_M: 0.094
  b_M: -0.026
  spin_decay: 0
  wind: [0, 0, 0]
  buoyancy: false
rebound:
  kind: sliding_rolling
  restitution: 0.93
  restitution_slope: 0
  friction: 0.25
  inertia_factor: 0.6666666666666666
  b1: [0.75, 0.0015]
  b2: [0.75, 0.0015]
  b3: -0.97
  b4: [-26, 0.53]
  b5: [25, 0.6]
  b6: 0.9
  kx: 0.648819
  cx: 0.010491
  ky: 0.64355
  cy: 0.024064
  kz: -0.707392
  cz: 0.46811
table:
  length: 2.74
  width: 1.525
  net_height: 0.1525
  net_overhang: 0.1525
  surface_z: 0
  floor_z: -0.76
