# Chen et al. 2010 (000): constant k_d 0.1196, k_m 0.003 (eq 6, trained values of section V), g 9.8015, friction rebound k_v 0.97, mu 0.22 (eq 22-28).
# Units SI (m, s, kg, rad/s). Load with --model config/models/chen2010.yaml or the preset name 'chen2010'.
# Keys: ball (mass, radius); flight (gravity; drag/magnus switches; aero constant|spin_axis_dependent;
#   k_d [1/m], k_m [-] for constant; rho, a_D, b_D, a_M, b_M for spin_axis_dependent; spin_decay [1/s];
#   wind [m/s] air velocity in the table frame; buoyancy); rebound (kind chen_friction|sliding_rolling|
#   zhang_linear|chen_linear and their parameters); table (geometry [m], surface_z, floor_z).
name: chen2010
ball:
  mass: 0.0027
  radius: 0.02
flight:
  gravity: 9.8015
  drag: true
  magnus: true
  aero: constant
  k_d: 0.1196
  k_m: 0.003
  rho: 1.29
  a_D: 0.505
  b_D: 0.065
  a_M: 0.094
  b_M: -0.026
  spin_decay: 0
  wind: [0, 0, 0]
  buoyancy: false
rebound:
  kind: chen_friction
  restitution: 0.97
  restitution_slope: 0
  friction: 0.22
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
