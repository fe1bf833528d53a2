# Zhang et al. 2014 (001): C_D 0.405, C_M 0.62, rho 1.29, m 2.75 g, g 9.82 (section VI) as k_D, k_M of eq 4; linear rebound b1..b6 (eq 20).
# Units SI (m, s, kg, rad/s). Load with --model config/models/zhang2014.yaml or the preset name 'zhang2014'.
# Keys: ball (mass, radius); flight (gravity; drag/magnus switches; aero constant|spin_axis_dependent;
#   k_d [1/m], k_m [-] for constant; rho, a_D, b_D, a_M, b_M for spin_axis_dependent; spin_decay [1/s];
#   wind [m/s] air velocity in the table frame; buoyancy); rebound (kind chen_friction|sliding_rolling|
#   zhang_linear|chen_linear and their parameters); table (geometry [m], surface_z, floor_z).
name: zhang2014
ball:
  mass: 0.00275
  radius: 0.02
flight:
  gravity: 9.82
  drag: true
  magnus: true
  aero: constant
  k_d: 0.1193690968631264
  k_m: 0.0036547575335870797
  rho: 1.29
  a_D: 0.505
  b_D: 0.065
  a_M: 0.094
  b_M: -0.026
  spin_decay: 0
  wind: [0, 0, 0]
  buoyancy: false
rebound:
  kind: zhang_linear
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
