name: pendubot twin (IROS 2024 records)
plant:
  m1: 0.5234602302310271
  m2: 0.6255677234174437
  l1: 0.2
  l2: 0.3
  r1: 0.2
  r2: 0.25569305436052964
  I1: 0.031887199591513114
  I2: 0.05086984812807257
  Ir: 0.00012836868975928847
  gr: 6.0
  b1: 6.010210785422398e-09
  b2: 4.6268168611953486e-15
  cf1: 0.12226364357287489
  cf2: 0.1018830377544636
  g: 9.81
actuation:
  transport_delay: 0.0003496698440663367
  lag: 0.000148840515067711
  torque_scale:
  - 1.0
  - 1.0
sensing:
  measurement_delay: 0.000335
  position_quantum: 0.00038147554741741054
  velocity: motor_estimate
  velocity_quantum: 0.01098901098901099
  velocity_range: 22.5
timing:
  comm_time: 0.00067
uncertainty:
  actuation.transport_delay: 0.0002219511056839264
  actuation.lag: 8.785455977536596e-05
  plant.cf1: 0.04200609401048977
  plant.cf2: 0.02901904104977685
  plant.b1: 0.00981309865703686
  plant.b2: 5.940856728624843e-08
  plant.Ir: 1.7319682854950114e-05
source:
  records: ../shared/reference/real_hardware/iros2024/pendubot/{ar_eapo,mcpilco}/experimentNN/trajectory.csv.gz
  fit_runs:
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
  holdout_runs:
  - 7
  - 8
  - 9
  - 10
  command: python scripts/calibrate_twin.py --robot both --force
  date: '2026-12-23'
  fit: plant
  timing_from: AR-EAPO runs (2 ms rows); MC-PILCO's 30 ms rows cannot separate delay
    and lag
  effective_delay_s: 1.4669844066336713e-05
  timing_note: the logs fix only E = transport_delay + measurement_delay - comm_time;
    comm_time is assumed (motor driver README, ESD CAN-USB/2) and measurement_delay
    = comm_time / 2
  two_path_timing:
    plant.cf1: 0.07544867882925135
    plant.cf2: 0.08404574593190048
    plant.b1: 0.017940889893908116
    plant.b2: 1.272605439029341e-07
    plant.Ir: 0.00011254461576821791
    delay: 1.0875069397244599e-05
    actuation.lag: 0.00015700169077706956
    fast.fraction: 0.9393805638638006
    fast.lag: 0.00015198609709193422
  sigma: 'standard deviation of per-run fits (timing: AR-EAPO runs; plant: all runs)'
  velocity: motor_estimate (the ICRA 2025 loop); the IROS 2024 loop used backward_difference
  report: results/twin/pendubot/summary.md
