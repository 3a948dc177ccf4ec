architecture:
  coxa_sensor: back
  femur_sensor: touch
  name: proposed
  routing: all
  source:
    '1': 1
    '2': 2
    '3': 3
    '4': 4
    '5': 5
    '6': 6
gait:
  events: []
  lift_fraction: null
  name: tripod
  period: 2.23
  retract_fraction: null
  retract_shift: null
  swing_duration: 0.5
  swing_start:
    '1': 0.0
    '2': 0.5
    '3': 0.0
    '4': 0.5
    '5': 0.5
    '6': 0.0
network:
  activation_threshold: 0.0
  dt: 0.01
  eps_motor: 4.0
  eps_sensory: 12.0
  eta:
    eta0: 1.0
    kind: constant
    tau: 100.0
  init_state_scale: 0.1
  init_weight_scale: 0.3
  matsuoka:
    alpha: 2.5
    beta: 2.5
    gamma: 0.25
    lambda1: 0.5
    lambda2: 0.05
    tau: 0.5
  motor_coupling:
    lambda1: null
    lambda2: null
  sensory_coupling:
    lambda1: null
    lambda2: null
robot:
  coxa_rest: {}
  coxa_sweep: {}
  flip_tilt: 80.0
  gain:
    coxa: 0.8
    femur: 1.5
  integrator: implicitfast
  kappa:
    coxa: 0.0
    femur: 0.6
  mjcf: phantomx.xml
  name: phantomx-femur-peak
  p_rest:
    coxa: 0.0
    femur: 0.0
  protract_cut: 0.0
  search: 0.0
  servo_force: 1.5
  servo_kp: 15.0
  servo_kv: 0.3
  sigma_e:
    coxa: 1.5
    femur: 3.0
  sigma_f:
    coxa: -1.5
    femur: -3.0
  stance_retract: 0.0
  substeps: 5
  theta1: 0.006666666666666667
  theta2: 0.03
  theta2_coxa: null
  tibia_stance: 70.0
  timestep: 0.002
training:
  duration: 8.0
  log_every: 10
  seed: 0
