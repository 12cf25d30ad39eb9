name: acrobot twin (IROS 2024 records)
plant:
  m1: 0.5234602302310271
  m2: 0.6255677234174437
  l1: 0.2
  l2: 0.3
  r1: 0.2
  r2: 0.25569305436052964
  I1: 0.031887199591513114
  I2: 0.05086984812807257
  Ir: 0.00014957462541050922
  gr: 6.0
  b1: 0.023855645349047015
  b2: 0.0015162744044235521
  cf1: 0.09485128662014956
  cf2: 0.10583169855155074
  g: 9.81
actuation:
  transport_delay: 1.0842021724855044e-18
  lag: 0.0030850854327393548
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
  actuation.transport_delay: 1.3664047212082994e-09
  actuation.lag: 0.00022333757530161567
  plant.cf1: 0.04442737833361226
  plant.cf2: 0.028927586290799782
  plant.b1: 0.030874808574971362
  plant.b2: 0.01438358824435289
  plant.Ir: 2.1722980160187555e-05
source:
  records: ../shared/reference/real_hardware/iros2024/acrobot/{ar_eapo,mcpilco}/experimentNN/trajectory.csv.gz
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
  effective_delay_s: -0.00033499999999999893
  timing_note: the logs fix only E = transport_delay + measurement_delay - comm_time;
    comm_time is assumed (motor driver README, ESD CAN-USB/2) and measurement_delay
    = comm_time / 2
  two_path_timing:
    plant.cf1: 0.1065774879087366
    plant.cf2: 0.0918523351500213
    plant.b1: 1.1787099733123169e-08
    plant.b2: 0.028261856107956524
    plant.Ir: 0.00017208320725046498
    delay: -0.00033488428500542586
    actuation.lag: 0.005308031616444886
    fast.fraction: 0.39729845633259275
    fast.lag: 3.97167074126633e-06
  sigma: 'standard deviation of per-run fits (timing: AR-EAPO runs; plant: all runs)'
  velocity: motor_estimate (the ICRA 2025 loop); the IROS 2024 loop used backward_difference
  report: results/twin/acrobot/summary.md
